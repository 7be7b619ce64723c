peeploc_add_library(sim SOURCES
  src/scenario.cc
  src/scenario_schema.cc
  src/scenario_reader.cc
  src/scenario_validate.cc
  src/building.cc
  src/aps.cc
  src/ap_changes.cc
  src/radio.cc
  src/mobility.cc
  src/des.cc
  src/protocol.cc
  src/simulate.cc
  src/simulate_common.cc
  src/baseline_data.cc
  src/firmware_loop.cc
  src/floors.cc
  src/tracking.cc)
target_link_libraries(peeploc_sim PUBLIC peeploc::core peeploc::firmware_core
  PRIVATE yaml-cpp OpenMP::OpenMP_CXX)
