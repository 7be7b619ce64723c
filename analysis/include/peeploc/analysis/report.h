// Results of runs as versioned JSON and as readable text tables.
//
// Two documents (docs/results-schema.md gives the full shapes):
//
//   run    "peeploc-results/1": one scenario, one seed; per estimator a "client"
//          block with the ten statistics of stats.h and, where the estimator
//          maps APs, an "ap" block (same names, "unresolved" for "discarded").
//   paper  "peeploc-paper/1": several floorplans x seeds; per floorplan and
//          pooled over all of them, the statistics over the concatenated
//          per-point errors, the per-seed means with a 95% confidence interval
//          across seeds (Student t, n_seeds - 1 dof), and the paper's own figures
//          (Section 6.2: the AP median; Table 3; analysis/paper_numbers.csv) for comparison.
//
// Counting, chosen to follow the paper (Section 6.1: "we discard test points in
// which we detect less than 3 APs"): test points the simulator discarded for
// hearing fewer than 3 APs never reach an estimator and are NOT in any
// estimator's `discarded`; they are reported once per run as
// "test_points_discarded_lt3_aps". An estimator's client `discarded` counts the
// evaluated test points it failed to fix; its AP `unresolved` counts the APs of
// the directory it did not place. So client count + discarded = evaluated
// test points.
//
// Estimators appear in the order given (the registry's registration order); in
// the paper document in order of first appearance over the runs, floorplans in
// order of first appearance, seeds sorted ascending.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "peeploc/analysis/efficiency.h"
#include "peeploc/analysis/floor_errors.h"
#include "peeploc/analysis/json.h"
#include "peeploc/analysis/stats.h"
#include "peeploc/analysis/walk_errors.h"
#include "peeploc/analysis/tracking.h"

namespace peeploc::analysis {

inline constexpr std::string_view kRunSchema = "peeploc-results/1";
inline constexpr std::string_view kPaperSchema = "peeploc-paper/1";

// One estimator's outcome in one run, reduced to errors and counts.
struct EstimatorErrors {
  std::string name;       // registry name
  bool maps_aps = false;  // EstimatorOutput::has_ap_map
  // With truth: one planar error per fixed test point / resolved AP, metres.
  // Without truth these stay empty and only the counts below are meaningful.
  std::vector<double> client_errors_m;
  int64_t client_fixed = 0;      // test points with a fix
  int64_t client_discarded = 0;  // evaluated test points without a fix
  std::vector<double> ap_errors_m;
  int64_t ap_resolved = 0;    // APs placed
  int64_t ap_unresolved = 0;  // APs of the directory not placed
  // Which test point / AP each error belongs to (aligned with client_errors_m
  // / ap_errors_m), so that per-point bounds can be paired with them.
  std::vector<int32_t> client_points;
  std::vector<int32_t> ap_indices;
  std::map<std::string, std::string> params = {};  // resolved parameters (provenance)
  // The walks' ATE/RTE, raw PDR and refined (walk_errors.h): estimators that
  // refine the walks, with truth.
  std::optional<WalkErrors> walks = {};
  // Multi-floor data, estimators that decide floors (floor_errors.h).
  std::optional<FloorErrors> floors = {};
};

struct RunErrors {
  std::string scenario;  // floorplan key in the paper document
  uint64_t seed = 0;
  bool has_truth = true;
  int64_t test_points_discarded_lt3_aps = 0;  // TestPointTable::discarded
  std::vector<EstimatorErrors> estimators;
  // The run's Cramér-Rao bounds (eval/crlb.h), empty when none was computed;
  // the documents then carry no `efficiency` block.
  CrlbBounds crlb;
  // Estimators configured but not run on this dataset, with why (a 2-D one on
  // multi-floor data, a missing table): `run --json`'s "inapplicable".
  std::vector<std::pair<std::string, std::string>> inapplicable;
  // Tracking of the walking clients (analysis/tracking.h), per map and
  // tracker; empty when the data has no tracking walks.
  std::vector<TrackingErrors> tracking;
};

// Statistics of one block: from the errors with truth, counts only (NaN error
// statistics, has_errors false) without.
ErrorStats ClientStats(const EstimatorErrors& e, bool has_truth);
ErrorStats ApStats(const EstimatorErrors& e, bool has_truth);

// The statistics blocks of an estimator's result, declared once: today
// `client` (test-point fixes, Fig. 9b) and `ap` (AP positions, Fig. 9a; only
// for estimators that map APs). The run and paper JSON documents, RunTable,
// results.h5 (`stats/<block>`, `cdf/<block>`), the gate rows and the sweep
// columns (eval/blocks.h re-exports this table) iterate it, so a block a later
// issue adds (an efficiency block, tracking, floors) is one row here.
struct StatBlock {
  std::string_view name;  // "client", "ap": JSON key, results.h5 group
  // The discarded count is called "unresolved" (analysis::StatName).
  bool ap_names = false;
  std::string_view table_title;  // heading of its RunTable section
  size_t table_width = 9;        // RunTable column width
  // Whether an estimator's result has the block at all (ap: it maps APs).
  bool (*present)(const EstimatorErrors& errors) = nullptr;
  // The block's statistics (counts only without truth).
  ErrorStats (*stats)(const EstimatorErrors& errors, bool has_truth) = nullptr;
  // Its per-point errors (with truth), counted and discarded items.
  const std::vector<double>& (*errors_m)(const EstimatorErrors& errors) = nullptr;
  int64_t (*count)(const EstimatorErrors& errors) = nullptr;
  int64_t (*discarded)(const EstimatorErrors& errors) = nullptr;
};

inline constexpr size_t kNumStatBlocks = 2;
// Indices of the blocks the paper table compares with the paper's figures.
inline constexpr size_t kClientBlock = 0;
inline constexpr size_t kApBlock = 1;

// The blocks in their fixed order (JSON members, h5 groups, gate rows, sweep
// columns).
const std::array<StatBlock, kNumStatBlocks>& StatBlocks();

// Writes the ten statistics as members of the currently open JSON object
// (names from StatFields(); "unresolved" for "discarded" when ap_block).
void WriteStatsMembers(JsonWriter& w, const ErrorStats& s, bool ap_block);

// The "peeploc-results/1" document of one run.
std::string RunJson(const RunErrors& run);

// The `provenance` member of a JSON document (docs/results-schema.md): this
// process's software_version, git_commit and command_line
// (core/provenance.h), and `estimators`: each estimator of `runs` (first
// appearance order) with its resolved parameters, from the first run that has it.
void WriteProvenance(JsonWriter& w, std::span<const RunErrors> runs);

// The "peeploc-paper/1" document over runs of several floorplans and seeds.
std::string PaperJson(std::span<const RunErrors> runs);

// The paper's own numbers (Section 6.2 and Table 3), metres, generated from
// their one source analysis/paper_numbers.csv (the report script and the tests
// read the same file).
double PaperApMedianM();
struct PaperClientFigure {
  std::string_view system;     // as named in Table 3
  std::string_view estimator;  // our registry name closest to it; "" if none
  double mean_m;
  double median_m;
  double std_m;
};
std::span<const PaperClientFigure> PaperTable3();

// Text tables, one row per estimator, fixed-width, numbers to 2 decimals and
// "-" where undefined.
std::string RunTable(const RunErrors& run);
// Pooled over all runs, with the across-seed CI of the mean and, with
// `paper_figures`, the paper's Table 3 figures beside ours (and Table 3 rows we
// have no estimator for); `run --seeds` on any scenario leaves them out.
std::string PaperTableText(std::span<const RunErrors> runs, bool paper_figures = true);

// The CSVs of `peeploc paper --csv-dir DIR` (docs/results-schema.md, "Paper
// CSVs"), RFC 4180, numbers as FormatNumber writes them ("" where undefined):
// `table`: the rows the paper tables print, one per scope (each floorplan,
//   then "pooled"), estimator and block: scope, estimator, block, the ten
//   statistics (count, discarded, mean_m ... max_m), seeds,
//   seed_mean_ci95_low_m, seed_mean_ci95_high_m (the 95% interval of the
//   per-seed means), paper_system, paper_mean_m, paper_median_m, paper_std_m
//   (Table 3 on client rows, the AP median on peeploc's ap rows); then a
//   pooled row per Table 3 system we have no estimator for (paper columns only).
// `cdf`: the pooled CDF of every estimator and block: estimator, block,
//   error_m, probability (the steps of ComputeCdf; none without truth).
struct PaperCsvText {
  std::string table;
  std::string cdf;
};
PaperCsvText PaperCsv(std::span<const RunErrors> runs);

}  // namespace peeploc::analysis
