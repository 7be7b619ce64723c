// The accuracy regression gate behind `peeploc check` (docs/accuracy-gate.md).
//
// The gate simulates the paper scenarios (scenarios/paper) at a fixed set of
// seeds, runs every estimator of a registry with its default parameters and
// reduces the results to the ten statistics of analysis/stats.h per floorplan,
// estimator and block (client; ap where the estimator maps APs) and pooled over
// all floorplans, exactly as `peeploc paper` pools them (concatenated per-point
// errors). It compares each statistic with a checked-in baseline:
//
//   allowed = abs_tol + rel_tol * |old|          (per statistic, ToleranceFor)
//   delta   = new - old
//   |delta| <= allowed            -> within tolerance (pass)
//   worse by more than allowed    -> regressed  (fail)
//   better by more than allowed   -> improved   (fail: update the baseline on purpose)
//
// "Worse" is larger for every length and for discarded / unresolved counts,
// smaller for `count` (fewer fixes / resolved APs). A statistic that is in the
// baseline but no longer measured (`missing`) fails: something the baseline
// gates is gone. A statistic measured but not in the baseline (`new`: a block,
// estimator or floorplan added since) is reported and not gated: it never
// fails the gate of the others, and it enters the baseline only with
// `--update-baseline` (never silently).
//
// The registry is a parameter so a test can swap an estimator (e.g. the naive
// slope under the `peeploc` name) and watch the gate fail.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "peeploc/core/status.h"
#include "peeploc/estimators/registry.h"

namespace peeploc::eval::gate {

inline constexpr std::string_view kBaselineSchema = "peeploc-accuracy-baseline/1";
inline constexpr std::string_view kCheckSchema = "peeploc-check/1";
inline constexpr std::string_view kPooled = "pooled";  // floorplan key of the pooled rows
inline constexpr std::string_view kRunBlock = "run";  // block of per-run (not per-estimator) counts
inline constexpr std::string_view kAnyEstimator = "*";

// Identifies one statistic: floorplan (or "pooled"), estimator, block
// ("client", "ap" or "run"), statistic (stats.h names; "unresolved" in ap blocks;
// "test_points_discarded_lt3_aps" in the run block).
struct StatKey {
  std::string floorplan, estimator, block, statistic;
  std::string ToString() const;  // "A/peeploc/client/median_m"
  friend bool operator==(const StatKey&, const StatKey&) = default;
};

struct StatValue {
  StatKey key;
  double value = 0.0;  // NaN when undefined (no errors; std of one error)
};

struct Baseline {
  std::vector<uint64_t> seeds;
  std::vector<std::string> floorplans;
  std::vector<StatValue> values;  // in measurement order
};

// The baseline file: a comment header and one CSV row per statistic, so that a
// diff of the file shows exactly which statistic an update moved:
//   # peeploc-accuracy-baseline/1
//   # seeds: 1,2,3
//   # floorplans: A,B,C,D1,D2
//   floorplan,estimator,block,statistic,value
//   A,peeploc,client,count,33
// Values are the shortest decimal that reads back to the same double; "null"
// for NaN. Parse errors name the file and line.
std::string FormatBaseline(const Baseline& baseline);
Result<Baseline> ParseBaseline(std::string_view text, const std::string& file);
Result<Baseline> ReadBaselineFile(const std::string& path);
Status WriteBaselineFile(const std::string& path, const Baseline& baseline);  // temp + rename

// Per-statistic tolerance: allowed |new - old| = abs + rel * |old|.
struct Tolerance {
  double abs = 0.0;
  double rel = 0.0;
  double Allowed(double old_value) const;
};
// By statistic name (see docs/accuracy-gate.md for the reasons behind each).
Tolerance ToleranceFor(std::string_view statistic);
// True when a larger value is better (only `count`).
bool HigherIsBetter(std::string_view statistic);

enum class Verdict { kUnchanged, kWithin, kRegressed, kImproved, kMissing, kNew };
const char* ToString(Verdict verdict);  // "unchanged", "within", "REGRESSED", ...

struct Row {
  StatKey key;
  double old_value = 0.0;  // NaN for kNew
  double new_value = 0.0;  // NaN for kMissing
  double delta = 0.0;      // new - old (NaN when either is NaN)
  double tolerance = 0.0;  // allowed |delta|
  Verdict verdict = Verdict::kUnchanged;
};

// Judges one statistic (NaN = undefined: NaN == NaN is unchanged; a value
// becoming undefined is a regression, an undefined value becoming defined an
// improvement).
Row Judge(const StatKey& key, double old_value, double new_value);

struct GateResult {
  std::vector<Row> rows;  // baseline order, then new statistics
  int unchanged = 0, within = 0, regressed = 0, improved = 0, missing = 0, added = 0;
  // `added` (NEW statistics) does not fail the gate; see the top of this file.
  bool passed() const { return regressed == 0 && improved == 0 && missing == 0; }
};
GateResult Compare(const Baseline& baseline, const Baseline& current);

struct GateOptions {
  std::string scenario_dir;  // holds <floorplan>.yaml
  std::vector<std::string> floorplans = {"A", "B", "C", "D1", "D2"};
  std::vector<uint64_t> seeds = {1, 2, 3};
  int threads = 1;
};

// Simulates every floorplan x seed and runs every estimator of `registry`
// (default parameters; the scenario's `estimators:` section, when present,
// selects and configures them as in `peeploc paper`).
Result<Baseline> Measure(const est::Registry& registry, const GateOptions& options);

// The table of what moved: every row whose verdict is not `unchanged` (all
// rows with all_rows), then a summary line.
std::string GateTable(const GateResult& result, bool all_rows);
// The "peeploc-check/1" JSON document: summary counts and every row.
std::string GateJson(const GateResult& result, const Baseline& current,
                     const std::string& baseline_file);

}  // namespace peeploc::eval::gate
