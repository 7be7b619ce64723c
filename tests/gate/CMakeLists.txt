# The accuracy gate (`peeploc check`, peeploc/eval/gate.h): tolerance logic,
# the baseline file round trip, the NEW-statistic rule, and a deliberately
# worsened estimator failing it.
peeploc_add_test(gate_test SOURCES gate_test.cc LIBS peeploc::eval peeploc::app_lib)
# The NEW-statistic rule through the command line (--update-baseline).
peeploc_add_test(gate_cli_test SOURCES gate_cli_test.cc LIBS peeploc::core)
target_compile_definitions(gate_cli_test PRIVATE PEEPLOC_CLI="$<TARGET_FILE:peeploc>")
add_dependencies(gate_cli_test peeploc)
