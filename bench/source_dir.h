// The source tree, for benchmarks that load the checked-in scenarios.
#pragma once

#include <string>

namespace peeploc::bench {

// The build gives the absolute source directory (bench/CMakeLists.txt): __FILE__
// alone is relative under ccache's CCACHE_BASEDIR (e.g. "../bench/source_dir.h"),
// which holds only when the benchmark runs from the build directory. Without the
// definition (a benchmark built by hand), the header's own path one level up.
inline std::string SourceDir() {
#ifdef PEEPLOC_SOURCE_DIR
  return PEEPLOC_SOURCE_DIR;
#else
  std::string path = __FILE__;
  for (int up = 0; up < 2; ++up) {
    const size_t slash = path.find_last_of('/');
    path = slash == std::string::npos ? std::string(".") : path.substr(0, slash);
  }
  return path;
#endif
}

}  // namespace peeploc::bench
