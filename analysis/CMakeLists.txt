# analysis: error statistics, CDFs, confidence intervals, JSON/text reports and
# the results.h5 writer (DESIGN.md, Outputs). Python plotting and the report in
# python/ (peeploc_report.py).
peeploc_add_library(analysis SOURCES
  src/stats.cc
  src/json.cc
  src/report.cc
  src/errors.cc
  src/results_h5.cc
  src/efficiency.cc
  src/tracking.cc)
# estimators is PUBLIC: errors.h takes est::EstimatorOutput. io stays PRIVATE
# (results_h5.cc only); HDF5 never reaches analysis' users.
target_link_libraries(peeploc_analysis PUBLIC peeploc::core peeploc::estimators PRIVATE peeploc::io)
