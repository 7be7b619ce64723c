# Tests mirror the libraries (STYLE.md 8): tests/<module>/<unit>_test.cc.
# peeploc_add_test(NAME <name> SOURCES ... LIBS ...) builds one gtest binary and
# registers its tests with ctest.
# The real recordings the tests read live in tests/data (README and licences
# there); the cache variable lets a build point them elsewhere.
set(PEEPLOC_TEST_DATA_DIR "${CMAKE_CURRENT_SOURCE_DIR}/data" CACHE PATH
    "Directory of the real recordings read by tests/baselines/real_data_test.cc")
function(peeploc_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest_main peeploc::warnings peeploc::sanitizers)
  target_compile_definitions(${name} PRIVATE
    PEEPLOC_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    PEEPLOC_TEST_DATA_DIR="${PEEPLOC_TEST_DATA_DIR}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()

add_subdirectory(core)
add_subdirectory(firmware)
add_subdirectory(io)
add_subdirectory(sim)
add_subdirectory(estimators)
add_subdirectory(analysis)
add_subdirectory(app)
foreach(module firmware_host baselines store sweep gate eval hardening)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt)
    add_subdirectory(${module})
  endif()
endforeach()

# Every CI tier installs its own packages through scripts/setup.sh and is listed
# in the README (tests/ci/check_tier_packages.sh; scripts/fresh-root-ci.sh is
# the full check on a bare Debian 12 root).
add_test(NAME CiScripts.TiersInstallTheirPackages
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/ci/check_tier_packages.sh ${PROJECT_SOURCE_DIR})
