// Scoring outputs against the truth (see errors.h):
//   e = hypot(x_est - x_true, y_est - y_true), metres, planar.
#include "peeploc/analysis/errors.h"

#include <cmath>
#include <limits>
#include <optional>
#include <set>

namespace peeploc::analysis {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

Error MakeError(const std::string& key, const std::string& message) {
  Error e;
  e.key = key;
  e.message = message;
  return e;
}

}  // namespace

Result<RowErrors> ComputeRowErrors(const est::EstimatorOutput& output, const Dataset& dataset) {
  const Observations& obs = dataset.obs;
  const size_t n_aps = obs.aps.size();
  const size_t n_points = obs.test_points.size();
  RowErrors rows;
  rows.ap_error_m.assign(output.aps.size(), kNaN);
  rows.fix_error_m.assign(output.fixes.size(), kNaN);
  for (size_t i = 0; i < output.aps.size(); ++i) {
    const int32_t ap = output.aps[i].ap;
    if (ap < 0 || static_cast<size_t>(ap) >= n_aps) {
      return MakeError("aps[" + std::to_string(i) + "].ap", "AP index " + std::to_string(ap) +
                                                                " outside the directory of " +
                                                                std::to_string(n_aps) + " APs");
    }
  }
  for (size_t i = 0; i < output.fixes.size(); ++i) {
    const int32_t point = output.fixes[i].point;
    if (point < 0 || static_cast<size_t>(point) >= n_points) {
      return MakeError("fixes[" + std::to_string(i) + "].point",
                       "test point index " + std::to_string(point) + " outside the " +
                           std::to_string(n_points) + " test points");
    }
  }
  if (!dataset.truth.has_value()) return rows;
  const Truth& truth = *dataset.truth;
  if (truth.aps.x_m.size() != n_aps || truth.aps.y_m.size() != n_aps) {
    return MakeError("truth.aps", "has " + std::to_string(truth.aps.x_m.size()) +
                                      " rows but the AP directory has " + std::to_string(n_aps));
  }
  if (truth.test_x_m.size() != n_points || truth.test_y_m.size() != n_points) {
    return MakeError("truth.test_points", "has " + std::to_string(truth.test_x_m.size()) +
                                              " rows but there are " + std::to_string(n_points) +
                                              " test points");
  }
  for (size_t i = 0; i < output.aps.size(); ++i) {
    const est::ApEstimate& a = output.aps[i];
    if (a.status != est::FitStatus::kConverged) continue;
    const auto j = static_cast<size_t>(a.ap);
    rows.ap_error_m[i] = std::hypot(a.x_m - truth.aps.x_m[j], a.y_m - truth.aps.y_m[j]);
  }
  for (size_t i = 0; i < output.fixes.size(); ++i) {
    const est::ClientFix& f = output.fixes[i];
    if (f.status != est::FitStatus::kConverged) continue;
    const auto k = static_cast<size_t>(f.point);
    rows.fix_error_m[i] = std::hypot(f.x_m - truth.test_x_m[k], f.y_m - truth.test_y_m[k]);
  }
  return rows;
}

Result<EstimatorErrors> ComputeEstimatorErrors(const std::string& name,
                                               const est::EstimatorOutput& output,
                                               const Dataset& dataset) {
  Result<RowErrors> rows = ComputeRowErrors(output, dataset);
  if (!rows.ok()) {
    Error e = rows.error();
    e.key = "estimators." + name + "." + e.key;
    return e;
  }
  EstimatorErrors out;
  out.name = name;
  out.maps_aps = output.has_ap_map;
  const bool has_truth = dataset.truth.has_value();

  // A point (AP) counts once: fixed if any row for it converged. Points with
  // no row at all are discarded too.
  std::set<int32_t> fixed_points;
  for (size_t i = 0; i < output.fixes.size(); ++i) {
    const est::ClientFix& f = output.fixes[i];
    if (f.status != est::FitStatus::kConverged) continue;
    if (!fixed_points.insert(f.point).second) continue;  // duplicate row: first wins
    // Recorded data may know some truths and not others (NaN): score what is known.
    if (has_truth && std::isfinite(rows->fix_error_m[i])) {
      out.client_errors_m.push_back(rows->fix_error_m[i]);
      out.client_points.push_back(f.point);
    }
  }
  out.client_fixed = static_cast<int64_t>(fixed_points.size());
  out.client_discarded = static_cast<int64_t>(dataset.obs.test_points.size()) - out.client_fixed;

  if (output.has_ap_map) {
    std::set<int32_t> resolved;
    for (size_t i = 0; i < output.aps.size(); ++i) {
      const est::ApEstimate& a = output.aps[i];
      if (a.status != est::FitStatus::kConverged) continue;
      if (!resolved.insert(a.ap).second) continue;
      if (has_truth && std::isfinite(rows->ap_error_m[i])) {
        out.ap_errors_m.push_back(rows->ap_error_m[i]);
        out.ap_indices.push_back(a.ap);
      }
    }
    out.ap_resolved = static_cast<int64_t>(resolved.size());
    out.ap_unresolved = static_cast<int64_t>(dataset.obs.aps.size()) - out.ap_resolved;
  }
  if (output.refined_walks) {
    Result<std::optional<WalkErrors>> walks = ComputeWalkErrors(dataset, *output.refined_walks);
    if (!walks.ok()) {
      Error e = walks.error();
      e.key = "estimators." + name + "." + e.key;
      return e;
    }
    out.walks = walks.value();
  }
  out.floors = ComputeFloorErrors(output, rows->fix_error_m, dataset);
  return out;
}

Result<RunErrors> ComputeRunErrors(const Dataset& dataset,
                                   const std::vector<NamedOutput>& outputs) {
  RunErrors run;
  run.scenario = dataset.obs.meta.scenario_name;
  run.seed = dataset.obs.meta.seed;
  run.has_truth = dataset.truth.has_value();
  run.test_points_discarded_lt3_aps = dataset.obs.test_points.discarded;
  for (const NamedOutput& o : outputs) {
    Result<EstimatorErrors> e = ComputeEstimatorErrors(o.name, o.output, dataset);
    if (!e.ok()) return e.error();
    e->params = o.params;
    run.estimators.push_back(std::move(e).value());
  }
  return run;
}

}  // namespace peeploc::analysis
