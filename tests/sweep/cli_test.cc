// `peeploc sweep` / `peeploc merge` end to end, through the binary: invalid
// specs exit 2 naming the key, 1 vs 2 threads and shard+merge give identical
// bytes, and a sweep SIGKILLed mid-way then resumed equals an uninterrupted one.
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
#include <vector>

#include "common/cli_runner.h"
#include "common/h5_content.h"
#include "common/temp_dir.h"

namespace {

namespace fs = std::filesystem;

using peeploc::testing::CommandResult;
using peeploc::testing::H5ContentButProvenance;
using peeploc::testing::ReadBytes;
using peeploc::testing::RunPeeploc;

size_t CountParts(const fs::path& dir) { return peeploc::testing::CountFilesWithExtension(dir, ".part"); }

class SweepCliTest : public peeploc::testing::TempDirTest {
 protected:
  std::string P(const std::string& name) const { return Path(name); }
  // A spec over the small example scenario with `runs` runs (one point per run).
  std::string WriteSpec(int points, int replicates, const std::string& extra = "") {
    std::string walks;
    for (int i = 0; i < points; ++i) walks += (i ? ", " : "") + std::to_string(2 + i % 3);
    std::string text = "name: cli\nbase: " + std::string(PEEPLOC_SOURCE_DIR) +
                       "/scenarios/examples/minimal.yaml\nreplicates: " + std::to_string(replicates) +
                       "\nestimators: [peeploc, naive]\n" + extra;
    if (extra.empty()) text += "cases:\n";
    for (int i = 0; extra.empty() && i < points; ++i)
      text += "  - {crowd.walks: " + std::to_string(2 + i % 3) + ", test_points.count: " +
              std::to_string(5 + i) + "}\n";
    std::ofstream(P("spec.yaml")) << text;
    return P("spec.yaml");
  }
};

TEST_F(SweepCliTest, HelpExplainsEveryOption) {
  const auto r = RunPeeploc("sweep --help");
  EXPECT_EQ(r.status, 0);
  for (const char* o : {"--output", "--threads", "--resume", "--csv", "--quiet", "--shard"})
    EXPECT_NE(r.out.find(o), std::string::npos) << o;
  EXPECT_EQ(RunPeeploc("merge --help").status, 0);
}

TEST_F(SweepCliTest, UnknownKeyPathExitsTwoNamingIt) {
  const std::string spec = WriteSpec(1, 1, "grid:\n  radio.nlos.multipath_kap: [0.1, 0.2]\n");
  const auto r = RunPeeploc("sweep " + spec + " -o " + P("x.h5") + " --quiet");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.out.find(spec + ":6:3: grid.radio.nlos.multipath_kap: unknown scenario key path"),
            std::string::npos)
      << r.out;
  EXPECT_FALSE(fs::exists(P("x.h5")));
}

TEST_F(SweepCliTest, ThreadsAndShardsGiveIdenticalBytes) {
  const std::string spec = WriteSpec(3, 1);
  ASSERT_EQ(RunPeeploc("sweep " + spec + " -o " + P("one.h5") + " -j 1 --quiet --csv " + P("one.csv")).status, 0);
  ASSERT_EQ(RunPeeploc("sweep " + spec + " -o " + P("two.h5") + " -j 2 --quiet --csv " + P("two.csv")).status, 0);
  // The command lines differ in their paths: everything but provenance is equal.
  EXPECT_EQ(H5ContentButProvenance(P("one.h5")), H5ContentButProvenance(P("two.h5")));
  EXPECT_EQ(ReadBytes(P("one.csv")), ReadBytes(P("two.csv")));
  EXPECT_FALSE(fs::exists(P("one.h5.parts")));  // removed once the file is committed
  ASSERT_EQ(RunPeeploc("sweep " + spec + " -o " + P("s0.h5") + " --shard 0/2 --quiet").status, 0);
  ASSERT_EQ(RunPeeploc("sweep " + spec + " -o " + P("s1.h5") + " --shard 1/2 --quiet").status, 0);
  const auto merge = RunPeeploc("merge -o " + P("m.h5") + " " + P("s1.h5") + " " + P("s0.h5"));
  ASSERT_EQ(merge.status, 0) << merge.out;
  EXPECT_EQ(H5ContentButProvenance(P("m.h5")), H5ContentButProvenance(P("one.h5")));
  // The CSV: header, then one row per run and estimator.
  std::istringstream csv(ReadBytes(P("one.csv")));
  std::string header;
  std::getline(csv, header);
  EXPECT_EQ(header.rfind("run,point,replicate,seed,estimator,crowd.walks,test_points.count,client_count,"
                         "client_discarded,client_mean_m",
                         0),
            0)
      << header;
  EXPECT_NE(header.find(",ap_count,ap_unresolved,ap_mean_m,"), std::string::npos);
  int rows = 0;
  for (std::string line; std::getline(csv, line);) ++rows;
  EXPECT_EQ(rows, 6);
}

TEST_F(SweepCliTest, KilledSweepResumesToTheUninterruptedBytes) {
  const int kRuns = 8;
  const std::string spec = WriteSpec(kRuns / 2, 2);
  ASSERT_EQ(RunPeeploc("sweep " + spec + " -o " + P("full.h5") + " -j 2 --quiet").status, 0);

  const std::string out = P("killed.h5");
  const fs::path parts = out + ".parts";
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    // One thread, so the kill lands between runs with some done and some not.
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
  EXPECT_GE(done, 2u);
  EXPECT_LT(done, static_cast<size_t>(kRuns));
  EXPECT_FALSE(fs::exists(out));  // nothing under the final name

  const auto resumed = RunPeeploc("sweep " + spec + " -o " + out + " -j 2 --resume");
  ASSERT_EQ(resumed.status, 0) << resumed.out;
  // Plain progress lines (stderr is a pipe here) end at the total.
  EXPECT_NE(resumed.out.find("sweep: 8/8 runs"), std::string::npos) << resumed.out;
  EXPECT_EQ(H5ContentButProvenance(out), H5ContentButProvenance(P("full.h5")));
}

}  // namespace
