foreach(unit scenario_loader building aps radio radio_exact mobility des protocol simulate simulate_stream)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${unit}_test.cc)
    peeploc_add_test(sim_${unit}_test SOURCES ${unit}_test.cc LIBS peeploc::sim)
  endif()
endforeach()
# Scenario AP changes (aps.changes): simulation, /truth/ap_changes, its HDF5 round trip.
peeploc_add_test(sim_ap_changes_test SOURCES ap_changes_test.cc LIBS peeploc::sim peeploc::io)
# Multi-floor buildings (sim/floors.h): slabs, walks, barometer, dataset groups,
# the single-floor dataset pinned.
peeploc_add_test(sim_floors_test SOURCES floors_test.cc LIBS peeploc::sim peeploc::io HDF5::HDF5)
# A layout per floor (building.floors.layouts): walls per floor segment, walks, placement, loader.
peeploc_add_test(sim_floor_layouts_test SOURCES floor_layouts_test.cc LIBS peeploc::sim)
# Walking clients to be tracked (scenario tracking:, issue 17, docs/tracking.md).
peeploc_add_test(sim_tracking_sim_test SOURCES tracking_sim_test.cc LIBS peeploc::sim peeploc::io)
peeploc_add_test(sim_overlay_test SOURCES overlay_test.cc LIBS peeploc::sim)
# GeoJSON floorplans (building.file, sim/geojson_building.h): round trip, WGS84, bad inputs.
peeploc_add_test(sim_geojson_building_test SOURCES geojson_building_test.cc LIBS peeploc::sim)
# radio.exchange and ftm.bandwidth_mhz (docs/nlos-model.md "Bandwidth"): readings per exchange kind, the bandwidth scaling, the loader keys.
peeploc_add_test(sim_exchange_test SOURCES exchange_test.cc LIBS peeploc::sim)
# The per-event fast paths (docs/benchmarks.md "Round 4"): walk cursor, row appender.
peeploc_add_test(sim_fast_paths_test SOURCES sim_fast_paths_test.cc LIBS peeploc::sim)
