// Estimator configuration from parameters: the one path by which `run`,
// `paper`, `check` and every point of a sweep turn estimator entries (the
// command line's `-e`, a `--config` file, a scenario's or a sweep spec's
// `estimators:` section) into configured estimators.
//
// An entry is a label, an estimator (a registered name or MAP:LOCATOR) and
// parameters, so one estimator can run several times with different parameters
// (an ablation) and be reported under distinct labels:
//
//   YAML:  {name: peeploc, label: peeploc_huber, params: {loss: huber}}
//   -e:    peeploc_huber=peeploc(loss=huber)
//          ablate=peeploc:naive(map.loss=huber,locate.aggregate=mean)
//
// A label is [A-Za-z0-9_:-]+ (no dots, so `estimators.<label>.<param>` is a
// sweep key; no commas, so lists stay lists); a plain entry's label is its name.
// Results, tables, JSON and results.h5 groups are keyed by label.
#pragma once

#include <map>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "peeploc/core/status.h"
#include "peeploc/estimators/registry.h"
#include "peeploc/sim/scenario.h"

namespace peeploc::eval {

// One estimator entry as written.
struct EstimatorEntry {
  std::string label;  // reported under; a plain entry's is `name`
  std::string name;   // registry name or MAP:LOCATOR
  std::map<std::string, std::string> params;
  // Where it was written, for messages: a YAML entry's file, line and column
  // (line 0: the command line), and the entry as text.
  std::string file;
  int line = 0;
  int column = 0;
};

// The entry in `-e` syntax: LABEL=NAME(k=v,...), the label left out when it is
// the name, the parentheses when there are no parameters (keys sorted).
std::string EntryText(const EstimatorEntry& entry);

// Whether `label` matches [A-Za-z0-9_:-]+; the error quotes it and says so:
//   estimator label "a.b": use only letters, digits, '_', ':' and '-'
Status CheckLabel(const std::string& label);

// Splits a comma-separated list at the commas outside parentheses:
// "a,b(x=1,y=2)" -> "a", "b(x=1,y=2)". Unbalanced parentheses or an empty item
// are errors, prefixed with `context` when it is not empty ("option
// --estimators: unclosed '(' in 'peeploc(loss=huber'").
Result<std::vector<std::string>> SplitEstimatorList(const std::string& context,
                                                    const std::string& text);

// One `-e` item: [LABEL=]NAME[(KEY=VALUE,...)].
Result<EstimatorEntry> ParseEstimatorEntry(const std::string& context, const std::string& item);
// A whole `-e` list (SplitEstimatorList, then ParseEstimatorEntry).
Result<std::vector<EstimatorEntry>> ParseEstimatorList(const std::string& context,
                                                       const std::string& text);

// A scenario's (or --config file's) section as entries, located at `file`.
std::vector<EstimatorEntry> EntriesFromSpecs(const std::vector<sim::EstimatorSpec>& specs,
                                             const std::string& file);

// A configured estimator ready to run, under the label it is reported by.
struct ConfiguredEstimator {
  std::string name;  // the entry's label: results, tables and files use it
  std::unique_ptr<est::Estimator> estimator;
  std::string registry_name;                  // registry name or MAP:LOCATOR
  std::map<std::string, std::string> params;  // as given (overrides applied)
};

// Values that override every configured estimator's parameters of the same
// meaning (the command line beats the scenario's `estimators:` section).
struct EstimatorOverrides {
  // offset_min_ns, offset_max_ns of the estimators that have them (peeploc,
  // naive): about -50, 50 for FTM ranges, 8000, 12000 for one-way ranging.
  std::optional<std::pair<double, double>> offset_bounds_ns;
};

// Which estimators a run configures. The list is the first non-empty of
// `entries` (-e), `config` (--config), the scenario's `estimators:` section and
// every registered estimator (registry order). An entry takes the parameters of
// the same label and estimator from the lower levels, its own on top (so `-e
// peeploc` keeps the section's peeploc parameters); then `label_params` (a
// sweep point's `estimators.<label>.<param>` values) and `overrides`.
struct EstimatorSelection {
  std::vector<EstimatorEntry> entries;
  std::vector<EstimatorEntry> config;
  std::map<std::string, std::map<std::string, std::string>> label_params;
  EstimatorOverrides overrides;
  // Tracker parameters (docs/tracking.md; `run --trackers`): tracker name ->
  // its parameters; trackers not named run with their defaults.
  std::map<std::string, std::map<std::string, std::string>> tracker_params;
};

// The entries a selection resolves to (parameters merged as above, before any
// estimator is created). Errors: a bad label, two entries with one label
//   two estimator entries are labelled "peeploc": peeploc (B.yaml:40:5) and
//   peeploc(loss=huber) (B.yaml:42:5); give one its own label (`label:` in YAML,
//   LABEL=NAME(...) with -e)
// and a label_params label that is not in the list (the error lists them).
Result<std::vector<EstimatorEntry>> ResolveEstimatorEntries(const est::Registry& registry,
                                                            const sim::Scenario* scenario,
                                                            const EstimatorSelection& selection);

// ResolveEstimatorEntries, then every entry created by the registry. Errors
// name the entry's file, line and column (the scenario's for an override) and
// the key `estimators.<label>`.
Result<std::vector<ConfiguredEstimator>> ConfigureEstimators(const est::Registry& registry,
                                                             const sim::Scenario* scenario,
                                                             const EstimatorSelection& selection);

// Shorthand: plain names (each its own label), then the scenario's section,
// then the registry.
Result<std::vector<ConfiguredEstimator>> ConfigureEstimators(
    const est::Registry& registry, const sim::Scenario* scenario,
    const std::vector<std::string>& names, const EstimatorOverrides& overrides = {});

}  // namespace peeploc::eval
