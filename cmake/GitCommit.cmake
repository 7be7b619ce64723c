# Writes OUTPUT (git_commit.cc) with the commit of SOURCE_DIR's checkout, or
# "unknown" outside a checkout (a release tarball) or without git. Run at every
# build by the peeploc_git_commit target (core/CMakeLists.txt); configure_file
# rewrites OUTPUT only when the commit changed, so a build after a commit
# recompiles this one file and relinks, nothing else.
set(commit "unknown")
find_program(GIT_EXECUTABLE git)
if(GIT_EXECUTABLE)
  execute_process(
    COMMAND "${GIT_EXECUTABLE}" -C "${SOURCE_DIR}" describe --always --dirty --abbrev=40 --match=NeVeRmAtCh
    OUTPUT_VARIABLE described
    RESULT_VARIABLE status
    ERROR_QUIET OUTPUT_STRIP_TRAILING_WHITESPACE)
  if(status EQUAL 0 AND NOT described STREQUAL "")
    set(commit "${described}")
  endif()
endif()
set(PEEPLOC_GIT_COMMIT "${commit}")
configure_file("${INPUT}" "${OUTPUT}" @ONLY)
