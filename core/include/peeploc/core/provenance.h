// What produced an output: the software version, the git commit it was built
// from and the command line. Every writer of a file or JSON document records
// it (docs/hdf5-schema.md, docs/results-schema.md, "Provenance").
//
// The command line is set once, by the `peeploc` front end before any work
// (app/src/cli.cc), with the thread options left out (-j/--threads: results do
// not depend on them, so files stay byte-identical across thread counts; MPI
// ranks come from the launcher, never from our command line). Library users
// and tests that set nothing record an empty command line.
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace peeploc {

struct Meta;

struct Provenance {
  std::string software_version;  // SoftwareVersion()
  std::string git_commit;        // GitCommit()
  std::string command_line;      // as set by SetProvenanceCommandLine, "" if never set
};

// The commit of the checkout the build was configured from (`git describe
// --always --dirty --abbrev=40`: the full hash, "-dirty" when the tree had
// uncommitted changes), refreshed at every build into one small generated
// file (cmake/GitCommit.cmake); "unknown" when built outside a git checkout.
const char* GitCommit();

// This process's provenance. Thread-safe.
Provenance CurrentProvenance();

// Records the command line CurrentProvenance() reports. Thread-safe; the front
// end calls it once per command.
void SetProvenanceCommandLine(std::string command_line);

// Sets meta's software_version, git_commit and command_line to this
// process's: every producer of a dataset (simulate, ingest, import) calls it.
void StampProvenance(Meta& meta);

// `args` joined by spaces, each quoted for a POSIX shell when it needs it
// ('it'\''s'), so the recorded line can be pasted back into a shell.
std::string ShellJoin(const std::vector<std::string>& args);

}  // namespace peeploc
