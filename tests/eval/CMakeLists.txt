# The eval library: configuration from parameters, the scenario x seed run loop
# (thread-count independence, which error a failure reports) and the blocks.
peeploc_add_test(eval_run_test SOURCES run_test.cc LIBS peeploc::eval peeploc::app_lib)
# The Cramér-Rao bound (eval/crlb.h, docs/crlb.md).
peeploc_add_test(eval_crlb_test SOURCES crlb_test.cc LIBS peeploc::eval)
