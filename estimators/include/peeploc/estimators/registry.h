// Estimators plug in by name (STYLE.md 5): an explicit registry, each entry
// declaring its parameters with default, unit, range and help.
//
//   Registry registry;
//   RegisterBuiltinEstimators(registry);   // explicit: no static initialisers
//   auto est = registry.Create("peeploc", {{"starts", "5"}, {"loss", "huber"}});
//
// Parameter values arrive as strings (from YAML or the command line) and are
// validated against their ParamSpec: unknown estimator names and unknown
// parameters are errors that list what is valid; a value that is not a number,
// not an integer where one is needed, out of range or not one of the choices is
// an error that states the valid range or choices.
//
// Map-based estimators are registered as stages (stages.h): map builders and
// locators, each with its own parameters, data needs and map model, and pairs
// of them under an estimator name:
//
//   registry.RegisterBuilder("peeploc", ...);   // Eq. 6 + Eq. 7
//   registry.RegisterLocator("naive", ...);     // Eq. 8 with slope 2/c
//   registry.RegisterPair("naive", help, "peeploc", "naive");
//   registry.Create("naive", {{"margin_m", "2"}});            // to both stages
//   registry.Create("peeploc:naive", {{"map.starts", "5"}, {"locate.aggregate", "mean"}});
//
// For a registered pair a parameter goes by its plain name to every stage that
// declares it; for a MAP:LOCATOR composition it is `map.NAME` or `locate.NAME`.
// A composition whose locator needs a model the builder does not make is an
// error naming both.
#pragma once

#include <functional>
#include <map>
#include <optional>
#include <utility>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "peeploc/core/status.h"
#include "peeploc/estimators/estimator.h"
#include "peeploc/estimators/stages.h"
#include "peeploc/estimators/tracker.h"

namespace peeploc::est {

// One parameter. Numeric unless `choices` is non-empty, in which case the value
// is one of `choices` and `default_choice` is its default.
struct ParamSpec {
  std::string name;
  std::string unit;  // "m", "ns", "ns/m", "" for counts and choices
  std::string help;
  double default_value = 0.0;
  double min = 0.0;  // inclusive
  double max = 0.0;  // inclusive
  bool integer = false;
  std::vector<std::string> choices;
  std::string default_choice;

  bool is_choice() const { return !choices.empty(); }
};

// Validated parameter values: every declared parameter is present (defaults
// filled in). Accessing an undeclared name is a programming error (CHECK).
class ParamValues {
 public:
  double Number(std::string_view name) const;
  int Int(std::string_view name) const;
  const std::string& Choice(std::string_view name) const;

  std::map<std::string, double, std::less<>> numbers;
  std::map<std::string, std::string, std::less<>> choices;
  // The estimator name Create was called with ("naive", "peeploc:naive"), for
  // the stages' messages.
  std::string estimator;

  // Every value as text (numbers as FormatNumber writes them: the shortest text that reads back), e.g. for MapProvenance::params.
  std::map<std::string, std::string> AsStrings() const;
};

// A parameter for listings (`peeploc estimators`): "default 3, range [1, 1000]",
// "default 1 s, range [0.001, 3600]" (the unit after the default), numbers as
// the shortest text that reads back (an integer range prints as integers:
// [0, 2147483647], never 2.14748e+09); a choice: "a|b (default a)".
std::string DescribeParam(const ParamSpec& spec);

using EstimatorFactory =
    std::function<Result<std::unique_ptr<Estimator>>(const ParamValues&)>;
using MapBuilderFactory =
    std::function<Result<std::unique_ptr<MapBuilder>>(const ParamValues&)>;
using LocatorFactory = std::function<Result<std::unique_ptr<Locator>>(const ParamValues&)>;
using TrackerFactory = std::function<Result<std::unique_ptr<Tracker>>(const ParamValues&)>;

// A builder and a locator made for one estimator name (a pair or a composition).
struct Stages {
  std::unique_ptr<MapBuilder> builder;
  std::unique_ptr<Locator> locator;
};

// What a builder or locator declares besides its parameters.
struct StageInfo {
  std::string help;
  std::vector<ParamSpec> specs;
  DataNeeds needs = 0;
  RangingModelKind model = RangingModelKind::kPosition;  // made (builder) or required (locator)
  // Handles data from several floors (docs/estimators.md "Floors"): false
  // (every stage today) means a 2-D stage, inapplicable on multi-floor data.
  bool supports_floors = false;
};

class Registry {
 public:
  // Errors if `name` is already registered or a spec is malformed (default
  // outside [min, max], default_choice not among choices, duplicate names).
  // A single-stage estimator (no AP map: the fingerprint baselines), with the
  // data it needs.
  Status Register(std::string name, std::string help, std::vector<ParamSpec> specs,
                  EstimatorFactory factory, DataNeeds needs = 0);
  // A map builder making maps of `model`; `needs` is what it reads.
  Status RegisterBuilder(std::string name, std::string help, std::vector<ParamSpec> specs,
                         DataNeeds needs, RangingModelKind model, MapBuilderFactory factory);
  // A locator needing maps that provide `model` (ModelProvides).
  Status RegisterLocator(std::string name, std::string help, std::vector<ParamSpec> specs,
                         DataNeeds needs, RangingModelKind model, LocatorFactory factory);
  // An estimator `name` running `builder` then `locator` (both registered, and
  // compatible). Its parameters are the union of theirs.
  Status RegisterPair(std::string name, std::string help, const std::string& builder,
                      const std::string& locator);

  // Errors: `unknown estimator "foo"; valid: a, b, c`,
  // `unknown parameter "p" for estimator "e"; valid: x, y`,
  // `parameter "p" of estimator "e": "abc" is not a number; valid range [1, 32]`,
  // `parameter "p" of estimator "e": 40 is out of range [1, 32]`,
  // `parameter "p" of estimator "e": 2.5 is not an integer; valid range [1, 32]`,
  // `parameter "p" of estimator "e": "l1" is not one of squared, huber, cauchy`,
  // or whatever the factory returns for inconsistent combinations.
  Result<std::unique_ptr<Estimator>> Create(
      std::string_view name, const std::map<std::string, std::string>& params) const;

  // The builder and locator of a registered pair or of "MAP:LOCATOR" (errors
  // as Create). For the map store, which runs the stages on its own data.
  Result<Stages> CreateStages(std::string_view name,
                              const std::map<std::string, std::string>& params) const;
  Result<std::unique_ptr<MapBuilder>> CreateBuilder(
      std::string_view name, const std::map<std::string, std::string>& params) const;
  Result<std::unique_ptr<Locator>> CreateLocator(
      std::string_view name, const std::map<std::string, std::string>& params) const;

  // Registered estimators (single-stage and pairs; not compositions), sorted.
  std::vector<std::string> names() const;
  std::vector<std::string> builder_names() const;  // sorted
  std::vector<std::string> locator_names() const;  // sorted
  // contains/specs/help/needs also accept "MAP:LOCATOR" (specs: map.X, locate.X).
  bool contains(std::string_view name) const;
  Result<std::vector<ParamSpec>> specs(std::string_view name) const;
  Result<std::string> help(std::string_view name) const;
  // The data the estimator reads (UnmetDataNeed decides applicability).
  Result<DataNeeds> needs(std::string_view name) const;
  Result<StageInfo> builder_info(std::string_view name) const;
  Result<StageInfo> locator_info(std::string_view name) const;
  // For a pair or a composition: its builder and locator names.
  std::optional<std::pair<std::string, std::string>> stages_of(std::string_view name) const;
  // Whether the estimator handles multi-floor data: a single-stage entry's own
  // declaration, a pair's or composition's when both its stages declare it.
  Result<bool> supports_floors(std::string_view name) const;
  // Declares a registered estimator, builder or locator multi-floor capable.
  Status DeclareSupportsFloors(std::string_view name);

  // Trackers (tracker.h; docs/tracking.md), a namespace of their own: `info`
  // holds the help, the parameters and the model the map must provide.
  // Parameter errors read as Create's with "tracker" for "estimator".
  Status RegisterTracker(std::string name, std::string help, std::vector<ParamSpec> specs,
                         RangingModelKind model, TrackerFactory factory);
  Result<std::unique_ptr<Tracker>> CreateTracker(
      std::string_view name, const std::map<std::string, std::string>& params) const;
  std::vector<std::string> tracker_names() const;  // sorted
  Result<StageInfo> tracker_info(std::string_view name) const;

 private:
  struct Entry {
    std::string help;
    std::vector<ParamSpec> specs;
    EstimatorFactory factory;  // single-stage
    DataNeeds needs = 0;
    std::string builder, locator;  // pairs
    bool supports_floors = false;  // single-stage (pairs: their stages')
  };
  struct BuilderEntry {
    StageInfo info;
    MapBuilderFactory factory;
  };
  struct LocatorEntry {
    StageInfo info;
    LocatorFactory factory;
  };
  std::map<std::string, Entry, std::less<>> entries_;
  std::map<std::string, BuilderEntry, std::less<>> builders_;
  std::map<std::string, LocatorEntry, std::less<>> locators_;
  struct TrackerEntry {
    StageInfo info;
    TrackerFactory factory;
  };
  std::map<std::string, TrackerEntry, std::less<>> trackers_;
  Error UnknownName(std::string_view name) const;
  Result<Stages> MakeStages(std::string_view name, const std::string& builder,
                            const std::string& locator, bool composed,
                            const std::map<std::string, std::string>& params) const;
  Result<std::pair<const BuilderEntry*, const LocatorEntry*>> Composition(
      std::string_view name) const;
};

// Registers naive, oracle_naive, oracle_slope and peeploc (ranging estimators,
// paper Sections 4.2-4.3). Other modules register theirs the same way.
void RegisterBuiltinEstimators(Registry& registry);

// Registers the trackers ekf and static (tracker.h, docs/tracking.md);
// RegisterBuiltinEstimators calls it. `static` creates its locators
// (peeploc, naive) from `registry`, which must hold them.
void RegisterBuiltinTrackers(Registry& registry);

}  // namespace peeploc::est
