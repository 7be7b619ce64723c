# io tests need only the io library (and the HDF5 C API, to build files our
# writer cannot make: 2-D datasets, fixed-length strings).
foreach(unit h5 dataset_io provenance)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${unit}_test.cc)
    peeploc_add_test(io_${unit}_test SOURCES ${unit}_test.cc LIBS peeploc::io HDF5::HDF5)
  endif()
endforeach()
