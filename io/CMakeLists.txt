peeploc_add_library(io SOURCES
  src/ap_map_h5.cc
  src/h5.cc
  src/dataset_io.cc
  src/provenance.cc)
target_link_libraries(peeploc_io PUBLIC peeploc::core PRIVATE HDF5::HDF5)
