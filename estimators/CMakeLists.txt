# estimators: the interface, the registry and the ranging estimators of paper
# Sections 4.2-4.3 (docs/estimators.md). Eigen comes PUBLIC through peeploc::core.
peeploc_add_library(estimators SOURCES
  src/estimator.cc
  src/floor_fit.cc
  src/joint_refine.cc
  src/nlos_fit.cc
  src/ranging_estimators.cc
  src/ranging_fit.cc
  src/registry.cc
  src/stages.cc
  src/track_ekf.cc
  src/track_smoother.cc)
target_link_libraries(peeploc_estimators PUBLIC peeploc::core PRIVATE OpenMP::OpenMP_CXX Ceres::ceres)
