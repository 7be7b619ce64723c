#include "peeploc/core/provenance.h"

#include <mutex>
#include <utility>

#include "peeploc/core/dataset.h"
#include "peeploc/core/version.h"

namespace peeploc {
namespace {

std::mutex& CommandLineMutex() {
  static std::mutex mutex;
  return mutex;
}

std::string& CommandLine() {
  static std::string command_line;
  return command_line;
}

bool NeedsQuoting(std::string_view arg) {
  if (arg.empty()) return true;
  for (const char c : arg) {
    const bool plain = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                       std::string_view("-_./=:,+@%").find(c) != std::string_view::npos;
    if (!plain) return true;
  }
  return false;
}

}  // namespace

Provenance CurrentProvenance() {
  Provenance p;
  p.software_version = SoftwareVersion();
  p.git_commit = GitCommit();
  std::lock_guard<std::mutex> lock(CommandLineMutex());
  p.command_line = CommandLine();
  return p;
}

void SetProvenanceCommandLine(std::string command_line) {
  std::lock_guard<std::mutex> lock(CommandLineMutex());
  CommandLine() = std::move(command_line);
}

void StampProvenance(Meta& meta) {
  Provenance p = CurrentProvenance();
  meta.software_version = std::move(p.software_version);
  meta.git_commit = std::move(p.git_commit);
  meta.command_line = std::move(p.command_line);
}

std::string ShellJoin(const std::vector<std::string>& args) {
  std::string out;
  for (const std::string& arg : args) {
    if (!out.empty()) out += ' ';
    if (!NeedsQuoting(arg)) {
      out += arg;
      continue;
    }
    out += '\'';
    for (const char c : arg) {
      if (c == '\'') {
        out += "'\\''";
      } else {
        out += c;
      }
    }
    out += '\'';
  }
  return out;
}

}  // namespace peeploc
