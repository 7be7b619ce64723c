// Multi-floor buildings (sim/floors.h, issue 19): slabs counted exactly on a
// 3-D path, walks that change floor only at stairs and elevators, the
// barometer's floor-change detector against its closed-form false-alarm rate,
// the multi-floor dataset groups' round trip, and single-floor datasets
// unchanged by all of it.
#include "peeploc/sim/floors.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <set>
#include <string>
#include <tuple>
#include <vector>

#include "common/h5_content.h"
#include "common/temp_dir.h"
#include "peeploc/io/dataset_io.h"
#include "peeploc/sim/aps.h"
#include "peeploc/sim/building.h"
#include "peeploc/sim/mobility.h"
#include "peeploc/sim/radio.h"
#include "peeploc/sim/scenario.h"
#include "peeploc/sim/scenario_loader.h"
#include "peeploc/sim/simulate.h"

namespace peeploc::sim {
namespace {

#ifndef PEEPLOC_SOURCE_DIR
#define PEEPLOC_SOURCE_DIR "."
#endif

// A 3-floor corridor-and-rooms office, 40 x 16 m, one stair and one elevator
// on the corridor centreline (y = 8), two APs per floor.
Scenario ThreeFloors() {
  Scenario s = DefaultScenario();
  s.name = "three_floors";
  s.text = "name: three_floors";
  s.building.length_m = 40.0;
  s.building.width_m = 16.0;
  s.building.floors.count = 3;
  s.building.floors.height_m = 3.5;
  s.building.floors.links = {{.position = {12.0, 8.0}, .kind = FloorLinkKind::kStairs, .length_m = 8.0},
                             {.position = {30.0, 8.0}, .kind = FloorLinkKind::kElevator, .length_m = 12.0}};
  s.aps.counts = {{"netgear_r6300v2", 1}, {"asus_rt_ac86u", 1}};
  s.aps.min_spacing_m = 6.0;
  s.crowd.walks = 2;
  s.crowd.pdr_limit_m = 30.0;
  s.test_points.count = 5;
  s.test_points.duration_s = 2.0;
  s.test_points.min_aps = 1;
  return s;
}

SlabModel FourFloorSlabs() {
  Scenario s = DefaultScenario();
  s.building.length_m = 40.0;
  s.building.width_m = 20.0;
  s.building.floors.count = 4;
  s.building.floors.height_m = 3.5;
  return MakeSlabModel(s);
}

TEST(Slabs, CountedExactlyOnAStraight3dPath) {
  const SlabModel m = FourFloorSlabs();
  // Floor 0 at 1.3 m to an AP on floor 3 at 3 * 3.5 + 2.5 = 13 m: the planes
  // z = 3.5, 7 and 10.5, all over the outline.
  EXPECT_EQ(m.SlabsCrossed({5, 5}, 1.3, {15, 5}, 13.0), 3);
  EXPECT_EQ(m.SlabsCrossed({15, 5}, 13.0, {5, 5}, 1.3), 3);  // symmetric
  EXPECT_EQ(m.SlabsCrossed({5, 5}, 1.3, {30, 18}, 2.5), 0);  // one floor
  EXPECT_EQ(m.SlabsCrossed({5, 5}, 4.8, {5, 5}, 6.0), 0);    // floor 1, both
  // From the apron (x = -10) to x = 10: t = (z - 1.3) / 11.7 puts the crossings
  // of 3.5 and 7 at x = -6.24 and -0.26, outdoors (no slab there), and that of
  // 10.5 at x = 5.73, inside: one slab.
  EXPECT_EQ(m.SlabsCrossed({-10, 5}, 1.3, {10, 5}, 13.0), 1);
  // A plane touched exactly at an end is not crossed (strictly between).
  EXPECT_EQ(m.SlabsCrossed({5, 5}, 3.5, {5, 5}, 6.0), 0);
  // ITU-R P.1238 office: 15 dB for the first slab, 4 dB for each further one.
  const Crossings three = m.Slabs(3);
  EXPECT_EQ(three.count, 3);
  EXPECT_DOUBLE_EQ(three.attenuation_db, 15.0 + 2 * 4.0);
  // The concrete material's wall terms per slab (sim/scenario.cc: 0.44 ns, 0.15).
  EXPECT_DOUBLE_EQ(three.excess_delay_ns, 3 * 0.44);
  EXPECT_DOUBLE_EQ(three.multipath_excess, 3 * 0.15);
  EXPECT_EQ(m.Slabs(0).attenuation_db, 0.0);
}

TEST(Slabs, RadioPathCarriesThemAndOneFloorIsTheOldPath) {
  Scenario s = ThreeFloors();
  auto building = BuildBuilding(s);
  ASSERT_TRUE(building.ok()) << building.error().ToString();
  std::vector<SimAp> aps(2);
  aps[0].position = {20.0, 4.0};
  aps[0].z_m = 2.5;
  aps[0].floor = 2;
  aps[1].position = {20.0, 4.0};
  aps[1].z_m = 2.5;
  aps[1].floor = 0;
  s.radio.path_loss.shadowing_sigma_db = 0.0;
  const RadioModel radio(s, building->walls, aps, 1);
  const Vec2 phone{20.0, 12.0};
  const double z0 = s.client.height_m;  // floor 0
  const PathGeometry up = radio.Path(0, phone, z0);
  EXPECT_EQ(up.slabs.count, 2);
  EXPECT_DOUBLE_EQ(up.slant_range_m, std::hypot(8.0, 2 * 3.5 + 2.5 - z0));
  // Same AP two floors down, same geometry mirrored in z: the free RSSI differs
  // by exactly the slabs' loss L_f(2) = 15 + 4 dB (path loss equal when |dz| is).
  const PathGeometry level = radio.Path(1, phone, 2 * 3.5 + 2.5 + (2 * 3.5 + 2.5 - z0));
  EXPECT_EQ(level.slabs.count, 2);
  const PathGeometry same_floor = radio.Path(1, phone, z0);
  EXPECT_EQ(same_floor.slabs.count, 0);
  EXPECT_NEAR(same_floor.free_rssi_dbm - up.free_rssi_dbm,
              19.0 + 10 * 2.0 * std::log10(up.slant_range_m / same_floor.slant_range_m), 1e-9);
  // NLOS excess gains the slabs' delay (the low-RSSI term switched off by a
  // high RSSI): sum of wall and slab delays plus the capped multipath.
  const double rssi = 0.0;
  const double excess_ns = radio.MeanRttNs(0, up, rssi, 0.0) - radio.MeanRttNs(0, [&] {
    PathGeometry p = up;
    p.slabs = Crossings{};
    return p;
  }(), rssi, 0.0);
  EXPECT_GT(excess_ns, 2 * 0.44 - 1e-9);
  // The overload without a height is the one at client.height_m, bit for bit.
  const PathGeometry plain = radio.Path(1, phone);
  EXPECT_EQ(plain.slant_range_m, same_floor.slant_range_m);
  EXPECT_EQ(plain.mean_rssi_dbm, same_floor.mean_rssi_dbm);
}

TEST(Floors, GraphJoinsFloorsOnlyAtLinks) {
  const Scenario s = ThreeFloors();
  auto b = BuildBuilding(s);
  ASSERT_TRUE(b.ok()) << b.error().ToString();
  ASSERT_EQ(b->floor_count, 3);
  ASSERT_EQ(b->nav_floor.size(), b->nav_nodes.size());
  int vertical = 0;
  for (size_t i = 0; i < b->nav_nodes.size(); ++i) {
    for (int32_t j : b->nav_adjacency[i]) {
      const int32_t df = b->nav_floor[static_cast<size_t>(j)] - b->nav_floor[i];
      if (df == 0) continue;
      ++vertical;
      EXPECT_EQ(std::abs(df), 1);
      EXPECT_TRUE(b->nav_kind[i] == NavKind::kStairs || b->nav_kind[i] == NavKind::kElevator);
      EXPECT_EQ(b->nav_nodes[i], b->nav_nodes[static_cast<size_t>(j)]);
    }
  }
  EXPECT_EQ(vertical, 2 * 2 * 2);  // 2 links x 2 floor pairs x both directions
  for (const Entrance& e : b->entrances) EXPECT_EQ(b->nav_floor[static_cast<size_t>(e.nav_node)], 0);
}

TEST(Floors, WalksChangeFloorOnlyAtStairsAndElevators) {
  Scenario s = ThreeFloors();
  s.crowd.pdr_limit_m = 150.0;  // long walks: several floor changes
  auto b = BuildBuilding(s);
  ASSERT_TRUE(b.ok()) << b.error().ToString();
  const double h = s.building.floors.height_m;
  const std::set<std::pair<double, double>> links = {{12.0, 8.0}, {30.0, 8.0}};
  int floor_changes = 0;
  for (int32_t w = 0; w < 12; ++w) {
    const WalkSamples walk = SimulateWalk(s, b.value(), 3, w);
    ASSERT_EQ(walk.true_z_m.size(), walk.time_ns.size());
    for (size_t i = 0; i < walk.time_ns.size(); ++i) {
      const double level = (walk.true_z_m[i] - s.client.height_m) / h;
      const bool on_a_floor = std::fabs(level - std::round(level)) < 1e-9;
      const Vec2 p = walk.true_position[i];
      // Between floors means inside a stair or elevator leg: at its 2-D point.
      if (!on_a_floor) {
        EXPECT_TRUE(links.contains({p.x, p.y})) << "walk " << w << " sample " << i;
      }
      if (i > 0 && walk.true_z_m[i] != walk.true_z_m[i - 1]) {
        EXPECT_EQ(p, walk.true_position[i - 1]) << "walk " << w << " moved in 2-D while climbing";
        EXPECT_TRUE(links.contains({p.x, p.y}));
        // PDR holds the 2-D estimate through the leg (its drift carries on after).
        EXPECT_EQ(walk.est_position[i], walk.est_position[i - 1]);
      }
      if (i > 0 && std::round(level) != std::round((walk.true_z_m[i - 1] - s.client.height_m) / h)) {
        ++floor_changes;
      }
      EXPECT_GE(walk.true_z_m[i], s.client.height_m - 1e-12);
      EXPECT_LE(walk.true_z_m[i], 2 * h + s.client.height_m + 1e-12);
    }
  }
  EXPECT_GT(floor_changes, 0) << "no walk changed floor: the test would prove nothing";
}

// Flat tracks through the barometer model: the detector's alarm rate over many
// seeds against P_fa = erfc(T / sqrt(2 Var D)) (sim/floors.h).
TEST(Barometer, FloorChangeFalseAlarmRateMatchesClosedForm) {
  BarometerConfig config;  // 1.3 Pa noise, 0.2 Pa/sqrt(s) drift, 100 Pa bias
  constexpr int kWindow = 4;
  constexpr double kDtS = 0.5;
  constexpr int kReadings = 400;
  const double noise_m = config.noise_pa / kPaPerM;
  const double drift_m = config.drift_pa_per_sqrt_s / kPaPerM;
  // A threshold with a measurable rate (~5%); the detector's use is h / 2.
  const double threshold_m = 0.15;
  const double p = FloorChangeFalseAlarmProbability(noise_m, drift_m, kDtS, kWindow, threshold_m);
  ASSERT_GT(p, 0.02);
  ASSERT_LT(p, 0.10);
  std::vector<int64_t> t(kReadings);
  for (int k = 0; k < kReadings; ++k) t[static_cast<size_t>(k)] = static_cast<int64_t>(k) * 500'000'000;
  const std::vector<double> z(kReadings, 1.3);
  int64_t alarms = 0, comparisons = 0;
  constexpr int kSeeds = 300;
  for (int seed = 1; seed <= kSeeds; ++seed) {
    RandomStream rng(static_cast<uint64_t>(seed), EntityKind::kWalk, 0, Purpose::kBarometer);
    const std::vector<double> pa = SimulateBarometerPa(config, t, z, rng);
    std::vector<double> height(pa.size());
    for (size_t i = 0; i < pa.size(); ++i) height[i] = BaroHeightM(pa[i], pa.front());
    alarms += static_cast<int64_t>(DetectFloorChanges(height, kWindow, threshold_m).size());
    comparisons += kReadings / kWindow - 1;
  }
  const double n = static_cast<double>(comparisons);
  const double rate = static_cast<double>(alarms) / n;
  // Adjacent comparisons share a block (correlation -1/2 of the noise parts),
  // so the count's variance is at most 3 n p (1 - p); 5 of those sigmas.
  const double tolerance = 5.0 * std::sqrt(3.0 * p * (1.0 - p) / n);
  EXPECT_NEAR(rate, p, tolerance) << alarms << " alarms in " << comparisons << " comparisons";
  // And at the working threshold (half a 3.5 m floor) a flat track never
  // alarms, while one floor up is always seen.
  EXPECT_LT(FloorChangeFalseAlarmProbability(noise_m, drift_m, kDtS, kWindow, 1.75), 1e-100);
  std::vector<double> step(kReadings, 0.0);
  for (size_t i = kReadings / 2; i < step.size(); ++i) step[i] = 3.5;
  RandomStream rng(99, EntityKind::kWalk, 0, Purpose::kBarometer);
  std::vector<double> z_step(step);
  for (double& v : z_step) v += 1.3;
  const std::vector<double> pa = SimulateBarometerPa(config, t, z_step, rng);
  std::vector<double> height(pa.size());
  for (size_t i = 0; i < pa.size(); ++i) height[i] = BaroHeightM(pa[i], pa.front());
  EXPECT_EQ(DetectFloorChanges(height, kWindow, 1.75), std::vector<int64_t>{kReadings / 2 / kWindow});
}

class MultiFloorDataset : public peeploc::testing::TempDirTest {};

TEST_F(MultiFloorDataset, FloorsTruthAndBarometerRoundTrip) {
  Scenario s = ThreeFloors();
  s.aps.height_m = 2.75;  // not the defaults: the dataset records the scenario's heights
  s.client.height_m = 1.5;
  auto d = Simulate(s);
  ASSERT_TRUE(d.ok()) << d.error().ToString();
  const Observations& obs = d->obs;
  const FloorTruth& ft = d->truth->floors;
  EXPECT_EQ(obs.floors.floor_base_z_m, (std::vector<double>{0.0, 3.5, 7.0}));
  EXPECT_EQ(obs.floors.ap_height_m, 2.75);
  EXPECT_EQ(obs.floors.phone_height_m, 1.5);
  EXPECT_EQ(ft.ap_floor, (std::vector<int32_t>{0, 0, 1, 1, 2, 2}));  // aps.counts per floor
  ASSERT_EQ(ft.crowd_z_m.size(), obs.crowd.size());
  ASSERT_EQ(ft.trajectory_z_m.size(), obs.trajectory.size());
  ASSERT_EQ(obs.floors.trajectory_baro_height_m.size(), obs.trajectory.size());
  ASSERT_EQ(ft.test_floor.size(), obs.test_points.size());
  ASSERT_EQ(ft.test_slabs.size(), obs.test.size());
  // Every test reading's slabs are |AP floor - point floor| (all inside).
  for (size_t i = 0; i < obs.test.size(); ++i) {
    const auto point = static_cast<size_t>(obs.test.point[i]);
    const auto ap = static_cast<size_t>(obs.test.ap[i]);
    EXPECT_EQ(ft.test_slabs[i], std::abs(ft.ap_floor[ap] - ft.test_floor[point])) << "reading " << i;
  }
  // Barometer heights follow the truth to within the noise (1.3 Pa = 0.11 m)
  // plus drift over a walk (0.2 Pa/sqrt(s)): 1 m is > 5 sigma for a minute.
  for (size_t i = 0; i < obs.trajectory.size(); ++i) {
    EXPECT_NEAR(obs.floors.trajectory_baro_height_m[i], ft.trajectory_z_m[i] - s.client.height_m, 1.0);
  }
  const std::string path = Path("floors.h5");
  ASSERT_TRUE(io::WriteDataset(d.value(), path).ok());
  const std::string content = peeploc::testing::H5ContentButProvenance(path);
  for (const char* group : {"truth/ap_floors group", "floors group", "trajectory_baro group"}) {
    EXPECT_NE(content.find(group), std::string::npos) << group;
  }
  auto back = io::ReadDataset(path);
  ASSERT_TRUE(back.ok()) << back.error().ToString();
  EXPECT_EQ(back->obs.floors.floor_base_z_m, obs.floors.floor_base_z_m);
  EXPECT_EQ(back->obs.floors.ap_height_m, 2.75);
  EXPECT_EQ(back->obs.floors.phone_height_m, 1.5);
  EXPECT_EQ(back->obs.floors.trajectory_baro_height_m, obs.floors.trajectory_baro_height_m);
  EXPECT_EQ(back->obs.floors.test_baro_height_m, obs.floors.test_baro_height_m);
  EXPECT_EQ(back->truth->floors.ap_floor, ft.ap_floor);
  EXPECT_EQ(back->truth->floors.crowd_slabs, ft.crowd_slabs);
  EXPECT_EQ(back->truth->floors.trajectory_floor, ft.trajectory_floor);
  EXPECT_EQ(back->truth->floors.test_z_m, ft.test_z_m);
  // A height that is no height is refused on reading, naming the attribute.
  Dataset negative = d.value();
  negative.obs.floors.phone_height_m = -1.0;
  ASSERT_TRUE(io::WriteDataset(negative, Path("negative.h5")).ok());
  auto refused = io::ReadDataset(Path("negative.h5"));
  ASSERT_FALSE(refused.ok());
  EXPECT_EQ(refused.error().key, "/floors/phone_height_m");
  EXPECT_EQ(refused.error().message, "must be a finite height >= 0 m, got -1");
  // A misaligned floor column is refused with its path.
  Dataset bad = d.value();
  bad.truth->floors.ap_floor.pop_back();
  const Status st = io::WriteDataset(bad, Path("bad.h5"));
  ASSERT_FALSE(st.ok());
  EXPECT_EQ(st.error().key, "/truth/ap_floors/floor");
}

TEST(MultiFloorScenario, ErrorsNameTheKey) {
  Scenario s = ThreeFloors();
  s.building.floors.links.clear();
  Status st = ValidateScenario(s);
  ASSERT_FALSE(st.ok());
  EXPECT_EQ(st.error().key, "building.floors.links");
  EXPECT_EQ(st.error().message, "a building with 3 floors needs at least one stair or elevator");
  s = ThreeFloors();
  s.building.floors.links[0].position = {12.0, 30.0};  // outside the 16 m outline
  st = ValidateScenario(s);
  ASSERT_FALSE(st.ok());
  EXPECT_EQ(st.error().key, "building.floors.links[0].position");
  const auto loaded = LoadScenarioText(
      "name: x\nbuilding:\n  length_m: 40\n  width_m: 16\n  floors:\n    count: 2\n"
      "    links:\n      - {position: [12, 8], kind: ladder}\naps:\n  counts: {netgear_r6300v2: 2}\n",
      "x.yaml");
  ASSERT_FALSE(loaded.ok());
  EXPECT_EQ(loaded.error().key, "building.floors.links[0].kind");
  EXPECT_EQ(loaded.error().line, 8);
}

// aps.counts is per floor: the building has count x floors APs, which bound
// test_points.min_aps (a test point hears the other floors through the slabs)
// and aps.changes[].ap, and which `validate` reports.
TEST(MultiFloorScenario, ApBoundsCountEveryFloorsAps) {
  Scenario s = ThreeFloors();  // 2 APs per floor, 6 in all
  s.test_points.min_aps = 6;
  EXPECT_TRUE(ValidateScenario(s).ok()) << ValidateScenario(s).error().ToString();
  s.test_points.min_aps = 7;
  EXPECT_EQ(ValidateScenario(s).error().ToString(),
            "test_points.min_aps: must be <= the number of APs (6), got 7");
}

// The shipped multi-floor scenarios load, and their buildings join every floor.
TEST(MultiFloorScenario, ShippedScenariosLoadAndConnectEveryFloor) {
  for (const auto& [file, floors, links] :
       {std::tuple<const char*, int, size_t>{"office3.yaml", 3, 1}, {"tower5.yaml", 5, 2}}) {
    auto s = LoadScenarioFile(std::string(PEEPLOC_SOURCE_DIR) + "/scenarios/multifloor/" + file);
    ASSERT_TRUE(s.ok()) << s.error().ToString();
    EXPECT_EQ(s->building.floors.count, floors) << file;
    EXPECT_EQ(s->building.floors.links.size(), links) << file;
    auto b = BuildBuilding(s.value());
    ASSERT_TRUE(b.ok()) << b.error().ToString();
    std::set<int32_t> seen;
    for (int32_t f : b->nav_floor) seen.insert(f);
    EXPECT_EQ(seen.size(), static_cast<size_t>(floors)) << file;
  }
}

// Single-floor datasets are what they were before the floors code (374da9a):
// the file's content, provenance aside, hashed. The value was taken from the
// dataset 374da9a's `peeploc simulate` wrote for this scenario (equal to the
// new one under h5diff). A change here means a single-floor number moved.
TEST_F(MultiFloorDataset, SingleFloorDatasetIsUnchangedByTheFloorsCode) {
  auto s = LoadScenarioFile(std::string(PEEPLOC_SOURCE_DIR) + "/tests/sim/data/single_floor_golden.yaml");
  ASSERT_TRUE(s.ok()) << s.error().ToString();
  auto d = Simulate(s.value());
  ASSERT_TRUE(d.ok()) << d.error().ToString();
  EXPECT_TRUE(d->obs.floors.floor_base_z_m.empty());
  EXPECT_TRUE(d->truth->floors.crowd_z_m.empty());
  const std::string path = Path("one_floor.h5");
  ASSERT_TRUE(io::WriteDataset(d.value(), path).ok());
  const std::string content = peeploc::testing::H5ContentButProvenance(path);
  for (const char* group : {"floors group", "_baro group"}) {  // as in the multi-floor file
    EXPECT_EQ(content.find(group), std::string::npos) << group;
  }
  uint64_t fnv = 1469598103934665603ull;
  for (unsigned char c : content) fnv = (fnv ^ c) * 1099511628211ull;
  EXPECT_EQ(fnv, 17949984145705298167ull) << "content FNV-1a " << fnv;
}

}  // namespace
}  // namespace peeploc::sim
