// `peeploc calibrate` and `--overlay` through the binary: a calibration on
// simulated data writes an overlay that simulate/validate accept; bad
// overlays and recordings that cannot be calibrated exit 2 naming what is
// wrong, with no output file.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "common/cli_runner.h"
#include "common/temp_dir.h"

namespace {

using peeploc::testing::CommandResult;
using peeploc::testing::RunPeeploc;

const std::string kSource = PEEPLOC_SOURCE_DIR;
const std::string kKnown = kSource + "/scenarios/studies/calibration_known.yaml";
const std::string kMinimal = kSource + "/scenarios/examples/minimal.yaml";

class CalibrateCliTest : public peeploc::testing::TempDirTest {
 protected:
  std::string Write(const std::string& name, const std::string& text) {
    const std::string path = Path(name);
    std::ofstream(path) << text;
    return path;
  }
};

TEST_F(CalibrateCliTest, OverlayFromASimulatedRecordingIsAcceptedOnTopOfAScenario) {
  const std::string data = Path("known.h5");
  ASSERT_EQ(RunPeeploc("simulate " + kKnown + " -q -o " + data).status, 0);
  const std::string overlay = Path("radio.yaml");
  const std::string per_ap = Path("aps.yaml");
  const CommandResult c = RunPeeploc("calibrate --data " + data + " -o " + overlay + " --per-ap " + per_ap + " --json");
  ASSERT_EQ(c.status, 0) << c.out;
  EXPECT_NE(c.out.find("\"schema\": \"peeploc-calibration/1\""), std::string::npos) << c.out;
  EXPECT_NE(c.out.find("\"exchange\": \"one_way_20mhz\", \"exchange_from_dataset\": true"), std::string::npos);
  EXPECT_NE(c.out.find("\"check\": {\"ks_residual\": "), std::string::npos);
  EXPECT_NE(c.out.find("\"defaults\": {\"ks_residual\": "), std::string::npos);
  const CommandResult v = RunPeeploc("validate " + kMinimal + " --overlay " + overlay);
  EXPECT_EQ(v.status, 0) << v.out;
  EXPECT_TRUE(std::filesystem::exists(per_ap));
  const CommandResult s = RunPeeploc("simulate " + kMinimal + " --overlay " + overlay + " -q -o " + Path("sim.h5"));
  EXPECT_EQ(s.status, 0) << s.out;
}

TEST_F(CalibrateCliTest, BadOverlaysExit2AtTheOverlaysLineAndColumn) {
  const std::string bad = Write("bad.yaml", "radio:\n  noise:\n    sigma_nz: 3\n");
  const std::string out = Path("x.h5");
  const CommandResult s = RunPeeploc("simulate " + kMinimal + " --overlay " + bad + " -o " + out);
  EXPECT_EQ(s.status, 2);
  EXPECT_EQ(s.out, "peeploc simulate: " + bad +
                       ":3:5: radio.noise.sigma_nz: unknown key; valid keys: outlier_fraction, outlier_scale_ns, "
                       "sigma_ns\n");
  EXPECT_FALSE(std::filesystem::exists(out));
  const std::string typed = Write("typed.yaml", "radio:\n  path_loss: {exponent: steep}\n");
  const CommandResult r = RunPeeploc("run " + kMinimal + " --overlay " + typed + " -e naive");
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.out, "peeploc run: " + typed +
                       ":2:25: radio.path_loss.exponent: expected a number, got \"steep\"\n");
  const CommandResult d = RunPeeploc("run --data " + out + " --overlay " + typed);
  EXPECT_EQ(d.status, 2);
  EXPECT_EQ(d.out, "peeploc run: option --overlay: only with a SCENARIO (a dataset is not simulated)\n");
  // A sweep's varied key cannot also come from an overlay.
  const std::string spec = Write("spec.yaml", "name: s\nbase: " + kMinimal +
                                                  "\ngrid:\n  radio.noise.sigma_ns: [10, 20]\n");
  const std::string noise = Write("noise.yaml", "radio:\n  noise: {sigma_ns: 5}\n");
  const CommandResult w = RunPeeploc("sweep " + spec + " --overlay " + noise + " -q -o " + Path("w.h5"));
  EXPECT_EQ(w.status, 2);
  EXPECT_EQ(w.out, "peeploc sweep: option --overlay: the overlay sets radio.noise.sigma_ns, which the sweep varies "
                   "(radio.noise.sigma_ns)\n");
}

TEST_F(CalibrateCliTest, PositionLessOrKindLessRecordingsExit2WithNoOutput) {
  // An imported recording with neither truth columns nor aps.csv.
  const std::string m = Write("m.csv",
                              "kind,trace,time_s,ap,range_m,rssi_dbm,x_m,y_m\n"
                              "crowd,w1,0.0,ap1,5.0,-50,1,2\n"
                              "crowd,w1,1.0,ap1,5.5,-51,1,3\n");
  const std::string data = Path("rec.h5");
  ASSERT_EQ(RunPeeploc("import --measurements " + m + " -o " + data).status, 0);
  const std::string out = Path("radio.yaml");
  const CommandResult kind = RunPeeploc("calibrate --data " + data + " -o " + out);
  EXPECT_EQ(kind.status, 2);
  EXPECT_EQ(kind.out, "peeploc calibrate: " + data +
                          ": the dataset (/meta source \"imported\") does not say which exchange produced its "
                          "ranges: give --exchange one_way_20mhz|ftm_20mhz|ftm_40mhz|ftm_80mhz\n");
  const CommandResult truth = RunPeeploc("calibrate --data " + data + " -o " + out + " --exchange ftm_20mhz");
  EXPECT_EQ(truth.status, 2);
  EXPECT_EQ(truth.out, "peeploc calibrate: " + data +
                           ": no ground truth (/truth): calibration needs the true position of every crowd row "
                           "(/truth crowd_x_m, crowd_y_m) and of every AP (/truth/aps x_m, y_m)\n");
  const CommandResult bad_kind = RunPeeploc("calibrate --data " + data + " -o " + out + " --exchange ftm");
  EXPECT_EQ(bad_kind.status, 2);
  EXPECT_EQ(bad_kind.out,
            "peeploc calibrate: option --exchange: unknown kind \"ftm\"; valid kinds: one_way_20mhz, ftm_20mhz, "
            "ftm_40mhz, ftm_80mhz\n");
  EXPECT_FALSE(std::filesystem::exists(out));
  // Nothing but the inputs: no output and no temporary left behind.
  EXPECT_EQ(Entries(), (std::vector<std::string>{"m.csv", "rec.h5"}));
}

}  // namespace
