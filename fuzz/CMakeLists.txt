# libFuzzer targets (issue 8, docs/reliability.md). Built only with
# -DPEEPLOC_BUILD_FUZZERS=ON and clang (the `asan` preset, build-asan, which also builds the tests); the libraries are then
# compiled with -fsanitize=fuzzer-no-link (coverage) by the preset's flags and
# the targets link -fsanitize=fuzzer. Seed corpora: fuzz/corpus/<target>/.
# Run: .ci/tiers/fuzz-smoke.sh, or build-asan/fuzz/<target> fuzz/corpus/<target>.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "PEEPLOC_BUILD_FUZZERS needs clang (libFuzzer): use `cmake --preset asan`")
endif()

function(peeploc_add_fuzzer name)
  cmake_parse_arguments(ARG "" "" "LIBS" ${ARGN})
  add_executable(${name}_fuzzer ${name}_fuzzer.cc)
  target_compile_features(${name}_fuzzer PRIVATE cxx_std_20)
  target_compile_options(${name}_fuzzer PRIVATE -fsanitize=fuzzer)
  target_link_options(${name}_fuzzer PRIVATE -fsanitize=fuzzer)
  target_compile_definitions(${name}_fuzzer PRIVATE PEEPLOC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_link_libraries(${name}_fuzzer PRIVATE ${ARG_LIBS} peeploc::sanitizers)
endfunction()

peeploc_add_fuzzer(scenario LIBS peeploc::sim)
peeploc_add_fuzzer(record LIBS peeploc::firmware_host)
peeploc_add_fuzzer(phone_inputs LIBS peeploc::firmware_host)
peeploc_add_fuzzer(h5_schema LIBS peeploc::io HDF5::HDF5)
if(TARGET peeploc::sweep)
  peeploc_add_fuzzer(sweep LIBS peeploc::sweep)
endif()
if(TARGET peeploc::baselines)
  peeploc_add_fuzzer(interchange LIBS peeploc::baselines peeploc::io)
endif()
