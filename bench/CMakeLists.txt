# Google Benchmark suite (STYLE.md 9): bench/<x>_benchmark.cc, argument sweeps
# so cost-versus-size curves come for free. Run: build/bench/<x>_benchmark.
foreach(unit walls simulate estimators paper decode fingerprint store sweep joint tracking)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${unit}_benchmark.cc)
    add_executable(${unit}_benchmark ${unit}_benchmark.cc)
    target_link_libraries(${unit}_benchmark PRIVATE peeploc::app_lib benchmark::benchmark peeploc::warnings)
    target_compile_definitions(${unit}_benchmark PRIVATE PEEPLOC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  endif()
endforeach()

# The scipy peer comparison (bench/peer/, docs/peer-comparison.md).
add_subdirectory(peer)

# The perf tier's instruction-count workloads (bench/perf/, .ci/tiers/perf.sh).
add_subdirectory(perf)
