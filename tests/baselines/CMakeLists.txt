# Tests of the baselines (docs/baselines.md).
foreach(unit fingerprints tree_learner ranging_baselines simulated_baselines real_data interchange)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${unit}_test.cc)
    peeploc_add_test(baselines_${unit}_test SOURCES ${unit}_test.cc
      LIBS peeploc::baselines peeploc::sim peeploc::io peeploc::estimators)
  endif()
endforeach()
# Interchange `track` rows (docs/interchange.md): import, export, scoring.
peeploc_add_test(baselines_interchange_track_test SOURCES interchange_track_test.cc
  LIBS peeploc::baselines peeploc::sim peeploc::io peeploc::estimators peeploc::analysis)
peeploc_add_test(baselines_carpark_track_test SOURCES carpark_track_test.cc
  LIBS peeploc::baselines peeploc::estimators peeploc::analysis)

# `peeploc run --data` through the command line (tests/common/cli_runner.h).
peeploc_add_test(baselines_run_data_cli_test SOURCES run_data_cli_test.cc LIBS peeploc::core)
target_compile_definitions(baselines_run_data_cli_test PRIVATE PEEPLOC_CLI="$<TARGET_FILE:peeploc>")
add_dependencies(baselines_run_data_cli_test peeploc)

# Bad input to `peeploc import`/`export`, `simulate` and `sweep` through the command line.
peeploc_add_test(baselines_interchange_cli_test SOURCES interchange_cli_test.cc LIBS peeploc::core)
target_compile_definitions(baselines_interchange_cli_test PRIVATE PEEPLOC_CLI="$<TARGET_FILE:peeploc>")
add_dependencies(baselines_interchange_cli_test peeploc)
