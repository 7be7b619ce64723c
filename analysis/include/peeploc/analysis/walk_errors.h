// The crowd walks' trajectory errors, raw PDR against the walks an estimator
// refined (peeploc_joint, issue 16; docs/results-schema.md, "Walks").
//
// Both over the indoor part of each walk (trajectory rows at or after the
// walk's GPS -> PDR hand-off, WalkTable::switch_ns), against the truth's
// trajectory, with no alignment (walks are in the building frame):
//
//   ate_m: sqrt(mean |p_i - g_i|^2) over every indoor sample i of every walk;
//   rte_m: sqrt(mean |(p_j - p_i) - (g_j - g_i)|^2) over the pairs (i, j) of
//          one walk with j the first indoor sample after i whose true walked
//          distance from i (along the true trajectory) is >= 10 m.
#pragma once

#include <cstdint>
#include <optional>

#include "peeploc/analysis/json.h"
#include "peeploc/core/dataset.h"
#include "peeploc/core/status.h"
#include "peeploc/estimators/estimator.h"

namespace peeploc::analysis {

inline constexpr double kRteDistanceM = 10.0;

struct WalkErrors {
  int64_t indoor_samples = 0;  // ATE terms
  int64_t rte_pairs = 0;       // RTE terms
  double ate_raw_m = 0.0, ate_refined_m = 0.0;  // NaN without samples
  double rte_raw_m = 0.0, rte_refined_m = 0.0;  // NaN without pairs
};

// The walks' errors of `walks` (aligned with dataset.obs.trajectory): nullopt
// without truth; an Error (key "refined_walks") when `walks` is not aligned
// with the trajectory table.
Result<std::optional<WalkErrors>> ComputeWalkErrors(const Dataset& dataset,
                                                    const est::RefinedWalks& walks);

// The "walks" member of an estimator in the run document:
//   "walks": {"indoor_samples": n, "rte_pairs": k,
//             "ate_m": {"raw_pdr": ..., "refined": ...},
//             "rte_m": {"raw_pdr": ..., "refined": ...}}
void WriteWalkErrorsMember(JsonWriter& w, const WalkErrors& e);

}  // namespace peeploc::analysis
