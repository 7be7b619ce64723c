// Runs the command line in the test's own process (app::RunCli), for tests
// that need its exit status without a fork of the binary.
#pragma once

#include <string>
#include <vector>

#include "peeploc/app/cli.h"

namespace peeploc::testing {

// `peeploc <arguments...>`: the exit status RunCli returns.
inline int RunCliInProcess(std::vector<std::string> arguments) {
  arguments.insert(arguments.begin(), "peeploc");
  std::vector<char*> argv;
  for (auto& a : arguments) argv.push_back(a.data());
  return app::RunCli(static_cast<int>(argv.size()), argv.data());
}

}  // namespace peeploc::testing
