// The statistics blocks of an estimator's result, declared once in
// analysis/report.h (analysis::StatBlocks(): `client`, `ap`) and re-exported
// here. The gate (gate.h: rows `floorplan/estimator/<block>/<statistic>`), the
// sweep table (columns `<block>_<statistic>`, part files), the run and paper
// JSON documents and tables and results.h5 all iterate that table, so a block
// a later issue adds (an efficiency block, tracking, floors) is one row there;
// the gate reports its statistics as NEW until the baseline records them.
#pragma once

#include <array>
#include <cstddef>

#include "peeploc/analysis/report.h"
#include "peeploc/analysis/stats.h"

namespace peeploc::eval {

using analysis::kNumStatBlocks;
using analysis::StatBlock;
using analysis::StatBlocks;

// Every block's statistics of one estimator, in StatBlocks() order.
using BlockStats = std::array<analysis::ErrorStats, kNumStatBlocks>;
BlockStats ComputeBlockStats(const analysis::EstimatorErrors& errors, bool has_truth);

}  // namespace peeploc::eval
