// `peeploc run` through the binary: labelled -e entries, --config with a
// scenario (a file holding only an `estimators:` section), the duplicate entry
// error, and `run --seeds` pooling (the JSON keys, intervals, one results.h5
// per seed, the same bytes whatever the thread count).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "common/cli_runner.h"
#include "common/temp_dir.h"
#include "common/without_provenance.h"

namespace {

using peeploc::testing::CommandResult;
using peeploc::testing::RunPeeploc;

const std::string kMinimal = std::string(PEEPLOC_SOURCE_DIR) + "/scenarios/examples/minimal.yaml";
const std::string kVariants = "-e 'peeploc,peeploc_huber=peeploc(loss=huber)'";

class RunCliTest : public peeploc::testing::TempDirTest {
 protected:
  std::string Write(const std::string& name, const std::string& text) {
    const std::string path = Path(name);
    std::ofstream(path) << text;
    return path;
  }
};

// Members are checked by their order in the document: an estimator's object
// follows its key, its statistics follow it.
size_t Find(const std::string& text, const std::string& needle, size_t from = 0) {
  return text.find(needle, from);
}

TEST_F(RunCliTest, SeedsPoolBothLabelsWithIntervalsWhateverTheThreads) {
  const CommandResult one =
      RunPeeploc("run " + kMinimal + " --seeds 3 " + kVariants + " --json -j 1 -o " + Path("out"));
  ASSERT_EQ(one.status, 0) << one.out;
  const std::string& j = one.out;
  EXPECT_NE(Find(j, "\"schema\": \"peeploc-paper/1\""), std::string::npos) << j;
  EXPECT_NE(Find(j, "\"seeds\": [1, 2, 3]"), std::string::npos) << j;
  // Both labels, pooled, each with per-seed means and a 95% interval.
  const size_t pooled = Find(j, "\"pooled\": {");
  ASSERT_NE(pooled, std::string::npos);
  for (const std::string label : {"peeploc", "peeploc_huber"}) {
    const size_t at = Find(j, "\"" + label + "\": {", pooled);
    ASSERT_NE(at, std::string::npos) << label;
    for (const std::string key :
         {"\"seeds\": 3", "\"seed_means_m\": [", "\"ci95_low_m\": ", "\"ci95_high_m\": "}) {
      EXPECT_NE(Find(j, key, at), std::string::npos) << label << " " << key;
    }
  }
  // The two variants are different estimators: their pooled means differ.
  const size_t a = Find(j, "\"mean_m\": ", Find(j, "\"peeploc\": {", pooled));
  const size_t b = Find(j, "\"mean_m\": ", Find(j, "\"peeploc_huber\": {", pooled));
  EXPECT_NE(j.substr(a, 30), j.substr(b, 30));
  // One results file per seed.
  for (int seed = 1; seed <= 3; ++seed) {
    EXPECT_TRUE(std::filesystem::exists(Path("out/minimal_seed" + std::to_string(seed) + ".h5")))
        << seed;
  }
  const CommandResult two =
      RunPeeploc("run " + kMinimal + " --seed-list 1,2,3 " + kVariants + " --json -j 2");
  ASSERT_EQ(two.status, 0) << two.out;
  // The same document but for the provenance, which records each command line.
  EXPECT_EQ(peeploc::test::WithoutProvenance(one.out), peeploc::test::WithoutProvenance(two.out));
}

// `run -j N` caps the estimators' inner regions at N threads (core/parallel.h)
// and the results do not depend on N: -j 1 and -j2 (the attached form every
// command takes) write the same bytes, provenance included (the thread option
// is left out of the recorded command line). Floorplan A, because its crowd
// (~69k rows) is above the size at which the AP fits run in parallel, so -j2
// really fits on two threads; one estimator keeps it ~1 s.
TEST_F(RunCliTest, RunWritesTheSameBytesWhateverTheThreads) {
  const std::string a = std::string(PEEPLOC_SOURCE_DIR) + "/scenarios/paper/A.yaml";
  const std::filesystem::path one = Path("one"), two = Path("two");
  for (const auto& d : {one, two}) std::filesystem::create_directory(d);
  auto run = [&](const std::filesystem::path& dir, const std::string& threads) {
    return RunPeeploc("run " + a + " -e peeploc -o out.h5 " + threads, "cd " + dir.string() + " && ");
  };
  const CommandResult r1 = run(one, "-j 1");
  ASSERT_EQ(r1.status, 0) << r1.out;
  const CommandResult r2 = run(two, "-j2");
  ASSERT_EQ(r2.status, 0) << r2.out;
  EXPECT_EQ(r1.out, r2.out);
  const std::string bytes = peeploc::testing::ReadBytes(one / "out.h5");
  EXPECT_GT(bytes.size(), 100000u);
  EXPECT_EQ(bytes, peeploc::testing::ReadBytes(two / "out.h5"));
  // `paper` parses -j2 as every command does (it stops at the missing
  // floorplan, after parsing), and an attached value on a flag is refused by name.
  const CommandResult paper = RunPeeploc("paper -j2 --floorplans NoSuch -q");
  EXPECT_EQ(paper.status, 2);
  EXPECT_NE(paper.out.find("NoSuch.yaml"), std::string::npos) << paper.out;
  EXPECT_EQ(paper.out.find("unexpected argument"), std::string::npos) << paper.out;
  const CommandResult flag = RunPeeploc("paper -qx");
  EXPECT_EQ(flag.status, 2);
  EXPECT_EQ(flag.out,
            "peeploc paper: option -q takes no value (got '-qx') (see `peeploc paper --help`)\n");
}

// `paper --csv-dir DIR` writes paper_table.csv and paper_cdf.csv (the exact
// layout is report_test's PaperCsv test); a DIR it cannot make fails before any
// run (exit 2) and leaves no file. The minimal example as the only floorplan
// and one seed keep it ~0.5 s.
TEST_F(RunCliTest, PaperCsvDirWritesTheTableAndTheCdfOrNothing) {
  const std::string scenarios = Path("plans");
  std::filesystem::create_directory(scenarios);
  std::filesystem::copy_file(kMinimal, scenarios + "/M.yaml");
  const std::string csv = Path("csv");
  const CommandResult r = RunPeeploc("paper --scenarios " + scenarios + " -f M --seeds 1 -e peeploc -q --csv-dir " + csv);
  ASSERT_EQ(r.status, 0) << r.out;
  std::ifstream table(csv + "/paper_table.csv"), cdf(csv + "/paper_cdf.csv");
  std::string header, row;
  ASSERT_TRUE(std::getline(table, header));
  EXPECT_EQ(header.rfind("scope,estimator,block,count,discarded,mean_m,", 0), 0u) << header;
  ASSERT_TRUE(std::getline(table, row));
  EXPECT_EQ(row.rfind("M,peeploc,client,", 0), 0u) << row;
  ASSERT_TRUE(std::getline(cdf, header));
  EXPECT_EQ(header, "estimator,block,error_m,probability");
  ASSERT_TRUE(std::getline(cdf, row));
  EXPECT_EQ(row.rfind("peeploc,client,", 0), 0u) << row;
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(csv), std::filesystem::directory_iterator()), 2);

  // A regular file where the directory should be: refused before any run.
  const std::string blocked = Write("blocked", "x");
  const CommandResult bad = RunPeeploc("paper --scenarios " + scenarios + " -f M --seeds 1 -e peeploc -q --csv-dir " + blocked + "/sub");
  EXPECT_EQ(bad.status, 2) << bad.out;
  EXPECT_NE(bad.out.find("peeploc paper: " + blocked + "/sub: cannot create the CSV directory"), std::string::npos) << bad.out;
}

// The pooled table of one's own scenario: intervals, no paper Table 3 columns
// (they belong to the paper's floorplans, `peeploc paper`).
TEST_F(RunCliTest, SeedsTableHasIntervalsAndNoPaperFigures) {
  const CommandResult r = RunPeeploc("run " + kMinimal + " --seeds 2 -e peeploc");
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_EQ(r.out.rfind("== minimal, 2 seeds\npooled over 1 floorplan(s), 2 run(s)", 0), 0u) << r.out;
  EXPECT_NE(r.out.find("mean 95% CI (seeds)"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("paper"), std::string::npos) << r.out;
}

TEST_F(RunCliTest, SeedsNeedAScenarioAndNoSingleSeed) {
  const CommandResult r = RunPeeploc("run " + kMinimal + " --seeds 2 --seed 4");
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.out, "peeploc run: option --seeds: only with a SCENARIO and without --seed\n");
}

TEST_F(RunCliTest, ConfigWithAScenarioAndDuplicateEntries) {
  const std::string two = Write("two.yaml",
                                "estimators:\n"
                                "  - {name: naive}\n"
                                "  - {name: naive, label: naive_wide, params: {margin_m: 5}}\n");
  CommandResult r = RunPeeploc("run " + kMinimal + " --config " + two + " --json");
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("\"naive\": {"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("\"naive_wide\": {"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("\"peeploc\": {"), std::string::npos) << r.out;  // --config beats all
  // -e beats --config.
  r = RunPeeploc("run " + kMinimal + " --config " + two + " -e peeploc --json");
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_EQ(r.out.find("\"naive\": {"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("\"peeploc\": {"), std::string::npos) << r.out;

  const std::string dup = Write("dup.yaml",
                                "estimators:\n"
                                "  - {name: naive}\n"
                                "  - {name: naive, params: {margin_m: 5}}\n");
  r = RunPeeploc("run " + kMinimal + " --config " + dup);
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.out,
            "peeploc run: " + dup +
                ":3:5: estimators.naive: two estimator entries are "
                "labelled \"naive\": naive (" +
                dup + ":2:5) and naive(margin_m=5) (" + dup +
                ":3:5); give one its own label (`label:` in YAML, LABEL=NAME(...) with -e)\n");
  r = RunPeeploc("run " + kMinimal + " -e 'peeploc,x.y=naive'");
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.out,
            "peeploc run: option --estimators: estimator label \"x.y\": use only letters, "
            "digits, '_', ':' and '-' (at least one)\n");
}

TEST_F(RunCliTest, TrackersOptionIsCheckedBeforeSimulating) {
  // --trackers (docs/tracking.md): the -e syntax without labels, each tracker
  // created before anything runs, so a bad entry fails at once with exit 2.
  CommandResult r = RunPeeploc("run " + kMinimal + " --trackers 'smoother(lag=1)'");
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.out,
            "peeploc run: option --trackers: unknown parameter \"lag\" for tracker \"smoother\"; "
            "valid: update_s, range_sigma_ns, reading_sigma_ns, pdr_sigma_frac, pdr_sigma_floor_m, "
            "accel_sigma_mps2, prior_sigma_m, init_sigma_m, nlos, huber_k, window_s, lag_s, "
            "max_iterations, margin_m, heading_bias_sigma_deg, step_scale_sigma\n");
  r = RunPeeploc("run " + kMinimal + " --trackers 'fast=ekf'");
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.out,
            "peeploc run: option --trackers: \"fast=ekf\": trackers take no label (they are keyed "
            "by name)\n");
  r = RunPeeploc("run " + kMinimal + " --trackers 'ekf(huber_k=2),ekf'");
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.out, "peeploc run: option --trackers: tracker \"ekf\" given twice\n");
  r = RunPeeploc("run " + kMinimal + " --trackers 'ukf'");
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.out, "peeploc run: option --trackers: unknown tracker \"ukf\"; valid: ekf, smoother, static\n");
  r = RunPeeploc("run " + kMinimal + " --trackers 'smoother(window_s=4,lag_s=4)'");
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.out,
            "peeploc run: option --trackers: parameter \"window_s\" of tracker \"smoother\": 4 s "
            "must be at least lag_s + 2 update_s = 4.5 s\n");
}

}  // namespace
