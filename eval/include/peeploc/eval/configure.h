// Estimator configuration from parameters: the one path by which `run`,
// `paper`, `check` and every point of a sweep turn estimator names and a
// scenario's `estimators:` section into configured estimators.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "peeploc/core/status.h"
#include "peeploc/estimators/registry.h"
#include "peeploc/sim/scenario.h"

namespace peeploc::eval {

// A configured estimator ready to run, under the name it is reported by.
struct ConfiguredEstimator {
  std::string name;
  std::unique_ptr<est::Estimator> estimator;
};

// Values that override every configured estimator's parameters of the same
// meaning (the command line beats the scenario's `estimators:` section).
struct EstimatorOverrides {
  // offset_min_ns, offset_max_ns of the estimators that have them (peeploc,
  // naive): about -50, 50 for FTM ranges, 8000, 12000 for one-way ranging.
  std::optional<std::pair<double, double>> offset_bounds_ns;
};

// Which estimators to run, in order: `names` if non-empty, else the scenario's
// `estimators:` section, else every registered estimator (registry order); a
// name given twice runs once. Parameters come from the scenario section
// (matched by name), then `overrides` apply to every estimator whose registry
// specs have the parameter. Errors name the scenario file, line and column of
// the offending entry.
Result<std::vector<ConfiguredEstimator>> ConfigureEstimators(
    const est::Registry& registry, const sim::Scenario* scenario,
    const std::vector<std::string>& names, const EstimatorOverrides& overrides = {});

}  // namespace peeploc::eval
