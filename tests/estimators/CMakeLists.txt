# Tests of the estimators library (STYLE.md 8).
foreach(unit ranging_fit nlos_fit registry ranging_estimators edge_cases floor_fit)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${unit}_test.cc)
    peeploc_add_test(estimators_${unit}_test SOURCES ${unit}_test.cc LIBS peeploc::estimators OpenMP::OpenMP_CXX)
  endif()
endforeach()
# The contract battery runs over every registry entry, the baselines' included.
peeploc_add_test(estimators_estimator_contract_test SOURCES estimator_contract_test.cc
  LIBS peeploc::estimators peeploc::baselines OpenMP::OpenMP_CXX)
# On simulator output (needs the simulator and the scenarios of the tree).
peeploc_add_test(estimators_slope_on_simulator_test SOURCES slope_on_simulator_test.cc
  LIBS peeploc::estimators peeploc::sim)
# peeploc_joint (issue 16): recovery of known walk errors, and on simulator output.
peeploc_add_test(estimators_joint_refine_test SOURCES joint_refine_test.cc
  LIBS peeploc::estimators)
peeploc_add_test(estimators_joint_on_simulator_test SOURCES joint_on_simulator_test.cc
  LIBS peeploc::estimators peeploc::sim)
# Trackers (issue 17, docs/tracking.md): synthetic walks from the filter's own model.
peeploc_add_test(estimators_tracking_test SOURCES tracking_test.cc LIBS peeploc::estimators)
