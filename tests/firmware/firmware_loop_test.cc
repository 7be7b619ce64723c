// Firmware in the loop, end to end: the scenario run through fw::Injector and
// fw::Sniffer (sim/firmware_loop.h) gives a serial recording that ingests into
// the simulator's own rows, and the estimators give the same results on both.
//
// The record carries RSSI as an int8 dBm (ESP-IDF's rx_ctrl.rssi), so the
// ingested RSSI is the simulator's rounded to whole dBm, and the estimators'
// RSSI weights (ranging_fit.cc) see those; the comparison of estimator results
// is therefore exact against the simulator's dataset with that one documented
// quantisation applied. Everything else (times, positions, AP, cycles, test
// points) must match bit for bit.
#include "peeploc/sim/firmware_loop.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <set>

#include "common/dataset_compare.h"
#include "common/in_process_cli.h"
#include "peeploc/app/cli.h"
#include "peeploc/estimators/registry.h"
#include "peeploc/firmware_host/decoder.h"
#include "peeploc/firmware_host/ingest.h"
#include "peeploc/firmware_host/inputs.h"
#include "peeploc/io/dataset_io.h"
#include "peeploc/sim/scenario_loader.h"
#include "peeploc/sim/simulate.h"

namespace peeploc::sim {
namespace {

namespace fs = std::filesystem;
using ::peeploc::testing::kCrowdColumnsButRssi;
using ::peeploc::testing::kTestColumnsButRssi;
using ::peeploc::testing::SameRow;

// Small but complete: walls (NLOS, wall attenuation), 5 APs, 3 walks, 4 test
// points; a low beacon cutoff lets the injector range weak links, so frames
// are lost, re-sent (Retry bit) and given up on (the sniffer's timeout path).
constexpr char kScenario[] = R"(name: fil_small
seed: 11
building:
  length_m: 60
  width_m: 24
aps:
  placement: explicit
  height_m: 2.7
  list:
    - {x_m: 5, y_m: 3, model: netgear_r6300v2}
    - {x_m: 55, y_m: 3, model: asus_rt_ac86u}
    - {x_m: 30, y_m: 21, model: netgear_r6300v2}
    - {x_m: 30, y_m: 8, model: asus_rt_ac86u}
    - {x_m: 12, y_m: 20, model: asus_rt_ac86u}
radio:
  ranging: {max_retries: 2}
  beacon: {cutoff_dbm: -88}
crowd:
  walks: 3
test_points:
  count: 4
)";

Scenario LoadSmall() {
  auto s = LoadScenarioText(kScenario, "fil_small.yaml");
  EXPECT_TRUE(s.ok()) << s.error().ToString();
  return s.value();
}

double FirmwareRssi(double rssi_dbm) { return std::clamp(std::round(rssi_dbm), -128.0, 127.0); }

// `outline`: the building's, as a deployment knows it (IngestOptions::bounds;
// without it the ingest takes the extent of the trajectories and test points).
Result<Dataset> Ingest(const FirmwareRecording& rec, const Rect& outline) {
  std::vector<fwhost::WalkInput> walks;
  for (size_t w = 0; w < rec.walks.size(); ++w) {
    fwhost::WalkInput in;
    in.name = "walk_" + std::to_string(w);
    const auto decoded = fwhost::DecodeBytes(rec.walks[w].serial);
    EXPECT_EQ(decoded.stats.corrupt, 0u);
    in.records = decoded.records;
    auto pdr = fwhost::ParseTrajectoryCsv(rec.walks[w].trajectory_csv, in.name);
    if (!pdr.ok()) return pdr.error();
    in.pdr = pdr.value();
    walks.push_back(std::move(in));
  }
  const auto test = fwhost::DecodeBytes(rec.test_serial);
  EXPECT_EQ(test.stats.corrupt, 0u);
  auto points = fwhost::ParseTestPoints(rec.test_points_csv, "test_points.csv");
  if (!points.ok()) return points.error();
  fwhost::IngestOptions options;
  options.device_name = "esp32s3_pair";
  options.bounds = outline;
  return fwhost::BuildDataset(walks, test.records, 0, points.value(), options);
}

class FirmwareLoopTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    const Scenario scenario = LoadSmall();
    auto simulated = Simulate(scenario, {}, &sim_stats_);
    ASSERT_TRUE(simulated.ok()) << simulated.error().ToString();
    sim_ = new Dataset(std::move(simulated.value()));
    auto rec = SimulateFirmwareInTheLoop(scenario);
    ASSERT_TRUE(rec.ok()) << rec.error().ToString();
    rec_ = new FirmwareRecording(std::move(rec.value()));
    auto ingested = Ingest(*rec_, sim_->obs.world.bounds);
    ASSERT_TRUE(ingested.ok()) << ingested.error().ToString();
    fil_ = new Dataset(std::move(ingested.value()));
  }
  static void TearDownTestSuite() {
    delete sim_;
    delete rec_;
    delete fil_;
  }
  static inline SimulateStats sim_stats_;
  static inline Dataset* sim_ = nullptr;
  static inline FirmwareRecording* rec_ = nullptr;
  static inline Dataset* fil_ = nullptr;
};

TEST_F(FirmwareLoopTest, TheFirmwareRanTheProtocol) {
  const FirmwareLoopStats& s = rec_->stats;
  // Every dummy frame the injector sent reached the sniffer, once per attempt:
  // the simulator's frames_sent counts attempts.
  EXPECT_GT(s.injector.dummies_sent, 1000u);
  EXPECT_EQ(s.sniffer.dummies, s.injector.dummies_sent + s.sniffer.retries);
  EXPECT_EQ(static_cast<int64_t>(s.sniffer.dummies), sim_stats_.frames_sent);
  EXPECT_GT(s.sniffer.retries, 0u);  // max_retries: 2 and lossy links
  // An attempt with an ACK is a record; exchanges whose every attempt went
  // unanswered end in the sniffer's timeout, never in a wrong pairing.
  EXPECT_EQ(static_cast<int64_t>(s.sniffer.paired), sim_stats_.frames_sent - sim_stats_.frames_lost);
  EXPECT_GT(s.sniffer.timeouts, 0u);
  EXPECT_EQ(s.sniffer.paired + s.sniffer.timeouts, s.injector.dummies_sent);
  EXPECT_EQ(s.sniffer.no_ack, 0u);
  EXPECT_EQ(s.sniffer.unmatched_acks, 0u);
  EXPECT_EQ(s.sniffer.queue_overflows, 0u);
  EXPECT_EQ(s.injector.tx_failures, 0u);
  EXPECT_EQ(s.injector.probes_sent, s.injector.intervals);
  EXPECT_GT(s.injector.beacons_taken, 0u);
  EXPECT_LT(s.injector.beacons_taken, s.injector.beacons);  // the RSSI gate bites
  // Beacons under the cutoff reach the injector and its gate drops them: the
  // ones the simulator counts as below the cutoff, no more, no fewer.
  EXPECT_EQ(static_cast<int64_t>(s.injector.beacons - s.injector.beacons_taken),
            sim_stats_.beacons_below_cutoff);
  EXPECT_EQ(s.test_points, 4);
  EXPECT_EQ(s.walk_records, static_cast<int64_t>(sim_->obs.crowd.size()));
  EXPECT_EQ(s.test_records, static_cast<int64_t>(sim_->obs.test.size()));
  // Each record is one 35-byte frame on the wire.
  size_t bytes = rec_->test_serial.size();
  for (const auto& w : rec_->walks) bytes += w.serial.size();
  EXPECT_EQ(bytes, fw::kRecordFrameLen * static_cast<size_t>(s.walk_records + s.test_records));
}

TEST_F(FirmwareLoopTest, IngestedRowsAreTheSimulatorsRows) {
  const Observations& a = sim_->obs;
  const Observations& b = fil_->obs;
  ASSERT_EQ(b.aps.bssid, a.aps.bssid);  // every AP heard; sorted == placement order
  ASSERT_EQ(b.walks.size(), a.walks.size());
  ASSERT_EQ(b.crowd.size(), a.crowd.size());
  ASSERT_GT(a.crowd.size(), 1000u);
  for (size_t i = 0; i < a.crowd.size(); ++i) {
    ASSERT_TRUE(SameRow(b.crowd, i, a.crowd, i, kCrowdColumnsButRssi)) << i;
    ASSERT_EQ(b.crowd.rssi_dbm[i], FirmwareRssi(a.crowd.rssi_dbm[i])) << i;
  }
  ASSERT_EQ(b.test_points.size(), a.test_points.size());
  ASSERT_EQ(b.test.size(), a.test.size());
  for (size_t i = 0; i < a.test.size(); ++i) {
    ASSERT_TRUE(SameRow(b.test, i, a.test, i, kTestColumnsButRssi)) << i;
    ASSERT_EQ(b.test.rssi_dbm[i], FirmwareRssi(a.test.rssi_dbm[i])) << i;
  }
  ASSERT_TRUE(fil_->truth.has_value());
  EXPECT_EQ(fil_->truth->test_x_m, sim_->truth->test_x_m);
  EXPECT_EQ(fil_->truth->test_y_m, sim_->truth->test_y_m);
  // The phone's trajectory log is the simulator's estimated trajectory.
  EXPECT_EQ(b.trajectory.time_ns, a.trajectory.time_ns);
  EXPECT_EQ(b.trajectory.est_x_m, a.trajectory.est_x_m);
  EXPECT_EQ(b.trajectory.est_y_m, a.trajectory.est_y_m);
  EXPECT_EQ(b.trajectory.source, a.trajectory.source);
}

TEST_F(FirmwareLoopTest, EstimatorsGiveTheSameResults) {
  // The reference: the simulator's dataset with RSSI in whole dBm, as the
  // record carries it. The recording was ingested with the building outline
  // (IngestOptions::bounds): the estimators bound their fits by the world.
  Observations reference = sim_->obs;
  for (double& r : reference.crowd.rssi_dbm) r = FirmwareRssi(r);
  for (double& r : reference.test.rssi_dbm) r = FirmwareRssi(r);
  const Observations& recorded = fil_->obs;
  // And with the GPS-to-PDR hand-off time as the trajectory log gives it (its
  // last GPS-sourced sample, firmware/host/src/ingest.cc), not the simulator's
  // exact switch: peeploc_joint anchors each walk's correction there.
  ASSERT_EQ(recorded.walks.switch_ns.size(), reference.walks.switch_ns.size());
  reference.walks.switch_ns = recorded.walks.switch_ns;
  const Rect& outline = sim_->obs.world.bounds;
  ASSERT_EQ(recorded.world.bounds.min.x, outline.min.x);
  ASSERT_EQ(recorded.world.bounds.min.y, outline.min.y);
  ASSERT_EQ(recorded.world.bounds.max.x, outline.max.x);
  ASSERT_EQ(recorded.world.bounds.max.y, outline.max.y);

  est::Registry registry;
  est::RegisterBuiltinEstimators(registry);
  int compared = 0;
  for (const std::string& name : registry.names()) {
    auto estimator = registry.Create(name, {});
    ASSERT_TRUE(estimator.ok()) << estimator.error().ToString();
    if (estimator.value()->needs_ap_truth()) continue;  // a recording has no AP truth
    auto want = estimator.value()->Run(reference, nullptr);
    auto got = estimator.value()->Run(recorded, nullptr);
    ASSERT_TRUE(want.ok()) << name << ": " << want.error().ToString();
    ASSERT_TRUE(got.ok()) << name << ": " << got.error().ToString();
    ASSERT_EQ(got->aps.size(), want->aps.size()) << name;
    for (size_t j = 0; j < want->aps.size(); ++j) {
      EXPECT_EQ(got->aps[j].status, want->aps[j].status) << name << " AP " << j;
      EXPECT_EQ(got->aps[j].x_m, want->aps[j].x_m) << name << " AP " << j;
      EXPECT_EQ(got->aps[j].y_m, want->aps[j].y_m) << name << " AP " << j;
      EXPECT_EQ(got->aps[j].offset_ns, want->aps[j].offset_ns) << name << " AP " << j;
      EXPECT_EQ(got->aps[j].slope_ns_per_m, want->aps[j].slope_ns_per_m) << name << " AP " << j;
      EXPECT_EQ(got->aps[j].covariance, want->aps[j].covariance) << name << " AP " << j;
    }
    ASSERT_EQ(got->fixes.size(), want->fixes.size()) << name;
    int converged = 0;
    for (size_t p = 0; p < want->fixes.size(); ++p) {
      EXPECT_EQ(got->fixes[p].status, want->fixes[p].status) << name << " point " << p;
      EXPECT_EQ(got->fixes[p].x_m, want->fixes[p].x_m) << name << " point " << p;
      EXPECT_EQ(got->fixes[p].y_m, want->fixes[p].y_m) << name << " point " << p;
      EXPECT_EQ(got->fixes[p].aps_used, want->fixes[p].aps_used) << name << " point " << p;
      converged += want->fixes[p].status == est::FitStatus::kConverged ? 1 : 0;
    }
    EXPECT_GT(converged, 0) << name;  // the comparison is of real fixes
    EXPECT_EQ(got->device_offset_ns, want->device_offset_ns) << name;
    ++compared;
  }
  EXPECT_GE(compared, 2);  // naive and peeploc at least
}

int Cli(std::vector<std::string> args) { return ::peeploc::testing::RunCliInProcess(std::move(args)); }

// The same path through the commands: `peeploc simulate --firmware-in-the-loop
// DIR` writes the files, `peeploc ingest` reads them like a board's.
TEST_F(FirmwareLoopTest, CliRecordingIngestsToTheSameDataset) {
  const fs::path dir = fs::temp_directory_path() / "peeploc_fil_cli_test";
  fs::remove_all(dir);
  const fs::path scenario = dir / "fil_small.yaml";
  fs::create_directories(dir);
  {
    std::FILE* f = std::fopen(scenario.c_str(), "w");
    ASSERT_NE(f, nullptr);
    std::fputs(kScenario, f);
    std::fclose(f);
  }
  const fs::path rec = dir / "recording";
  ASSERT_EQ(Cli({"simulate", scenario.string(), "--firmware-in-the-loop", rec.string(), "-q"}), 0);
  std::string streams, trajectories;
  for (size_t w = 0; w < rec_->walks.size(); ++w) {
    char stem[32];
    std::snprintf(stem, sizeof stem, "walk_%03zu", w);
    streams += (w ? "," : "") + (rec / (std::string(stem) + ".bin")).string();
    trajectories += (w ? "," : "") + (rec / (std::string(stem) + "_trajectory.csv")).string();
  }
  const fs::path out = dir / "fil.h5";
  // The building outline of the scenario (60 x 24 m), as `simulate` prints it.
  const Rect& outline = sim_->obs.world.bounds;
  char bounds[128];
  std::snprintf(bounds, sizeof bounds, "%.17g,%.17g,%.17g,%.17g", outline.min.x, outline.min.y,
                outline.max.x, outline.max.y);  // exact: 17 significant digits round-trip
  ASSERT_EQ(Cli({"ingest", "--replay", streams, "--trajectory", trajectories, "--test-points",
                 (rec / "test_points.csv").string(), "--test-replay",
                 (rec / "test_points.bin").string(), "--bounds", bounds, "-o", out.string(),
                 "-q"}),
            0);
  auto read = io::ReadDataset(out.string());
  ASSERT_TRUE(read.ok()) << read.error().ToString();
  const Observations& a = fil_->obs;
  const Observations& b = read->obs;
  EXPECT_EQ(b.aps.bssid, a.aps.bssid);
  EXPECT_EQ(b.crowd.time_ns, a.crowd.time_ns);
  EXPECT_EQ(b.crowd.est_x_m, a.crowd.est_x_m);
  EXPECT_EQ(b.crowd.rtt_cycles, a.crowd.rtt_cycles);
  EXPECT_EQ(b.crowd.rssi_dbm, a.crowd.rssi_dbm);
  EXPECT_EQ(b.test.time_ns, a.test.time_ns);
  EXPECT_EQ(b.test.rtt_cycles, a.test.rtt_cycles);
  EXPECT_EQ(b.world.bounds.min.x, 0.0);
  EXPECT_EQ(b.world.bounds.min.y, 0.0);
  EXPECT_EQ(b.world.bounds.max.x, 60.0);
  EXPECT_EQ(b.world.bounds.max.y, 24.0);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace peeploc::sim
