# Tests of the estimators library (STYLE.md 8).
foreach(unit ranging_fit registry estimator_contract ranging_estimators edge_cases)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${unit}_test.cc)
    peeploc_add_test(estimators_${unit}_test SOURCES ${unit}_test.cc LIBS peeploc::estimators OpenMP::OpenMP_CXX)
  endif()
endforeach()
# On simulator output (needs the simulator and the scenarios of the tree).
peeploc_add_test(estimators_slope_on_simulator_test SOURCES slope_on_simulator_test.cc
  LIBS peeploc::estimators peeploc::sim)
