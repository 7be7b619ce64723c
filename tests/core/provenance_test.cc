// Provenance (core/provenance.h): the commit configured at build time, the
// command line set by the front end, shell quoting of what it records.
#include "peeploc/core/provenance.h"

#include <gtest/gtest.h>

#include <string>
#include <thread>
#include <vector>

#include "peeploc/core/dataset.h"
#include "peeploc/core/version.h"

namespace peeploc {
namespace {

// Either "unknown" (built outside a checkout) or the 40-hex commit, with
// "-dirty" when the tree had uncommitted changes.
TEST(Provenance, GitCommitIsAFullHashOrUnknown) {
  const std::string commit = GitCommit();
  if (commit == "unknown") GTEST_SKIP() << "built outside a git checkout";
  const std::string hash = commit.substr(0, 40);
  ASSERT_GE(commit.size(), 40u) << commit;
  EXPECT_EQ(hash.find_first_not_of("0123456789abcdef"), std::string::npos) << commit;
  EXPECT_TRUE(commit.size() == 40 || commit.substr(40) == "-dirty") << commit;
}

TEST(Provenance, CurrentIsTheBuildAndTheRecordedCommandLine) {
  SetProvenanceCommandLine("");
  Provenance p = CurrentProvenance();
  EXPECT_EQ(p.software_version, SoftwareVersion());
  EXPECT_EQ(p.git_commit, GitCommit());
  EXPECT_EQ(p.command_line, "");
  SetProvenanceCommandLine("peeploc run A.yaml");
  EXPECT_EQ(CurrentProvenance().command_line, "peeploc run A.yaml");
  Meta meta;
  StampProvenance(meta);
  EXPECT_EQ(meta.software_version, SoftwareVersion());
  EXPECT_EQ(meta.git_commit, GitCommit());
  EXPECT_EQ(meta.command_line, "peeploc run A.yaml");
  // Readers on worker threads see it whole (the tsan tier checks the lock).
  std::vector<std::thread> readers;
  for (int i = 0; i < 4; ++i)
    readers.emplace_back([] { EXPECT_EQ(CurrentProvenance().command_line, "peeploc run A.yaml"); });
  for (auto& t : readers) t.join();
  SetProvenanceCommandLine("");
}

TEST(Provenance, ShellJoinQuotesOnlyWhatAShellWouldSplitOrExpand) {
  EXPECT_EQ(ShellJoin({"peeploc", "run", "scenarios/paper/A.yaml", "-e", "peeploc,naive", "--seed=3"}),
            "peeploc run scenarios/paper/A.yaml -e peeploc,naive --seed=3");
  EXPECT_EQ(ShellJoin({"peeploc", "run", "my scenario.yaml", ""}), "peeploc run 'my scenario.yaml' ''");
  EXPECT_EQ(ShellJoin({"-e", "h=peeploc(loss=huber)", "it's", "$HOME", "a*"}),
            "-e 'h=peeploc(loss=huber)' 'it'\\''s' '$HOME' 'a*'");
  EXPECT_EQ(ShellJoin({}), "");
}

}  // namespace
}  // namespace peeploc
