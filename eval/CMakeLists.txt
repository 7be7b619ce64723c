# eval: the one place where estimators are configured from parameters, run over
# scenario x seed (OpenMP, inner regions serial), scored and gated against the
# accuracy baseline (docs/ARCHITECTURE.md, docs/accuracy-gate.md). `peeploc run`,
# `paper`, `check` and `sweep` call it; the app only parses and prints.
peeploc_add_library(eval SOURCES
  src/blocks.cc
  src/configure.cc
  src/run.cc
  src/gate.cc
  src/crlb.cc
  src/tracking.cc
  src/calibration.cc)
target_link_libraries(peeploc_eval
  PUBLIC peeploc::core peeploc::sim peeploc::estimators peeploc::analysis
  PRIVATE OpenMP::OpenMP_CXX)
