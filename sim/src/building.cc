// Building generator: outline, walls with gaps, regions and navigation graph.
//
// corridor_rooms layout, in a local frame (u along the long axis, v across):
//
//   v = Wv  +--------+--------+----- ... -----+   exterior wall (gaps = entrances)
//           |  room  |  room  |               |   rooms: u in [i*rw, (i+1)*rw],
//   v = vc1 +--- ----+--- ----+----- ... -----+   last room absorbs the remainder
//      ==>  :  corridor, width cw, centreline v = Wv/2      :  <==  entrances at
//   v = vc0 +--- ----+--- ----+----- ... -----+                   both ends
//           |  room  |  room  |               |   a door gap of door_width_m in
//   v = 0   +--------+--------+----- ... -----+   the middle of each room's
//                                                 corridor wall
//   vc0 = (Wv - cw) / 2, vc1 = vc0 + cw.
//
// The navigation graph has corridor centreline nodes (every ~2.5 m and in front
// of each door), a node in each door gap and one at each room centre; a door, its
// corridor node and its room centre are collinear (perpendicular to the
// corridor), so every edge runs through the middle of a gap. Every edge is
// checked with WallIndex::CountCrossings == 0 before it is added.
//
// explicit layout: the given walls plus the outline with gaps at the entrance
// points; the graph is a 1.5 m grid over free space (nodes at least 0.4 m from
// every wall, edges to the 8 neighbours that cross no wall), cut to the part
// reachable from the first entrance.
#include "peeploc/sim/building.h"

#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "scenario_schema.h"

namespace peeploc::sim {
namespace {

constexpr double kOutsideOffsetM = 1.0;   // entrance outside/inside points from the gap
using internal::kMinRoomDepthM;           // rooms shallower than this are not rooms
constexpr double kJambM = 0.2;            // wall kept either side of a door/entrance gap
constexpr double kNavSpacingM = 2.5;      // corridor centreline node spacing
constexpr double kNavMergeM = 0.5;        // centreline nodes closer than this merge
constexpr double kGridStepM = 1.5;        // explicit layout grid spacing
constexpr double kGridClearanceM = 0.4;   // grid nodes keep this far from walls
constexpr double kEntranceLinkM = 2.2;    // entrance inside point links to grid nodes within
constexpr double kTileM = 10.0;           // explicit layout: regions are tiles of this size

using internal::FormatG;
using internal::KeyError;

double PointSegmentDistance(Vec2 p, const Segment& s) {
  const Vec2 d = s.b - s.a;
  const double len2 = Dot(d, d);
  double t = len2 > 0.0 ? Dot(p - s.a, d) / len2 : 0.0;
  t = std::clamp(t, 0.0, 1.0);
  return Distance(p, s.a + t * d);
}

// Appends the pieces of segment a-b left after cutting the gaps, given as
// (centre, width) in the segment's arc-length parameter.
void AddWallWithGaps(Vec2 a, Vec2 b, std::vector<std::pair<double, double>> gaps,
                     int32_t material, bool exterior, std::vector<Wall>* walls) {
  const double length = Distance(a, b);
  const Vec2 dir = (1.0 / length) * (b - a);
  std::sort(gaps.begin(), gaps.end());
  double t = 0.0;
  auto emit = [&](double t0, double t1) {
    if (t1 - t0 > 1e-9) {
      walls->push_back(Wall{{a + t0 * dir, a + t1 * dir}, material, exterior});
    }
  };
  for (const auto& [centre, width] : gaps) {
    emit(t, centre - 0.5 * width);
    t = std::max(t, centre + 0.5 * width);
  }
  emit(t, length);
}

std::string KnownMaterials(const Scenario& scenario) {
  std::string out;
  for (const auto& [name, m] : scenario.materials) {
    out += (out.empty() ? "" : ", ") + name;
  }
  return out;
}

// Builds the material table and resolves a material name to its index.
struct MaterialTable {
  std::vector<std::string> names;
  std::vector<Material> materials;
  int32_t Find(const std::string& name) const {
    for (size_t i = 0; i < names.size(); ++i) {
      if (names[i] == name) return static_cast<int32_t>(i);
    }
    return -1;
  }
};

MaterialTable MakeMaterials(const Scenario& scenario) {
  MaterialTable table;
  for (const auto& [name, m] : scenario.materials) {  // std::map order
    table.names.push_back(name);
    table.materials.push_back(
        Material{name, m.attenuation_db, m.excess_delay_ns, m.multipath_excess});
  }
  return table;
}

// Graph under construction: edges are added only when they cross no wall.
class NavBuilder {
 public:
  // `walls`: the walls edges must not cross (a floor's, Building::WallsOfFloor);
  // null: the building's.
  explicit NavBuilder(Building* b, const WallIndex* walls = nullptr)
      : b_(b), walls_(walls != nullptr ? walls : &b->walls) {}
  int32_t AddNode(Vec2 p, NavKind kind) {
    b_->nav_nodes.push_back(p);
    b_->nav_kind.push_back(kind);
    b_->nav_adjacency.emplace_back();
    return static_cast<int32_t>(b_->nav_nodes.size() - 1);
  }
  // Returns false (and adds nothing) when the segment would cross a wall.
  bool AddEdge(int32_t i, int32_t j) {
    if (i == j) return false;
    const Vec2 p = b_->nav_nodes[static_cast<size_t>(i)];
    const Vec2 q = b_->nav_nodes[static_cast<size_t>(j)];
    if (walls_->CountCrossings(p, q) != 0) return false;
    auto& ai = b_->nav_adjacency[static_cast<size_t>(i)];
    if (std::find(ai.begin(), ai.end(), j) != ai.end()) return true;
    ai.push_back(j);
    b_->nav_adjacency[static_cast<size_t>(j)].push_back(i);
    return true;
  }

 private:
  Building* b_;
  const WallIndex* walls_;
};

// Nodes reachable from `start`.
std::vector<char> Reachable(const Building& b, int32_t start) {
  std::vector<char> seen(b.nav_nodes.size(), 0);
  std::deque<int32_t> queue{start};
  seen[static_cast<size_t>(start)] = 1;
  while (!queue.empty()) {
    const int32_t i = queue.front();
    queue.pop_front();
    for (int32_t j : b.nav_adjacency[static_cast<size_t>(i)]) {
      if (!seen[static_cast<size_t>(j)]) {
        seen[static_cast<size_t>(j)] = 1;
        queue.push_back(j);
      }
    }
  }
  return seen;
}

Result<Building> BuildCorridorRooms(const Scenario& scenario, const MaterialTable& table,
                                    Building b) {
  const BuildingConfig& cfg = scenario.building;
  const bool long_x = cfg.length_m >= cfg.width_m;
  const double lu = long_x ? cfg.length_m : cfg.width_m;
  const double wv = long_x ? cfg.width_m : cfg.length_m;
  const std::string short_key = long_x ? "building.width_m" : "building.length_m";
  auto world = [long_x](double u, double v) { return long_x ? Vec2{u, v} : Vec2{v, u}; };
  auto world_rect = [&](double u0, double v0, double u1, double v1) {
    const Vec2 a = world(u0, v0), c = world(u1, v1);
    return Rect{{std::min(a.x, c.x), std::min(a.y, c.y)}, {std::max(a.x, c.x), std::max(a.y, c.y)}};
  };

  const double cw = cfg.corridor_width_m;
  const double rw = cfg.room_width_m;
  if (!(cw > 0.0)) {
    return KeyError("building.corridor_width_m", "must be > 0, got " + FormatG(cw));
  }
  if (!(rw > 0.0)) return KeyError("building.room_width_m", "must be > 0, got " + FormatG(rw));
  if (!(cfg.door_width_m > 0.0)) {
    return KeyError("building.door_width_m", "must be > 0, got " + FormatG(cfg.door_width_m));
  }
  if (!(cfg.entrance_width_m > 0.0)) {
    return KeyError("building.entrance_width_m",
                     "must be > 0, got " + FormatG(cfg.entrance_width_m));
  }
  const double depth = 0.5 * (wv - cw);
  if (depth < kMinRoomDepthM) {
    return KeyError(short_key, "a corridor of " + FormatG(cw) + " m plus two rows of rooms at least " +
                                    FormatG(kMinRoomDepthM) + " m deep do not fit in " + FormatG(wv) +
                                    " m");
  }
  if (lu < 2.0 * kOutsideOffsetM + 1.0) {
    return KeyError(long_x ? "building.length_m" : "building.width_m",
                     "too short for a corridor: " + FormatG(lu) + " m");
  }
  const int n_rooms = std::max(1, static_cast<int>(std::floor(lu / rw + 1e-9)));
  const double narrowest = std::min(rw, lu);
  if (cfg.door_width_m > narrowest - 2.0 * kJambM) {
    return KeyError("building.door_width_m", "a door of " + FormatG(cfg.door_width_m) +
                                                  " m does not fit in a room " + FormatG(narrowest) +
                                                  " m wide");
  }
  if (cfg.entrance_width_m > cw) {
    return KeyError("building.entrance_width_m",
                     "an entrance of " + FormatG(cfg.entrance_width_m) +
                         " m is wider than the corridor (" + FormatG(cw) + " m)");
  }
  const int max_entrances = 2 + 2 * n_rooms;
  if (cfg.entrances < 1 || cfg.entrances > max_entrances) {
    return KeyError("building.entrances", "must be in [1, " + std::to_string(max_entrances) +
                                               "] for this layout, got " +
                                               std::to_string(cfg.entrances));
  }
  if (cfg.entrances > 2 && cfg.entrance_width_m > narrowest - 2.0 * kJambM) {
    return KeyError("building.entrance_width_m",
                     "entrances beyond the corridor's two ends open into rooms, and " +
                         FormatG(cfg.entrance_width_m) + " m does not fit in a room " +
                         FormatG(narrowest) + " m wide");
  }
  const int32_t interior = table.Find(cfg.interior_material);
  const int32_t exterior = table.Find(cfg.exterior_material);

  const double vc0 = depth, vc1 = depth + cw;
  std::vector<double> room_u0(static_cast<size_t>(n_rooms)), room_u1(room_u0.size());
  for (int i = 0; i < n_rooms; ++i) {
    room_u0[static_cast<size_t>(i)] = i * rw;
    room_u1[static_cast<size_t>(i)] = (i + 1 == n_rooms) ? lu : (i + 1) * rw;
  }
  auto room_centre_u = [&](int i) {
    return 0.5 * (room_u0[static_cast<size_t>(i)] + room_u1[static_cast<size_t>(i)]);
  };

  // Entrances: the corridor's two ends first, then into rooms on alternate long
  // sides, spread evenly along the length.
  struct EntranceSpec {
    int side;   // 0: u = 0 end, 1: u = lu end, 2: v = 0 side, 3: v = wv side
    int room;   // for sides 2 and 3
  };
  std::vector<EntranceSpec> specs;
  specs.push_back({0, -1});
  if (cfg.entrances >= 2) specs.push_back({1, -1});
  const int extra = cfg.entrances - 2;
  std::vector<std::vector<char>> used(2, std::vector<char>(static_cast<size_t>(n_rooms), 0));
  for (int i = 0; i < extra; ++i) {
    const int side = i % 2;
    const int on_side = (extra + 1 - side) / 2;
    const int k = i / 2;
    const double u_target = lu * (k + 1) / (on_side + 1);
    int room = std::min(n_rooms - 1, static_cast<int>(u_target / rw));
    // Nearest free room on that side (there is one: at most n_rooms per side).
    for (int d = 0; d < n_rooms; ++d) {
      if (room + d < n_rooms && !used[static_cast<size_t>(side)][static_cast<size_t>(room + d)]) {
        room += d;
        break;
      }
      if (room - d >= 0 && !used[static_cast<size_t>(side)][static_cast<size_t>(room - d)]) {
        room -= d;
        break;
      }
    }
    used[static_cast<size_t>(side)][static_cast<size_t>(room)] = 1;
    specs.push_back({2 + side, room});
  }

  // ---- walls ----
  std::vector<Wall> walls;
  const double ew = cfg.entrance_width_m;
  {
    std::vector<std::pair<double, double>> end0, end1, side0, side1;
    for (const auto& s : specs) {
      if (s.side == 0) end0.emplace_back(0.5 * wv, ew);
      if (s.side == 1) end1.emplace_back(0.5 * wv, ew);
      if (s.side == 2) side0.emplace_back(room_centre_u(s.room), ew);
      if (s.side == 3) side1.emplace_back(room_centre_u(s.room), ew);
    }
    AddWallWithGaps(world(0, 0), world(lu, 0), side0, exterior, true, &walls);
    AddWallWithGaps(world(0, wv), world(lu, wv), side1, exterior, true, &walls);
    AddWallWithGaps(world(0, 0), world(0, wv), end0, exterior, true, &walls);
    AddWallWithGaps(world(lu, 0), world(lu, wv), end1, exterior, true, &walls);
  }
  {
    std::vector<std::pair<double, double>> doors;
    for (int i = 0; i < n_rooms; ++i) doors.emplace_back(room_centre_u(i), cfg.door_width_m);
    AddWallWithGaps(world(0, vc0), world(lu, vc0), doors, interior, false, &walls);
    AddWallWithGaps(world(0, vc1), world(lu, vc1), doors, interior, false, &walls);
    for (int i = 1; i < n_rooms; ++i) {
      const double u = room_u0[static_cast<size_t>(i)];
      walls.push_back(Wall{{world(u, 0), world(u, vc0)}, interior, false});
      walls.push_back(Wall{{world(u, vc1), world(u, wv)}, interior, false});
    }
  }
  b.walls = WallIndex(std::move(walls), table.materials, b.apron);

  // ---- navigation graph ----
  NavBuilder nav(&b);
  const double vc = 0.5 * wv;
  // Corridor centreline positions: door positions, plus regular ones not too
  // close to a door, plus the two ends (entrance inside points).
  std::vector<std::pair<double, bool>> us;  // (u, is door position)
  for (int i = 0; i < n_rooms; ++i) us.emplace_back(room_centre_u(i), true);
  const double u_first = kOutsideOffsetM, u_last = lu - kOutsideOffsetM;
  const int k_reg = std::max(1, static_cast<int>(std::ceil((u_last - u_first) / kNavSpacingM)));
  for (int k = 0; k <= k_reg; ++k) {
    const double u = u_first + (u_last - u_first) * k / k_reg;
    bool near_door = false;
    for (int i = 0; i < n_rooms; ++i) {
      near_door = near_door || std::abs(room_centre_u(i) - u) < kNavMergeM;
    }
    if (!near_door || k == 0 || k == k_reg) us.emplace_back(u, false);
  }
  std::sort(us.begin(), us.end());
  std::vector<std::pair<double, bool>> merged;
  for (const auto& e : us) {
    if (!merged.empty() && e.first - merged.back().first < kNavMergeM) {
      merged.back().second = merged.back().second || e.second;
      if (e.second) merged.back().first = e.first;  // a door keeps its exact position
      continue;
    }
    merged.push_back(e);
  }
  std::vector<int32_t> corridor_nodes;
  for (const auto& e : merged) corridor_nodes.push_back(nav.AddNode(world(e.first, vc), NavKind::kCorridor));
  for (size_t i = 1; i < corridor_nodes.size(); ++i) {
    nav.AddEdge(corridor_nodes[i - 1], corridor_nodes[i]);
  }
  auto corridor_node_at = [&](double u) {
    size_t best = 0;
    for (size_t i = 0; i < merged.size(); ++i) {
      if (std::abs(merged[i].first - u) < std::abs(merged[best].first - u)) best = i;
    }
    return corridor_nodes[best];
  };

  // Rooms and their doors; regions.
  std::vector<std::vector<int32_t>> room_node(2, std::vector<int32_t>(static_cast<size_t>(n_rooms)));
  for (int side = 0; side < 2; ++side) {
    const double v_door = side == 0 ? vc0 : vc1;
    const double v_centre = side == 0 ? 0.5 * vc0 : 0.5 * (vc1 + wv);
    for (int i = 0; i < n_rooms; ++i) {
      const double u = room_centre_u(i);
      const int32_t door = nav.AddNode(world(u, v_door), NavKind::kDoor);
      const int32_t centre = nav.AddNode(world(u, v_centre), NavKind::kRoom);
      nav.AddEdge(corridor_node_at(u), door);
      nav.AddEdge(door, centre);
      room_node[static_cast<size_t>(side)][static_cast<size_t>(i)] = centre;
      Region r;
      r.rect = side == 0 ? world_rect(room_u0[static_cast<size_t>(i)], 0, room_u1[static_cast<size_t>(i)], vc0)
                         : world_rect(room_u0[static_cast<size_t>(i)], vc1, room_u1[static_cast<size_t>(i)], wv);
      r.nav_node = centre;
      b.regions.push_back(r);
    }
  }
  {
    Region corridor;
    corridor.rect = world_rect(0, vc0, lu, vc1);
    corridor.is_corridor = true;
    b.regions.push_back(corridor);
  }

  // Entrances.
  for (const auto& s : specs) {
    Entrance e;
    if (s.side == 0 || s.side == 1) {
      const int32_t node = s.side == 0 ? corridor_nodes.front() : corridor_nodes.back();
      const double u_gap = s.side == 0 ? 0.0 : lu;
      const double out = s.side == 0 ? -kOutsideOffsetM : lu + kOutsideOffsetM;
      e.gap = world(u_gap, vc);
      e.outside = world(out, vc);
      e.inside = b.nav_nodes[static_cast<size_t>(node)];
      e.nav_node = node;
    } else {
      const double u = room_centre_u(s.room);
      const int side = s.side - 2;
      const double in_offset = std::min(kOutsideOffsetM, 0.25 * depth);
      const double v_gap = side == 0 ? 0.0 : wv;
      const double sign = side == 0 ? 1.0 : -1.0;
      e.gap = world(u, v_gap);
      e.outside = world(u, v_gap - sign * kOutsideOffsetM);
      e.inside = world(u, v_gap + sign * in_offset);
      e.nav_node = nav.AddNode(e.inside, NavKind::kEntrance);
      nav.AddEdge(e.nav_node, room_node[static_cast<size_t>(side)][static_cast<size_t>(s.room)]);
    }
    b.entrances.push_back(e);
  }
  return b;
}

Result<Building> BuildExplicit(const Scenario& scenario, const MaterialTable& table,
                               Building b) {
  const BuildingConfig& cfg = scenario.building;
  const double len = cfg.length_m, wid = cfg.width_m;
  const int32_t exterior = table.Find(cfg.exterior_material);
  std::vector<Wall> walls;
  for (size_t i = 0; i < cfg.walls.size(); ++i) {
    const WallConfig& w = cfg.walls[i];
    const std::string key = "building.walls[" + std::to_string(i) + "]";
    const int32_t m = table.Find(w.material);
    if (m < 0) {
      return KeyError(key + ".material", "unknown material '" + w.material +
                                              "' (known: " + KnownMaterials(scenario) + ")");
    }
    if (Distance(w.from, w.to) <= 0.0) return KeyError(key, "wall has zero length");
    walls.push_back(Wall{{w.from, w.to}, m, false});
  }
  if (cfg.entrance_points.empty()) {
    return KeyError("building.entrance_points", "an explicit layout needs at least one entrance");
  }
  if (!(cfg.entrance_width_m > 0.0)) {
    return KeyError("building.entrance_width_m",
                     "must be > 0, got " + FormatG(cfg.entrance_width_m));
  }
  // Sides: 0 y = 0, 1 y = wid, 2 x = 0, 3 x = len; gaps in arc length from the
  // side's first corner.
  std::vector<std::vector<std::pair<double, double>>> gaps(4);
  const double ew = cfg.entrance_width_m;
  for (size_t i = 0; i < cfg.entrance_points.size(); ++i) {
    const Vec2 p = cfg.entrance_points[i];
    const std::string key = "building.entrance_points[" + std::to_string(i) + "]";
    const double d[4] = {std::abs(p.y), std::abs(p.y - wid), std::abs(p.x), std::abs(p.x - len)};
    const int side = static_cast<int>(std::min_element(d, d + 4) - d);
    const bool along_x = side < 2;
    const double t = along_x ? p.x : p.y;
    const double side_len = along_x ? len : wid;
    if (d[side] > internal::kEntranceSnapToleranceM || t < -internal::kEntranceSnapToleranceM || t > side_len + internal::kEntranceSnapToleranceM) {
      return KeyError(key, "entrance (" + FormatG(p.x) + ", " + FormatG(p.y) +
                                ") is not on the outline (0,0)-(" + FormatG(len) + "," + FormatG(wid) + ")");
    }
    if (t - 0.5 * ew < kJambM || t + 0.5 * ew > side_len - kJambM) {
      return KeyError(key, "an entrance of " + FormatG(ew) + " m at (" + FormatG(p.x) + ", " + FormatG(p.y) +
                                ") does not fit between the outline's corners");
    }
    for (const auto& [c, w] : gaps[static_cast<size_t>(side)]) {
      if (std::abs(c - t) < ew + kJambM) {
        return KeyError(key, "overlaps another entrance");
      }
    }
    gaps[static_cast<size_t>(side)].emplace_back(t, ew);
    Entrance e;
    Vec2 normal;  // outward
    switch (side) {
      case 0: e.gap = {t, 0.0}; normal = {0.0, -1.0}; break;
      case 1: e.gap = {t, wid}; normal = {0.0, 1.0}; break;
      case 2: e.gap = {0.0, t}; normal = {-1.0, 0.0}; break;
      default: e.gap = {len, t}; normal = {1.0, 0.0}; break;
    }
    e.outside = e.gap + kOutsideOffsetM * normal;
    e.inside = e.gap - kOutsideOffsetM * normal;
    b.entrances.push_back(e);
  }
  AddWallWithGaps({0, 0}, {len, 0}, gaps[0], exterior, true, &walls);
  AddWallWithGaps({0, wid}, {len, wid}, gaps[1], exterior, true, &walls);
  AddWallWithGaps({0, 0}, {0, wid}, gaps[2], exterior, true, &walls);
  AddWallWithGaps({len, 0}, {len, wid}, gaps[3], exterior, true, &walls);
  b.walls = WallIndex(std::move(walls), table.materials, b.apron);

  // Grid graph over free space.
  NavBuilder nav(&b);
  const int nx = static_cast<int>(std::floor(len / kGridStepM));
  const int ny = static_cast<int>(std::floor(wid / kGridStepM));
  const double x0 = 0.5 * (len - (nx - 1) * kGridStepM);
  const double y0 = 0.5 * (wid - (ny - 1) * kGridStepM);
  std::vector<int32_t> grid(static_cast<size_t>(std::max(0, nx * ny)), -1);
  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < nx; ++i) {
      const Vec2 p{x0 + i * kGridStepM, y0 + j * kGridStepM};
      if (WallClearance(b, p) >= kGridClearanceM) {
        grid[static_cast<size_t>(j * nx + i)] = nav.AddNode(p, NavKind::kGrid);
      }
    }
  }
  auto at = [&](int i, int j) {
    return (i < 0 || j < 0 || i >= nx || j >= ny) ? -1 : grid[static_cast<size_t>(j * nx + i)];
  };
  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < nx; ++i) {
      const int32_t a = at(i, j);
      if (a < 0) continue;
      const int di[4] = {1, 0, 1, 1}, dj[4] = {0, 1, 1, -1};
      for (int k = 0; k < 4; ++k) {
        const int32_t c = at(i + di[k], j + dj[k]);
        if (c >= 0) nav.AddEdge(a, c);
      }
    }
  }
  const size_t n_grid = b.nav_nodes.size();
  for (size_t i = 0; i < b.entrances.size(); ++i) {
    Entrance& e = b.entrances[i];
    e.nav_node = nav.AddNode(e.inside, NavKind::kEntrance);
    bool linked = false;
    for (size_t g = 0; g < n_grid; ++g) {
      if (Distance(b.nav_nodes[g], e.inside) <= kEntranceLinkM) {
        linked = nav.AddEdge(e.nav_node, static_cast<int32_t>(g)) || linked;
      }
    }
    if (!linked) {
      return KeyError("building.entrance_points[" + std::to_string(i) + "]",
                       "the entrance does not lead into free space (no walkable point within " +
                           FormatG(kEntranceLinkM) + " m of its inside)");
    }
  }
  // Keep only what is reachable from the first entrance.
  const std::vector<char> seen = Reachable(b, b.entrances[0].nav_node);
  for (size_t i = 1; i < b.entrances.size(); ++i) {
    if (!seen[static_cast<size_t>(b.entrances[i].nav_node)]) {
      return KeyError("building.entrance_points[" + std::to_string(i) + "]",
                       "not connected to entrance 0 through the free space");
    }
  }
  std::vector<int32_t> remap(b.nav_nodes.size(), -1);
  Building out = std::move(b);
  std::vector<Vec2> nodes;
  std::vector<NavKind> kinds;
  for (size_t i = 0; i < out.nav_nodes.size(); ++i) {
    if (seen[i]) {
      remap[i] = static_cast<int32_t>(nodes.size());
      nodes.push_back(out.nav_nodes[i]);
      kinds.push_back(out.nav_kind[i]);
    }
  }
  std::vector<std::vector<int32_t>> adjacency(nodes.size());
  for (size_t i = 0; i < out.nav_nodes.size(); ++i) {
    if (!seen[i]) continue;
    for (int32_t j : out.nav_adjacency[i]) {
      adjacency[static_cast<size_t>(remap[i])].push_back(remap[static_cast<size_t>(j)]);
    }
  }
  out.nav_nodes = std::move(nodes);
  out.nav_kind = std::move(kinds);
  out.nav_adjacency = std::move(adjacency);
  for (Entrance& e : out.entrances) e.nav_node = remap[static_cast<size_t>(e.nav_node)];

  // Regions: tiles of about kTileM (explicit walls carry no notion of rooms).
  const int tx = std::max(1, static_cast<int>(std::ceil(len / kTileM)));
  const int ty = std::max(1, static_cast<int>(std::ceil(wid / kTileM)));
  for (int j = 0; j < ty; ++j) {
    for (int i = 0; i < tx; ++i) {
      Region r;
      r.rect = {{len * i / tx, wid * j / ty}, {len * (i + 1) / tx, wid * (j + 1) / ty}};
      out.regions.push_back(r);
    }
  }
  return out;
}
// building.floors.layouts[index]: that floor's own layout, built by the same
// generators from a copy of the scenario whose building takes the layout's
// keys; entrances as the ground floor's (the corridor's ends; the explicit
// layout: the first one's position), then the outline closed (an upper floor has no doors to the street) and the entrances
// dropped. Errors name the layout's keys.
Result<Building> BuildFloorLayout(const Scenario& scenario, const MaterialTable& table,
                                  const Building& ground, size_t index);

// building.floors: repeat the one-floor graph on every floor (or take a
// floor's own, BuildFloorLayout) and join the floors by their links
// (building.h). A link node connects to every node of its floor within
// kLinkReachM in plain sight of that floor's walls, so it is reached along the
// corridor it stands in; none in sight is an error naming the link.
Status AddFloors(const Scenario& scenario, const MaterialTable& table, Building* b) {
  constexpr double kLinkReachM = 12.0;
  const FloorsConfig& cfg = scenario.building.floors;
  const size_t n = b->nav_nodes.size();
  b->floor_count = std::max(1, cfg.count);
  b->nav_floor.assign(n, 0);
  if (cfg.count <= 1) return Status::Ok();
  std::vector<Building> own(static_cast<size_t>(cfg.count));
  if (!cfg.layouts.empty()) b->floor_layouts.resize(static_cast<size_t>(cfg.count));
  for (size_t l = 0; l < cfg.layouts.size(); ++l) {
    const auto f = static_cast<size_t>(cfg.layouts[l].floor);
    Result<Building> built = BuildFloorLayout(scenario, table, *b, l);
    if (!built.ok()) return built.error();
    own[f] = std::move(built).value();
    b->floor_layouts[f].own = true;
  }
  // Floor f's nodes are [first[f], first[f + 1]): with every floor repeated,
  // first[f] = f n as before.
  std::vector<size_t> first{0};
  for (int32_t f = 1; f < cfg.count; ++f) {
    first.push_back(b->nav_nodes.size());
    const auto offset = static_cast<int32_t>(b->nav_nodes.size());
    Building* from = b->has_floor_layouts() && b->floor_layouts[static_cast<size_t>(f)].own
                         ? &own[static_cast<size_t>(f)]
                         : nullptr;
    const size_t count = from != nullptr ? from->nav_nodes.size() : n;
    for (size_t i = 0; i < count; ++i) {
      b->nav_nodes.push_back(from != nullptr ? from->nav_nodes[i] : b->nav_nodes[i]);
      b->nav_kind.push_back(from != nullptr ? from->nav_kind[i] : b->nav_kind[i]);
      b->nav_floor.push_back(f);
      std::vector<int32_t> adjacency = from != nullptr ? from->nav_adjacency[i] : b->nav_adjacency[i];
      for (int32_t& j : adjacency) j += offset;
      b->nav_adjacency.push_back(std::move(adjacency));
    }
    if (from != nullptr) {
      Building::FloorLayout& layout = b->floor_layouts[static_cast<size_t>(f)];
      layout.walls = std::move(from->walls);
      layout.regions = std::move(from->regions);
      for (Region& r : layout.regions) {
        if (r.nav_node >= 0) r.nav_node += offset;
      }
    }
  }
  first.push_back(b->nav_nodes.size());
  for (size_t l = 0; l < cfg.links.size(); ++l) {
    const FloorLinkConfig& link = cfg.links[l];
    const NavKind kind = link.kind == FloorLinkKind::kElevator ? NavKind::kElevator : NavKind::kStairs;
    int32_t below = -1;
    for (int32_t f = 0; f < cfg.count; ++f) {
      NavBuilder nav(b, &b->WallsOfFloor(f));
      const int32_t node = nav.AddNode(link.position, kind);
      b->nav_floor.push_back(f);
      bool linked = false;
      for (size_t i = first[static_cast<size_t>(f)]; i < first[static_cast<size_t>(f) + 1]; ++i) {
        const auto j = static_cast<int32_t>(i);
        if (Distance(b->nav_nodes[static_cast<size_t>(j)], link.position) <= kLinkReachM) {
          linked = nav.AddEdge(node, j) || linked;
        }
      }
      if (!linked) {
        return KeyError("building.floors.links[" + std::to_string(l) + "].position",
                        "no navigation node within " + FormatG(kLinkReachM) +
                            " m in plain sight of the link");
      }
      if (below >= 0) {  // the vertical leg: same 2-D point, no wall to test
        b->nav_adjacency[static_cast<size_t>(node)].push_back(below);
        b->nav_adjacency[static_cast<size_t>(below)].push_back(node);
      }
      below = node;
    }
  }
  return Status::Ok();
}

Result<Building> BuildFloorLayout(const Scenario& scenario, const MaterialTable& table,
                                  const Building& ground, size_t index) {
  const FloorLayoutConfig& layout = scenario.building.floors.layouts[index];
  Scenario floor = scenario;
  BuildingConfig& cfg = floor.building;
  cfg.layout = layout.layout;
  cfg.corridor_width_m = layout.corridor_width_m;
  cfg.room_width_m = layout.room_width_m;
  cfg.door_width_m = layout.door_width_m;
  cfg.interior_material = layout.interior_material;
  cfg.walls = layout.walls;
  // The gaps are closed below: any width the corridor admits will do.
  cfg.entrance_width_m = std::min(cfg.entrance_width_m, 0.5 * layout.corridor_width_m);
  // One entrance, the ground floor's first: the explicit grid keeps the part
  // of the floor connected to it (the links must stand in that part).
  cfg.entrance_points = {ground.entrances.front().gap};
  const std::string prefix = "building.floors.layouts[" + std::to_string(index) + "].";
  if (table.Find(cfg.interior_material) < 0) {
    return KeyError(prefix + "interior_material", "unknown material '" + cfg.interior_material +
                                                      "' (known: " + KnownMaterials(scenario) + ")");
  }
  Building b;
  b.outline = ground.outline;
  b.apron = ground.apron;
  b.material_names = table.names;
  Result<Building> built = cfg.layout == LayoutKind::kCorridorRooms
                               ? BuildCorridorRooms(floor, table, std::move(b))
                               : BuildExplicit(floor, table, std::move(b));
  if (!built.ok()) {
    Error error = built.error();
    // "building.walls[3]" -> "building.floors.layouts[i].walls[3]".
    if (error.key.rfind("building.", 0) == 0) error.key = prefix + error.key.substr(9);
    return error;
  }
  Building& out = built.value();
  std::vector<Wall> walls;
  for (const Wall& w : out.walls.walls()) {
    if (!w.exterior) walls.push_back(w);
  }
  const int32_t exterior = table.Find(scenario.building.exterior_material);
  const Vec2 c[4] = {out.outline.min, {out.outline.max.x, out.outline.min.y}, out.outline.max,
                     {out.outline.min.x, out.outline.max.y}};
  for (int k = 0; k < 4; ++k) walls.push_back(Wall{{c[k], c[(k + 1) % 4]}, exterior, true});
  out.walls = WallIndex(std::move(walls), table.materials, out.apron);
  out.entrances.clear();
  return built;
}

}  // namespace

double WallClearance(const Building& building, Vec2 p) { return WallClearance(building.walls, p); }

double WallClearance(const WallIndex& walls, Vec2 p) {
  double best = std::numeric_limits<double>::infinity();
  for (const Wall& w : walls.walls()) {
    best = std::min(best, PointSegmentDistance(p, w.segment));
  }
  return best;
}

Result<Building> BuildBuilding(const Scenario& scenario) {
  const BuildingConfig& cfg = scenario.building;
  if (!(cfg.length_m > 0.0)) return KeyError("building.length_m", "must be > 0, got " + FormatG(cfg.length_m));
  if (!(cfg.width_m > 0.0)) return KeyError("building.width_m", "must be > 0, got " + FormatG(cfg.width_m));
  if (!(cfg.apron_m > 2.0 * kOutsideOffsetM)) {
    return KeyError("building.apron_m", "must be > " + FormatG(2.0 * kOutsideOffsetM) +
                                             " m (walks start on the apron), got " + FormatG(cfg.apron_m));
  }
  const MaterialTable table = MakeMaterials(scenario);
  if (table.Find(cfg.exterior_material) < 0) {
    return KeyError("building.exterior_material", "unknown material '" + cfg.exterior_material +
                                                       "' (known: " + KnownMaterials(scenario) + ")");
  }
  if (cfg.layout == LayoutKind::kCorridorRooms && table.Find(cfg.interior_material) < 0) {
    return KeyError("building.interior_material", "unknown material '" + cfg.interior_material +
                                                       "' (known: " + KnownMaterials(scenario) + ")");
  }
  Building b;
  b.outline = {{0.0, 0.0}, {cfg.length_m, cfg.width_m}};
  b.apron = b.outline.Expanded(cfg.apron_m);
  b.material_names = table.names;
  Result<Building> built = cfg.layout == LayoutKind::kCorridorRooms
                               ? BuildCorridorRooms(scenario, table, std::move(b))
                               : BuildExplicit(scenario, table, std::move(b));
  if (!built.ok()) return built;
  if (Status floors = AddFloors(scenario, table, &built.value()); !floors.ok()) return floors.error();
  const Building& out = built.value();
  // Invariant of the generators: one connected graph containing every entrance.
  const std::vector<char> seen = Reachable(out, out.entrances.front().nav_node);
  for (size_t i = 0; i < seen.size(); ++i) {
    PEEPLOC_CHECK(seen[i], "navigation graph is not connected");
  }
  return built;
}

}  // namespace peeploc::sim
