# The perf CI tier's fixed workloads (.ci/tiers/perf.sh counts their
# instructions with callgrind; bench/perf/perf_compare.py compares the counts
# with bench/perf/baseline.csv).
add_executable(perf_workloads perf_workloads.cc)
target_link_libraries(perf_workloads PRIVATE peeploc::sim peeploc::estimators peeploc::warnings)
# An absolute path: the tier runs it from anywhere.
target_compile_definitions(perf_workloads PRIVATE PEEPLOC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
