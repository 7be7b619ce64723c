// Simulated walking clients (scenario `tracking:`, docs/tracking.md): the rest
// of the dataset is unchanged, the walks are deterministic whatever the
// threads, the HDF5 groups appear only with walks and read back, `start:
// inside` gives relative PDR, and the loader checks the section.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "common/small_scenario.h"
#include "common/temp_dir.h"
#include "peeploc/io/dataset_io.h"
#include "peeploc/io/h5.h"
#include "peeploc/sim/scenario_loader.h"
#include "peeploc/sim/simulate.h"

namespace peeploc {
namespace {

using testing::ExpectSameDataset;
using testing::MustSimulate;
using testing::SmallScenario;

sim::Scenario Walkers(int walks) {
  sim::Scenario s = SmallScenario("walkers", 5);
  s.crowd.walks = 2;
  s.tracking.walks = walks;
  s.tracking.length_m = 20.0;
  return s;
}

class TrackingSim : public testing::TempDirTest {};

TEST_F(TrackingSim, AddsTrackingWalksAndChangesNothingElse) {
  const Dataset without = MustSimulate(Walkers(0));
  const Dataset with = MustSimulate(Walkers(3));
  // Every table the dataset had before tracking existed is the same.
  ExpectSameDataset(without, with);
  EXPECT_EQ(without.obs.track_walks.size(), 0u);
  ASSERT_EQ(with.obs.track_walks.size(), 3u);
  ASSERT_GT(with.obs.track.size(), 0u);
  ASSERT_EQ(with.truth->track_los.size(), with.obs.track.size());
  ASSERT_EQ(with.truth->track_pdr_x_m.size(), with.obs.track_pdr.size());
  for (size_t w = 0; w < 3; ++w) {
    EXPECT_EQ(with.obs.track_walks.start_known[w], 1);
    // Tracked from the PDR hand-off: at least 20 m of PDR at >= 0.3 m/s.
    EXPECT_GT(with.obs.track_walks.end_ns[w] - with.obs.track_walks.start_ns[w], 10'000'000'000);
  }
  for (size_t i = 0; i < with.obs.track.size(); ++i) {
    const auto w = static_cast<size_t>(with.obs.track.point[i]);
    ASSERT_GE(with.obs.track.time_ns[i], with.obs.track_walks.start_ns[w]);
  }
  // Without walks no /tracking group is written; with them all of them, read back.
  ASSERT_TRUE(io::WriteDataset(without, Path("without.h5")).ok());
  ASSERT_TRUE(io::WriteDataset(with, Path("with.h5")).ok());
  auto r0 = io::H5Reader::Open(Path("without.h5"));
  ASSERT_TRUE(r0.ok());
  EXPECT_FALSE(r0->HasGroup("/tracking"));
  EXPECT_FALSE(r0->HasGroup("/truth/tracking"));
  auto back = io::ReadDataset(Path("with.h5"));
  ASSERT_TRUE(back.ok()) << back.error().ToString();
  EXPECT_EQ(back->obs.track_walks.start_ns, with.obs.track_walks.start_ns);
  EXPECT_EQ(back->obs.track_pdr.est_x_m, with.obs.track_pdr.est_x_m);
  EXPECT_EQ(back->obs.track.rtt_cycles, with.obs.track.rtt_cycles);
  EXPECT_EQ(back->truth->track_pdr_y_m, with.truth->track_pdr_y_m);
  EXPECT_EQ(back->truth->track_walls, with.truth->track_walls);
}

TEST(TrackingSimDeterminism, SameWalksWhateverTheThreads) {
  sim::SimulateOptions two;
  two.threads = 2;
  const Dataset a = MustSimulate(Walkers(3));
  const Dataset b = MustSimulate(Walkers(3), two);
  EXPECT_EQ(a.obs.track.time_ns, b.obs.track.time_ns);
  EXPECT_EQ(a.obs.track.rtt_cycles, b.obs.track.rtt_cycles);
  EXPECT_EQ(a.obs.track_pdr.est_y_m, b.obs.track_pdr.est_y_m);
  EXPECT_EQ(a.obs.track_walks.device, b.obs.track_walks.device);
}

TEST(TrackingSimStart, InsideGivesRelativePdrWithoutAPrior) {
  sim::Scenario s = Walkers(2);
  s.tracking.start = sim::TrackStart::kInside;
  s.tracking.pdr_error_scale = 0.0;  // perfect PDR: displacements are the truth's
  const Dataset d = MustSimulate(s);
  ASSERT_EQ(d.obs.track_walks.size(), 2u);
  size_t first = 0;
  for (size_t i = 0; i < d.obs.track_pdr.size(); ++i) {
    if (i > 0 && d.obs.track_pdr.walk[i] != d.obs.track_pdr.walk[i - 1]) first = i;
    if (i == first) {
      EXPECT_EQ(d.obs.track_walks.start_known[static_cast<size_t>(d.obs.track_pdr.walk[i])], 0);
      EXPECT_EQ(d.obs.track_pdr.est_x_m[i], 0.0);
      EXPECT_EQ(d.obs.track_pdr.est_y_m[i], 0.0);
      continue;
    }
    const double dx = d.obs.track_pdr.est_x_m[i] - d.obs.track_pdr.est_x_m[first];
    const double tx = d.truth->track_pdr_x_m[i] - d.truth->track_pdr_x_m[first];
    EXPECT_NEAR(dx, tx, 1e-9) << "row " << i;
  }
}

TEST(TrackingSimLoader, ReadsTheSectionAndChecksIt) {
  const std::string base =
      "name: t\nbuilding: {length_m: 40, width_m: 20}\naps: {counts: {netgear_r6300v2: 3}}\n";
  auto ok = sim::LoadScenarioText(
      base + "tracking: {walks: 4, length_m: 30, start: inside, pdr_error_scale: 2, "
             "ranging_interval_ms: 500, max_rate_hz: 10}\n",
      "t.yaml");
  ASSERT_TRUE(ok.ok()) << ok.error().ToString();
  EXPECT_EQ(ok->tracking.walks, 4);
  EXPECT_EQ(ok->tracking.start, sim::TrackStart::kInside);
  EXPECT_EQ(ok->tracking.ranging_interval_ms, 500.0);
  auto bad = sim::LoadScenarioText(base + "tracking: {start: outside}\n", "t.yaml");
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.error().key, "tracking.start");
  auto negative = sim::LoadScenarioText(base + "tracking: {walks: -1}\n", "t.yaml");
  ASSERT_FALSE(negative.ok());
  EXPECT_EQ(negative.error().key, "tracking.walks");
  EXPECT_EQ(negative.error().line, 4);
}

}  // namespace
}  // namespace peeploc
