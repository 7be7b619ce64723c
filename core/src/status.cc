#include "peeploc/core/status.h"

namespace peeploc {

Error MakeError(std::string message, std::string key, std::string file, int line, int column) {
  Error e;
  e.file = std::move(file);
  e.line = line;
  e.column = column;
  e.key = std::move(key);
  e.message = std::move(message);
  return e;
}

std::string Error::ToString() const {
  // Appended piece by piece: `":" + std::to_string(n)` inlines into a memcpy
  // that Debian 12's GCC 12 flags as -Wrestrict (a false positive, GCC PR 105329).
  std::string out;
  if (!file.empty()) {
    out += file;
    if (line > 0) {
      out += ':';
      out += std::to_string(line);
      if (column > 0) {
        out += ':';
        out += std::to_string(column);
      }
    }
    out += ": ";
  }
  if (!key.empty()) {
    out += key;
    out += ": ";
  }
  out += message;
  return out;
}

void CheckFailed(const char* file, int line, const char* condition, const std::string& message) {
  std::fprintf(stderr, "%s:%d: CHECK failed: %s: %s\n", file, line, condition, message.c_str());
  std::abort();
}

}  // namespace peeploc
