// The statistics blocks of an estimator's result, declared once.
//
// A block is one list of per-point errors of an estimator reduced to the ten
// statistics of analysis/stats.h: today `client` (test-point fixes, Fig. 9b)
// and `ap` (AP positions, Fig. 9a; only for estimators that map APs). The gate
// (gate.h: rows `floorplan/estimator/<block>/<statistic>`) and the sweep table
// (columns `<block>_<statistic>`, part files) iterate this table, so a block a
// later issue adds (an efficiency block, tracking, floors) is one row here and
// appears in both; the gate reports its statistics as NEW until the baseline
// records them. The run and paper JSON documents and text tables
// (analysis/report.h) and results.h5 still write `client` and `ap` by name.
#pragma once

#include <array>
#include <cstddef>
#include <string_view>

#include "peeploc/analysis/report.h"
#include "peeploc/analysis/stats.h"

namespace peeploc::eval {

struct StatBlock {
  std::string_view name;  // "client", "ap"
  // The discarded count is called "unresolved" (analysis::StatName).
  bool ap_names = false;
  // Whether an estimator's result has the block at all (ap: it maps APs); a
  // sweep row keeps every block, with counts only where there is none.
  bool (*present)(const analysis::EstimatorErrors& errors) = nullptr;
  // The block's statistics (counts only without truth).
  analysis::ErrorStats (*stats)(const analysis::EstimatorErrors& errors, bool has_truth) = nullptr;
};

inline constexpr size_t kNumStatBlocks = 2;

// The blocks in their fixed order (the order of gate rows and sweep columns).
const std::array<StatBlock, kNumStatBlocks>& StatBlocks();

// Every block's statistics of one estimator, in StatBlocks() order.
using BlockStats = std::array<analysis::ErrorStats, kNumStatBlocks>;
BlockStats ComputeBlockStats(const analysis::EstimatorErrors& errors, bool has_truth);

}  // namespace peeploc::eval
