# The accuracy gate (`peeploc check`, peeploc/eval/gate.h): tolerance logic,
# the baseline file round trip, the NEW-statistic rule, and a deliberately
# worsened estimator failing it.
peeploc_add_test(gate_test SOURCES gate_test.cc LIBS peeploc::eval peeploc::app_lib)
