peeploc_add_test(app_cli_test SOURCES cli_test.cc LIBS peeploc::io)
target_compile_definitions(app_cli_test PRIVATE PEEPLOC_CLI="$<TARGET_FILE:peeploc>")
add_dependencies(app_cli_test peeploc)
