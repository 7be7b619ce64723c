// The building: outline, walls with materials, entrances, free space, and the
// navigation graph that pedestrians' routes follow (never through a wall).
//
// Two layouts (BuildingConfig::layout): the corridor-and-rooms generator (one
// corridor along the long axis, rooms on both sides, each with a door onto the
// corridor, entrances through the outline into the corridor) and an explicit
// wall list. The outline's exterior walls are always present, with gaps at the
// entrances. The outdoor apron around the outline is where GPS works.
#pragma once

#include <cstdint>
#include <vector>

#include "peeploc/core/geometry.h"
#include "peeploc/core/status.h"
#include "peeploc/core/walls.h"
#include "peeploc/sim/scenario.h"

namespace peeploc::sim {

struct Entrance {
  Vec2 outside;  // a point on the apron just outside the gap
  Vec2 gap;      // centre of the gap in the outline
  Vec2 inside;   // a point just inside
  int32_t nav_node = -1;  // the inside point's node in the navigation graph
};

// A free-space region (a room or the corridor) used to place APs, test points
// and route waypoints.
struct Region {
  Rect rect;
  bool is_corridor = false;
  int32_t nav_node = -1;  // node at the region's centre (rooms) or -1
};

// What a navigation node is (routes enter rooms through doors and come back).
enum class NavKind : uint8_t {
  kCorridor = 0,  // corridor centreline (corridor-and-rooms layout)
  kDoor = 1,      // inside a door gap
  kRoom = 2,      // a room's centre
  kEntrance = 3,  // an entrance's inside point that is not a corridor node
  kGrid = 4,      // free-space grid node (explicit layout)
  kStairs = 5,    // a building.floors.links stair on one floor
  kElevator = 6,  // an elevator stop on one floor
};

struct Building {
  Rect outline;   // (0,0) - (length_m, width_m)
  Rect apron;     // outline expanded by apron_m
  std::vector<std::string> material_names;  // index = Wall::material
  WallIndex walls;                           // owns walls and materials
  std::vector<Entrance> entrances;
  std::vector<Region> regions;
  // Navigation graph: nodes in free space; an edge's straight segment crosses
  // no wall (it passes through door and entrance gaps).
  std::vector<Vec2> nav_nodes;
  std::vector<std::vector<int32_t>> nav_adjacency;
  std::vector<NavKind> nav_kind;  // aligned with nav_nodes
  // building.floors (sim/floors.h): the 2-D graph is repeated on every floor
  // (floor f's copy of node i is f * nodes_per_floor + i; entrances are floor
  // 0's), and each link joins its node on floor f to its node on f + 1 (the
  // only edges between floors). One floor: nav_floor all 0. A floor with its
  // own layout (building.floors.layouts) has its own graph instead of the
  // copy, numbered after the floors below it.
  int32_t floor_count = 1;
  std::vector<int32_t> nav_floor;  // aligned with nav_nodes
  // building.floors.layouts: per floor, its own walls and regions (`own`
  // false: the floor repeats floor 0's, `walls` and `regions` above). Empty
  // when every floor repeats floor 0 (then nothing below differs from one
  // layout). An own layout's outline wall is closed (entrances are floor 0's).
  struct FloorLayout {
    bool own = false;
    WallIndex walls;
    std::vector<Region> regions;  // nav_node in the whole graph's numbering
  };
  std::vector<FloorLayout> floor_layouts;
  bool has_floor_layouts() const { return !floor_layouts.empty(); }
  const WallIndex& WallsOfFloor(int32_t floor) const {
    const size_t f = static_cast<size_t>(floor);
    return f < floor_layouts.size() && floor_layouts[f].own ? floor_layouts[f].walls : walls;
  }
  const std::vector<Region>& RegionsOfFloor(int32_t floor) const {
    const size_t f = static_cast<size_t>(floor);
    return f < floor_layouts.size() && floor_layouts[f].own ? floor_layouts[f].regions : regions;
  }
};

// Deterministic: the same config gives the same building.
Result<Building> BuildBuilding(const Scenario& scenario);

// Distance from p to the nearest wall (exterior walls included), metres; a
// brute-force scan, for placement (not for per-frame use).
double WallClearance(const Building& building, Vec2 p);
// The same against one wall set (a floor's, Building::WallsOfFloor).
double WallClearance(const WallIndex& walls, Vec2 p);

// RadioModel::SetFloorWalls' argument: floor f's walls per floor, empty when
// every floor repeats floor 0's (the radio then takes its one-layout path).
inline std::vector<const WallIndex*> FloorWallsOf(const Building& building) {
  std::vector<const WallIndex*> out;
  if (!building.has_floor_layouts()) return out;
  for (int32_t f = 0; f < building.floor_count; ++f) out.push_back(&building.WallsOfFloor(f));
  return out;
}

}  // namespace peeploc::sim
