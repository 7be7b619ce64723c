// `peeploc check` and a statistic the baseline has no row for (a block added
// after the baseline was recorded): reported as NEW, not a failure, and it
// enters the baseline only with --update-baseline (docs/accuracy-gate.md).
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "common/cli_runner.h"

namespace {

namespace fs = std::filesystem;

using peeploc::testing::ReadBytes;
using peeploc::testing::RunPeeploc;

// The baseline without the `ap` block of `peeploc`, as if that block had been
// declared after the baseline was measured. Returns the number of rows taken out.
int DropBlock(const std::string& text, const std::string& estimator_block, std::string* out) {
  std::istringstream in(text);
  std::string line;
  int dropped = 0;
  while (std::getline(in, line)) {
    if (line.find("," + estimator_block + ",") != std::string::npos) {
      ++dropped;
      continue;
    }
    *out += line + "\n";
  }
  return dropped;
}

// On a temporary baseline of floorplan A at seed 1 (every estimator: ~1 s of
// work per check): NEW rows pass and stay out of the file until
// --update-baseline; then a MISSING row fails.
TEST(GateCli, NewStatisticIsReportedNotGatedAndAcceptedOnlyByUpdate) {
  const fs::path dir = fs::temp_directory_path() / ("peeploc_gate_cli_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string baseline = (dir / "baseline.csv").string();
  const std::string common =
      " --baseline " + baseline + " --scenarios " + PEEPLOC_SOURCE_DIR + "/scenarios/paper -j 2";
  auto made = RunPeeploc("check" + common + " --update-baseline -f A --seeds 1");
  ASSERT_EQ(made.status, 0) << made.out;
  const std::string full = ReadBytes(baseline);
  std::string partial;
  // floorplans A and pooled: 10 statistics each.
  ASSERT_EQ(DropBlock(full, "peeploc,ap", &partial), 20);
  { std::ofstream(baseline, std::ios::binary | std::ios::trunc) << partial; }

  // Compared: the 20 rows are NEW, the gate passes on the others, the file stays.
  auto checked = RunPeeploc("check" + common);
  EXPECT_EQ(checked.status, 0) << checked.out;
  EXPECT_NE(checked.out.find("A/peeploc/ap/median_m"), std::string::npos) << checked.out;
  EXPECT_NE(checked.out.find("0 regressed, 0 improved, 0 missing, 20 new: PASS\n"
                             "20 new statistic(s) not in the baseline, not gated: record them on "
                             "purpose with `peeploc check --update-baseline`\n"),
            std::string::npos)
      << checked.out;
  EXPECT_EQ(ReadBytes(baseline), partial);
  auto json = RunPeeploc("check" + common + " --json");
  EXPECT_EQ(json.status, 0) << json.out;
  EXPECT_NE(json.out.find("\"passed\": true"), std::string::npos) << json.out;
  EXPECT_NE(json.out.find("\"new\": 20\n"), std::string::npos) << json.out;
  EXPECT_NE(json.out.find("\"A/peeploc/ap/median_m\": {"), std::string::npos);
  EXPECT_EQ(ReadBytes(baseline), partial);

  // --update-baseline records them: the file is the full baseline again and
  // nothing is new any more.
  auto updated = RunPeeploc("check" + common + " --update-baseline");
  EXPECT_EQ(updated.status, 0) << updated.out;
  EXPECT_EQ(ReadBytes(baseline), full);
  auto again = RunPeeploc("check" + common);
  EXPECT_EQ(again.status, 0) << again.out;
  EXPECT_NE(again.out.find("0 missing, 0 new: PASS"), std::string::npos) << again.out;
  EXPECT_EQ(again.out.find("not gated"), std::string::npos) << again.out;

  // A statistic the tree no longer measures still fails (MISSING).
  { std::ofstream(baseline, std::ios::binary | std::ios::app) << "A,retired,client,mean_m,1.5\n"; }
  auto missing = RunPeeploc("check" + common);
  EXPECT_EQ(missing.status, 1) << missing.out;
  EXPECT_NE(missing.out.find("A/retired/client/mean_m"), std::string::npos) << missing.out;
  EXPECT_NE(missing.out.find("MISSING"), std::string::npos) << missing.out;
  EXPECT_NE(missing.out.find("1 missing, 0 new: FAIL"), std::string::npos) << missing.out;
  fs::remove_all(dir);
}

}  // namespace
