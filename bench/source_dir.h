// The source tree, for benchmarks that load the checked-in scenarios.
#pragma once

#include <string>

namespace peeploc::bench {

// From this header's own path (bench/ is one level down), so a benchmark
// needs no compile definition.
inline std::string SourceDir() {
  std::string path = __FILE__;
  for (int up = 0; up < 2; ++up) {
    const size_t slash = path.find_last_of('/');
    path = slash == std::string::npos ? std::string(".") : path.substr(0, slash);
  }
  return path;
}

}  // namespace peeploc::bench
