// Shared helpers for tests that drive the `peeploc` binary (its path comes from
// the PEEPLOC_CLI compile definition, set with $<TARGET_FILE:peeploc>).
#pragma once

#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <string>

#include "common/temp_dir.h"

namespace peeploc::testing {

struct CommandResult {
  int status = -1;  // exit status; -1 if the process did not exit normally
  std::string out;  // stdout and stderr merged
};

// Runs `command` through the shell and collects its output.
inline CommandResult RunCommand(const std::string& command) {
  CommandResult result;
  FILE* pipe = popen((command + " 2>&1").c_str(), "r");
  if (pipe == nullptr) return result;
  std::array<char, 4096> buffer{};
  size_t n = 0;
  while ((n = fread(buffer.data(), 1, buffer.size(), pipe)) > 0) result.out.append(buffer.data(), n);
  const int raw = pclose(pipe);
  result.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  return result;
}

// Runs `peeploc <arguments>` through the shell and collects its output;
// `prefix` goes before it ("cd DIR && ").
inline CommandResult RunPeeploc(const std::string& arguments, const std::string& prefix = "") {
  return RunCommand(prefix + std::string(PEEPLOC_CLI) + " " + arguments);
}

}  // namespace peeploc::testing
