configure_file(src/version.cc.in ${CMAKE_CURRENT_BINARY_DIR}/version.cc @ONLY)
peeploc_add_library(core SOURCES
  src/ap_map.cc
  src/geometry.cc
  src/random.cc
  src/statistics.cc
  src/status.cc
  src/text.cc
  src/walls.cc
  ${CMAKE_CURRENT_BINARY_DIR}/version.cc)
target_link_libraries(peeploc_core PUBLIC Eigen3::Eigen)
