// The scenario schema: the field tables, the number and range formatting of
// every scenario message, and ScenarioKeys() (scenario_schema.h).
#include "scenario_schema.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <tuple>

#include "peeploc/sim/scenario_loader.h"

namespace peeploc::sim {
namespace internal {

// F(kind, member, ...) names the key after the member expression itself.
#define PEEPLOC_F(R, kind, member, ...)                                            \
  Field<R> {                                                                       \
    #member, Kind::kind, [](R& r) -> void* { return &r.member; } __VA_OPT__(, ) __VA_ARGS__ \
  }
// A typed enum member: its enumerator values are the indices of `names`.
#define PEEPLOC_ENUM(R, member, ...)                                                     \
  Field<R> {                                                                             \
    #member, Kind::kEnum, nullptr, Any(), __VA_ARGS__, false, nullptr,                   \
        [](const R& r) { return static_cast<int>(r.member); },                           \
        [](R& r, int index) { r.member = static_cast<decltype(r.member)>(index); }       \
  }
// Custom entries: parsed by dedicated code, listed so unknown-key messages and
// ScenarioKeys() know them.
#define PEEPLOC_CUSTOM(R, path, type) \
  Field<R> { path, Kind::kCustom, nullptr, {}, {}, false, type }

const std::vector<Field<Scenario>>& ScenarioFields() {
  using S = Scenario;
  static const std::vector<Field<Scenario>> fields = {
      PEEPLOC_F(S, kString, name, Any(), {}, true),
      PEEPLOC_F(S, kUint64, seed),
      PEEPLOC_CUSTOM(S, "description", "string"),
      // building
      // Required unless building.file gives them (scenario_reader.cc ReadScenario).
      PEEPLOC_F(S, kNumber, building.length_m, OpenClosed(0, 5000)),
      PEEPLOC_F(S, kNumber, building.width_m, OpenClosed(0, 5000)),
      PEEPLOC_F(S, kString, building.file),
      PEEPLOC_F(S, kNumber, building.apron_m, Closed(0, 1000)),
      PEEPLOC_ENUM(S, building.layout, {"corridor_rooms", "explicit"}),
      PEEPLOC_F(S, kNumber, building.corridor_width_m, OpenClosed(0, 100)),
      PEEPLOC_F(S, kNumber, building.room_width_m, OpenClosed(0, 1000)),
      PEEPLOC_F(S, kNumber, building.door_width_m, OpenClosed(0, 20)),
      PEEPLOC_F(S, kInt, building.entrances, Closed(1, 64)),
      PEEPLOC_F(S, kNumber, building.entrance_width_m, OpenClosed(0, 100)),
      PEEPLOC_F(S, kString, building.interior_material),
      PEEPLOC_F(S, kString, building.exterior_material),
      PEEPLOC_CUSTOM(S, "building.walls", "list of walls"),
      PEEPLOC_CUSTOM(S, "building.entrance_points", "list of [x, y]"),
      // building.floors (sim/floors.h)
      PEEPLOC_F(S, kInt, building.floors.count, Closed(1, 200)),
      PEEPLOC_F(S, kNumber, building.floors.height_m, OpenClosed(0, 100)),
      PEEPLOC_F(S, kString, building.floors.slab_material),
      PEEPLOC_F(S, kNumber, building.floors.slab_loss_db, Closed(0, 100)),
      PEEPLOC_F(S, kNumber, building.floors.slab_loss_extra_db, Closed(0, 100)),
      PEEPLOC_CUSTOM(S, "building.floors.links", "list of stairs and elevators"),
      PEEPLOC_CUSTOM(S, "building.floors.layouts", "list of per-floor layouts"),
      // device tables (merged over the defaults)
      PEEPLOC_CUSTOM(S, "materials", "mapping"),
      PEEPLOC_CUSTOM(S, "ap_models", "mapping"),
      PEEPLOC_CUSTOM(S, "client_models", "mapping"),
      // aps
      PEEPLOC_ENUM(S, aps.placement, {"explicit", "generated"}),
      PEEPLOC_CUSTOM(S, "aps.counts", "mapping model -> integer"),
      PEEPLOC_F(S, kNumber, aps.min_spacing_m, Closed(0, 1000)),
      PEEPLOC_F(S, kNumber, aps.height_m, Closed(0, 100)),
      PEEPLOC_F(S, kNumber, aps.wall_clearance_m, Closed(0, 50)),
      PEEPLOC_CUSTOM(S, "aps.list", "list of APs"),
      PEEPLOC_CUSTOM(S, "aps.changes", "list of AP changes"),
      // client
      PEEPLOC_F(S, kNumber, client.height_m, Closed(0, 10)),
      PEEPLOC_F(S, kStringList, client.crowd_devices),
      PEEPLOC_F(S, kStringList, client.test_devices),
      // radio
      PEEPLOC_F(S, kNumber, radio.path_loss.reference_loss_db, Closed(0, 200)),
      PEEPLOC_F(S, kNumber, radio.path_loss.exponent, Closed(1, 8)),
      PEEPLOC_F(S, kNumber, radio.path_loss.shadowing_sigma_db, Closed(0, 30)),
      PEEPLOC_F(S, kNumber, radio.path_loss.shadowing_cell_m, OpenClosed(0, 1000)),
      PEEPLOC_F(S, kNumber, radio.path_loss.fading_sigma_db, Closed(0, 30)),
      PEEPLOC_F(S, kNumber, radio.beacon.interval_ms, OpenClosed(0, 10000)),
      PEEPLOC_F(S, kNumber, radio.beacon.cutoff_dbm, Closed(-150, 30)),
      PEEPLOC_F(S, kNumber, radio.ranging.interval_ms, OpenClosed(0, 60000)),
      PEEPLOC_F(S, kNumber, radio.ranging.max_rate_hz, OpenClosed(0, 10000)),
      PEEPLOC_F(S, kNumber, radio.ranging.frame_spacing_us, OpenClosed(0, 1e6)),
      PEEPLOC_F(S, kNumber, radio.ranging.ack_timeout_us, OpenClosed(0, 1e6)),
      PEEPLOC_F(S, kInt, radio.ranging.max_retries, Closed(0, 16)),
      PEEPLOC_F(S, kNumber, radio.loss.rssi50_dbm, Closed(-150, 30)),
      PEEPLOC_F(S, kNumber, radio.loss.width_db, OpenClosed(0, 50)),
      PEEPLOC_F(S, kNumber, radio.noise.sigma_ns, Closed(0, 1e5)),
      PEEPLOC_F(S, kNumber, radio.noise.outlier_fraction, Closed(0, 1)),
      PEEPLOC_F(S, kNumber, radio.noise.outlier_scale_ns, Closed(0, 1e6)),
      PEEPLOC_ENUM(S, radio.exchange, {"one_way_20mhz", "ftm_20mhz", "ftm_40mhz", "ftm_80mhz"}),
      PEEPLOC_ENUM(S, radio.nlos.model, {"none", "physical"}),
      PEEPLOC_F(S, kNumber, radio.nlos.multipath_cap, Closed(0, 10)),
      PEEPLOC_F(S, kNumber, radio.nlos.low_rssi_ns_per_db, Closed(0, 1000)),
      PEEPLOC_F(S, kNumber, radio.nlos.low_rssi_ref_dbm, Closed(-150, 30)),
      PEEPLOC_F(S, kNumber, radio.nlos.scale, Closed(0, 100)),
      // crowd
      PEEPLOC_F(S, kInt, crowd.walks, Closed(1, 100000)),
      PEEPLOC_F(S, kNumber, crowd.speed_mean_mps, OpenClosed(0, 5)),
      PEEPLOC_F(S, kNumber, crowd.speed_sigma_mps, Closed(0, 2)),
      PEEPLOC_F(S, kNumber, crowd.step_rate_hz, OpenClosed(0, 5)),
      PEEPLOC_F(S, kNumber, crowd.pdr_limit_m, OpenClosed(0, 10000)),
      PEEPLOC_F(S, kNumber, crowd.start_distance_m, Closed(0, 1000)),
      PEEPLOC_F(S, kNumber, crowd.room_visit_probability, Closed(0, 1)),
      PEEPLOC_F(S, kInt, crowd.max_samples_per_ap, Closed(0, 1000000000)),
      // gps
      PEEPLOC_F(S, kNumber, gps.sigma_m, Closed(0, 100)),
      PEEPLOC_F(S, kNumber, gps.correlation_s, OpenClosed(0, 3600)),
      PEEPLOC_F(S, kNumber, gps.accuracy_outdoor_m, OpenClosed(0, 100)),
      PEEPLOC_F(S, kNumber, gps.accuracy_growth_per_m, Closed(0, 100)),
      PEEPLOC_F(S, kNumber, gps.switch_accuracy_m, OpenClosed(0, 1000)),
      PEEPLOC_F(S, kNumber, gps.outage_bias_m, Closed(0, 100)),
      // pdr
      PEEPLOC_F(S, kNumber, pdr.step_scale_sigma, Closed(0, 1)),
      PEEPLOC_F(S, kNumber, pdr.heading_bias_sigma_deg, Closed(0, 180)),
      PEEPLOC_F(S, kNumber, pdr.heading_walk_deg_per_sqrt_s, Closed(0, 10)),
      PEEPLOC_F(S, kNumber, pdr.step_length_noise, Closed(0, 1)),
      // test points
      PEEPLOC_F(S, kInt, test_points.count, Closed(1, 100000)),
      PEEPLOC_F(S, kNumber, test_points.duration_s, OpenClosed(0, 3600)),
      PEEPLOC_F(S, kInt, test_points.min_aps, Closed(1, 64)),
      PEEPLOC_F(S, kInt, test_points.max_candidates, Closed(1, 100000000)),
      // baselines (docs/baselines.md)
      PEEPLOC_ENUM(S, fingerprints.training, {"crowd", "none", "survey"}),
      PEEPLOC_F(S, kNumber, fingerprints.survey_spacing_m, OpenClosed(0, 1000)),
      PEEPLOC_F(S, kInt, fingerprints.scans_per_point, Closed(1, 1000)),
      PEEPLOC_F(S, kNumber, fingerprints.crowd_scan_interval_s, OpenClosed(0, 3600)),
      PEEPLOC_F(S, kNumber, fingerprints.sensitivity_dbm, Closed(-150, 30)),
      PEEPLOC_F(S, kBool, ftm.enabled),
      PEEPLOC_F(S, kInt, ftm.readings_per_ap, Closed(1, 100000)),
      PEEPLOC_F(S, kNumber, ftm.range_sigma_m, Closed(0, 100)),
      PEEPLOC_F(S, kNumber, ftm.pair_offset_mean_m, Closed(-100, 100)),
      PEEPLOC_F(S, kNumber, ftm.pair_offset_sigma_m, Closed(0, 100)),
      PEEPLOC_F(S, kNumber, ftm.min_rssi_dbm, Closed(-150, 30)),
      PEEPLOC_F(S, kNumber, ftm.bandwidth_mhz, Closed(20, 160)),
      PEEPLOC_F(S, kNumber, openlocate.gps_bias_sigma_m, Closed(0, 1000)),
      // barometer (multi-floor buildings, sim/floors.h)
      PEEPLOC_F(S, kNumber, barometer.noise_pa, Closed(0, 1000)),
      PEEPLOC_F(S, kNumber, barometer.drift_pa_per_sqrt_s, Closed(0, 100)),
      PEEPLOC_F(S, kNumber, barometer.bias_sigma_pa, Closed(0, 10000)),
      PEEPLOC_F(S, kNumber, barometer.reference_age_s, Closed(0, 86400)),
      // estimators (validated by the estimator registry)
      PEEPLOC_CUSTOM(S, "estimators", "list of {name, label, params}"),
      // tracking (docs/tracking.md)
      PEEPLOC_F(S, kInt, tracking.walks, Closed(0, 100000)),
      PEEPLOC_F(S, kNumber, tracking.length_m, OpenClosed(0, 10000)),
      PEEPLOC_ENUM(S, tracking.start, {"entrance", "inside"}),
      PEEPLOC_F(S, kNumber, tracking.pdr_error_scale, Closed(0, 100)),
      PEEPLOC_F(S, kNumber, tracking.ranging_interval_ms, Closed(0, 60000)),
      PEEPLOC_F(S, kNumber, tracking.max_rate_hz, Closed(0, 1000)),
      PEEPLOC_CUSTOM(S, "tracking.trackers", "list of NAME(K=V,...) or {name, params}"),
  };
  return fields;
}

const std::vector<Field<MaterialConfig>>& MaterialFields() {
  using M = MaterialConfig;
  static const std::vector<Field<MaterialConfig>> fields = {
      PEEPLOC_F(M, kNumber, attenuation_db, Closed(0, 100)),
      PEEPLOC_F(M, kNumber, excess_delay_ns, Closed(0, 1000)),
      PEEPLOC_F(M, kNumber, multipath_excess, Closed(0, 10)),
  };
  return fields;
}

const std::vector<Field<ApModelConfig>>& ApModelFields() {
  using A = ApModelConfig;
  static const std::vector<Field<ApModelConfig>> fields = {
      PEEPLOC_F(A, kNumber, proc_mean_ns, Closed(0, 1e6)),
      PEEPLOC_F(A, kNumber, proc_sigma_ns, Closed(0, 1e5)),
      PEEPLOC_F(A, kNumber, proc_min_ns, Closed(0, 1e6)),
      PEEPLOC_F(A, kNumber, proc_max_ns, Closed(0, 1e6)),
      PEEPLOC_F(A, kNumber, tx_power_dbm, Closed(-20, 40)),
      PEEPLOC_F(A, kNumber, proc_jitter_ns, Closed(0, 1e5)),
      PEEPLOC_F(A, kNumber, range_slope, Closed(0.5, 2)),
      PEEPLOC_F(A, kNumber, range_offset_m, Closed(-1000, 1000)),
  };
  return fields;
}

const std::vector<Field<ClientModelConfig>>& ClientModelFields() {
  using C = ClientModelConfig;
  static const std::vector<Field<ClientModelConfig>> fields = {
      PEEPLOC_F(C, kNumber, offset_ns, Closed(-1e6, 1e6)),
  };
  return fields;
}

using ExplicitAp = ApPlacementConfig::Explicit;
const std::vector<Field<ExplicitAp>>& ExplicitApFields() {
  static const std::vector<Field<ExplicitAp>> fields = {
      {"x_m", Kind::kNumber, [](ExplicitAp& a) -> void* { return &a.position.x; }, Any(), {}, true},
      {"y_m", Kind::kNumber, [](ExplicitAp& a) -> void* { return &a.position.y; }, Any(), {}, true},
      PEEPLOC_F(ExplicitAp, kNumber, z_m, Closed(0, 100)),
      PEEPLOC_F(ExplicitAp, kString, model, Any(), {}, true),
      PEEPLOC_F(ExplicitAp, kInt, floor, Closed(0, 199)),
  };
  return fields;
}

// aps.changes[]: the kind is the one of move_m / replace_with / remove given
// (scenario_reader.cc ReadApChanges).
const std::vector<Field<ApChange>>& ApChangeFields() {
  static const std::vector<Field<ApChange>> fields = {
      PEEPLOC_F(ApChange, kInt, ap, Closed(0, 65534), {}, true),
      PEEPLOC_F(ApChange, kInt, after_walk, Closed(0, 100000), {}, true),
      PEEPLOC_F(ApChange, kVec2, move_m),
      PEEPLOC_F(ApChange, kString, replace_with),
      PEEPLOC_F(ApChange, kBool, remove),
  };
  return fields;
}

// building.floors.links[]: one stair or elevator shaft through every floor.
const std::vector<Field<FloorLinkConfig>>& FloorLinkFields() {
  static const std::vector<Field<FloorLinkConfig>> fields = {
      PEEPLOC_F(FloorLinkConfig, kVec2, position, Any(), {}, true),
      PEEPLOC_ENUM(FloorLinkConfig, kind, {"stairs", "elevator"}),
      PEEPLOC_F(FloorLinkConfig, kNumber, length_m, OpenClosed(0, 1000)),
      PEEPLOC_F(FloorLinkConfig, kNumber, opening_m, Closed(0, 100)),
  };
  return fields;
}

// building.floors.layouts[]: one floor's own layout (scenario.h
// FloorLayoutConfig); the layout keys and ranges are the building's own
// (ScenarioFields above), the floor's range is checked by the validation
// (1 .. count - 1).
const std::vector<Field<FloorLayoutConfig>>& FloorLayoutFields() {
  using L = FloorLayoutConfig;
  static const std::vector<Field<L>> fields = {
      PEEPLOC_F(L, kInt, floor, Any(), {}, true), PEEPLOC_ENUM(L, layout, {"corridor_rooms", "explicit"}),
      PEEPLOC_F(L, kNumber, corridor_width_m, OpenClosed(0, 100)),
      PEEPLOC_F(L, kNumber, room_width_m, OpenClosed(0, 1000)), PEEPLOC_F(L, kNumber, door_width_m, OpenClosed(0, 20)),
      PEEPLOC_F(L, kString, interior_material), PEEPLOC_CUSTOM(L, "walls", "list of walls"),
  };
  return fields;
}

const std::vector<Field<WallConfig>>& WallFields() {
  static const std::vector<Field<WallConfig>> fields = {
      PEEPLOC_F(WallConfig, kVec2, from, Any(), {}, true),
      PEEPLOC_F(WallConfig, kVec2, to, Any(), {}, true),
      PEEPLOC_F(WallConfig, kString, material),
  };
  return fields;
}

#undef PEEPLOC_F
#undef PEEPLOC_CUSTOM
#undef PEEPLOC_ENUM

// ---- formatting ---------------------------------------------------------------

std::string Join(const std::vector<std::string>& items, const char* sep) {
  std::string out;
  for (size_t i = 0; i < items.size(); ++i) {
    if (i > 0) out += sep;
    out += items[i];
  }
  return out;
}

std::string JoinPath(const std::string& prefix, const std::string& key) {
  return prefix.empty() ? key : prefix + "." + key;
}
std::string RangeText(const Range& range) {
  const bool has_min = range.min > -kInf;
  const bool has_max = range.max < kInf;
  if (has_min && has_max) {
    // Appended piece by piece: GCC 12 flags `"..." + std::string&&` once this
    // file's inlining changes (-Wrestrict false positive, GCC PR 105329).
    std::string out = range.min_open ? "(" : "[";
    out += FormatNumber(range.min);
    out += ", ";
    out += FormatNumber(range.max);
    out += range.max_open ? ")" : "]";
    return out;
  }
  if (has_min) return std::string(range.min_open ? "> " : ">= ") + FormatNumber(range.min);
  if (has_max) return std::string(range.max_open ? "< " : "<= ") + FormatNumber(range.max);
  return "any";
}

std::string RangeViolation(double value, const Range& range) {
  if (!std::isfinite(value)) return "must be a finite number, got " + FormatNumber(value);
  if (value < range.min || (range.min_open && value == range.min)) {
    return std::string(range.min_open ? "must be > " : "must be >= ") + FormatNumber(range.min) +
           ", got " + FormatNumber(value);
  }
  if (value > range.max || (range.max_open && value == range.max)) {
    return std::string(range.max_open ? "must be < " : "must be <= ") + FormatNumber(range.max) +
           ", got " + FormatNumber(value);
  }
  return {};
}

// ---- errors -------------------------------------------------------------------

Error KeyError(const std::string& key, const std::string& message) {
  Error e;
  e.key = key;
  e.message = message;
  return e;
}

std::string FormatG(double value) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%g", value);
  return buf;
}

Error ErrorSink::First() const {
  auto order = [](const Error& e) {
    return std::make_tuple(e.line > 0 ? e.line : std::numeric_limits<int>::max(), e.column);
  };
  auto it = std::min_element(errors_.begin(), errors_.end(), [&](const Error& a, const Error& b) {
    return order(a) < order(b);
  });
  return *it;
}

Location ErrorSink::Find(std::string path, bool at_key) const {
  if (locations_ == nullptr) return {};
  while (!path.empty()) {
    const auto& table = at_key ? locations_->key : locations_->value;
    if (auto it = table.find(path); it != table.end()) return it->second;
    at_key = false;  // ancestors: where their value (the mapping) starts
    const size_t cut = path.find_last_of(".[");
    if (cut == std::string::npos) break;
    path.resize(cut);
  }
  return {};
}

namespace {

template <typename Root>
void AppendKeys(const std::vector<Field<Root>>& table, const std::string& prefix,
                std::vector<ScenarioKeyInfo>& out) {
  for (const Field<Root>& field : table) {
    ScenarioKeyInfo info;
    info.path = JoinPath(prefix, field.path);
    info.required = field.required;
    switch (field.kind) {
      case Kind::kNumber: info.type = "number"; info.valid = RangeText(field.range); break;
      case Kind::kInt: info.type = "integer"; info.valid = RangeText(field.range); break;
      case Kind::kUint64: info.type = "uint64"; info.valid = "[0, 2^64 - 1]"; break;
      case Kind::kString: info.type = "string"; info.valid = "any"; break;
      case Kind::kBool: info.type = "boolean"; info.valid = "0 | 1 | false | true"; break;
      case Kind::kEnum: info.type = "enum"; info.valid = Join(field.values, " | "); break;
      case Kind::kStringList: info.type = "list of strings"; info.valid = "client model names"; break;
      case Kind::kVec2: info.type = "[x, y]"; info.valid = "metres"; break;
      case Kind::kCustom: info.type = field.type_name; info.valid = "see below"; break;
    }
    out.push_back(std::move(info));
  }
}


}  // namespace

std::vector<ScenarioKeyInfo> AllScenarioKeys() {
  std::vector<ScenarioKeyInfo> keys;
  AppendKeys(ScenarioFields(), "", keys);
  AppendKeys(MaterialFields(), "materials.<name>", keys);
  AppendKeys(ApModelFields(), "ap_models.<name>", keys);
  AppendKeys(ClientModelFields(), "client_models.<name>", keys);
  keys.push_back({"aps.counts.<model>", "integer", RangeText(kApCountRange), false});
  AppendKeys(ExplicitApFields(), "aps.list[]", keys);
  AppendKeys(ApChangeFields(), "aps.changes[]", keys);
  AppendKeys(WallFields(), "building.walls[]", keys);
  AppendKeys(FloorLinkFields(), "building.floors.links[]", keys);
  AppendKeys(FloorLayoutFields(), "building.floors.layouts[]", keys);
  AppendKeys(WallFields(), "building.floors.layouts[].walls[]", keys);
  keys.push_back({"building.entrance_points[]", "[x, y]", "on the outline", false});
  keys.push_back({"estimators[].name", "string", "a registered estimator", true});
  keys.push_back({"estimators[].label", "string", "[A-Za-z0-9_:-]+, unique", false});
  keys.push_back({"estimators[].params", "mapping of scalars", "estimator-specific", false});
  return keys;
}

}  // namespace internal

std::vector<ScenarioKeyInfo> ScenarioKeys() { return internal::AllScenarioKeys(); }

}  // namespace peeploc::sim
