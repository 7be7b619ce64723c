# Sweep tests: the spec, the runner (thread / shard identity, parts) and the CLI
# (kill and resume: fork/exec of the peeploc binary).
foreach(unit spec runner errors)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${unit}_test.cc)
    peeploc_add_test(sweep_${unit}_test SOURCES ${unit}_test.cc LIBS peeploc::app_lib)
  endif()
endforeach()
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.cc)
  peeploc_add_test(sweep_cli_test SOURCES cli_test.cc LIBS peeploc::core HDF5::HDF5)
  target_compile_definitions(sweep_cli_test PRIVATE PEEPLOC_CLI="$<TARGET_FILE:peeploc>")
  add_dependencies(sweep_cli_test peeploc)
endif()
# MPI (only with -DPEEPLOC_WITH_MPI=ON): 1 and 2 ranks give the single-process
# bytes, and 2 ranks resume a killed single-process sweep. The launcher flags
# default to Open MPI's (2 ranks on a small machine, CI runs as root).
if(PEEPLOC_WITH_MPI AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/mpi_test.cc)
  find_package(MPI REQUIRED COMPONENTS CXX)
  set(PEEPLOC_MPIEXEC_FLAGS "--oversubscribe --allow-run-as-root" CACHE STRING
      "Flags for ${MPIEXEC_EXECUTABLE} in the MPI sweep test")
  peeploc_add_test(sweep_mpi_test SOURCES mpi_test.cc LIBS peeploc::core HDF5::HDF5)
  target_compile_definitions(sweep_mpi_test PRIVATE PEEPLOC_CLI="$<TARGET_FILE:peeploc>"
    PEEPLOC_MPIEXEC="${MPIEXEC_EXECUTABLE} ${MPIEXEC_NUMPROC_FLAG}"
    PEEPLOC_MPIEXEC_FLAGS="${PEEPLOC_MPIEXEC_FLAGS}")
  add_dependencies(sweep_mpi_test peeploc)
endif()
