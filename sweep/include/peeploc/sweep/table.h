// Sweep results: the per-run part files (resume), sweep.h5 and the CSV table.
//
// sweep.h5 (docs/sweeps.md gives the full layout):
//   /        attributes schema "peeploc-sweep/1", name, spec (the sweep YAML),
//            fingerprint, base_seed, replicates, num_points, num_runs,
//            shard_index, shard_count, estimators (comma-separated as requested)
//   /params  name (string), numeric (uint8): the swept key paths in order
//   /points  point (int64), scenario (string: the resolved YAML), and one string
//            column per key path with the point's value
//   /point_estimators  point (int64), label, estimator (string): each point's
//            estimators in run order (SweepPoint::estimators)
//   /point_params      point (int64), label, param, value (string): every
//            declared parameter of each, defaults filled in (absent, both, in
//            files of a plan resolved without a registry or of older writers)
//   /runs    the tidy table, one row per run and estimator, ordered by run then
//            estimator: run, point, replicate, seed (int64), estimator (string),
//            one column per key path (float64 when every value is a number,
//            else string), <block>_<stat> for every block of eval/blocks.h
//            (client_*, ap_*) and the ten statistics of analysis/stats.h
//            (ap_unresolved for the AP discarded count)
//
// Everything is written in a fixed order with H5Writer (no time stamps, pinned
// format), so equal results give equal bytes whatever the threads, ranks or
// sharding.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "peeploc/analysis/stats.h"
#include "peeploc/core/status.h"
#include "peeploc/eval/blocks.h"
#include "peeploc/sweep/spec.h"

namespace peeploc::sweep {

struct EstimatorRow {
  std::string estimator;
  eval::BlockStats blocks;  // in eval::StatBlocks() order (client, ap)
};

struct RunResult {
  int64_t run = 0;
  int64_t point = 0;
  int64_t replicate = 0;
  uint64_t seed = 0;
  std::vector<EstimatorRow> rows;  // in the configured estimator order
  // Per-point errors, per row and block, kept by `sweep --keep-errors` (errors.h).
  bool has_errors = false;
  std::vector<std::array<std::vector<double>, eval::kNumStatBlocks>> errors_m;
};

// The text of one part file: exact (doubles as C99 hex floats), with the plan's
// fingerprint so that parts of another sweep are refused, and an end marker.
std::string SerializeRun(const RunResult& run, const std::string& fingerprint);
// Errors name `file` and say what is wrong (other sweep, truncated, malformed).
Result<RunResult> ParseRun(const std::string& text, const std::string& file,
                           const std::string& fingerprint);

// A sweep file: the plan (without loaded scenarios), which share of the runs it
// holds, and the runs it holds in run order.
struct SweepFile {
  SweepPlan plan;
  int64_t shard_index = 0;
  int64_t shard_count = 1;
  std::vector<RunResult> runs;
};

// `runs` must be in run order (the writer checks). Written via a temporary file.
Status WriteSweepH5(const std::string& path, const SweepPlan& plan, std::span<const RunResult> runs,
                    int64_t shard_index = 0, int64_t shard_count = 1);
Result<SweepFile> ReadSweepH5(const std::string& path);
// The /runs table as CSV (same columns and order; shortest round-trip numbers,
// "nan" where undefined). Written via a temporary file.
Status WriteSweepCsv(const std::string& path, const SweepPlan& plan, std::span<const RunResult> runs);

// Joins shard files of one sweep (same fingerprint) into the complete result:
// every run exactly once, else an error naming the first missing or duplicated run.
Result<SweepFile> MergeSweepFiles(const std::vector<std::string>& paths);

// True when every point's value of parameter i is a finite number.
bool ParamIsNumeric(const SweepPlan& plan, size_t i);

}  // namespace peeploc::sweep
