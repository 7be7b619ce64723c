# A project outside the PeepLoc tree that writes its own locator against the
# installed package (docs/packaging.md). Built by .ci/tiers/package.sh:
#   cmake -S tests/package_consumer -B build -DCMAKE_PREFIX_PATH=<install prefix>
cmake_minimum_required(VERSION 3.25)
project(peeploc_package_consumer LANGUAGES CXX)

find_package(peeploc 0.1 REQUIRED)

add_executable(consumer consumer.cc)
target_link_libraries(consumer PRIVATE peeploc::estimators)

# Linking the whole application library proves that every private dependency of
# the static libraries (yaml-cpp, HDF5, OpenMP, SQLite, libpq, ...) is found by
# peeplocConfig.cmake.
add_executable(consumer_app consumer_app.cc)
target_link_libraries(consumer_app PRIVATE peeploc::app_lib)
