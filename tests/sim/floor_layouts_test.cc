// A layout per floor (building.floors.layouts, issue 19): the radio's walls
// counted on each floor's segment of the straight 3-D path, exactly; walks
// that stay in their floor's free space and change floor only at the links;
// APs placed clear of their floor's own walls; the loader's errors
// naming the key; the shipped scenario; slab openings at stairwells counted
// exactly. Every test here runs in < 0.2 s.
#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <string>
#include <vector>

#include "peeploc/sim/aps.h"
#include "peeploc/sim/building.h"
#include "peeploc/sim/floors.h"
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

// Two floors 3.5 m apart over 40 x 16 m: floor 0 an open hall (explicit
// layout without interior walls, entrance at (0, 8)); floor 1 its own
// explicit layout with one drywall partition x = 20, y in [2, 14] (walkable
// round both ends). One stair at (6, 8).
Scenario OpenHallUnderPartition() {
  auto loaded = LoadScenarioText(R"(name: hall_partition
building:
  length_m: 40
  width_m: 16
  layout: explicit
  entrance_points: [[0, 8]]
  floors:
    count: 2
    height_m: 3.5
    links: [{position: [6, 8], kind: stairs, length_m: 8}]
    layouts:
      - floor: 1
        layout: explicit
        walls: [{from: [20, 2], to: [20, 14], material: drywall}]
aps:
  counts: {netgear_r6300v2: 1}
crowd: {walks: 2}
test_points: {count: 4, duration_s: 1, min_aps: 1}
)",
                                 "hall_partition.yaml");
  EXPECT_TRUE(loaded.ok()) << loaded.error().ToString();
  return loaded.ok() ? loaded.value() : DefaultScenario();
}

SimAp ApAt(Vec2 p, int floor) {
  SimAp ap;
  ap.position = p;
  ap.z_m = 2.5;
  ap.floor = floor;
  return ap;
}

TEST(FloorLayouts, BuildingKeepsEachFloorsWallsAndRegions) {
  const Scenario s = OpenHallUnderPartition();
  auto b = BuildBuilding(s);
  ASSERT_TRUE(b.ok()) << b.error().ToString();
  ASSERT_TRUE(b->has_floor_layouts());
  // Floor 0: the outline with its entrance gap (no interior wall); floor 1: the
  // partition plus the closed outline (4 exterior walls, no gap).
  int interior0 = 0;
  for (const Wall& w : b->WallsOfFloor(0).walls()) interior0 += w.exterior ? 0 : 1;
  EXPECT_EQ(interior0, 0);
  int interior1 = 0, exterior1 = 0;
  for (const Wall& w : b->WallsOfFloor(1).walls()) (w.exterior ? exterior1 : interior1) += 1;
  EXPECT_EQ(interior1, 1);
  EXPECT_EQ(exterior1, 4);
  EXPECT_EQ(&b->WallsOfFloor(0), &b->walls);
  // Floor 1's graph is its own: no node of it on the partition, none outside.
  for (size_t i = 0; i < b->nav_nodes.size(); ++i) {
    if (b->nav_floor[i] != 1) continue;
    EXPECT_TRUE(b->outline.Contains(b->nav_nodes[i]));
    for (int32_t j : b->nav_adjacency[i]) {
      if (b->nav_floor[static_cast<size_t>(j)] != 1) continue;
      EXPECT_EQ(b->WallsOfFloor(1).CountCrossings(b->nav_nodes[i], b->nav_nodes[static_cast<size_t>(j)]), 0);
    }
  }
  // And the ground floor's graph crosses x = 20 at y = 8 (nothing stands there),
  // floor 1's does not.
  bool crosses0 = false, crosses1 = false;
  for (size_t i = 0; i < b->nav_nodes.size(); ++i) {
    for (int32_t j : b->nav_adjacency[i]) {
      const Vec2 p = b->nav_nodes[i], q = b->nav_nodes[static_cast<size_t>(j)];
      const bool across = (p.x - 20.0) * (q.x - 20.0) < 0.0 && std::fabs(p.y - 8.0) < 4.0;
      if (across && b->nav_floor[i] == 0) crosses0 = true;
      if (across && b->nav_floor[i] == 1) crosses1 = true;
    }
  }
  EXPECT_TRUE(crosses0);
  EXPECT_FALSE(crosses1);
  EXPECT_FALSE(b->RegionsOfFloor(1).empty());
  for (const Entrance& e : b->entrances) EXPECT_EQ(b->nav_floor[static_cast<size_t>(e.nav_node)], 0);
}

// The exact counts (floors 3.5 m apart, AP 2.5 m above its floor, phone 1.3 m):
// an AP on floor 1 at (12, 8), z = 6; a phone on floor 0 at (x, 8), z = 1.3.
// The path meets the slab z = 3.5 at t = 2.5 / 4.7 of the way from the AP, so
// its floor-1 part ends at x = 12 + (x - 12) 2.5 / 4.7: for x = 26 at 19.447
// (short of the partition at 20: no wall, although the 2-D projection crosses
// it), for x = 30 at 21.574 (one wall). On floor 1 itself the path to x = 26
// crosses it; on floor 0, nothing.
TEST(FloorLayouts, RadioCountsEachFloorsWallsOnItsSegmentOfThe3dPath) {
  Scenario s = OpenHallUnderPartition();
  s.radio.path_loss.shadowing_sigma_db = 0.0;
  auto b = BuildBuilding(s);
  ASSERT_TRUE(b.ok()) << b.error().ToString();
  const std::vector<SimAp> aps = {ApAt({12.0, 8.0}, 1), ApAt({12.0, 8.0}, 0)};
  RadioModel radio(s, b->walls, aps, 1);
  radio.SetFloorWalls(FloorWallsOf(b.value()));
  ASSERT_TRUE(radio.per_floor_walls());
  const double z0 = s.client.height_m, z1 = 3.5 + s.client.height_m;
  const double drywall_db = s.materials.at("drywall").attenuation_db;
  ASSERT_GT(drywall_db, 0.0);

  const PathGeometry short_of_it = radio.Path(0, {26.0, 8.0}, z0);
  EXPECT_EQ(short_of_it.crossings.count, 0);
  EXPECT_EQ(short_of_it.slabs.count, 1);
  EXPECT_EQ(b->WallsOfFloor(1).CountCrossings({12.0, 8.0}, {26.0, 8.0}), 1);  // the 2-D projection does

  const PathGeometry through = radio.Path(0, {30.0, 8.0}, z0);
  EXPECT_EQ(through.crossings.count, 1);
  EXPECT_DOUBLE_EQ(through.crossings.attenuation_db, drywall_db);
  EXPECT_EQ(through.mean_rssi_dbm, through.free_rssi_dbm - drywall_db);
  EXPECT_EQ(through.slabs.count, 1);

  EXPECT_EQ(radio.Path(0, {26.0, 8.0}, z1).crossings.count, 1);  // both on floor 1
  EXPECT_EQ(radio.Path(1, {26.0, 8.0}, z0).crossings.count, 0);  // both on floor 0
  // Up to floor 1 from an AP on floor 0: the slab at t = 1 / 2.3 from the AP,
  // the floor-1 part from x = 12 + 14 / 2.3 = 18.09 on: the partition.
  EXPECT_EQ(radio.Path(1, {26.0, 8.0}, z1).crossings.count, 1);
  // Up to floor 1 at x = 16.5 (the floor-1 part from 12 + 4.5 / 2.3 on): none.
  EXPECT_EQ(radio.Path(1, {16.5, 8.0}, z1).crossings.count, 0);

  // The split point itself: the sums are those of WallIndex::Cross on the two
  // sub-segments, so the walls equal CrossBruteForce's there.
  const double t = 2.5 / 4.7;
  const Vec2 split{12.0 + t * 18.0, 8.0};
  const Crossings upper = b->WallsOfFloor(1).CrossBruteForce({12.0, 8.0}, split);
  const Crossings lower = b->WallsOfFloor(0).CrossBruteForce(split, {30.0, 8.0});
  EXPECT_EQ(through.crossings.count, upper.count + lower.count);
  EXPECT_DOUBLE_EQ(through.crossings.excess_delay_ns, upper.excess_delay_ns + lower.excess_delay_ns);
}

TEST(FloorLayouts, WithoutLayoutsTheRadioTakesTheOneLayoutPath) {
  Scenario s = OpenHallUnderPartition();
  s.building.floors.layouts.clear();
  auto b = BuildBuilding(s);
  ASSERT_TRUE(b.ok()) << b.error().ToString();
  EXPECT_FALSE(b->has_floor_layouts());
  EXPECT_TRUE(FloorWallsOf(b.value()).empty());
  EXPECT_EQ(&b->RegionsOfFloor(1), &b->regions);
}

// Walks on a floor with its own layout: every step stays clear of that floor's
// walls, and the floor changes only at the stair's 2-D point.
TEST(FloorLayouts, WalksStayInTheirFloorsFreeSpaceAndClimbOnlyAtLinks) {
  Scenario s = OpenHallUnderPartition();
  s.crowd.pdr_limit_m = 150.0;  // long walks: several floor changes
  auto b = BuildBuilding(s);
  ASSERT_TRUE(b.ok()) << b.error().ToString();
  const SlabModel slabs = MakeSlabModel(s);
  int upper_steps = 0, climbs = 0;
  for (int32_t w = 0; w < 8; ++w) {
    const WalkSamples walk = SimulateWalk(s, b.value(), 5, w);
    ASSERT_EQ(walk.true_z_m.size(), walk.time_ns.size());
    for (size_t i = 1; i < walk.time_ns.size(); ++i) {
      const Vec2 p = walk.true_position[i - 1], q = walk.true_position[i];
      if (walk.true_z_m[i] != walk.true_z_m[i - 1]) {
        EXPECT_EQ(p, q) << "walk " << w << " moved in 2-D while climbing";
        EXPECT_EQ(q, (Vec2{6.0, 8.0}));
        ++climbs;
        continue;
      }
      const int floor = slabs.PhoneFloor(walk.true_z_m[i], s.client.height_m);
      ASSERT_EQ(b->WallsOfFloor(floor).CountCrossings(p, q), 0) << "walk " << w << " sample " << i;
      upper_steps += floor == 1 ? 1 : 0;
    }
  }
  EXPECT_GT(climbs, 0);
  EXPECT_GT(upper_steps, 100) << "no walk reached floor 1: the test would prove nothing";
}

TEST(FloorLayouts, ApsKeepClearOfTheirFloorsWalls) {
  Scenario s = OpenHallUnderPartition();
  s.aps.counts = {{"netgear_r6300v2", 6}};
  s.aps.min_spacing_m = 2.0;
  s.aps.wall_clearance_m = 1.0;
  auto b = BuildBuilding(s);
  ASSERT_TRUE(b.ok()) << b.error().ToString();
  auto aps = PlaceAps(s, b.value(), 7);
  ASSERT_TRUE(aps.ok()) << aps.error().ToString();
  ASSERT_EQ(aps->size(), 12u);
  for (const SimAp& ap : aps.value()) {
    EXPECT_GE(WallClearance(b->WallsOfFloor(ap.floor), ap.position), 1.0) << ap.floor;
  }
}

TEST(FloorLayouts, LoaderErrorsNameTheLayoutsKeys) {
  const std::string head =
      "name: x\nbuilding:\n  length_m: 40\n  width_m: 16\n  floors:\n    count: 3\n"
      "    links:\n      - {position: [12, 8]}\n    layouts:\n";
  const std::string aps = "aps:\n  counts: {netgear_r6300v2: 3}\n";
  auto loaded = LoadScenarioText(head + "      - {floor: 3}\n" + aps, "x.yaml");
  ASSERT_FALSE(loaded.ok());
  EXPECT_EQ(loaded.error().key, "building.floors.layouts[0].floor");
  EXPECT_EQ(loaded.error().message,
            "must be in [1, building.floors.count - 1] = [1, 2] (floor 0 is the building's own layout), got 3");
  EXPECT_EQ(loaded.error().line, 10);
  loaded = LoadScenarioText(head + "      - {floor: 1}\n      - {floor: 1, room_width_m: 8}\n" + aps, "x.yaml");
  ASSERT_FALSE(loaded.ok());
  EXPECT_EQ(loaded.error().key, "building.floors.layouts[1].floor");
  EXPECT_EQ(loaded.error().message, "floor 1 has a layout already");
  EXPECT_EQ(loaded.error().line, 11);
  loaded = LoadScenarioText(head + "      - {floor: 1, rooms: 3}\n" + aps, "x.yaml");
  ASSERT_FALSE(loaded.ok());
  EXPECT_EQ(loaded.error().key, "building.floors.layouts[0].rooms");
  EXPECT_EQ(loaded.error().message,
            "unknown key; valid keys: corridor_width_m, door_width_m, floor, interior_material, layout, "
            "room_width_m, walls");
  loaded = LoadScenarioText(head + "      - floor: 2\n        layout: explicit\n        walls:\n"
                                   "          - {from: [5, 1], to: [5, 9], material: unobtainium}\n" + aps,
                            "x.yaml");
  ASSERT_FALSE(loaded.ok());
  EXPECT_EQ(loaded.error().key, "building.floors.layouts[0].walls[0].material");
  EXPECT_EQ(loaded.error().line, 13);
  loaded = LoadScenarioText(head + "      - floor: 2\n        walls:\n          - {from: [5, 1], to: [5, 9]}\n" + aps,
                            "x.yaml");
  ASSERT_FALSE(loaded.ok());
  EXPECT_EQ(loaded.error().key, "building.floors.layouts[0].walls");
  EXPECT_EQ(loaded.error().message, "only used by layout: explicit");
  // links[].opening_m (slab openings): a side >= 0.
  std::string opened = head;
  opened.replace(opened.find("{position: [12, 8]}"), 19, "{position: [12, 8], opening_m: -1}");
  loaded = LoadScenarioText(opened + "      - {floor: 1}\n" + aps, "x.yaml");
  ASSERT_FALSE(loaded.ok());
  EXPECT_EQ(loaded.error().key, "building.floors.links[0].opening_m");
  EXPECT_EQ(loaded.error().line, 8);
  // A well-formed one loads, and its walls take the layout's interior material.
  loaded = LoadScenarioText(head + "      - floor: 2\n        layout: explicit\n        interior_material: concrete\n"
                                   "        walls:\n          - {from: [5, 1], to: [5, 9]}\n" + aps,
                            "x.yaml");
  ASSERT_TRUE(loaded.ok()) << loaded.error().ToString();
  ASSERT_EQ(loaded->building.floors.layouts.size(), 1u);
  EXPECT_EQ(loaded->building.floors.layouts[0].walls.at(0).material, "concrete");
  auto b = BuildBuilding(loaded.value());  // an explicit floor over corridor_rooms ones
  ASSERT_TRUE(b.ok()) << b.error().ToString();
  EXPECT_EQ(b->WallsOfFloor(2).walls().size(), 5u);  // the wall and the closed outline
}

// Slab openings (building.floors.links[].opening_m): 4 floors 3.5 m apart over
// 40 x 20 m, a stairwell at (10, 10) with a 4 m square opening ([8, 12]^2).
// From (5, 10) at z = 1.3 to (15, 10) at z = 13 the planes z = 3.5, 7 and 10.5
// are met at t = (z - 1.3) / 11.7, x = 5 + 10 t = 6.88, 9.87, 12.86: the middle
// one inside the opening, so 2 slabs instead of 3; straight up the well, none.
TEST(SlabOpenings, APathThroughTheStairwellCrossesNoSlabThere) {
  Scenario s = DefaultScenario();
  s.building.length_m = 40.0;
  s.building.width_m = 20.0;
  s.building.floors.count = 4;
  s.building.floors.height_m = 3.5;
  s.building.floors.links = {{.position = {10.0, 10.0}, .kind = FloorLinkKind::kStairs, .length_m = 8.0}};
  const SlabModel closed = MakeSlabModel(s);
  s.building.floors.links[0].opening_m = 4.0;
  const SlabModel open = MakeSlabModel(s);
  ASSERT_EQ(open.openings.size(), 1u);
  EXPECT_TRUE(closed.openings.empty());
  EXPECT_EQ(closed.SlabsCrossed({5, 10}, 1.3, {15, 10}, 13.0), 3);
  EXPECT_EQ(open.SlabsCrossed({5, 10}, 1.3, {15, 10}, 13.0), 2);
  EXPECT_EQ(closed.SlabsCrossed({10, 10}, 1.3, {10.5, 10}, 13.0), 3);
  EXPECT_EQ(open.SlabsCrossed({10, 10}, 1.3, {10.5, 10}, 13.0), 0);
  // Just outside the opening's edge (x = 12.05 at every plane): all three.
  EXPECT_EQ(open.SlabsCrossed({12.05, 10}, 1.3, {12.05, 10}, 13.0), 3);
  // The radio's loss follows: L_f(2) = 15 + 4 dB instead of L_f(3) = 15 + 8 dB.
  EXPECT_DOUBLE_EQ(open.Slabs(2).attenuation_db, 19.0);
  EXPECT_DOUBLE_EQ(closed.Slabs(3).attenuation_db, 23.0);
}

// scenarios/multifloor/lobby4.yaml: an open lobby under three office floors.
TEST(FloorLayouts, ShippedLobbyScenarioHasItsOwnUpperFloors) {
  auto s = LoadScenarioFile(std::string(PEEPLOC_SOURCE_DIR) + "/scenarios/multifloor/lobby4.yaml");
  ASSERT_TRUE(s.ok()) << s.error().ToString();
  auto b = BuildBuilding(s.value());
  ASSERT_TRUE(b.ok()) << b.error().ToString();
  ASSERT_EQ(b->floor_count, 4);
  EXPECT_EQ(b->WallsOfFloor(0).walls().size(), b->walls.walls().size());
  std::set<size_t> wall_counts;
  for (int f = 0; f < 4; ++f) wall_counts.insert(b->WallsOfFloor(f).walls().size());
  EXPECT_EQ(wall_counts.size(), 3u);  // the lobby, floors 1-2, floor 3's larger rooms
  std::set<int32_t> floors;
  for (int32_t f : b->nav_floor) floors.insert(f);
  EXPECT_EQ(floors.size(), 4u);
}

}  // namespace
}  // namespace peeploc::sim
