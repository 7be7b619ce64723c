// Scenario YAML -> Scenario (docs/scenarios.md), phase 1 of the loader: shape
// and type (unknown/duplicate/missing keys, wrong types, bad enum values), read
// through the field tables of scenario_schema.h, recording the YAML mark of
// every key path. Phase 2 (scenario_validate.cc) then checks ranges and
// cross-field constraints on the typed scenario, located through those marks.
// The first error in document order of the first phase that has errors is
// returned.
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <charconv>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <optional>
#include <set>
#include <sstream>
#include <type_traits>

#include "peeploc/sim/scenario_loader.h"
#include "geojson_plan.h"
#include "scenario_schema.h"

namespace peeploc::sim {
namespace {

using internal::ErrorSink;
using internal::ExplicitAp;
using internal::Field;
using internal::Join;
using internal::JoinPath;
using internal::Kind;
using internal::Location;
using internal::Locations;
using internal::ToLocation;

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

// ---- scalar parsing -----------------------------------------------------------

// A scalar that is entirely a number of type T (an optional leading '+'
// allowed; for double, finite only).
template <typename T>
std::optional<T> ParseNumber(const YAML::Node& node) {
  if (!node.IsScalar()) return std::nullopt;
  std::string_view text = node.Scalar();
  if (!text.empty() && text.front() == '+') text.remove_prefix(1);
  if (text.empty()) return std::nullopt;
  T value = 0;
  auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (ec != std::errc() || ptr != text.data() + text.size()) return std::nullopt;
  if constexpr (std::is_floating_point_v<T>) {
    if (!std::isfinite(value)) return std::nullopt;
  }
  return value;
}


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

  template <typename T>
  void ReadNumber(const YAML::Node& value, const YAML::Mark& mark, const std::string& full,
                  const char* what, void* target) {
    if (auto v = ParseNumber<T>(value)) {
      *static_cast<T*>(target) = *v;
    } else {
      errors_->At(mark, full, std::string("expected ") + what + ", got " + Describe(value));
    }
  }

  template <typename Root>
  void ReadLeaf(const Field<Root>& field, const YAML::Node& key, const YAML::Node& value,
                const std::string& full, Root& root) {
    void* target = field.at != nullptr ? field.at(root) : nullptr;
    const YAML::Mark mark = MarkOf(key, value);
    switch (field.kind) {
      case Kind::kNumber:
        ReadNumber<double>(value, mark, full, "a number", target);
        break;
      case Kind::kInt:
        ReadNumber<int>(value, mark, full, "an integer", target);
        break;
      case Kind::kUint64:
        ReadNumber<uint64_t>(value, mark, full, "a non-negative integer", target);
        break;
      case Kind::kString:
        if (value.IsScalar()) {
          *static_cast<std::string*>(target) = value.Scalar();
        } else {
          errors_->At(mark, full, "expected a string, got " + Describe(value));
        }
        break;
      case Kind::kBool: {
        const std::string text = value.IsScalar() ? value.Scalar() : std::string();
        if (text == "1" || text == "true") {
          *static_cast<bool*>(target) = true;
        } else if (text == "0" || text == "false") {
          *static_cast<bool*>(target) = false;
        } else {
          errors_->At(mark, full, "expected 0, 1, false or true, got " + Describe(value));
        }
        break;
      }
      case Kind::kEnum: {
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
        field.set_index(root, static_cast<int>(it - field.values.begin()));
        break;
      }
      case Kind::kStringList: {
        std::vector<std::string> items;
        const bool is_list = ForEachItem(
            value, mark, full, "a list of strings", [&](const YAML::Node& item, const std::string& path) {
              if (!item.IsScalar()) {
                errors_->At(item.Mark(), path, "expected a string, got " + Describe(item));
              } else {
                items.push_back(item.Scalar());
              }
            });
        if (is_list) *static_cast<std::vector<std::string>*>(target) = std::move(items);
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
      if (auto v = ParseNumber<double>(item)) {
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
        ReadNamedTable(value, mark, full, internal::MaterialFields(), scenario.materials);
      } else if (rel == "ap_models") {
        ReadNamedTable(value, mark, full, internal::ApModelFields(), scenario.ap_models);
      } else if (rel == "client_models") {
        ReadNamedTable(value, mark, full, internal::ClientModelFields(), scenario.client_models);
      } else if (rel == "aps.counts") {
        ReadCounts(value, mark, full, scenario.aps.counts);
      } else if (rel == "aps.list") {
        ReadItems(value, mark, full, "a list of APs", internal::ExplicitApFields(), "z_m",
                  scenario.aps.list, ap_z_given);
      } else if (rel == "aps.changes") {
        ReadApChanges(value, mark, full, scenario.aps.changes);
      } else if (rel == "building.walls") {
        ReadItems(value, mark, full, "a list of walls", internal::WallFields(), "material",
                  scenario.building.walls, wall_material_given);
      } else if (rel == "building.floors.links") {
        std::vector<bool> length_given;
        ReadItems(value, mark, full, "a list of stairs and elevators", internal::FloorLinkFields(),
                  "length_m", scenario.building.floors.links, length_given);
      } else if (rel == "building.floors.layouts") {
        ReadFloorLayouts(value, mark, full, scenario.building.floors.layouts);
      } else if (rel == "building.entrance_points") {
        ForEachItem(value, mark, full, "a list of [x, y]",
                    [&](const YAML::Node& item, const std::string& path) {
                      if (auto point = ReadVec2(item, item.Mark(), path)) {
                        scenario.building.entrance_points.push_back(*point);
                      }
                    });
      } else if (rel == "estimators") {
        ReadEstimators(value, mark, full, scenario.estimators);
      } else if (rel == "tracking.trackers") {
        ReadTrackers(value, mark, full, scenario.tracking.trackers);
      }
    };
    ReadMapping(root, "", internal::ScenarioFields(), "", scenario, custom);
    // building.length_m and width_m are required unless building.file gives
    // them (geojson_building.cc): the messages the required flag gave.
    if (!locations_->key.contains("building")) {
      errors_->At(root.Mark(), "building", "missing required key");
    } else if (!locations_->key.contains("building.file") && root["building"].IsMap()) {
      for (const char* key : {"building.length_m", "building.width_m"}) {
        if (!locations_->key.contains(key)) {
          errors_->At(root["building"].Mark(), key, "missing required key");
        }
      }
    }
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

  // building.floors.layouts: each item a floor's layout, its walls' material
  // defaulting to the item's interior_material (as building.walls' does).
  void ReadFloorLayouts(const YAML::Node& value, const YAML::Mark& mark, const std::string& full,
                        std::vector<FloorLayoutConfig>& out) {
    ReadList(value, mark, full, "a list of per-floor layouts", [&](const YAML::Node& item,
                                                                   const std::string& path) {
      FloorLayoutConfig layout;
      std::vector<bool> material_given;
      ReadMapping(item, path, internal::FloorLayoutFields(), "", layout,
                  [&](const std::string& rel, const YAML::Node& key, const YAML::Node& walls,
                      const std::string& walls_full) {
                    if (rel == "walls") {
                      ReadItems(walls, MarkOf(key, walls), walls_full, "a list of walls",
                                internal::WallFields(), "material", layout.walls, material_given);
                    }
                  });
      for (size_t i = 0; i < layout.walls.size(); ++i) {
        if (i < material_given.size() && !material_given[i]) layout.walls[i].material = layout.interior_material;
      }
      out.push_back(std::move(layout));
    });
  }

  // aps.changes: each item names its kind by giving exactly one of move_m,
  // replace_with, remove (true).
  void ReadApChanges(const YAML::Node& value, const YAML::Mark& mark, const std::string& full,
                     std::vector<internal::ApChange>& out) {
    ReadList(value, mark, full, "a list of AP changes", [&](const YAML::Node& item,
                                                            const std::string& path) {
      internal::ApChange change;
      ReadMapping(item, path, internal::ApChangeFields(), change);
      const bool moved = locations_->key.contains(path + ".move_m");
      const bool replaced = locations_->key.contains(path + ".replace_with");
      const bool removed = locations_->key.contains(path + ".remove");
      if (int(moved) + int(replaced) + int(removed) != 1) {
        errors_->At(item.Mark(), path, "give exactly one of move_m, replace_with, remove");
      } else if (removed && !change.remove) {
        errors_->At(item.Mark(), path + ".remove", "must be true (leave the change out instead)");
      }
      change.kind = moved      ? ApChangeKind::kMoved
                    : replaced ? ApChangeKind::kReplaced
                               : ApChangeKind::kRemoved;
      out.push_back(change);
    });
  }

  // A list of mappings read through `fields`; given[i] says whether item i
  // wrote `defaulted` (whose default depends on other keys).
  template <typename Item>
  void ReadItems(const YAML::Node& value, const YAML::Mark& mark, const std::string& full,
                 const char* what, const std::vector<Field<Item>>& fields, const char* defaulted,
                 std::vector<Item>& out, std::vector<bool>& given) {
    ReadList(value, mark, full, what, [&](const YAML::Node& item, const std::string& path) {
      Item parsed;
      ReadMapping(item, path, fields, parsed);
      given.push_back(locations_->key.contains(path + "." + defaulted));
      out.push_back(parsed);
    });
  }

  template <typename ItemFn>
  void ReadList(const YAML::Node& value, const YAML::Mark& mark, const std::string& full,
                const char* what, ItemFn&& item_fn) {
    ForEachItem(value, mark, full, what, [&](const YAML::Node& item, const std::string& path) {
      if (!item.IsMap()) {
        errors_->At(item.Mark(), path, "expected a mapping, got " + Describe(item));
        return;
      }
      item_fn(item, path);
    });
  }

  // Calls item_fn(item, path) for each item of the sequence `value`, recording
  // its mark; false (and an error) when `value` is not a sequence.
  template <typename ItemFn>
  bool ForEachItem(const YAML::Node& value, const YAML::Mark& mark, const std::string& full,
                   const char* what, ItemFn&& item_fn) {
    if (!value.IsSequence()) {
      errors_->At(mark, full, std::string("expected ") + what + ", got " + Describe(value));
      return false;
    }
    for (size_t i = 0; i < value.size(); ++i) {
      const YAML::Node item = value[i];
      const std::string path = full + "[" + std::to_string(i) + "]";
      RecordItem(path, item);
      item_fn(item, path);
    }
    return true;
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
      if (auto v = ParseNumber<int>(count)) {
        counts[name] = *v;
      } else {
        errors_->At(MarkOf(key, count), path, "expected an integer, got " + Describe(count));
      }
    });
  }

  void ReadEstimators(const YAML::Node& value, const YAML::Mark& mark, const std::string& full,
                      std::vector<EstimatorSpec>& out) {
    ReadList(value, mark, full, "a list of estimators", [&](const YAML::Node& item, const std::string& path) {
      out.push_back(ReadEstimatorItem(item, path));
    });
  }

  // One {name, label, params} item of `estimators:` (or of tracking.trackers).
  EstimatorSpec ReadEstimatorItem(const YAML::Node& item, const std::string& path) {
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
      } else if (name == "label") {
        if (entry.IsScalar()) {
          spec.label = entry.Scalar();
        } else {
          errors_->At(MarkOf(key, entry), entry_path,
                      "expected a string, got " + Describe(entry));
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
        errors_->At(key.Mark(), entry_path, "unknown key; valid keys: name, label, params");
      }
    });
    if (!has_name) errors_->At(item.Mark(), path + ".name", "missing required key");
    return spec;
  }

  // tracking.trackers: a string item is kept whole (eval/tracking.h parses it
  // with run --trackers' parser), a mapping item is read as an estimator's
  // {name, params}; a label is refused (trackers are keyed by name).
  void ReadTrackers(const YAML::Node& value, const YAML::Mark& mark, const std::string& full,
                    std::vector<TrackingConfig::TrackerSpec>& out) {
    ForEachItem(value, mark, full, "a list of trackers", [&](const YAML::Node& item, const std::string& path) {
      TrackingConfig::TrackerSpec spec;
      const Location where = ToLocation(item.Mark());
      spec.line = where.line;
      spec.column = where.column;
      if (item.IsScalar()) {
        spec.text = item.Scalar();
        out.push_back(std::move(spec));
        return;
      }
      if (!item.IsMap()) {
        errors_->At(item.Mark(), path, "expected NAME(K=V,...) or a mapping, got " + Describe(item));
        return;
      }
      if (item["label"].IsDefined()) {
        errors_->At(item["label"].Mark(), path + ".label", "trackers take no label (they are keyed by name)");
        return;
      }
      EstimatorSpec read = ReadEstimatorItem(item, path);
      spec.name = read.name;
      spec.params = read.params;
      out.push_back(std::move(spec));
    });
  }

 private:
  ErrorSink* errors_;
  Locations* locations_;
};

// The YAML text as a node; a syntax error at the file's line:column (the
// scenario loader and the overlays share it).
Result<YAML::Node> ParseYamlText(const std::string& text, const std::string& file_name) {
  try {
    return YAML::Load(text);
  } catch (const YAML::ParserException& e) {
    const Location where = ToLocation(e.mark);
    return Error{file_name, where.line, where.column, "", e.msg};
  }
}

Result<Scenario> LoadImpl(const std::string& text, const std::string& file_name) {
  Locations locations;
  ErrorSink parse_errors(file_name, nullptr);
  Result<YAML::Node> parsed = ParseYamlText(text, file_name);
  if (!parsed.ok()) return parsed.error();
  YAML::Node root = parsed.value();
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
  if (Status plan = internal::ApplyBuildingFile(scenario, locations, file_name); !plan.ok()) {
    return plan.error();
  }

  ErrorSink check_errors(file_name, &locations);
  internal::Validate(scenario, check_errors);
  if (!check_errors.empty()) return check_errors.First();
  return scenario;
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

Result<std::vector<EstimatorSpec>> LoadEstimatorsFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return Error{path, 0, 0, "", std::string("cannot open file: ") + std::strerror(errno)};
  std::ostringstream buffer;
  buffer << in.rdbuf();
  if (in.bad()) return Error{path, 0, 0, "", "cannot read file"};
  try {
    const YAML::Node root = YAML::Load(buffer.str());
    // A file holding nothing but an `estimators:` section is read as that
    // section alone; anything else must be a whole scenario.
    if (root.IsMap() && root.size() == 1 && root["estimators"].IsDefined()) {
      Locations locations;
      ErrorSink errors(path, nullptr);
      Parser parser(&errors, &locations);
      std::vector<EstimatorSpec> out;
      const YAML::Node section = root["estimators"];
      parser.ReadEstimators(section, section.Mark(), "estimators", out);
      if (!errors.empty()) return errors.First();
      return out;
    }
  } catch (const YAML::Exception&) {
    // LoadScenarioText reports the syntax error with its location.
  }
  auto scenario = LoadScenarioText(buffer.str(), path);
  if (!scenario.ok()) return scenario.error();
  return scenario->estimators;
}

}  // namespace peeploc::sim

// ---- overlays (`--overlay FILE`, docs/calibration.md) ---------------------------

namespace peeploc::sim {
namespace {

// The top-level sections an overlay may set: the model-level parameters that
// apply to any scenario (not its building, APs, crowd or estimators).
const std::vector<std::string>& OverlaySections() {
  static const std::vector<std::string> sections = {"ap_models", "client_models", "materials",
                                                    "radio"};
  return sections;
}

// `over` merged into `base`: mappings key by key (recursively), anything else
// replaced. Fresh nodes, so neither input is modified.
YAML::Node MergeTrees(const YAML::Node& base, const YAML::Node& over) {
  if (!base.IsMap() || !over.IsMap()) return YAML::Clone(over);
  YAML::Node out = YAML::Clone(base);
  for (auto it = over.begin(); it != over.end(); ++it) {
    const std::string key = it->first.Scalar();
    const YAML::Node old = out[key];
    out[key] = old.IsDefined() ? MergeTrees(old, it->second) : YAML::Clone(it->second);
  }
  return out;
}

Result<Scenario> ApplyOverlayImpl(const Scenario& base, const std::string& text,
                                  const std::string& file_name,
                                  std::vector<std::string>* written_keys) {
  Result<YAML::Node> parsed = ParseYamlText(text, file_name);
  if (!parsed.ok()) return parsed.error();
  YAML::Node root = parsed.value();
  if (!root.IsMap()) {
    const Location where = ToLocation(root.Mark());
    return Error{file_name, where.line, where.column, "",
                 "expected a mapping of " + Join(OverlaySections()) + " at the top level, got " +
                     Describe(root)};
  }
  // Phase 1 on the overlay alone, read over a copy of the base scenario, so
  // every type error is located in the overlay.
  Scenario merged = base;
  Locations locations;
  ErrorSink parse_errors(file_name, nullptr);
  Parser parser(&parse_errors, &locations);
  parser.ForEachEntry(root, "", [&](const std::string& name, const YAML::Node& key,
                                    const YAML::Node& value, const std::string& full) {
    const YAML::Mark mark = value.IsNull() ? key.Mark() : value.Mark();
    if (name == "radio") {
      if (!value.IsMap()) {
        parse_errors.At(mark, full, "expected a mapping, got " + Describe(value));
        return;
      }
      parser.ReadMapping(value, full, internal::ScenarioFields(), "radio", merged,
                         [](const std::string&, const YAML::Node&, const YAML::Node&,
                            const std::string&) {});
    } else if (name == "materials") {
      parser.ReadNamedTable(value, mark, full, internal::MaterialFields(), merged.materials);
    } else if (name == "ap_models") {
      parser.ReadNamedTable(value, mark, full, internal::ApModelFields(), merged.ap_models);
    } else if (name == "client_models") {
      parser.ReadNamedTable(value, mark, full, internal::ClientModelFields(), merged.client_models);
    } else {
      parse_errors.At(key.Mark(), full,
                      "not a model-level key; an overlay may set only " + Join(OverlaySections()));
    }
  });
  if (!parse_errors.empty()) return parse_errors.First();
  if (written_keys != nullptr) {
    for (const auto& [path, where] : locations.key) written_keys->push_back(path);
  }
  // Phase 2 on the merged scenario, located through the overlay's marks (a
  // check on a key the overlay did not write lands on its nearest written
  // ancestor, or on the overlay without a line).
  ErrorSink check_errors(file_name, &locations);
  internal::Validate(merged, check_errors);
  if (!check_errors.empty()) return check_errors.First();
  // The merged YAML becomes the scenario's text, so a dataset's /meta records
  // what was simulated; reloading it gives the same scenario.
  YAML::Node base_tree;
  try {
    base_tree = YAML::Load(base.text);
  } catch (const YAML::Exception& e) {
    return Error{base.source_file, 0, 0, "", "cannot re-read the scenario text: " + e.msg};
  }
  YAML::Emitter out;
  out << MergeTrees(base_tree, root);
  auto reloaded = LoadScenarioText(std::string(out.c_str()) + "\n", base.source_file);
  if (!reloaded.ok()) {
    Error e = reloaded.error();
    e.message += " (after applying overlay " + file_name + ")";
    return e;
  }
  return reloaded;
}

}  // namespace

Result<Scenario> ApplyOverlayText(const Scenario& base, const std::string& text,
                                  const std::string& file_name,
                                  std::vector<std::string>* written_keys) {
  try {
    return ApplyOverlayImpl(base, text, file_name, written_keys);
  } catch (const YAML::Exception& e) {
    const Location where = ToLocation(e.mark);
    return Error{file_name, where.line, where.column, "", e.msg};
  }
}

Result<Scenario> ApplyOverlayFiles(Scenario scenario, const std::vector<std::string>& paths,
                                   std::vector<std::string>* written_keys) {
  for (const std::string& path : paths) {
    std::ifstream in(path, std::ios::binary);
    if (!in) return Error{path, 0, 0, "", std::string("cannot open overlay: ") + std::strerror(errno)};
    std::ostringstream buffer;
    buffer << in.rdbuf();
    if (in.bad()) return Error{path, 0, 0, "", "cannot read overlay"};
    auto merged = ApplyOverlayText(scenario, buffer.str(), path, written_keys);
    if (!merged.ok()) return merged.error();
    scenario = std::move(merged).value();
  }
  return scenario;
}

Result<Scenario> LoadScenarioFileWithOverlays(const std::string& path,
                                              const std::vector<std::string>& overlays) {
  auto scenario = LoadScenarioFile(path);
  if (!scenario.ok() || overlays.empty()) return scenario;
  return ApplyOverlayFiles(std::move(scenario).value(), overlays);
}

}  // namespace peeploc::sim
