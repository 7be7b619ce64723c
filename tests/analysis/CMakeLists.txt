foreach(unit stats json report errors results_h5 efficiency walk_errors floor_errors tracks_h5)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${unit}_test.cc)
    peeploc_add_test(analysis_${unit}_test SOURCES ${unit}_test.cc LIBS peeploc::analysis peeploc::io)
  endif()
endforeach()

# The Python tests, on Debian's /usr/bin/python3 with numpy, scipy, pandas, h5py and
# matplotlib (scripts/setup.sh installs them), each given the peeploc binary too:
# - analysis_python_report: analysis/python/peeploc_report.py on synthetic results.h5
#   files built with h5py, and `peeploc report` passing its options through;
# - analysis_python_sweep_plot: the sweep plot and peeploc_data.py on synthetic sweep.h5
#   files (docs/sweeps.md), the worked example of docs/notebooks.md, and a small real
#   `peeploc sweep --keep-errors`;
# - analysis_python_crlb_plot: the Cramér-Rao figures (analysis/python/peeploc_crlb_plot.py,
#   docs/crlb.md).
# - analysis_python_walks_plot: raw PDR vs refined vs true walks (analysis/python/
#   peeploc_walks_plot.py, docs/results-schema.md, "Walks").
# - analysis_python_paper_cdf_plot: the pooled CDFs of `paper --csv-dir`
#   (analysis/python/peeploc_paper_cdf_plot.py, docs/results.md, "peeploc_joint").
# - analysis_python_floors_plot: the per-floor figure of multi-floor results
#   (analysis/python/peeploc_floors_plot.py, issue 19), and `peeploc report` writing it.
find_program(PEEPLOC_SYSTEM_PYTHON3 NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(PEEPLOC_SYSTEM_PYTHON3)
  foreach(py report sweep_plot crlb_plot walks_plot tracks tracking_plot paper_cdf_plot floors_plot)
    add_test(NAME analysis_python_${py}
      COMMAND ${PEEPLOC_SYSTEM_PYTHON3} ${PROJECT_SOURCE_DIR}/tests/analysis/${py}_py_test.py
        ${PROJECT_SOURCE_DIR}/analysis/python ${CMAKE_CURRENT_BINARY_DIR}/${py}_py_test
        $<TARGET_FILE:peeploc>)
    set_tests_properties(analysis_python_${py} PROPERTIES TIMEOUT 300)
  endforeach()
endif()
