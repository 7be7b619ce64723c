# PeepLoc: simulation and benchmarking of crowdsourced indoor localization with
# non-cooperative Wi-Fi ranging (see docs/ARCHITECTURE.md for the map of the code).
cmake_minimum_required(VERSION 3.25)
project(peeploc VERSION 0.1.0 LANGUAGES C CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(PEEPLOC_TOP_LEVEL OFF)
if(CMAKE_SOURCE_DIR STREQUAL PROJECT_SOURCE_DIR)
  set(PEEPLOC_TOP_LEVEL ON)
endif()
option(PEEPLOC_BUILD_TESTS "Build the GoogleTest suite" ${PEEPLOC_TOP_LEVEL})
option(PEEPLOC_BUILD_BENCHMARKS "Build the Google Benchmark suite" ${PEEPLOC_TOP_LEVEL})

set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

include(cmake/PeeplocOptions.cmake)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(Ceres REQUIRED)  # estimators (PRIVATE): peeploc_joint

add_subdirectory(firmware/core)
add_subdirectory(core)
add_subdirectory(io)
add_subdirectory(sim)
add_subdirectory(estimators)
add_subdirectory(analysis)
# eval: estimator configuration, the scenario x seed run loop, scoring, the gate.
add_subdirectory(eval)
# Each of these appends the libraries the app must link to the global property
# PEEPLOC_APP_LIBS; none is optional (the app's commands use them all).
add_subdirectory(firmware/host)
add_subdirectory(baselines)
add_subdirectory(store)
add_subdirectory(sweep)
add_subdirectory(app)

if(PEEPLOC_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  add_subdirectory(tests)
endif()

if(PEEPLOC_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()

# cmake --install: libraries, headers, `peeploc` and the exported package (docs/packaging.md).
include(cmake/PeeplocInstall.cmake)

# libFuzzer targets (clang only: `cmake --preset asan`, docs/reliability.md).
option(PEEPLOC_BUILD_FUZZERS "Build the libFuzzer targets in fuzz/ (clang)" OFF)
if(PEEPLOC_BUILD_FUZZERS)
  add_subdirectory(fuzz)
endif()
