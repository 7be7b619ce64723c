foreach(unit scenario_loader building aps radio radio_exact mobility des protocol simulate simulate_stream)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${unit}_test.cc)
    peeploc_add_test(sim_${unit}_test SOURCES ${unit}_test.cc LIBS peeploc::sim)
  endif()
endforeach()
# Scenario AP changes (aps.changes): simulation, /truth/ap_changes, its HDF5 round trip.
peeploc_add_test(sim_ap_changes_test SOURCES ap_changes_test.cc LIBS peeploc::sim peeploc::io)
peeploc_add_test(sim_overlay_test SOURCES overlay_test.cc LIBS peeploc::sim)
