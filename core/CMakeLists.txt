configure_file(src/version.cc.in ${CMAKE_CURRENT_BINARY_DIR}/version.cc @ONLY)
# The git commit (core/provenance.h): regenerated at every build into one small
# file, rewritten only when the commit changes (cmake/GitCommit.cmake).
add_custom_target(peeploc_git_commit
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
          -DINPUT=${CMAKE_CURRENT_SOURCE_DIR}/src/git_commit.cc.in
          -DOUTPUT=${CMAKE_CURRENT_BINARY_DIR}/git_commit.cc
          -P ${PROJECT_SOURCE_DIR}/cmake/GitCommit.cmake
  BYPRODUCTS ${CMAKE_CURRENT_BINARY_DIR}/git_commit.cc
  COMMENT "" VERBATIM)
peeploc_add_library(core SOURCES
  src/ap_map.cc
  src/ap_map_fields.cc
  src/geometry.cc
  src/provenance.cc
  src/random.cc
  src/statistics.cc
  src/status.cc
  src/text.cc
  src/walls.cc
  ${CMAKE_CURRENT_BINARY_DIR}/version.cc
  ${CMAKE_CURRENT_BINARY_DIR}/git_commit.cc)
add_dependencies(peeploc_core peeploc_git_commit)
target_link_libraries(peeploc_core PUBLIC Eigen3::Eigen)
