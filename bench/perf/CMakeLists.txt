# The perf CI tier's fixed workloads (.ci/tiers/perf.sh counts their
# instructions with callgrind; bench/perf/perf_compare.py compares the counts
# with bench/perf/baseline.csv).
add_executable(perf_workloads perf_workloads.cc)
target_link_libraries(perf_workloads PRIVATE peeploc::sim peeploc::estimators peeploc::warnings)
target_include_directories(perf_workloads PRIVATE ${PROJECT_SOURCE_DIR}/bench)  # ap_samples.h
# An absolute path: the tier runs it from anywhere.
target_compile_definitions(perf_workloads PRIVATE PEEPLOC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# PerfGate.Compare: the comparison on synthetic counts (the tier adds the real
# slowed run under callgrind).
if(PEEPLOC_BUILD_TESTS AND EXISTS /usr/bin/python3)
  add_test(NAME PerfGate.Compare
    COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/perf_compare_test.py
      ${CMAKE_CURRENT_SOURCE_DIR}/perf_compare.py $<TARGET_FILE:perf_workloads>
      ${CMAKE_CURRENT_BINARY_DIR}/perf_compare_test)
  set_tests_properties(PerfGate.Compare PROPERTIES TIMEOUT 60)
endif()

# PerfGate.PaperBreakdown: paper_breakdown.py's parsing and per-estimator
# arithmetic on synthetic callgrind_annotate text (docs/benchmarks.md).
if(PEEPLOC_BUILD_TESTS AND EXISTS /usr/bin/python3)
  add_test(NAME PerfGate.PaperBreakdown
    COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/paper_breakdown_test.py
      ${CMAKE_CURRENT_SOURCE_DIR}/paper_breakdown.py)
  set_tests_properties(PerfGate.PaperBreakdown PROPERTIES TIMEOUT 60)
endif()
