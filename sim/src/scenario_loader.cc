// Scenario YAML -> validated Scenario (docs/scenarios.md).
//
// The schema is a set of flat field tables (one per struct that YAML fills:
// Scenario, MaterialConfig, ApModelConfig, ClientModelConfig, an explicit AP, a
// wall). Each entry's dotted path is the stringized member expression, so the
// YAML keys mirror the struct field names by construction. The walker derives the
// valid keys at every mapping level from the table (unknown keys list them), and
// ValidateScenario checks the same tables' ranges on the typed result, so a
// scenario built in code gets the same checks as one loaded from YAML.
//
// Two phases: (1) shape and type (unknown/duplicate/missing keys, wrong types,
// bad enum values), recording the YAML mark of every key path; (2) ranges and
// cross-field checks on the typed scenario, located through those marks. The
// first error in document order of the first phase that has errors is returned.
#include "peeploc/sim/scenario_loader.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <charconv>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <tuple>

#include "peeploc/core/text.h"

namespace peeploc::sim {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
// The corridor_rooms generator needs rooms of at least this depth on both sides
// of the corridor (a room shallower than 2 m is not a room).
constexpr double kMinRoomDepthM = 2.0;
// An entrance point must lie within this distance of the outline.
constexpr double kOnOutlineToleranceM = 0.01;

// ---- schema -----------------------------------------------------------------

struct Range {
  double min = -kInf;
  double max = kInf;
  bool min_open = false;  // (min, ...
  bool max_open = false;  // ..., max)
};
constexpr Range Any() { return {}; }
constexpr Range AtLeast(double v) { return {v, kInf, false, false}; }
constexpr Range Above(double v) { return {v, kInf, true, false}; }
constexpr Range Closed(double a, double b) { return {a, b, false, false}; }
constexpr Range OpenClosed(double a, double b) { return {a, b, true, false}; }

enum class Kind { kNumber, kInt, kUint64, kString, kEnum, kLayout, kStringList, kVec2, kCustom };

template <typename Root>
struct Field {
  const char* path;        // relative to Root, dotted
  Kind kind;
  void* (*at)(Root&);      // the member; nullptr for kCustom
  Range range = {};
  std::vector<std::string> values = {};  // kEnum / kLayout
  bool required = false;
  const char* type_name = nullptr;       // for kCustom (ScenarioKeys)
};

// F(kind, member, ...) names the key after the member expression itself.
#define PEEPLOC_F(R, kind, member, ...)                                            \
  Field<R> {                                                                       \
    #member, Kind::kind, [](R& r) -> void* { return &r.member; } __VA_OPT__(, ) __VA_ARGS__ \
  }
// Custom entries: parsed by dedicated code, listed so unknown-key messages and
// ScenarioKeys() know them.
#define PEEPLOC_CUSTOM(R, path, type) \
  Field<R> { path, Kind::kCustom, nullptr, {}, {}, false, type }

const std::vector<std::string> kLayoutNames = {"corridor_rooms", "explicit"};

const std::vector<Field<Scenario>>& ScenarioFields() {
  using S = Scenario;
  static const std::vector<Field<Scenario>> fields = {
      PEEPLOC_F(S, kString, name, Any(), {}, true),
      PEEPLOC_F(S, kUint64, seed),
      PEEPLOC_CUSTOM(S, "description", "string"),
      // building
      PEEPLOC_F(S, kNumber, building.length_m, OpenClosed(0, 5000), {}, true),
      PEEPLOC_F(S, kNumber, building.width_m, OpenClosed(0, 5000), {}, true),
      PEEPLOC_F(S, kNumber, building.apron_m, Closed(0, 1000)),
      PEEPLOC_F(S, kLayout, building.layout, Any(), kLayoutNames),
      PEEPLOC_F(S, kNumber, building.corridor_width_m, OpenClosed(0, 100)),
      PEEPLOC_F(S, kNumber, building.room_width_m, OpenClosed(0, 1000)),
      PEEPLOC_F(S, kNumber, building.door_width_m, OpenClosed(0, 20)),
      PEEPLOC_F(S, kInt, building.entrances, Closed(1, 64)),
      PEEPLOC_F(S, kNumber, building.entrance_width_m, OpenClosed(0, 100)),
      PEEPLOC_F(S, kString, building.interior_material),
      PEEPLOC_F(S, kString, building.exterior_material),
      PEEPLOC_CUSTOM(S, "building.walls", "list of walls"),
      PEEPLOC_CUSTOM(S, "building.entrance_points", "list of [x, y]"),
      // device tables (merged over the defaults)
      PEEPLOC_CUSTOM(S, "materials", "mapping"),
      PEEPLOC_CUSTOM(S, "ap_models", "mapping"),
      PEEPLOC_CUSTOM(S, "client_models", "mapping"),
      // aps
      PEEPLOC_F(S, kEnum, aps.placement, Any(), {"explicit", "generated"}),
      PEEPLOC_CUSTOM(S, "aps.counts", "mapping model -> integer"),
      PEEPLOC_F(S, kNumber, aps.min_spacing_m, Closed(0, 1000)),
      PEEPLOC_F(S, kNumber, aps.height_m, Closed(0, 100)),
      PEEPLOC_F(S, kNumber, aps.wall_clearance_m, Closed(0, 50)),
      PEEPLOC_CUSTOM(S, "aps.list", "list of APs"),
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
      PEEPLOC_F(S, kEnum, radio.nlos.model, Any(), {"none", "physical"}),
      PEEPLOC_F(S, kNumber, radio.nlos.multipath_cap, Closed(0, 10)),
      PEEPLOC_F(S, kNumber, radio.nlos.low_rssi_ns_per_db, Closed(0, 1000)),
      PEEPLOC_F(S, kNumber, radio.nlos.low_rssi_ref_dbm, Closed(-150, 30)),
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
      PEEPLOC_F(S, kEnum, fingerprints.training, Any(), {"crowd", "none", "survey"}),
      PEEPLOC_F(S, kNumber, fingerprints.survey_spacing_m, OpenClosed(0, 1000)),
      PEEPLOC_F(S, kInt, fingerprints.scans_per_point, Closed(1, 1000)),
      PEEPLOC_F(S, kNumber, fingerprints.crowd_scan_interval_s, OpenClosed(0, 3600)),
      PEEPLOC_F(S, kNumber, fingerprints.sensitivity_dbm, Closed(-150, 30)),
      PEEPLOC_F(S, kInt, ftm.enabled, Closed(0, 1)),
      PEEPLOC_F(S, kInt, ftm.readings_per_ap, Closed(1, 100000)),
      PEEPLOC_F(S, kNumber, ftm.range_sigma_m, Closed(0, 100)),
      PEEPLOC_F(S, kNumber, ftm.pair_offset_mean_m, Closed(-100, 100)),
      PEEPLOC_F(S, kNumber, ftm.pair_offset_sigma_m, Closed(0, 100)),
      PEEPLOC_F(S, kNumber, ftm.min_rssi_dbm, Closed(-150, 30)),
      PEEPLOC_F(S, kNumber, openlocate.gps_bias_sigma_m, Closed(0, 1000)),
      // estimators (validated by the estimator registry)
      PEEPLOC_CUSTOM(S, "estimators", "list of {name, params}"),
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

// ---- formatting ---------------------------------------------------------------

// %g, with as many more digits than its 6 as the value needs to round-trip:
// -3, 0.5, 100000, 1e+06, 94.17.
std::string Join(const std::vector<std::string>& items, const char* sep = ", ") {
  std::string out;
  for (size_t i = 0; i < items.size(); ++i) {
    if (i > 0) out += sep;
    out += items[i];
  }
  return out;
}

template <typename Map>
std::string JoinKeys(const Map& map) {
  std::vector<std::string> names;
  for (const auto& [name, value] : map) names.push_back(name);
  return names.empty() ? "(none)" : Join(names);
}

std::string JoinPath(const std::string& prefix, const std::string& key) {
  return prefix.empty() ? key : prefix + "." + key;
}

std::string Describe(const YAML::Node& node) {
  switch (node.Type()) {
    case YAML::NodeType::Null:
      return "null";
    case YAML::NodeType::Map:
      return "a mapping";
    case YAML::NodeType::Sequence:
      return "a sequence of " + std::to_string(node.size()) + (node.size() == 1 ? " item" : " items");
    case YAML::NodeType::Scalar:
      return QuoteValue(node.Scalar());
    default:
      return "nothing";
  }
}

std::string RangeText(const Range& range) {
  const bool has_min = range.min > -kInf;
  const bool has_max = range.max < kInf;
  if (has_min && has_max) {
    return std::string(range.min_open ? "(" : "[") + FormatNumber(range.min) + ", " +
           FormatNumber(range.max) + (range.max_open ? ")" : "]");
  }
  if (has_min) return std::string(range.min_open ? "> " : ">= ") + FormatNumber(range.min);
  if (has_max) return std::string(range.max_open ? "< " : "<= ") + FormatNumber(range.max);
  return "any";
}

// Empty when `value` is inside `range`; else the message, naming the violated side.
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

// ---- scalar parsing -----------------------------------------------------------

std::optional<double> ParseDouble(const YAML::Node& node) {
  if (!node.IsScalar()) return std::nullopt;
  std::string_view text = node.Scalar();
  if (!text.empty() && text.front() == '+') text.remove_prefix(1);
  if (text.empty()) return std::nullopt;
  double value = 0.0;
  auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (ec != std::errc() || ptr != text.data() + text.size() || !std::isfinite(value)) {
    return std::nullopt;
  }
  return value;
}

template <typename Int>
std::optional<Int> ParseInteger(const YAML::Node& node) {
  if (!node.IsScalar()) return std::nullopt;
  std::string_view text = node.Scalar();
  if (!text.empty() && text.front() == '+') text.remove_prefix(1);
  if (text.empty()) return std::nullopt;
  Int value = 0;
  auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (ec != std::errc() || ptr != text.data() + text.size()) return std::nullopt;
  return value;
}

// ---- errors and locations -----------------------------------------------------

struct Location {
  int line = 0;    // 1-based
  int column = 0;  // 1-based
};

Location ToLocation(const YAML::Mark& mark) {
  if (mark.line < 0) return {};
  return {mark.line + 1, mark.column + 1};
}

// Where each key path was written: the key itself and its value.
struct Locations {
  std::map<std::string, Location> key;
  std::map<std::string, Location> value;
};

class ErrorSink {
 public:
  ErrorSink(std::string file, const Locations* locations)
      : file_(std::move(file)), locations_(locations) {}

  void At(Location where, std::string key, std::string message) {
    errors_.push_back(Error{file_, where.line, where.column, std::move(key), std::move(message)});
  }
  void At(const YAML::Mark& mark, std::string key, std::string message) {
    At(ToLocation(mark), std::move(key), std::move(message));
  }
  // Located through the recorded marks: the key path's value (or its key when
  // `at_key`), else the nearest ancestor that was written.
  void Key(const std::string& key, std::string message, bool at_key = false) {
    At(Find(key, at_key), key, std::move(message));
  }

  bool empty() const { return errors_.empty(); }
  // First in document order; errors without a location come last.
  Error First() const {
    auto order = [](const Error& e) {
      return std::make_tuple(e.line > 0 ? e.line : std::numeric_limits<int>::max(), e.column);
    };
    auto it = std::min_element(errors_.begin(), errors_.end(), [&](const Error& a, const Error& b) {
      return order(a) < order(b);
    });
    return *it;
  }

 private:
  Location Find(std::string path, bool at_key) const {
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

  std::string file_;
  const Locations* locations_;
  std::vector<Error> errors_;
};

// ---- phase 1: shape and types ---------------------------------------------------

class Parser {
 public:
  Parser(ErrorSink* errors, Locations* locations) : errors_(errors), locations_(locations) {}

  // Calls visit(name, key_node, value_node, full_path) for each entry of a
  // mapping, reporting non-scalar and duplicate keys, and recording marks.
  template <typename Visit>
  void ForEachEntry(const YAML::Node& map, const std::string& prefix, Visit&& visit) {
    std::set<std::string> seen;
    for (auto it = map.begin(); it != map.end(); ++it) {
      const YAML::Node key = it->first;
      const YAML::Node value = it->second;
      if (!key.IsScalar()) {
        errors_->At(key.Mark(), prefix, "expected a key, got " + Describe(key));
        continue;
      }
      const std::string name = key.Scalar();
      const std::string full = JoinPath(prefix, name);
      if (!seen.insert(name).second) {
        errors_->At(key.Mark(), full, "duplicate key");
        continue;
      }
      Record(full, key, value);
      visit(name, key, value, full);
    }
  }

  void Record(const std::string& full, const YAML::Node& key, const YAML::Node& value) {
    locations_->key[full] = ToLocation(key.Mark());
    // A null value's mark points past it; use the key's.
    locations_->value[full] = ToLocation(value.IsNull() ? key.Mark() : value.Mark());
  }
  void RecordItem(const std::string& full, const YAML::Node& item) {
    locations_->key[full] = locations_->value[full] = ToLocation(item.Mark());
  }

  // Reads the mapping `node` at table-relative level `rel` of `table` into
  // `root`; `custom(rel_path, key, value, full_path)` handles kCustom entries.
  template <typename Root, typename Custom>
  void ReadMapping(const YAML::Node& node, const std::string& full_prefix,
                   const std::vector<Field<Root>>& table, const std::string& rel, Root& root,
                   Custom&& custom) {
    std::map<std::string, const Field<Root>*> leaves;
    std::map<std::string, bool> children;  // name -> required
    for (const Field<Root>& field : table) {
      std::string_view path = field.path;
      if (!rel.empty()) {
        if (path.size() <= rel.size() || path.substr(0, rel.size()) != rel ||
            path[rel.size()] != '.') {
          continue;
        }
        path.remove_prefix(rel.size() + 1);
      }
      const size_t dot = path.find('.');
      const std::string child(path.substr(0, dot));
      if (dot == std::string_view::npos) leaves[child] = &field;
      children[child] = children[child] || field.required;
    }
    std::set<std::string> present;
    ForEachEntry(node, full_prefix, [&](const std::string& name, const YAML::Node& key,
                                        const YAML::Node& value, const std::string& full) {
      present.insert(name);
      if (!children.contains(name)) {
        std::vector<std::string> valid;
        for (const auto& [child, required] : children) valid.push_back(child);
        errors_->At(key.Mark(), full, "unknown key; valid keys: " + Join(valid));
        return;
      }
      const std::string child_rel = JoinPath(rel, name);
      if (auto leaf = leaves.find(name); leaf != leaves.end()) {
        if (leaf->second->kind == Kind::kCustom) {
          custom(child_rel, key, value, full);
        } else {
          ReadLeaf(*leaf->second, key, value, full, root);
        }
        return;
      }
      if (!value.IsMap()) {
        errors_->At(MarkOf(key, value), full, "expected a mapping, got " + Describe(value));
        return;
      }
      ReadMapping(value, full, table, child_rel, root, custom);
    });
    for (const auto& [child, required] : children) {
      if (required && !present.contains(child)) {
        errors_->At(node.Mark(), JoinPath(full_prefix, child), "missing required key");
      }
    }
  }

  template <typename Root>
  void ReadMapping(const YAML::Node& node, const std::string& full_prefix,
                   const std::vector<Field<Root>>& table, Root& root) {
    ReadMapping(node, full_prefix, table, "", root,
                [](const std::string&, const YAML::Node&, const YAML::Node&, const std::string&) {});
  }

  static YAML::Mark MarkOf(const YAML::Node& key, const YAML::Node& value) {
    return value.IsNull() ? key.Mark() : value.Mark();
  }

  template <typename Root>
  void ReadLeaf(const Field<Root>& field, const YAML::Node& key, const YAML::Node& value,
                const std::string& full, Root& root) {
    void* target = field.at(root);
    const YAML::Mark mark = MarkOf(key, value);
    switch (field.kind) {
      case Kind::kNumber:
        if (auto v = ParseDouble(value)) {
          *static_cast<double*>(target) = *v;
        } else {
          errors_->At(mark, full, "expected a number, got " + Describe(value));
        }
        break;
      case Kind::kInt:
        if (auto v = ParseInteger<int>(value)) {
          *static_cast<int*>(target) = *v;
        } else {
          errors_->At(mark, full, "expected an integer, got " + Describe(value));
        }
        break;
      case Kind::kUint64:
        if (auto v = ParseInteger<uint64_t>(value)) {
          *static_cast<uint64_t*>(target) = *v;
        } else {
          errors_->At(mark, full, "expected a non-negative integer, got " + Describe(value));
        }
        break;
      case Kind::kString:
        if (value.IsScalar()) {
          *static_cast<std::string*>(target) = value.Scalar();
        } else {
          errors_->At(mark, full, "expected a string, got " + Describe(value));
        }
        break;
      case Kind::kEnum:
      case Kind::kLayout: {
        if (!value.IsScalar()) {
          errors_->At(mark, full, "expected one of " + Join(field.values) + ", got " + Describe(value));
          break;
        }
        auto it = std::find(field.values.begin(), field.values.end(), value.Scalar());
        if (it == field.values.end()) {
          errors_->At(mark, full,
                      "unknown value " + QuoteValue(value.Scalar()) + "; valid values: " + Join(field.values));
          break;
        }
        if (field.kind == Kind::kEnum) {
          *static_cast<std::string*>(target) = *it;
        } else {
          *static_cast<LayoutKind*>(target) =
              *it == "explicit" ? LayoutKind::kExplicit : LayoutKind::kCorridorRooms;
        }
        break;
      }
      case Kind::kStringList: {
        if (!value.IsSequence()) {
          errors_->At(mark, full, "expected a list of strings, got " + Describe(value));
          break;
        }
        std::vector<std::string> items;
        for (size_t i = 0; i < value.size(); ++i) {
          const YAML::Node item = value[i];
          const std::string item_path = full + "[" + std::to_string(i) + "]";
          RecordItem(item_path, item);
          if (!item.IsScalar()) {
            errors_->At(item.Mark(), item_path, "expected a string, got " + Describe(item));
          } else {
            items.push_back(item.Scalar());
          }
        }
        *static_cast<std::vector<std::string>*>(target) = std::move(items);
        break;
      }
      case Kind::kVec2:
        if (auto v = ReadVec2(value, mark, full)) *static_cast<Vec2*>(target) = *v;
        break;
      case Kind::kCustom:
        break;
    }
  }

  std::optional<Vec2> ReadVec2(const YAML::Node& value, const YAML::Mark& mark,
                               const std::string& full) {
    if (!value.IsSequence() || value.size() != 2) {
      errors_->At(mark, full, "expected [x, y], got " + Describe(value));
      return std::nullopt;
    }
    double xy[2] = {0.0, 0.0};
    bool ok = true;
    for (size_t i = 0; i < 2; ++i) {
      const YAML::Node item = value[i];
      if (auto v = ParseDouble(item)) {
        xy[i] = *v;
      } else {
        errors_->At(item.Mark(), full + "[" + std::to_string(i) + "]",
                    "expected a number, got " + Describe(item));
        ok = false;
      }
    }
    if (!ok) return std::nullopt;
    return Vec2{xy[0], xy[1]};
  }

  // materials / ap_models / client_models: name -> fields, merged over what the
  // map already holds (the defaults).
  template <typename Config>
  void ReadNamedTable(const YAML::Node& value, const YAML::Mark& mark, const std::string& full,
                      const std::vector<Field<Config>>& fields, std::map<std::string, Config>& out) {
    if (!value.IsMap()) {
      errors_->At(mark, full, "expected a mapping of names, got " + Describe(value));
      return;
    }
    ForEachEntry(value, full, [&](const std::string& name, const YAML::Node& key,
                                  const YAML::Node& entry, const std::string& entry_path) {
      if (!entry.IsMap()) {
        errors_->At(MarkOf(key, entry), entry_path, "expected a mapping, got " + Describe(entry));
        return;
      }
      Config& config = out[name];  // default entry, or a new one with struct defaults
      ReadMapping(entry, entry_path, fields, config);
    });
  }

  void ReadScenario(const YAML::Node& root, Scenario& scenario) {
    std::vector<bool> ap_z_given;
    std::vector<bool> wall_material_given;
    auto custom = [&](const std::string& rel, const YAML::Node& key, const YAML::Node& value,
                      const std::string& full) {
      const YAML::Mark mark = MarkOf(key, value);
      if (rel == "description") {
        if (!value.IsScalar() && !value.IsNull()) {
          errors_->At(mark, full, "expected a string, got " + Describe(value));
        }
      } else if (rel == "materials") {
        ReadNamedTable(value, mark, full, MaterialFields(), scenario.materials);
      } else if (rel == "ap_models") {
        ReadNamedTable(value, mark, full, ApModelFields(), scenario.ap_models);
      } else if (rel == "client_models") {
        ReadNamedTable(value, mark, full, ClientModelFields(), scenario.client_models);
      } else if (rel == "aps.counts") {
        ReadCounts(value, mark, full, scenario.aps.counts);
      } else if (rel == "aps.list") {
        ReadList(value, mark, full, "a list of APs", [&](const YAML::Node& item, const std::string& path) {
          ExplicitAp ap;
          ReadMapping(item, path, ExplicitApFields(), ap);
          ap_z_given.push_back(locations_->key.contains(path + ".z_m"));
          scenario.aps.list.push_back(ap);
        });
      } else if (rel == "building.walls") {
        ReadList(value, mark, full, "a list of walls", [&](const YAML::Node& item, const std::string& path) {
          WallConfig wall;
          ReadMapping(item, path, WallFields(), wall);
          wall_material_given.push_back(locations_->key.contains(path + ".material"));
          scenario.building.walls.push_back(wall);
        });
      } else if (rel == "building.entrance_points") {
        if (!value.IsSequence()) {
          errors_->At(mark, full, "expected a list of [x, y], got " + Describe(value));
          return;
        }
        for (size_t i = 0; i < value.size(); ++i) {
          const YAML::Node item = value[i];
          const std::string path = full + "[" + std::to_string(i) + "]";
          RecordItem(path, item);
          if (auto point = ReadVec2(item, item.Mark(), path)) {
            scenario.building.entrance_points.push_back(*point);
          }
        }
      } else if (rel == "estimators") {
        ReadEstimators(value, mark, full, scenario.estimators);
      }
    };
    ReadMapping(root, "", ScenarioFields(), "", scenario, custom);
    // Defaults that depend on other keys, applied after the whole file is read so
    // key order does not matter.
    for (size_t i = 0; i < scenario.aps.list.size(); ++i) {
      if (i < ap_z_given.size() && !ap_z_given[i]) scenario.aps.list[i].z_m = scenario.aps.height_m;
    }
    for (size_t i = 0; i < scenario.building.walls.size(); ++i) {
      if (i < wall_material_given.size() && !wall_material_given[i]) {
        scenario.building.walls[i].material = scenario.building.interior_material;
      }
    }
  }

  template <typename ItemFn>
  void ReadList(const YAML::Node& value, const YAML::Mark& mark, const std::string& full,
                const char* what, ItemFn&& item_fn) {
    if (!value.IsSequence()) {
      errors_->At(mark, full, std::string("expected ") + what + ", got " + Describe(value));
      return;
    }
    for (size_t i = 0; i < value.size(); ++i) {
      const YAML::Node item = value[i];
      const std::string path = full + "[" + std::to_string(i) + "]";
      RecordItem(path, item);
      if (!item.IsMap()) {
        errors_->At(item.Mark(), path, "expected a mapping, got " + Describe(item));
        continue;
      }
      item_fn(item, path);
    }
  }

  void ReadCounts(const YAML::Node& value, const YAML::Mark& mark, const std::string& full,
                  std::map<std::string, int>& counts) {
    if (!value.IsMap()) {
      errors_->At(mark, full, "expected a mapping of AP model names to counts, got " + Describe(value));
      return;
    }
    counts.clear();
    ForEachEntry(value, full, [&](const std::string& name, const YAML::Node& key,
                                  const YAML::Node& count, const std::string& path) {
      if (auto v = ParseInteger<int>(count)) {
        counts[name] = *v;
      } else {
        errors_->At(MarkOf(key, count), path, "expected an integer, got " + Describe(count));
      }
    });
  }

  void ReadEstimators(const YAML::Node& value, const YAML::Mark& mark, const std::string& full,
                      std::vector<EstimatorSpec>& out) {
    ReadList(value, mark, full, "a list of estimators", [&](const YAML::Node& item, const std::string& path) {
      EstimatorSpec spec;
      const Location where = ToLocation(item.Mark());
      spec.line = where.line;
      spec.column = where.column;
      bool has_name = false;
      ForEachEntry(item, path, [&](const std::string& name, const YAML::Node& key,
                                   const YAML::Node& entry, const std::string& entry_path) {
        if (name == "name") {
          has_name = true;
          if (entry.IsScalar()) {
            spec.name = entry.Scalar();
          } else {
            errors_->At(MarkOf(key, entry), entry_path, "expected a string, got " + Describe(entry));
          }
        } else if (name == "params") {
          if (!entry.IsMap()) {
            errors_->At(MarkOf(key, entry), entry_path, "expected a mapping, got " + Describe(entry));
            return;
          }
          ForEachEntry(entry, entry_path, [&](const std::string& param, const YAML::Node& param_key,
                                              const YAML::Node& param_value, const std::string& param_path) {
            if (param_value.IsScalar()) {
              spec.params[param] = param_value.Scalar();
            } else {
              errors_->At(MarkOf(param_key, param_value), param_path,
                          "expected a scalar, got " + Describe(param_value));
            }
          });
        } else {
          errors_->At(key.Mark(), entry_path, "unknown key; valid keys: name, params");
        }
      });
      if (!has_name) errors_->At(item.Mark(), path + ".name", "missing required key");
      out.push_back(std::move(spec));
    });
  }

 private:
  ErrorSink* errors_;
  Locations* locations_;
};

// ---- phase 2: ranges and cross-field checks -------------------------------------

template <typename Root>
void CheckRanges(const Root& root, const std::vector<Field<Root>>& table, const std::string& prefix,
                 ErrorSink& errors) {
  Root& mutable_root = const_cast<Root&>(root);  // the accessors are shared with the parser; read only
  for (const Field<Root>& field : table) {
    const std::string key = JoinPath(prefix, field.path);
    if (field.kind == Kind::kNumber || field.kind == Kind::kInt) {
      void* target = field.at(mutable_root);
      const double value = field.kind == Kind::kNumber ? *static_cast<const double*>(target)
                                                       : *static_cast<const int*>(target);
      std::string message = RangeViolation(value, field.range);
      if (!message.empty()) errors.Key(key, message);
    } else if (field.kind == Kind::kEnum) {
      const auto& value = *static_cast<const std::string*>(field.at(mutable_root));
      if (std::find(field.values.begin(), field.values.end(), value) == field.values.end()) {
        errors.Key(key, "unknown value " + QuoteValue(value) + "; valid values: " + Join(field.values));
      }
    }
  }
}

std::string PointText(Vec2 p) { return "(" + FormatNumber(p.x) + ", " + FormatNumber(p.y) + ")"; }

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
  auto check_material = [&](const std::string& key, const std::string& material) {
    if (!s.materials.contains(material)) {
      errors.Key(key, "unknown material \"" + material + "\"; defined materials: " + JoinKeys(s.materials));
    }
  };
  check_material("building.interior_material", b.interior_material);
  check_material("building.exterior_material", b.exterior_material);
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
    for (size_t i = 0; i < b.walls.size(); ++i) {
      const WallConfig& wall = b.walls[i];
      const std::string key = "building.walls[" + std::to_string(i) + "]";
      if (!outline.Expanded(1e-9).Contains(wall.from)) {
        errors.Key(key + ".from", PointText(wall.from) + " is outside the outline " + outline_text);
      }
      if (!outline.Expanded(1e-9).Contains(wall.to)) {
        errors.Key(key + ".to", PointText(wall.to) + " is outside the outline " + outline_text);
      }
      if (wall.from == wall.to) errors.Key(key, "wall has zero length");
      check_material(key + ".material", wall.material);
    }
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
  int ap_total = 0;
  if (s.aps.placement == "generated") {
    for (const auto& [model, count] : s.aps.counts) {
      const std::string key = "aps.counts." + model;
      if (!s.ap_models.contains(model)) {
        errors.Key(key, "unknown AP model \"" + model + "\"; defined models: " + JoinKeys(s.ap_models),
                   /*at_key=*/true);
      }
      std::string message = RangeViolation(count, Closed(0, 10000));
      if (!message.empty()) errors.Key(key, message);
      ap_total += std::max(count, 0);
    }
    if (ap_total == 0) errors.Key("aps.counts", "generated placement needs at least one AP");
    if (!s.aps.list.empty()) errors.Key("aps.list", "only used by placement: explicit");
  } else if (s.aps.placement == "explicit") {
    ap_total = static_cast<int>(s.aps.list.size());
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
  if (s.gps.switch_accuracy_m <= s.gps.accuracy_outdoor_m) {
    errors.Key("gps.switch_accuracy_m", "must be > gps.accuracy_outdoor_m (" +
                                            FormatNumber(s.gps.accuracy_outdoor_m) + "), got " +
                                            FormatNumber(s.gps.switch_accuracy_m));
  }

  for (size_t i = 0; i < s.estimators.size(); ++i) {
    if (s.estimators[i].name.empty()) {
      errors.Key("estimators[" + std::to_string(i) + "].name", "must not be empty");
    }
  }
}

Result<Scenario> LoadImpl(const std::string& text, const std::string& file_name) {
  Locations locations;
  ErrorSink parse_errors(file_name, nullptr);
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::ParserException& e) {
    const Location where = ToLocation(e.mark);
    return Error{file_name, where.line, where.column, "", e.msg};
  }
  if (root.IsNull()) {
    return Error{file_name, 0, 0, "", "empty scenario: expected a mapping with at least name and building"};
  }
  if (!root.IsMap()) {
    const Location where = ToLocation(root.Mark());
    return Error{file_name, where.line, where.column, "",
                 "expected a mapping at the top level, got " + Describe(root)};
  }
  Scenario scenario = DefaultScenario();
  scenario.source_file = file_name;
  scenario.text = text;
  Parser parser(&parse_errors, &locations);
  parser.ReadScenario(root, scenario);
  if (!parse_errors.empty()) return parse_errors.First();

  ErrorSink check_errors(file_name, &locations);
  Validate(scenario, check_errors);
  if (!check_errors.empty()) return check_errors.First();
  return scenario;
}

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
      case Kind::kEnum:
      case Kind::kLayout: info.type = "enum"; info.valid = Join(field.values, " | "); break;
      case Kind::kStringList: info.type = "list of strings"; info.valid = "client model names"; break;
      case Kind::kVec2: info.type = "[x, y]"; info.valid = "metres"; break;
      case Kind::kCustom: info.type = field.type_name; info.valid = "see below"; break;
    }
    out.push_back(std::move(info));
  }
}

}  // namespace

Result<Scenario> LoadScenarioText(const std::string& text, const std::string& file_name) {
  try {
    return LoadImpl(text, file_name);
  } catch (const YAML::Exception& e) {  // should not happen: the parser checks types first
    const Location where = ToLocation(e.mark);
    return Error{file_name, where.line, where.column, "", e.msg};
  } catch (const std::exception& e) {
    return Error{file_name, 0, 0, "", std::string("internal error while loading: ") + e.what()};
  }
}

Result<Scenario> LoadScenarioFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return Error{path, 0, 0, "", std::string("cannot open file: ") + std::strerror(errno)};
  std::ostringstream buffer;
  buffer << in.rdbuf();
  if (in.bad()) return Error{path, 0, 0, "", "cannot read file"};
  return LoadScenarioText(buffer.str(), path);
}

Status ValidateScenario(const Scenario& scenario) {
  ErrorSink errors(scenario.source_file, nullptr);
  Validate(scenario, errors);
  if (!errors.empty()) return errors.First();
  return Status::Ok();
}

std::vector<ScenarioKeyInfo> ScenarioKeys() {
  std::vector<ScenarioKeyInfo> keys;
  AppendKeys(ScenarioFields(), "", keys);
  AppendKeys(MaterialFields(), "materials.<name>", keys);
  AppendKeys(ApModelFields(), "ap_models.<name>", keys);
  AppendKeys(ClientModelFields(), "client_models.<name>", keys);
  keys.push_back({"aps.counts.<model>", "integer", RangeText(Closed(0, 10000)), false});
  AppendKeys(ExplicitApFields(), "aps.list[]", keys);
  AppendKeys(WallFields(), "building.walls[]", keys);
  keys.push_back({"building.entrance_points[]", "[x, y]", "on the outline", false});
  keys.push_back({"estimators[].name", "string", "a registered estimator", true});
  keys.push_back({"estimators[].params", "mapping of scalars", "estimator-specific", false});
  return keys;
}

}  // namespace peeploc::sim
