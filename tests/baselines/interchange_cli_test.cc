// Bad input through the command line (docs/interchange.md): `peeploc import`
// accounts for every row and warns about data it cannot localize, `peeploc
// export` carries the building outline so that a re-import needs no --bounds,
// and an error that echoes a 2 MB value (CSV, scenario YAML, sweep YAML) shows
// at most about 80 characters of it with its length.
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "common/cli_runner.h"
#include "common/temp_dir.h"

namespace {

namespace fs = std::filesystem;
using peeploc::testing::ReadBytes;
using peeploc::testing::RunPeeploc;

class BadInputCli : public peeploc::testing::TempDirTest {
 protected:
  std::string Write(const std::string& name, const std::string& text) {
    const fs::path p = dir_ / name;
    std::ofstream(p, std::ios::binary) << text;
    return p.string();
  }
};

const char kHeader[] = "kind,trace,time_s,ap,rtt_ns,rssi_dbm,x_m,y_m\n";

TEST_F(BadInputCli, SkipBadRowsReportsImportedAndSkippedThatAddUp) {
  // 5 good rows, 3 bad ones.
  const std::string m = Write("m.csv", std::string(kHeader) +
                                           "crowd,w,0,a,10000,-50,1,2\n"
                                           "crowd,w,1,b,10000,-50,1,2\n"
                                           "crowd,w,2,c,10000,abc,1,2\n"
                                           "crowd,w,3,c,10000,-50,1,2\n"
                                           "crowd,w,4,c\x1b,10000,-50,1,2\n"
                                           "test,p,0,a,10000,-50,,\n"
                                           "test,p,1,b,10000,-50,,,\n"
                                           "test,p,2,c,10000,-50,,\n");
  const std::string out = (dir_ / "d.h5").string();
  const auto r = RunPeeploc("import --measurements " + m + " --skip-bad-rows -o " + out);
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("peeploc import: skipped: " + m + ":4:19: rssi_dbm: \"abc\" is not a number\n"),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("peeploc import: skipped: " + m + ":6:12: ap: control byte 0x1B in a field\n"),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("peeploc import: skipped: " + m + ":8: expected 8 fields, got 9\n"),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("read 8 rows: imported 5, skipped 3; 3 crowd, 2 test readings, 0 fingerprint "
                       "rows, 1 test points, 3 APs -> " +
                       out + "\n"),
            std::string::npos)
      << r.out;
  EXPECT_EQ(r.out.find("warning"), std::string::npos) << r.out;

  // Without --skip-bad-rows the first bad row fails the import: exit 2, no output file.
  const std::string none = (dir_ / "none.h5").string();
  const auto f = RunPeeploc("import --measurements " + m + " -o " + none);
  EXPECT_EQ(f.status, 2) << f.out;
  EXPECT_EQ(f.out, "peeploc import: " + m + ":4:19: rssi_dbm: \"abc\" is not a number\n");
  EXPECT_FALSE(fs::exists(none));
}

TEST_F(BadInputCli, AnImportWithoutTestPointsOrWithFewerThanThreeApsWarns) {
  const std::string m = Write("m.csv", std::string(kHeader) +
                                           "crowd,w,0,a,10000,-50,1,2\n"
                                           "crowd,w,1,b,10000,-50,1,2\n");
  const auto r = RunPeeploc("import --measurements " + m + " -o " + (dir_ / "d.h5").string());
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("peeploc import: warning: " + m +
                       ": no test points (no kind=test rows): there is nothing to localize\n"),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("peeploc import: warning: " + m + ": only 2 APs: a 2-D fix needs at least 3\n"),
            std::string::npos)
      << r.out;
  EXPECT_TRUE(fs::exists(dir_ / "d.h5"));
}

// import --bounds -> export -> import without --bounds -> export: the two
// exports are byte-identical, the outline included.
TEST_F(BadInputCli, ExportWritesTheBoundsSoARoundTripNeedsNoBoundsOption) {
  std::string csv = std::string(kHeader);
  for (const char* ap : {"a", "b", "c"}) {
    csv += std::string("crowd,w,0.25,") + ap + ",10000.125,-50,1.5,2\n";
    csv += std::string("test,p,0,") + ap + ",10000,-51,,\n";
  }
  const std::string m = Write("m.csv", csv);
  const std::string d1 = (dir_ / "d1.h5").string(), d2 = (dir_ / "d2.h5").string();
  ASSERT_EQ(RunPeeploc("import --measurements " + m + " --bounds -5.5,-6,25.125,30 -o " + d1).status, 0);
  const auto e1 = RunPeeploc("export " + d1 + " --csv " + (dir_ / "e1").string());
  ASSERT_EQ(e1.status, 0) << e1.out;
  const std::string first = ReadBytes(dir_ / "e1" / "measurements.csv");
  EXPECT_EQ(first.substr(0, first.find("kind,")),
            "# peeploc interchange v1 (docs/interchange.md)\n# bounds_m: -5.5,-6,25.125,30\n");
  const auto i2 =
      RunPeeploc("import --measurements " + (dir_ / "e1" / "measurements.csv").string() + " -o " + d2);
  ASSERT_EQ(i2.status, 0) << i2.out;
  ASSERT_EQ(RunPeeploc("export " + d2 + " --csv " + (dir_ / "e2").string()).status, 0);
  EXPECT_EQ(ReadBytes(dir_ / "e2" / "measurements.csv"), first);
}

TEST_F(BadInputCli, ALongValueIsEchoedShortWithItsLength) {
  const std::string big(2 * 1024 * 1024, '7');
  // Interchange CSV.
  const std::string m = Write("m.csv", std::string(kHeader) + "crowd,w,0,a,10000,x" + big + ",1,2\n");
  const auto c = RunPeeploc("import --measurements " + m + " -o " + (dir_ / "d.h5").string());
  EXPECT_EQ(c.status, 2);
  EXPECT_EQ(c.out, "peeploc import: " + m + ":2:19: rssi_dbm: \"x" + std::string(76, '7') +
                       "...\" (2097153 bytes) is not a number\n");
  // Scenario YAML: the paper's scenario C with a 2 MB seed.
  std::string scenario = ReadBytes(std::string(PEEPLOC_SOURCE_DIR) + "/scenarios/paper/C.yaml");
  const size_t seed_at = scenario.find("\nseed: ");
  ASSERT_NE(seed_at, std::string::npos);
  scenario.replace(seed_at + 7, scenario.find('\n', seed_at + 1) - seed_at - 7, big);
  const std::string s = Write("s.yaml", scenario);
  const auto y = RunPeeploc("simulate " + s + " -o " + (dir_ / "s.h5").string());
  EXPECT_EQ(y.status, 2) << y.out.substr(0, 300);
  EXPECT_EQ(y.out, "peeploc simulate: " + s + ":5:7: seed: expected a non-negative integer, got \"" +
                       std::string(77, '7') + "...\" (2097152 bytes)\n")
      << y.out.substr(0, 300);
  EXPECT_FALSE(fs::exists(dir_ / "s.h5"));
  // Sweep YAML.
  const std::string w = Write("w.yaml", "name: w\nbase: " + std::string(PEEPLOC_SOURCE_DIR) +
                                            "/scenarios/paper/C.yaml\nseed: " + big + "\n");
  const auto sw = RunPeeploc("sweep " + w + " -o " + (dir_ / "w.h5").string());
  EXPECT_EQ(sw.status, 2) << sw.out.substr(0, 300);
  EXPECT_LT(sw.out.size(), 400u) << sw.out.substr(0, 300);
  EXPECT_NE(sw.out.find("seed: expected an unsigned integer, got '" + std::string(77, '7') +
                        "...' (2097152 bytes)"),
            std::string::npos)
      << sw.out.substr(0, 300);
}

}  // namespace
