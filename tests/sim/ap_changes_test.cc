// Scenario AP changes between walks (aps.changes, docs/scenarios.md "AP
// changes"): the YAML keys and their errors, what the walks after the change
// hear, /truth/ap_changes and its HDF5 round trip, and that a scenario without
// changes simulates exactly as before.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "common/small_scenario.h"
#include "common/temp_dir.h"
#include "peeploc/core/units.h"
#include "peeploc/io/dataset_io.h"
#include "peeploc/sim/scenario_loader.h"
#include "peeploc/sim/simulate.h"

namespace peeploc::sim {
namespace {

using ::peeploc::testing::MustSimulate;
using ApChange = ApPlacementConfig::Change;

constexpr int kWalks = 6;
constexpr int kAfterWalk = 3;

// No NLOS and no outliers: an RTT is 2 d / c + t_proc + noise, so the change of
// t_proc shows in the median residual.
Scenario CleanScenario() {
  Scenario s = ::peeploc::testing::SmallScenario("changes", 11);
  s.crowd.walks = kWalks;
  s.radio.nlos.model = NlosModelKind::kNone;
  s.radio.noise.outlier_fraction = 0.0;
  return s;
}

ApChange Change(int ap, int after_walk, ApChangeKind kind) {
  ApChange c;
  c.ap = ap;
  c.after_walk = after_walk;
  c.kind = kind;
  c.remove = kind == ApChangeKind::kRemoved;
  return c;
}
ApChange Moved(int ap, int after_walk, double dx_m, double dy_m) {
  ApChange c = Change(ap, after_walk, ApChangeKind::kMoved);
  c.move_m = {dx_m, dy_m};
  return c;
}
ApChange Replaced(int ap, int after_walk, const std::string& model) {
  ApChange c = Change(ap, after_walk, ApChangeKind::kReplaced);
  c.replace_with = model;
  return c;
}

std::string BaseYaml() {
  return "name: c\nbuilding: {length_m: 40, width_m: 20}\n"
         "aps:\n  placement: generated\n  counts: {netgear_r6300v2: 2, asus_rt_ac86u: 2}\n"
         "  min_spacing_m: 6\n";
}

std::string LoadError(const std::string& changes) {
  Result<Scenario> s = LoadScenarioText(BaseYaml() + changes + "crowd: {walks: 5}\n", "c.yaml");
  return s.ok() ? std::string("(loaded)") : s.error().ToString();
}

TEST(ApChangesLoader, ReadsEveryKind) {
  Result<Scenario> s = LoadScenarioText(
      BaseYaml() +
          "  changes:\n"
          "    - {ap: 1, after_walk: 2, move_m: [3, -1.5]}\n"
          "    - {ap: 2, after_walk: 4, replace_with: asus_rt_ac86u}\n"
          "    - {ap: 0, after_walk: 5, remove: true}\n"
          "crowd: {walks: 5}\n",
      "c.yaml");
  ASSERT_TRUE(s.ok()) << s.error().ToString();
  const auto& changes = s->aps.changes;
  ASSERT_EQ(changes.size(), 3u);
  EXPECT_EQ(changes[0].kind, ApChangeKind::kMoved);
  EXPECT_EQ(changes[0].ap, 1);
  EXPECT_EQ(changes[0].after_walk, 2);
  EXPECT_EQ(changes[0].move_m.x, 3.0);
  EXPECT_EQ(changes[0].move_m.y, -1.5);
  EXPECT_EQ(changes[1].kind, ApChangeKind::kReplaced);
  EXPECT_EQ(changes[1].replace_with, "asus_rt_ac86u");
  EXPECT_EQ(changes[2].kind, ApChangeKind::kRemoved);
}

TEST(ApChangesLoader, ErrorsNameFileLineColumnAndKey) {
  EXPECT_EQ(LoadError("  changes:\n    - {ap: 1, after_walk: 2, move_m: [1, 0], remove: true}\n"),
            "c.yaml:8:7: aps.changes[0]: give exactly one of move_m, replace_with, remove");
  EXPECT_EQ(LoadError("  changes:\n    - {ap: 1, after_walk: 2}\n"),
            "c.yaml:8:7: aps.changes[0]: give exactly one of move_m, replace_with, remove");
  EXPECT_EQ(LoadError("  changes:\n    - {ap: 4, after_walk: 2, remove: true}\n"),
            "c.yaml:8:12: aps.changes[0].ap: must be < the number of APs (4), got 4");
  EXPECT_EQ(LoadError("  changes:\n    - {ap: 1, after_walk: 6, remove: true}\n"),
            "c.yaml:8:27: aps.changes[0].after_walk: must be <= crowd.walks (5), got 6");
  EXPECT_EQ(LoadError("  changes:\n    - {ap: 1, after_walk: 2, replace_with: cisco}\n"),
            "c.yaml:8:44: aps.changes[0].replace_with: unknown AP model \"cisco\"; defined models: "
            "asus_rt_ac86u, netgear_r6300v2");
  EXPECT_EQ(LoadError("  changes:\n    - {ap: 1, after_walk: 2, remove: false}\n"),
            "c.yaml:8:7: aps.changes[0].remove: must be true (leave the change out instead)");
  EXPECT_EQ(LoadError("  changes:\n    - {ap: 1, after_walk: 2, remove: true}\n"
                      "    - {ap: 1, after_walk: 3, move_m: [1, 1]}\n"),
            "c.yaml:9:7: aps.changes[1]: AP 1 is removed after walk 2 (a removed AP changes no more)");
  EXPECT_EQ(LoadError("  changes:\n    - {ap: 1, after_walk: 2, move_m: 3}\n"),
            "c.yaml:8:38: aps.changes[0].move_m: expected [x, y], got \"3\"");
}

// Rows of one AP in the walks before / from kAfterWalk.
struct Split {
  std::vector<size_t> before, after;
};
Split RowsOf(const Dataset& d, int32_t ap) {
  Split split;
  for (size_t i = 0; i < d.obs.crowd.size(); ++i) {
    if (d.obs.crowd.ap[i] != ap) continue;
    (d.obs.crowd.walk[i] < kAfterWalk ? split.before : split.after).push_back(i);
  }
  return split;
}

double Median(std::vector<double> v) {
  std::nth_element(v.begin(), v.begin() + static_cast<long>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

// rtt_ns - 2 d / c over the rows, d the slant range to AP position (x, y, z).
double MedianResidualNs(const Dataset& d, const std::vector<size_t>& rows, double x, double y,
                        double dz) {
  std::vector<double> r;
  for (size_t i : rows) {
    const double dx = d.truth->crowd_x_m[i] - x;
    const double dy = d.truth->crowd_y_m[i] - y;
    r.push_back(d.obs.crowd.rtt_ns[i] - kTwoOverC_ns_per_m * std::sqrt(dx * dx + dy * dy + dz * dz));
  }
  return Median(r);
}

class ApChangesSim : public ::peeploc::testing::TempDirTest {
 protected:
  static void SetUpTestSuite() { unchanged_ = new Dataset(MustSimulate(CleanScenario())); }
  static void TearDownTestSuite() { delete unchanged_; }
  static inline Dataset* unchanged_ = nullptr;
  const ApTruthTable& aps() const { return unchanged_->truth->aps; }
};

TEST_F(ApChangesSim, NoChangeWritesNoTableAndEmptyChangesAreIdentical) {
  EXPECT_EQ(unchanged_->truth->ap_changes.size(), 0u);
  Scenario s = CleanScenario();
  s.aps.changes.clear();
  ::peeploc::testing::ExpectSameDataset(MustSimulate(s), *unchanged_);
}

TEST_F(ApChangesSim, MovedApIsHeardAtItsNewPlaceAfterTheWalk) {
  // Move AP 0 8 m towards the building's centre (stays inside the outline).
  const double dx_m = aps().x_m[0] < 20.0 ? 8.0 : -8.0;
  Scenario s = CleanScenario();
  s.aps.changes.push_back(Moved(0, kAfterWalk, dx_m, 0.0));
  const Dataset d = MustSimulate(s);
  const Truth& t = *d.truth;
  // The AP table holds the final state; the change table the change.
  EXPECT_EQ(t.aps.x_m[0], aps().x_m[0] + dx_m);
  EXPECT_EQ(t.aps.y_m[0], aps().y_m[0]);
  ASSERT_EQ(t.ap_changes.size(), 1u);
  EXPECT_EQ(t.ap_changes.ap[0], 0);
  EXPECT_EQ(t.ap_changes.after_walk[0], kAfterWalk);
  EXPECT_EQ(t.ap_changes.kind[0], static_cast<uint8_t>(ApChangeKind::kMoved));
  EXPECT_EQ(t.ap_changes.dx_m[0], dx_m);
  // Walks before the change are the unchanged world's, row for row.
  const Split was = RowsOf(*unchanged_, 0);
  const Split now = RowsOf(d, 0);
  ASSERT_EQ(now.before.size(), was.before.size());
  for (size_t k = 0; k < now.before.size(); ++k) {
    EXPECT_EQ(d.obs.crowd.rtt_cycles[now.before[k]], unchanged_->obs.crowd.rtt_cycles[was.before[k]]);
  }
  // After it, the RTTs fit the new position (residual = t_proc, noise 20 ns
  // per row, median over >= 50 rows) and not the old one (8 m = 53 ns of 2 d / c
  // at the nearest, more on average).
  ASSERT_GE(now.after.size(), 50u);
  const double dz = t.aps.z_m[0] - s.client.height_m;
  const double proc = t.aps.processing_ns[0];
  EXPECT_NEAR(MedianResidualNs(d, now.after, t.aps.x_m[0], t.aps.y_m[0], dz), proc, 8.0);
  EXPECT_GT(std::abs(MedianResidualNs(d, now.after, aps().x_m[0], aps().y_m[0], dz) - proc), 20.0);
  EXPECT_NEAR(MedianResidualNs(d, now.before, aps().x_m[0], aps().y_m[0], dz), proc, 8.0);
}

TEST_F(ApChangesSim, ReplacedApHasANewProcessingDelayAfterTheWalk) {
  Scenario s = CleanScenario();
  s.aps.changes.push_back(Replaced(1, kAfterWalk, "asus_rt_ac86u"));
  const Dataset d = MustSimulate(s);
  const Truth& t = *d.truth;
  ASSERT_EQ(t.ap_changes.size(), 1u);
  EXPECT_EQ(t.ap_changes.processing_ns[0], t.aps.processing_ns[1]);
  EXPECT_EQ(t.ap_model_names[static_cast<size_t>(t.aps.model[1])], "asus_rt_ac86u");
  EXPECT_EQ(t.ap_changes.model[0], t.aps.model[1]);
  EXPECT_NE(t.aps.processing_ns[1], aps().processing_ns[1]);
  const Split rows = RowsOf(d, 1);
  ASSERT_GE(rows.after.size(), 50u);
  const double dz = t.aps.z_m[1] - s.client.height_m;
  EXPECT_NEAR(MedianResidualNs(d, rows.before, t.aps.x_m[1], t.aps.y_m[1], dz), aps().processing_ns[1], 8.0);
  EXPECT_NEAR(MedianResidualNs(d, rows.after, t.aps.x_m[1], t.aps.y_m[1], dz), t.aps.processing_ns[1], 8.0);
}

TEST_F(ApChangesSim, RemovedApIsNotHeardAfterTheWalkNorAtTestPoints) {
  Scenario s = CleanScenario();
  s.test_points.min_aps = 2;
  s.aps.changes.push_back(Change(2, kAfterWalk, ApChangeKind::kRemoved));
  const Dataset d = MustSimulate(s);
  const Split rows = RowsOf(d, 2);
  EXPECT_GT(rows.before.size(), 0u);
  EXPECT_EQ(rows.after.size(), 0u);
  EXPECT_EQ(std::count(d.obs.test.ap.begin(), d.obs.test.ap.end(), 2), 0);
  EXPECT_GT(std::count(unchanged_->obs.test.ap.begin(), unchanged_->obs.test.ap.end(), 2), 0);
  // The AP keeps its row (indices stay) with its physical parameters.
  EXPECT_EQ(d.truth->aps.tx_power_dbm[2], aps().tx_power_dbm[2]);
}

TEST_F(ApChangesSim, IndependentOfThreadsAndRoundTripsThroughHdf5) {
  Scenario s = CleanScenario();
  s.aps.changes.push_back(Replaced(3, 2, "netgear_r6300v2"));
  s.aps.changes.push_back(Change(0, 4, ApChangeKind::kRemoved));
  SimulateOptions serial;
  serial.chunk_walks = 1;
  SimulateOptions parallel;
  parallel.threads = 2;
  const Dataset one = MustSimulate(s, serial);
  const Dataset two = MustSimulate(s, parallel);
  ::peeploc::testing::ExpectSameDataset(one, two);
  ASSERT_TRUE(io::WriteDataset(one, Path("d.h5")).ok());
  Result<Dataset> back = io::ReadDataset(Path("d.h5"));
  ASSERT_TRUE(back.ok()) << back.error().ToString();
  const ApChangeTable& a = one.truth->ap_changes;
  const ApChangeTable& b = back->truth->ap_changes;
  ASSERT_EQ(b.size(), 2u);
  EXPECT_EQ(b.ap, a.ap);
  EXPECT_EQ(b.after_walk, a.after_walk);
  EXPECT_EQ(b.kind, a.kind);
  EXPECT_EQ(b.model, a.model);
  EXPECT_EQ(b.processing_ns[0], a.processing_ns[0]);
  EXPECT_TRUE(std::isnan(b.processing_ns[1]));
}

TEST_F(ApChangesSim, MoveOutsideTheOutlineIsAnError) {
  Scenario s = CleanScenario();
  s.source_file = "s.yaml";
  s.aps.changes.push_back(Moved(0, 1, 100.0, 0.0));
  Result<Dataset> d = Simulate(s, {});
  ASSERT_FALSE(d.ok());
  EXPECT_EQ(d.error().key, "aps.changes[0].move_m");
  EXPECT_NE(d.error().message.find("outside the building outline"), std::string::npos);
}

}  // namespace
}  // namespace peeploc::sim
