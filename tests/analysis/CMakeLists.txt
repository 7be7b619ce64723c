foreach(unit stats json report errors results_h5 efficiency)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${unit}_test.cc)
    peeploc_add_test(analysis_${unit}_test SOURCES ${unit}_test.cc LIBS peeploc::analysis peeploc::io)
  endif()
endforeach()

# The Python report (analysis/python/peeploc_report.py) on a small synthetic
# results.h5 built with h5py: Debian's /usr/bin/python3 with numpy, h5py and
# matplotlib (scripts/setup.sh installs them).
find_program(PEEPLOC_SYSTEM_PYTHON3 NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(PEEPLOC_SYSTEM_PYTHON3)
  add_test(NAME analysis_python_report
    COMMAND ${PEEPLOC_SYSTEM_PYTHON3} ${PROJECT_SOURCE_DIR}/tests/analysis/report_py_test.py
      ${PROJECT_SOURCE_DIR}/analysis/python ${CMAKE_CURRENT_BINARY_DIR}/report_py_test)
  set_tests_properties(analysis_python_report PROPERTIES TIMEOUT 300)
  # The Cramér-Rao figures (analysis/python/peeploc_crlb_plot.py, docs/crlb.md).
  add_test(NAME analysis_python_crlb_plot
    COMMAND ${PEEPLOC_SYSTEM_PYTHON3} ${PROJECT_SOURCE_DIR}/tests/analysis/crlb_plot_py_test.py
      ${PROJECT_SOURCE_DIR}/analysis/python ${CMAKE_CURRENT_BINARY_DIR}/crlb_plot_py_test)
  set_tests_properties(analysis_python_crlb_plot PROPERTIES TIMEOUT 300)
endif()
