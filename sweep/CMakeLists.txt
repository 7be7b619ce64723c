# sweep: parameter sweeps over scenarios (issue 5, docs/sweeps.md): the sweep
# YAML, the runner (over the eval library's run loop) with durable per-run
# part files (resume), sharding, merging and the sweep.h5 / CSV table.
# -DPEEPLOC_WITH_MPI=ON adds the MPI work queue (src/mpi.cc, peeploc/sweep/mpi.h;
# Debian: openmpi-bin libopenmpi-dev): `mpirun -np K peeploc sweep ...`. MPI is
# a private dependency; PEEPLOC_WITH_MPI is defined for the users of the library
# (the sweep command) because mpi.h exists only then.
option(PEEPLOC_WITH_MPI "Distribute sweeps over MPI ranks (mpirun; needs an MPI library)" OFF)

set(peeploc_sweep_sources src/spec.cc src/table.cc src/runner.cc src/errors.cc)
if(PEEPLOC_WITH_MPI)
  list(APPEND peeploc_sweep_sources src/mpi.cc)
endif()
peeploc_add_library(sweep SOURCES ${peeploc_sweep_sources})
target_link_libraries(peeploc_sweep
  PUBLIC peeploc::core peeploc::sim peeploc::estimators peeploc::analysis peeploc::io peeploc::eval
  PRIVATE yaml-cpp OpenMP::OpenMP_CXX)
if(PEEPLOC_WITH_MPI)
  find_package(MPI REQUIRED COMPONENTS CXX)
  target_link_libraries(peeploc_sweep PRIVATE MPI::MPI_CXX)
  target_compile_definitions(peeploc_sweep PUBLIC PEEPLOC_WITH_MPI=1)
endif()
set_property(GLOBAL APPEND PROPERTY PEEPLOC_APP_LIBS peeploc::sweep)
