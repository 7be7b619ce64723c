// Internal to peeploc_sim (not installed): the scenario schema that the reader
// (scenario_reader.cc), the validation (scenario_validate.cc) and the building
// generator (building.cc) share.
//
// The schema is a set of flat field tables (one per struct that YAML fills:
// Scenario, MaterialConfig, ApModelConfig, ClientModelConfig, an explicit AP, a
// wall). Each entry's dotted path is the stringized member expression, so the
// YAML keys mirror the struct field names by construction. The reader derives the
// valid keys at every mapping level from the tables (unknown keys list them), and
// the validation checks the same tables' ranges on the typed result, so a
// scenario built in code gets the same checks as one loaded from YAML.
#pragma once

#include <yaml-cpp/yaml.h>

#include <limits>
#include <map>
#include <string>
#include <vector>

#include "peeploc/core/status.h"
#include "peeploc/core/text.h"
#include "peeploc/sim/scenario.h"

namespace peeploc::sim::internal {

inline constexpr double kInf = std::numeric_limits<double>::infinity();

// The corridor_rooms generator needs rooms of at least this depth on both sides
// of the corridor (a room shallower than 2 m is not a room).
inline constexpr double kMinRoomDepthM = 2.0;
// Validation: an explicit entrance point must lie within this distance of the
// outline.
inline constexpr double kOnOutlineToleranceM = 0.01;
// The generator snaps an entrance point this close to the outline onto it; it
// is wider than kOnOutlineToleranceM so that every validated point snaps (a
// scenario built in code and not validated gets the wider margin).
inline constexpr double kEntranceSnapToleranceM = 0.05;

// ---- field tables -------------------------------------------------------------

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

// kEnum: a typed enum whose enumerator values are the indices of their YAML
// names in Field::values. kBool: 0 | 1 | false | true.
enum class Kind { kNumber, kInt, kUint64, kBool, kString, kEnum, kStringList, kVec2, kCustom };

template <typename Root>
struct Field {
  const char* path;        // relative to Root, dotted
  Kind kind;
  void* (*at)(Root&);      // the member; nullptr for kEnum and kCustom
  Range range = {};
  std::vector<std::string> values = {};  // kEnum
  bool required = false;
  const char* type_name = nullptr;       // for kCustom (ScenarioKeys)
  int (*get_index)(const Root&) = nullptr;  // kEnum: the member's enumerator
  void (*set_index)(Root&, int) = nullptr;
};

using ExplicitAp = ApPlacementConfig::Explicit;

const std::vector<Field<Scenario>>& ScenarioFields();
const std::vector<Field<MaterialConfig>>& MaterialFields();
const std::vector<Field<ApModelConfig>>& ApModelFields();
const std::vector<Field<ClientModelConfig>>& ClientModelFields();
const std::vector<Field<ExplicitAp>>& ExplicitApFields();
const std::vector<Field<FloorLinkConfig>>& FloorLinkFields();
const std::vector<Field<FloorLayoutConfig>>& FloorLayoutFields();
const std::vector<Field<WallConfig>>& WallFields();
using ApChange = ApPlacementConfig::Change;
const std::vector<Field<ApChange>>& ApChangeFields();

// aps.counts.<model>: generated APs of one model.
inline constexpr Range kApCountRange = Closed(0, 10000);

// ---- formatting -----------------------------------------------------------------

using peeploc::FormatNumber;  // core/text.h: shortest text that reads back exactly
std::string Join(const std::vector<std::string>& items, const char* sep = ", ");
std::string JoinPath(const std::string& prefix, const std::string& key);
template <typename Map>
std::string JoinKeys(const Map& map) {
  std::vector<std::string> names;
  for (const auto& [name, value] : map) names.push_back(name);
  return names.empty() ? "(none)" : Join(names);
}
std::string RangeText(const Range& range);
// Empty when `value` is inside `range`; else the message, naming the violated side.
std::string RangeViolation(double value, const Range& range);

// ---- errors and locations -----------------------------------------------------

// The error of a scenario key found while building the world (building.cc,
// aps.cc), and its numbers printed with %g.
Error KeyError(const std::string& key, const std::string& message);
std::string FormatG(double value);

struct Location {
  int line = 0;    // 1-based
  int column = 0;  // 1-based
};

inline Location ToLocation(const YAML::Mark& mark) {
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
  Error First() const;

 private:
  Location Find(std::string path, bool at_key) const;

  std::string file_;
  const Locations* locations_;
  std::vector<Error> errors_;
};

// Phase 2 (scenario_validate.cc): ranges and cross-field checks on the typed
// scenario, located through the marks the reader recorded.
void Validate(const Scenario& s, ErrorSink& errors);

}  // namespace peeploc::sim::internal
