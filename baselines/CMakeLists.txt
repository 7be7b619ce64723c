# baselines: the paper's comparison methods (Section 6.3, Table 3) as registered
# estimators: RADAR kNN and DumbLoc XGBoost / random forest fingerprinting, FTM +
# OpenLocate, RSS ranging (docs/baselines.md). XGBoost's C API comes from
# Debian's libxgboost-dev.
find_library(PEEPLOC_XGBOOST_LIB xgboost REQUIRED)
find_path(PEEPLOC_XGBOOST_INCLUDE xgboost/c_api.h REQUIRED)
peeploc_add_library(baselines SOURCES
  src/fingerprints.cc
  src/tree_learner.cc
  src/fingerprint_estimators.cc
  src/ranging_baselines.cc
  src/register.cc
  src/interchange.cc)
target_include_directories(peeploc_baselines PRIVATE ${PEEPLOC_XGBOOST_INCLUDE})
target_link_libraries(peeploc_baselines PUBLIC peeploc::estimators peeploc::core
  PRIVATE ${PEEPLOC_XGBOOST_LIB})
set_property(GLOBAL APPEND PROPERTY PEEPLOC_APP_LIBS peeploc::baselines)
