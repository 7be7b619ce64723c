# The eval library: configuration from parameters, the scenario x seed run loop
# (thread-count independence, which error a failure reports) and the blocks.
peeploc_add_test(eval_run_test SOURCES run_test.cc LIBS peeploc::eval peeploc::app_lib)
# Estimator entries: -e syntax, labels, precedence, duplicates.
peeploc_add_test(eval_configure_test SOURCES configure_test.cc LIBS peeploc::eval peeploc::app_lib)
