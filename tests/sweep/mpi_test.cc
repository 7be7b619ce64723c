// `mpirun -np 2 peeploc sweep` (built with -DPEEPLOC_WITH_MPI=ON): the file is
// the single-process file byte for byte (the same binary without mpirun runs
// as an MPI singleton), rank 0 reports progress up to the total, and 2 ranks
// resume a single-process sweep that was SIGKILLed mid-way to the
// uninterrupted bytes.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>

#include "common/cli_runner.h"
#include "common/h5_content.h"

namespace {

namespace fs = std::filesystem;

using peeploc::testing::CommandResult;
using peeploc::testing::H5ContentButProvenance;
using peeploc::testing::ReadBytes;
using peeploc::testing::RunCommand;

CommandResult Peeploc(const std::string& arguments) { return peeploc::testing::RunPeeploc(arguments); }

CommandResult MpiPeeploc(int ranks, const std::string& arguments) {
  return RunCommand(std::string(PEEPLOC_MPIEXEC) + " " + std::to_string(ranks) + " " + PEEPLOC_MPIEXEC_FLAGS +
                    " " + PEEPLOC_CLI + " " + arguments);
}

size_t CountParts(const fs::path& dir) { return peeploc::testing::CountFilesWithExtension(dir, ".part"); }

class SweepMpiTest : public peeploc::testing::TempDirTest {
 protected:
  std::string P(const std::string& name) const { return Path(name); }
  // `points` points of the small example scenario x `replicates`.
  std::string WriteSpec(int points, int replicates) {
    std::string text = "name: mpi\nbase: " + std::string(PEEPLOC_SOURCE_DIR) +
                       "/scenarios/examples/minimal.yaml\nreplicates: " + std::to_string(replicates) +
                       "\nestimators: [peeploc, naive]\ncases:\n";
    for (int i = 0; i < points; ++i)
      text += "  - {crowd.walks: " + std::to_string(2 + i % 3) + ", test_points.count: " + std::to_string(5 + i) +
              "}\n";
    std::ofstream(P("spec.yaml")) << text;
    return P("spec.yaml");
  }
};

TEST_F(SweepMpiTest, OneAndTwoRanksGiveTheSingleProcessBytes) {
  const std::string spec = WriteSpec(3, 2);
  const auto single = Peeploc("sweep " + spec + " -o " + P("one.h5") + " -j 1 --quiet --csv " + P("one.csv"));
  ASSERT_EQ(single.status, 0) << single.out;  // singleton MPI, no mpirun
  const auto one = MpiPeeploc(1, "sweep " + spec + " -o " + P("r1.h5") + " -j 1 --quiet");
  ASSERT_EQ(one.status, 0) << one.out;
  const auto two = MpiPeeploc(2, "sweep " + spec + " -o " + P("r2.h5") + " -j 1 --csv " + P("r2.csv"));
  ASSERT_EQ(two.status, 0) << two.out;
  EXPECT_EQ(H5ContentButProvenance(P("r1.h5")), H5ContentButProvenance(P("one.h5")));
  EXPECT_EQ(H5ContentButProvenance(P("r2.h5")), H5ContentButProvenance(P("one.h5")));
  EXPECT_EQ(ReadBytes(P("r2.csv")), ReadBytes(P("one.csv")));
  EXPECT_FALSE(fs::exists(P("r2.h5.parts")));
  // Progress comes from rank 0 only (plain lines: stderr is a pipe) and ends at
  // the global total even when the last run finished on rank 1.
  EXPECT_NE(two.out.find("sweep: 6/6 runs"), std::string::npos) << two.out;
  size_t finals = 0;
  for (size_t at = two.out.find("sweep: 6/6 runs"); at != std::string::npos;
       at = two.out.find("sweep: 6/6 runs", at + 1))
    ++finals;
  EXPECT_EQ(finals, 1u) << two.out;
}

TEST_F(SweepMpiTest, ShardOverTwoRanksMergesToTheWholeSweep) {
  const std::string spec = WriteSpec(3, 1);
  ASSERT_EQ(Peeploc("sweep " + spec + " -o " + P("whole.h5") + " -j 1 --quiet").status, 0);
  const auto s0 = MpiPeeploc(2, "sweep " + spec + " -o " + P("s0.h5") + " -j 1 --quiet --shard 0/2");
  ASSERT_EQ(s0.status, 0) << s0.out;
  ASSERT_EQ(Peeploc("sweep " + spec + " -o " + P("s1.h5") + " -j 1 --quiet --shard 1/2").status, 0);
  const auto merge = Peeploc("merge -o " + P("m.h5") + " " + P("s0.h5") + " " + P("s1.h5"));
  ASSERT_EQ(merge.status, 0) << merge.out;
  EXPECT_EQ(H5ContentButProvenance(P("m.h5")), H5ContentButProvenance(P("whole.h5")));
}

TEST_F(SweepMpiTest, TwoRanksResumeAKilledSweepToTheUninterruptedBytes) {
  const int kRuns = 8;
  const std::string spec = WriteSpec(kRuns / 2, 2);
  ASSERT_EQ(Peeploc("sweep " + spec + " -o " + P("full.h5") + " -j 2 --quiet").status, 0);
  const std::string out = P("killed.h5");
  const fs::path parts = out + ".parts";
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    execl(PEEPLOC_CLI, PEEPLOC_CLI, "sweep", spec.c_str(), "-o", out.c_str(), "-j", "1", "--quiet",
          static_cast<char*>(nullptr));
    _exit(127);
  }
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (CountParts(parts) < 2 && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  ASSERT_EQ(kill(child, SIGKILL), 0);
  int status = 0;
  ASSERT_EQ(waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFSIGNALED(status)) << "the sweep finished before it was killed";
  const size_t done = CountParts(parts);
  ASSERT_GE(done, 2u);
  ASSERT_LT(done, static_cast<size_t>(kRuns));
  const auto resumed = MpiPeeploc(2, "sweep " + spec + " -o " + out + " -j 1 --resume");
  ASSERT_EQ(resumed.status, 0) << resumed.out;
  EXPECT_NE(resumed.out.find("sweep: 8/8 runs"), std::string::npos) << resumed.out;
  EXPECT_EQ(H5ContentButProvenance(out), H5ContentButProvenance(P("full.h5")));
  EXPECT_FALSE(fs::exists(parts));
}

TEST_F(SweepMpiTest, InvalidSpecIsReportedOnceAndExitsNonZero) {
  std::ofstream(P("bad.yaml")) << "name: bad\nbase: " << PEEPLOC_SOURCE_DIR
                               << "/scenarios/examples/minimal.yaml\ngrid:\n  crowd.walkz: [1, 2]\n";
  const auto r = MpiPeeploc(2, "sweep " + P("bad.yaml") + " -o " + P("x.h5") + " --quiet");
  EXPECT_NE(r.status, 0);
  const std::string message = "grid.crowd.walkz: unknown scenario key path";
  const size_t first = r.out.find(message);
  ASSERT_NE(first, std::string::npos) << r.out;
  EXPECT_EQ(r.out.find(message, first + 1), std::string::npos) << r.out;  // rank 0 only
  EXPECT_FALSE(fs::exists(P("x.h5")));
}

}  // namespace
