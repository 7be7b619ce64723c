// Phase 2 of the scenario loader: ranges (from the field tables of
// scenario_schema.h) and cross-field checks on the typed scenario. The loader
// locates each error through the marks its reader recorded; ValidateScenario
// runs the same checks on a scenario built in code (no locations).
#include <algorithm>
#include <cctype>
#include <cmath>
#include <map>
#include <string>

#include "peeploc/sim/aps.h"
#include "peeploc/sim/scenario_loader.h"
#include "scenario_schema.h"

namespace peeploc::sim {
namespace internal {
namespace {

template <typename Root>
void CheckRanges(const Root& root, const std::vector<Field<Root>>& table, const std::string& prefix,
                 ErrorSink& errors) {
  Root& mutable_root = const_cast<Root&>(root);  // the accessors are shared with the reader; read only
  for (const Field<Root>& field : table) {
    const std::string key = JoinPath(prefix, field.path);
    if (field.kind == Kind::kNumber || field.kind == Kind::kInt) {
      void* target = field.at(mutable_root);
      const double value = field.kind == Kind::kNumber ? *static_cast<const double*>(target)
                                                       : *static_cast<const int*>(target);
      std::string message = RangeViolation(value, field.range);
      if (!message.empty()) errors.Key(key, message);
    } else if (field.kind == Kind::kEnum) {
      // Only a scenario built in code can hold an enumerator without a name.
      const int index = field.get_index(root);
      if (index < 0 || static_cast<size_t>(index) >= field.values.size()) {
        errors.Key(key, "unknown value " + std::to_string(index) + "; valid values: " +
                            Join(field.values));
      }
    }
  }
}

std::string PointText(Vec2 p) {
  // Not "(" + ...: GCC 12 warns -Wrestrict on that (a false positive).
  std::string text = "(";
  text += FormatNumber(p.x) + ", " + FormatNumber(p.y) + ")";
  return text;
}

// An explicit wall list (building.walls, building.floors.layouts[].walls):
// both ends within the outline, a length, a known material.
// `material` at `key` must be one of the scenario's materials.
void CheckMaterial(const Scenario& s, const std::string& key, const std::string& material,
                   ErrorSink& errors) {
  if (!s.materials.contains(material)) {
    errors.Key(key, "unknown material \"" + material + "\"; defined materials: " + JoinKeys(s.materials));
  }
}

void CheckWalls(const Scenario& s, const std::vector<WallConfig>& walls, const std::string& prefix,
                ErrorSink& errors) {
  const Rect outline = Rect{{0.0, 0.0}, {s.building.length_m, s.building.width_m}}.Expanded(1e-9);
  const std::string outline_text = "[0, " + FormatNumber(s.building.length_m) + "] x [0, " +
                                   FormatNumber(s.building.width_m) + "]";
  for (size_t i = 0; i < walls.size(); ++i) {
    const WallConfig& wall = walls[i];
    const std::string key = prefix + "[" + std::to_string(i) + "]";
    for (const auto& [end, name] : {std::pair{wall.from, ".from"}, std::pair{wall.to, ".to"}}) {
      if (!outline.Contains(end)) errors.Key(key + name, PointText(end) + " is outside the outline " + outline_text);
    }
    if (wall.from == wall.to) errors.Key(key, "wall has zero length");
    CheckMaterial(s, key + ".material", wall.material, errors);
  }
}

// building.floors.layouts: floors 1 .. count - 1, each at most once (floor 0
// is the building's own layout), a known interior material, walls only with
// the explicit layout and a room wider than its door (the generator checks the
// rest of the corridor_rooms geometry, sim/src/building.cc).
void ValidateFloorLayouts(const Scenario& s, ErrorSink& errors) {
  const FloorsConfig& f = s.building.floors;
  std::vector<char> seen(static_cast<size_t>(std::max(f.count, 1)), 0);
  for (size_t i = 0; i < f.layouts.size(); ++i) {
    const FloorLayoutConfig& layout = f.layouts[i];
    const std::string key = "building.floors.layouts[" + std::to_string(i) + "]";
    CheckRanges(layout, FloorLayoutFields(), key, errors);
    if (layout.floor < 1 || layout.floor >= f.count) {
      errors.Key(key + ".floor", "must be in [1, building.floors.count - 1] = [1, " +
                                     std::to_string(f.count - 1) + "] (floor 0 is the building's own layout), got " +
                                     std::to_string(layout.floor));
    } else if (seen[static_cast<size_t>(layout.floor)]++ != 0) {
      errors.Key(key + ".floor", "floor " + std::to_string(layout.floor) + " has a layout already");
    }
    CheckMaterial(s, key + ".interior_material", layout.interior_material, errors);
    if (layout.layout == LayoutKind::kCorridorRooms) {
      if (!layout.walls.empty()) errors.Key(key + ".walls", "only used by layout: explicit");
      if (layout.door_width_m >= layout.room_width_m) {
        errors.Key(key + ".door_width_m", "must be < room_width_m (" + FormatNumber(layout.room_width_m) +
                                              "), got " + FormatNumber(layout.door_width_m));
      }
    } else {
      CheckWalls(s, layout.walls, key + ".walls", errors);
    }
  }
}

// building.floors: a slab material that exists, links inside the outline
// (their free space is the building generator's check), at least one link when
// there is more than one floor (walks enter on the ground floor and reach the
// others only by a link), explicit APs on existing floors and below the slab.
void ValidateFloors(const Scenario& s, ErrorSink& errors) {
  const FloorsConfig& f = s.building.floors;
  for (size_t i = 0; i < f.links.size(); ++i) {
    CheckRanges(f.links[i], FloorLinkFields(), "building.floors.links[" + std::to_string(i) + "]",
                errors);
  }
  ValidateFloorLayouts(s, errors);
  if (f.count <= 1) {
    if (!f.links.empty()) errors.Key("building.floors.links", "only used when building.floors.count > 1");
  } else {
    CheckMaterial(s, "building.floors.slab_material", f.slab_material, errors);
    if (f.links.empty()) {
      errors.Key("building.floors.links", "a building with " + std::to_string(f.count) +
                                              " floors needs at least one stair or elevator");
    }
    const Rect outline{{0.0, 0.0}, {s.building.length_m, s.building.width_m}};
    for (size_t i = 0; i < f.links.size(); ++i) {
      if (!outline.Contains(f.links[i].position)) {
        errors.Key("building.floors.links[" + std::to_string(i) + "].position",
                   PointText(f.links[i].position) + " is outside the building outline");
      }
    }
    if (s.crowd.max_samples_per_ap > 0) {
      errors.Key("crowd.max_samples_per_ap", "the crowd row budget does not carry the floors' "
                                             "truth columns yet: use 0 with building.floors.count > 1");
    }
    if (!(s.aps.height_m < f.height_m)) {
      errors.Key("aps.height_m", "must be < building.floors.height_m (" + FormatNumber(f.height_m) +
                                     ", an AP hangs below the slab above), got " +
                                     FormatNumber(s.aps.height_m));
    }
    if (!(s.client.height_m < f.height_m)) {
      errors.Key("client.height_m", "must be < building.floors.height_m (" +
                                        FormatNumber(f.height_m) + "), got " +
                                        FormatNumber(s.client.height_m));
    }
  }
  for (size_t i = 0; i < s.aps.list.size(); ++i) {
    const ExplicitAp& ap = s.aps.list[i];
    const std::string key = "aps.list[" + std::to_string(i) + "]";
    if (ap.floor >= f.count) {
      errors.Key(key + ".floor", "must be < building.floors.count (" + std::to_string(f.count) +
                                     "), got " + std::to_string(ap.floor));
    }
    if (f.count > 1 && !(ap.z_m < f.height_m)) {
      errors.Key(key + ".z_m", "must be < building.floors.height_m (" + FormatNumber(f.height_m) +
                                   "), got " + FormatNumber(ap.z_m));
    }
  }
}

// aps.changes: indices, walks and models; a removed AP changes no more.
void ValidateApChanges(const Scenario& s, int ap_total, ErrorSink& errors) {
  std::map<int, int> removed_after;  // AP -> after_walk of its removal
  for (const ApChange& change : s.aps.changes) {
    if (change.kind == ApChangeKind::kRemoved) removed_after.emplace(change.ap, change.after_walk);
  }
  for (size_t i = 0; i < s.aps.changes.size(); ++i) {
    const ApChange& change = s.aps.changes[i];
    const std::string key = "aps.changes[" + std::to_string(i) + "]";
    CheckRanges(change, ApChangeFields(), key, errors);
    if (ap_total > 0 && change.ap >= ap_total) {
      errors.Key(key + ".ap", "must be < the number of APs (" + std::to_string(ap_total) +
                                  "), got " + std::to_string(change.ap));
    }
    if (change.after_walk > s.crowd.walks) {
      errors.Key(key + ".after_walk", "must be <= crowd.walks (" + std::to_string(s.crowd.walks) +
                                          "), got " + std::to_string(change.after_walk));
    }
    if (change.kind == ApChangeKind::kReplaced && !s.ap_models.contains(change.replace_with)) {
      errors.Key(key + ".replace_with", "unknown AP model \"" + change.replace_with +
                                            "\"; defined models: " + JoinKeys(s.ap_models));
    }
    const auto removal = removed_after.find(change.ap);
    if (change.kind != ApChangeKind::kRemoved && removal != removed_after.end() &&
        removal->second <= change.after_walk) {
      errors.Key(key, "AP " + std::to_string(change.ap) + " is removed after walk " +
                          std::to_string(removal->second) + " (a removed AP changes no more)");
    }
  }
}

}  // namespace

void Validate(const Scenario& s, ErrorSink& errors) {
  if (s.name.empty()) errors.Key("name", "must not be empty");
  CheckRanges(s, ScenarioFields(), "", errors);
  for (const auto& [name, material] : s.materials) {
    CheckRanges(material, MaterialFields(), "materials." + name, errors);
  }
  for (const auto& [name, model] : s.ap_models) {
    const std::string prefix = "ap_models." + name;
    CheckRanges(model, ApModelFields(), prefix, errors);
    if (model.proc_max_ns < model.proc_min_ns) {
      errors.Key(prefix + ".proc_max_ns", "must be >= proc_min_ns (" + FormatNumber(model.proc_min_ns) +
                                              "), got " + FormatNumber(model.proc_max_ns));
    } else if (model.proc_mean_ns < model.proc_min_ns || model.proc_mean_ns > model.proc_max_ns) {
      errors.Key(prefix + ".proc_mean_ns",
                 "must be in [proc_min_ns, proc_max_ns] = [" + FormatNumber(model.proc_min_ns) + ", " +
                     FormatNumber(model.proc_max_ns) + "], got " + FormatNumber(model.proc_mean_ns));
    }
  }
  for (const auto& [name, model] : s.client_models) {
    CheckRanges(model, ClientModelFields(), "client_models." + name, errors);
  }

  // Building.
  const BuildingConfig& b = s.building;
  const Rect outline{{0.0, 0.0}, {b.length_m, b.width_m}};
  const std::string outline_text = "[0, " + FormatNumber(b.length_m) + "] x [0, " +
                                   FormatNumber(b.width_m) + "]";
  CheckMaterial(s, "building.interior_material", b.interior_material, errors);
  CheckMaterial(s, "building.exterior_material", b.exterior_material, errors);
  if (b.layout == LayoutKind::kCorridorRooms) {
    const double short_m = std::min(b.length_m, b.width_m);
    const double long_m = std::max(b.length_m, b.width_m);
    const double needed_m = b.corridor_width_m + 2.0 * kMinRoomDepthM;
    if (short_m > 0.0 && short_m < needed_m) {
      errors.Key("building", "too small for the corridor_rooms layout: the shorter side is " +
                                 FormatNumber(short_m) + " m, it needs corridor_width_m + 2 x " +
                                 FormatNumber(kMinRoomDepthM) + " m of rooms = " +
                                 FormatNumber(needed_m) + " m");
    }
    if (long_m > 0.0 && b.room_width_m > long_m) {
      errors.Key("building.room_width_m", "must be <= the longer side (" + FormatNumber(long_m) +
                                              "), got " + FormatNumber(b.room_width_m));
    }
    if (b.door_width_m >= b.room_width_m) {
      errors.Key("building.door_width_m", "must be < building.room_width_m (" +
                                              FormatNumber(b.room_width_m) + "), got " +
                                              FormatNumber(b.door_width_m));
    }
    if (b.entrance_width_m > b.corridor_width_m) {
      errors.Key("building.entrance_width_m", "must be <= building.corridor_width_m (" +
                                                  FormatNumber(b.corridor_width_m) + "), got " +
                                                  FormatNumber(b.entrance_width_m));
    }
    if (!b.walls.empty()) {
      errors.Key("building.walls", "only used by layout: explicit");
    }
    if (!b.entrance_points.empty()) {
      errors.Key("building.entrance_points", "only used by layout: explicit");
    }
  } else {
    CheckWalls(s, b.walls, "building.walls", errors);
    if (b.entrance_points.empty()) {
      errors.Key("building.entrance_points", "the explicit layout needs at least one entrance point");
    }
    for (size_t i = 0; i < b.entrance_points.size(); ++i) {
      const Vec2 p = b.entrance_points[i];
      const double inside_m = std::min({p.x, b.length_m - p.x, p.y, b.width_m - p.y});
      const double dx = std::max({0.0, -p.x, p.x - b.length_m});
      const double dy = std::max({0.0, -p.y, p.y - b.width_m});
      const double off_m = inside_m >= 0.0 ? inside_m : std::hypot(dx, dy);
      if (off_m > kOnOutlineToleranceM) {
        errors.Key("building.entrance_points[" + std::to_string(i) + "]",
                   "must lie on the outline, " + PointText(p) + " is " + FormatNumber(off_m) +
                       " m from it");
      }
    }
  }
  if (s.crowd.start_distance_m > b.apron_m) {
    errors.Key("crowd.start_distance_m", "must be <= building.apron_m (" + FormatNumber(b.apron_m) +
                                             "), got " + FormatNumber(s.crowd.start_distance_m));
  }

  // APs.
  if (s.aps.placement == ApPlacementKind::kGenerated) {
    int per_floor = 0;
    for (const auto& [model, count] : s.aps.counts) {
      const std::string key = "aps.counts." + model;
      if (!s.ap_models.contains(model)) {
        errors.Key(key, "unknown AP model \"" + model + "\"; defined models: " + JoinKeys(s.ap_models),
                   /*at_key=*/true);
      }
      std::string message = RangeViolation(count, kApCountRange);
      if (!message.empty()) errors.Key(key, message);
      per_floor += std::max(count, 0);
    }
    if (per_floor == 0) errors.Key("aps.counts", "generated placement needs at least one AP");
    if (!s.aps.list.empty()) errors.Key("aps.list", "only used by placement: explicit");
  } else if (s.aps.placement == ApPlacementKind::kExplicit) {
    if (s.aps.list.empty()) errors.Key("aps.list", "explicit placement needs at least one AP");
    for (size_t i = 0; i < s.aps.list.size(); ++i) {
      const ExplicitAp& ap = s.aps.list[i];
      const std::string key = "aps.list[" + std::to_string(i) + "]";
      CheckRanges(ap, ExplicitApFields(), key, errors);
      if (!s.ap_models.contains(ap.model)) {
        errors.Key(key + ".model",
                   "unknown AP model \"" + ap.model + "\"; defined models: " + JoinKeys(s.ap_models));
      }
      if (!outline.Expanded(1e-9).Contains(ap.position)) {
        errors.Key(key, PointText(ap.position) + " is outside the outline " + outline_text);
      }
    }
    if (!s.aps.counts.empty()) errors.Key("aps.counts", "only used by placement: generated");
  }
  // On several floors aps.counts is per floor, and a test point hears the
  // other floors' APs through the slabs: the bounds below (aps.changes[].ap,
  // min_aps) are over the building's APs.
  const int ap_total = ScenarioApCount(s);
  ValidateApChanges(s, ap_total, errors);
  ValidateFloors(s, errors);
  if (ap_total > 0 && s.test_points.min_aps > ap_total) {
    errors.Key("test_points.min_aps", "must be <= the number of APs (" + std::to_string(ap_total) +
                                          "), got " + std::to_string(s.test_points.min_aps));
  }

  // Client devices.
  auto check_devices = [&](const std::string& key, const std::vector<std::string>& devices) {
    if (devices.empty()) errors.Key(key, "must name at least one client model");
    for (size_t i = 0; i < devices.size(); ++i) {
      if (!s.client_models.contains(devices[i])) {
        errors.Key(key + "[" + std::to_string(i) + "]", "unknown client model \"" + devices[i] +
                                                            "\"; defined models: " +
                                                            JoinKeys(s.client_models));
      }
    }
  };
  check_devices("client.crowd_devices", s.client.crowd_devices);
  check_devices("client.test_devices", s.client.test_devices);

  // Radio and GPS consistency.
  if (s.radio.ranging.ack_timeout_us >= s.radio.ranging.frame_spacing_us) {
    errors.Key("radio.ranging.ack_timeout_us",
               "must be < radio.ranging.frame_spacing_us (" +
                   FormatNumber(s.radio.ranging.frame_spacing_us) + "), got " +
                   FormatNumber(s.radio.ranging.ack_timeout_us));
  }
  // 802.11 channel widths (docs/nlos-model.md "Bandwidth").
  if (const double bw_mhz = s.ftm.bandwidth_mhz;
      bw_mhz != 20.0 && bw_mhz != 40.0 && bw_mhz != 80.0 && bw_mhz != 160.0) {
    errors.Key("ftm.bandwidth_mhz", "must be one of 20, 40, 80, 160, got " + FormatNumber(bw_mhz));
  }
  if (s.gps.switch_accuracy_m <= s.gps.accuracy_outdoor_m) {
    errors.Key("gps.switch_accuracy_m", "must be > gps.accuracy_outdoor_m (" +
                                            FormatNumber(s.gps.accuracy_outdoor_m) + "), got " +
                                            FormatNumber(s.gps.switch_accuracy_m));
  }

  for (size_t i = 0; i < s.estimators.size(); ++i) {
    if (s.estimators[i].name.empty()) {
      errors.Key("estimators[" + std::to_string(i) + "].name", "must not be empty");
    }
    // Labels sit in dotted sweep keys and comma-separated lists (eval/configure.h).
    const std::string& label = s.estimators[i].label;
    const bool label_ok = std::all_of(label.begin(), label.end(), [](char c) {
      return std::isalnum(static_cast<unsigned char>(c)) != 0 || c == '_' || c == ':' || c == '-';
    });
    if (!label_ok) {
      errors.Key("estimators[" + std::to_string(i) + "].label",
                 "use only letters, digits, '_', ':' and '-', got " + QuoteValue(label));
    }
  }
}

}  // namespace internal

Status ValidateScenario(const Scenario& scenario) {
  internal::ErrorSink errors(scenario.source_file, nullptr);
  internal::Validate(scenario, errors);
  if (!errors.empty()) return errors.First();
  return Status::Ok();
}

}  // namespace peeploc::sim
