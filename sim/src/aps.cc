// AP placement and per-AP device parameters.
//
//   t_proc_j ~ N(proc_mean_ns, proc_sigma_ns) truncated to [proc_min_ns, proc_max_ns]
//
// is AP j's true processing delay, the constant c_j of paper Eq. 1
// (RTT = 2 d / c + t_proc), drawn once per AP from its model.
//
// Generated placement is stratified: rooms (non-corridor regions) are visited in
// a random order without replacement, one AP per room per pass, so APs spread
// over the building; within a room the position is uniform over the rectangle
// shrunk by wall_clearance_m, redrawn while it is closer than min_spacing_m to
// an earlier AP or closer than wall_clearance_m to a wall. When the room gives up
// (kTriesPerRoom) any region is tried; when that fails too the scenario is
// reported as impossible (key aps.min_spacing_m).
//
// Streams: the room order from (seed, kWorld, 0, kApPlacement) (it is shared by
// all APs); AP j's position from (seed, kAp, j, kApPlacement); its device
// parameters (t_proc, beacon phase) from (seed, kAp, j, kApDevice).
#include "peeploc/sim/aps.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "peeploc/core/random.h"

#include "scenario_schema.h"

namespace peeploc::sim {
namespace {

constexpr int kTriesPerRoom = 200;
constexpr int kTriesAnywhere = 5000;
constexpr int kTruncatedNormalTries = 1000;

using internal::FormatG;
using internal::KeyError;

double TruncatedNormal(RandomStream& rng, double mean, double sigma, double lo, double hi) {
  if (sigma > 0.0) {
    for (int i = 0; i < kTruncatedNormalTries; ++i) {
      const double x = rng.Normal(mean, sigma);
      if (x >= lo && x <= hi) return x;
    }
  }
  return std::clamp(mean, lo, hi);
}

std::string MakeBssid(size_t j) {
  // Locally administered unicast (bit 1 of the first octet set), one per index.
  char buf[32];
  std::snprintf(buf, sizeof buf, "02:00:00:%02x:%02x:%02x", static_cast<unsigned>((j >> 16) & 0xff),
                static_cast<unsigned>((j >> 8) & 0xff), static_cast<unsigned>(j & 0xff));
  return buf;
}

// The model's part of a device: model, t_proc (Eq. 1, the first draws of rng)
// and transmit power.
void DrawModel(const Scenario& scenario, const std::string& model_name, RandomStream& rng,
               SimAp* ap) {
  const ApModelConfig& model = scenario.ap_models.at(model_name);
  ap->model_name = model_name;
  ap->model = static_cast<int32_t>(
      std::distance(scenario.ap_models.begin(), scenario.ap_models.find(model_name)));
  ap->processing_ns = TruncatedNormal(rng, model.proc_mean_ns, model.proc_sigma_ns,
                                      model.proc_min_ns, model.proc_max_ns);
  ap->tx_power_dbm = model.tx_power_dbm;
}

// Device parameters of AP j (everything but the position).
void DrawDevice(const Scenario& scenario, uint64_t seed, size_t j, const std::string& model_name,
                SimAp* ap) {
  ap->bssid = MakeBssid(j);
  RandomStream rng(seed, EntityKind::kAp, j, Purpose::kApDevice);
  DrawModel(scenario, model_name, rng, ap);
  const double interval_ns = scenario.radio.beacon.interval_ms * 1e6;
  ap->beacon_phase_ns =
      interval_ns > 0.0 ? static_cast<int64_t>(std::floor(rng.Uniform(0.0, interval_ns))) : 0;
}

bool Admissible(const Building& building, const std::vector<SimAp>& placed, Vec2 p,
                double min_spacing_m, double clearance_m, int32_t floor) {
  for (const SimAp& other : placed) {
    if (other.floor == floor && Distance(other.position, p) < min_spacing_m) return false;
  }
  return WallClearance(building.WallsOfFloor(floor), p) >= clearance_m;
}

bool DrawIn(const Rect& r, double clearance_m, RandomStream& rng, Vec2* p) {
  const Rect inner{{r.min.x + clearance_m, r.min.y + clearance_m},
                   {r.max.x - clearance_m, r.max.y - clearance_m}};
  if (inner.width_m() < 0.0 || inner.height_m() < 0.0) return false;
  *p = {rng.Uniform(inner.min.x, inner.max.x), rng.Uniform(inner.min.y, inner.max.y)};
  return true;
}

}  // namespace

int ScenarioApCount(const Scenario& scenario) {
  if (scenario.aps.placement == ApPlacementKind::kExplicit) {
    return static_cast<int>(scenario.aps.list.size());
  }
  int per_floor = 0;
  for (const auto& [model, count] : scenario.aps.counts) per_floor += std::max(count, 0);
  return per_floor * std::max(1, scenario.building.floors.count);
}

Result<std::vector<SimAp>> PlaceAps(const Scenario& scenario, const Building& building,
                                    uint64_t seed) {
  const ApPlacementConfig& cfg = scenario.aps;
  std::vector<SimAp> aps;
  if (cfg.placement == ApPlacementKind::kExplicit) {
    for (size_t j = 0; j < cfg.list.size(); ++j) {
      const auto& entry = cfg.list[j];
      const std::string key = "aps.list[" + std::to_string(j) + "]";
      if (scenario.ap_models.find(entry.model) == scenario.ap_models.end()) {
        return KeyError(key + ".model", "unknown AP model '" + entry.model + "'");
      }
      if (!building.outline.Contains(entry.position)) {
        std::string message = "(";
        message += FormatG(entry.position.x) + ", " + FormatG(entry.position.y) +
                   ") is outside the building outline";
        return KeyError(key + ".position", message);
      }
      SimAp ap;
      ap.position = entry.position;
      ap.z_m = entry.z_m;
      ap.floor = entry.floor;
      DrawDevice(scenario, seed, j, entry.model, &ap);
      aps.push_back(ap);
    }
    return aps;
  }
  if (cfg.min_spacing_m < 0.0) {
    return KeyError("aps.min_spacing_m", "must be >= 0, got " + FormatG(cfg.min_spacing_m));
  }
  if (cfg.wall_clearance_m < 0.0) {
    return KeyError("aps.wall_clearance_m", "must be >= 0, got " + FormatG(cfg.wall_clearance_m));
  }
  std::vector<std::string> models;  // one entry per AP, in std::map order
  for (const auto& [name, count] : cfg.counts) {
    if (scenario.ap_models.find(name) == scenario.ap_models.end()) {
      return KeyError("aps.counts." + name, "unknown AP model '" + name + "'");
    }
    if (count < 0) {
      return KeyError("aps.counts." + name, "must be >= 0, got " + std::to_string(count));
    }
    for (int i = 0; i < count; ++i) models.push_back(name);
  }
  // Multi-floor (building.floors.count > 1): aps.counts is per floor, floor
  // by floor from the ground up; the spacing holds between APs of one floor.
  const size_t per_floor = models.size();
  for (int f = 1; f < scenario.building.floors.count; ++f) {
    for (size_t i = 0; i < per_floor; ++i) models.push_back(models[i]);
  }
  auto floor_of = [&](size_t j) { return per_floor == 0 ? 0 : static_cast<int32_t>(j / per_floor); };
  // Rooms (non-corridor regions) and all regions, per floor: one set, shared
  // by every floor, unless floors have their own layouts
  // (building.floors.layouts: each floor its own regions and its own passes,
  // all from the one order stream).
  const bool own_layouts = building.has_floor_layouts();
  const size_t sets = own_layouts ? static_cast<size_t>(building.floor_count) : 1;
  std::vector<std::vector<size_t>> rooms(sets), all(sets), order(sets);
  for (size_t f = 0; f < sets; ++f) {
    const std::vector<Region>& regions = building.RegionsOfFloor(static_cast<int32_t>(f));
    for (size_t r = 0; r < regions.size(); ++r) {
      all[f].push_back(r);
      if (!regions[r].is_corridor) rooms[f].push_back(r);
    }
    if (rooms[f].empty()) rooms[f] = all[f];
    if (all[f].empty() && !models.empty()) {
      return KeyError("aps.placement", "the building has no free-space regions to place APs in");
    }
  }
  RandomStream order_rng(seed, EntityKind::kWorld, 0, Purpose::kApPlacement);
  for (size_t j = 0; j < models.size(); ++j) {
    const size_t set = own_layouts ? static_cast<size_t>(floor_of(j)) : 0;
    const std::vector<Region>& regions = building.RegionsOfFloor(floor_of(j));
    std::vector<size_t>& queue = order[set];
    if (queue.empty()) {  // a new pass over the rooms, in a fresh random order
      queue = rooms[set];
      for (size_t i = queue.size(); i > 1; --i) {
        std::swap(queue[i - 1], queue[order_rng.UniformInt(i)]);
      }
    }
    const size_t room = queue.back();
    queue.pop_back();
    RandomStream rng(seed, EntityKind::kAp, j, Purpose::kApPlacement);
    Vec2 p;
    bool ok = false;
    for (int t = 0; t < kTriesPerRoom && !ok; ++t) {
      ok = DrawIn(regions[room].rect, cfg.wall_clearance_m, rng, &p) &&
           Admissible(building, aps, p, cfg.min_spacing_m, cfg.wall_clearance_m, floor_of(j));
    }
    for (int t = 0; t < kTriesAnywhere && !ok; ++t) {
      const size_t r = all[set][rng.UniformInt(all[set].size())];
      ok = DrawIn(regions[r].rect, cfg.wall_clearance_m, rng, &p) &&
           Admissible(building, aps, p, cfg.min_spacing_m, cfg.wall_clearance_m, floor_of(j));
    }
    if (!ok) {
      return KeyError("aps.min_spacing_m",
                       "cannot place " + std::to_string(models.size()) + " APs at least " +
                           FormatG(cfg.min_spacing_m) + " m apart and " + FormatG(cfg.wall_clearance_m) +
                           " m from walls (placed " + std::to_string(j) + ")");
    }
    SimAp ap;
    ap.position = p;
    ap.z_m = cfg.height_m;
    ap.floor = floor_of(j);
    DrawDevice(scenario, seed, j, models[j], &ap);
    aps.push_back(ap);
  }
  return aps;
}

void RedrawApDevice(const Scenario& scenario, uint64_t seed, size_t change_index,
                    const std::string& model_name, SimAp* ap) {
  RandomStream rng(seed, EntityKind::kAp, change_index, Purpose::kApChange);
  DrawModel(scenario, model_name, rng, ap);
}

}  // namespace peeploc::sim
