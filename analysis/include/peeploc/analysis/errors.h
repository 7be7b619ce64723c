// Scoring an estimator's output against the ground truth.
//
//   AP error      e_j = || (x^_j, y^_j) - (x_j, y_j) ||_2      (planar, metres)
//   client error  e_k = || (x^_k, y^_k) - (x_k, y_k) ||_2
//
// Both are planar (2-D) distances, as in the paper's evaluation (Section 6.2,
// Figs. 9a and 9b): the paper's fits are 2-D and the AP mounting height is not
// estimated. An AP estimate is "resolved" and a client fix "fixed" exactly when
// its FitStatus is kConverged; every other status (and an AP or test point the
// output has no row for) counts as unresolved / discarded and gets no error.
// Test points that the simulator discarded for hearing fewer than 3 APs never
// reach the estimators: they are reported once per run as
// RunErrors::test_points_discarded_lt3_aps, not in any estimator's `discarded`
// (the paper discards those test points, Section 6.1).
//
// AP errors are scored only for estimators whose output has_ap_map (oracles
// echo the truth and would score zero by construction).
#pragma once

#include <map>
#include <string>
#include <vector>

#include "peeploc/analysis/report.h"
#include "peeploc/core/dataset.h"
#include "peeploc/core/status.h"
#include "peeploc/estimators/estimator.h"

namespace peeploc::analysis {

// An estimator's output under its registry name (registration order is kept
// by whoever builds the list).
struct NamedOutput {
  std::string name;
  est::EstimatorOutput output;
  // The estimator's resolved parameters (Estimator::params()), provenance.
  std::map<std::string, std::string> params = {};
};

// Per-row errors aligned with output.aps / output.fixes: the planar error in
// metres, NaN where the row is unresolved / not fixed or there is no truth.
// Errors (not statuses) for malformed input: an ap / point index outside the
// directory / test-point table, or truth tables that are not aligned with them.
struct RowErrors {
  std::vector<double> ap_error_m;
  std::vector<double> fix_error_m;
};
Result<RowErrors> ComputeRowErrors(const est::EstimatorOutput& output, const Dataset& dataset);

// Reduces one output to the errors and counts of report.h.
Result<EstimatorErrors> ComputeEstimatorErrors(const std::string& name,
                                               const est::EstimatorOutput& output,
                                               const Dataset& dataset);

// All outputs of one run, in the order given.
Result<RunErrors> ComputeRunErrors(const Dataset& dataset, const std::vector<NamedOutput>& outputs);

}  // namespace peeploc::analysis
