# Tests of the AP map store (docs/store.md). PostgreSQL cases run when
# PEEPLOC_TEST_POSTGRES_URI names a server (.ci/tiers/postgres.sh) and skip otherwise.
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/map_store_test.cc)
  peeploc_add_test(store_map_store_test SOURCES map_store_test.cc
    LIBS peeploc::store peeploc::sim peeploc::estimators peeploc::io)
endif()
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/store_cli_test.cc)
  peeploc_add_test(store_cli_test SOURCES store_cli_test.cc LIBS peeploc::core)
  target_compile_definitions(store_cli_test PRIVATE PEEPLOC_CLI="$<TARGET_FILE:peeploc>")
  add_dependencies(store_cli_test peeploc)
endif()
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/change_detection_test.cc)
  # The change test on synthetic readings (store/src/change_detection.h is internal).
  peeploc_add_test(store_change_detection_test SOURCES change_detection_test.cc LIBS peeploc::store)
  target_include_directories(store_change_detection_test PRIVATE ${PROJECT_SOURCE_DIR}/store/src)
endif()
