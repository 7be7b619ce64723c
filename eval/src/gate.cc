// The accuracy regression gate (gate.h, docs/accuracy-gate.md).
#include "peeploc/eval/gate.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <optional>
#include <sstream>

#include "peeploc/analysis/json.h"
#include "peeploc/analysis/report.h"
#include "peeploc/analysis/stats.h"
#include "peeploc/eval/blocks.h"
#include "peeploc/eval/configure.h"
#include "peeploc/eval/run.h"
#include "peeploc/sim/scenario_loader.h"

namespace peeploc::eval::gate {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

Error MakeError(const std::string& file, int line, std::string message) {
  Error e;
  e.file = file;
  e.line = line;
  e.message = std::move(message);
  return e;
}

std::vector<std::string> SplitChar(std::string_view text, char sep) {
  std::vector<std::string> out;
  size_t start = 0;
  while (true) {
    const size_t pos = text.find(sep, start);
    out.emplace_back(text.substr(start, pos == std::string_view::npos ? std::string_view::npos
                                                                      : pos - start));
    if (pos == std::string_view::npos) break;
    start = pos + 1;
  }
  return out;
}

std::optional<double> ParseDouble(std::string_view text) {
  if (text == "null") return kNaN;
  double v = 0.0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (ec != std::errc() || end != text.data() + text.size() || !std::isfinite(v)) return std::nullopt;
  return v;
}

std::optional<uint64_t> ParseU64(std::string_view text) {
  uint64_t v = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (ec != std::errc() || end != text.data() + text.size() || text.empty()) return std::nullopt;
  return v;
}

bool IsCountStat(std::string_view s) {
  return s == "count" || s == "discarded" || s == analysis::kApDiscardedName ||
         s == "test_points_discarded_lt3_aps";
}

// One estimator's errors over several runs (concatenated, as `peeploc paper` pools).
void Merge(analysis::EstimatorErrors& into, const analysis::EstimatorErrors& e) {
  into.name = e.name;
  into.maps_aps = into.maps_aps || e.maps_aps;
  into.client_errors_m.insert(into.client_errors_m.end(), e.client_errors_m.begin(),
                              e.client_errors_m.end());
  into.ap_errors_m.insert(into.ap_errors_m.end(), e.ap_errors_m.begin(), e.ap_errors_m.end());
  into.client_fixed += e.client_fixed;
  into.client_discarded += e.client_discarded;
  into.ap_resolved += e.ap_resolved;
  into.ap_unresolved += e.ap_unresolved;
}

struct Group {
  std::string key;
  int64_t lt3 = 0;
  std::vector<analysis::EstimatorErrors> estimators;  // order of first appearance
  void Add(const analysis::RunErrors& run) {
    lt3 += run.test_points_discarded_lt3_aps;
    for (const auto& e : run.estimators) {
      auto it = std::find_if(estimators.begin(), estimators.end(),
                             [&](const auto& p) { return p.name == e.name; });
      if (it == estimators.end()) {
        estimators.push_back({});
        it = estimators.end() - 1;
      }
      Merge(*it, e);
    }
  }
  void Emit(std::vector<StatValue>& out) const {
    out.push_back({{key, std::string(kAnyEstimator), std::string(kRunBlock),
                    "test_points_discarded_lt3_aps"},
                   static_cast<double>(lt3)});
    for (const auto& e : estimators) {
      for (const StatBlock& block : StatBlocks()) {
        if (!block.present(e)) continue;
        const analysis::ErrorStats stats = block.stats(e, /*has_truth=*/true);
        for (const auto& f : analysis::StatFields()) {
          const std::string statistic(analysis::StatName(f, block.ap_names));
          out.push_back({{key, e.name, std::string(block.name), statistic}, f.Value(stats)});
        }
      }
    }
  }
};

std::string FormatValue(const StatKey& key, double v) {
  if (!std::isfinite(v)) return "-";
  char buf[64];
  if (IsCountStat(key.statistic)) {
    std::snprintf(buf, sizeof buf, "%.0f", v);
  } else {
    std::snprintf(buf, sizeof buf, "%.4f", v);
  }
  return buf;
}

std::string FormatDelta(const StatKey& key, double v) {
  if (!std::isfinite(v)) return "-";
  char buf[64];
  std::snprintf(buf, sizeof buf, IsCountStat(key.statistic) ? "%+.0f" : "%+.4f", v);
  return buf;
}

}  // namespace

std::string StatKey::ToString() const {
  return floorplan + "/" + estimator + "/" + block + "/" + statistic;
}

// ---- baseline file ------------------------------------------------------------

std::string FormatBaseline(const Baseline& baseline) {
  std::string out = "# " + std::string(kBaselineSchema) + "\n";
  out += "# Accuracy gate baseline (docs/accuracy-gate.md). Regenerate only on purpose:\n";
  out += "#   peeploc check --update-baseline\n";
  out += "# seeds: ";
  // Appended piece by piece: `"," + std::string` trips GCC 12's -Wrestrict
  // false positive (the one in core/src/status.cc).
  for (size_t i = 0; i < baseline.seeds.size(); ++i) {
    if (i > 0) out += ',';
    out += std::to_string(baseline.seeds[i]);
  }
  out += "\n# floorplans: ";
  for (size_t i = 0; i < baseline.floorplans.size(); ++i) {
    if (i > 0) out += ',';
    out += baseline.floorplans[i];
  }
  out += "\nfloorplan,estimator,block,statistic,value\n";
  for (const auto& v : baseline.values) {
    out += v.key.floorplan + "," + v.key.estimator + "," + v.key.block + "," + v.key.statistic +
           "," + analysis::JsonNumber(v.value) + "\n";
  }
  return out;
}

Result<Baseline> ParseBaseline(std::string_view text, const std::string& file) {
  Baseline b;
  bool have_schema = false, have_seeds = false, have_floorplans = false, have_header = false;
  int line_no = 0;
  size_t start = 0;
  while (start < text.size()) {
    size_t end = text.find('\n', start);
    if (end == std::string_view::npos) end = text.size();
    std::string_view line = text.substr(start, end - start);
    start = end + 1;
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    if (line.empty()) continue;
    if (line.front() == '#') {
      std::string_view body = line.substr(1);
      while (!body.empty() && body.front() == ' ') body.remove_prefix(1);
      if (line_no == 1) {
        if (body != kBaselineSchema)
          return MakeError(file, line_no, "expected the schema line '# " + std::string(kBaselineSchema) +
                                              "', got '" + std::string(line) + "'");
        have_schema = true;
      } else if (body.starts_with("seeds:")) {
        std::string_view list = body.substr(6);
        while (!list.empty() && list.front() == ' ') list.remove_prefix(1);
        for (const auto& item : SplitChar(list, ',')) {
          auto v = ParseU64(item);
          if (!v) return MakeError(file, line_no, "seeds: '" + item + "' is not an unsigned integer");
          b.seeds.push_back(*v);
        }
        have_seeds = true;
      } else if (body.starts_with("floorplans:")) {
        std::string_view list = body.substr(11);
        while (!list.empty() && list.front() == ' ') list.remove_prefix(1);
        for (const auto& item : SplitChar(list, ',')) {
          if (item.empty()) return MakeError(file, line_no, "floorplans: empty item");
          b.floorplans.push_back(item);
        }
        have_floorplans = true;
      }
      continue;
    }
    if (!have_schema) return MakeError(file, 1, "missing the schema line '# " + std::string(kBaselineSchema) + "'");
    if (!have_header) {
      if (line != "floorplan,estimator,block,statistic,value")
        return MakeError(file, line_no,
                         "expected the header 'floorplan,estimator,block,statistic,value', got '" +
                             std::string(line) + "'");
      have_header = true;
      continue;
    }
    const auto cells = SplitChar(line, ',');
    if (cells.size() != 5)
      return MakeError(file, line_no, "expected 5 comma-separated cells, got " + std::to_string(cells.size()));
    for (size_t i = 0; i < 4; ++i)
      if (cells[i].empty()) return MakeError(file, line_no, "empty cell " + std::to_string(i + 1));
    auto v = ParseDouble(cells[4]);
    if (!v) return MakeError(file, line_no, "value '" + cells[4] + "' is not a finite number or null");
    StatKey key{cells[0], cells[1], cells[2], cells[3]};
    for (const auto& existing : b.values)
      if (existing.key == key) return MakeError(file, line_no, "duplicate statistic " + key.ToString());
    b.values.push_back({std::move(key), *v});
  }
  if (!have_schema) return MakeError(file, 0, "empty baseline file");
  if (!have_seeds || b.seeds.empty()) return MakeError(file, 0, "missing '# seeds: ...' line");
  if (!have_floorplans || b.floorplans.empty()) return MakeError(file, 0, "missing '# floorplans: ...' line");
  if (!have_header) return MakeError(file, 0, "missing the header line");
  return b;
}

Result<Baseline> ReadBaselineFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return MakeError(path, 0, "cannot open baseline file");
  std::stringstream ss;
  ss << in.rdbuf();
  return ParseBaseline(ss.str(), path);
}

Status WriteBaselineFile(const std::string& path, const Baseline& baseline) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) return MakeError(tmp, 0, "cannot create file");
    const std::string text = FormatBaseline(baseline);
    out.write(text.data(), static_cast<std::streamsize>(text.size()));
    out.close();
    if (!out) return MakeError(tmp, 0, "write failed");
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) return MakeError(path, 0, "cannot rename " + tmp + ": " + ec.message());
  return Status::Ok();
}

// ---- tolerances ----------------------------------------------------------------

double Tolerance::Allowed(double old_value) const {
  return abs + rel * (std::isfinite(old_value) ? std::abs(old_value) : 0.0);
}

Tolerance ToleranceFor(std::string_view s) {
  // Counts: one AP or test point may flip across a threshold (min_spread_m,
  // the degeneracy test) under a floating-point reassociation.
  if (IsCountStat(s)) return {1.0, 0.0};
  // Central statistics move little when one point moves.
  if (s == "mean_m" || s == "median_m" || s == "rmse_m") return {0.01, 0.01};
  if (s == "std_m" || s == "p75_m") return {0.02, 0.02};
  // Tails rest on a handful of points (P95 of 33 fixes is between the 31st and
  // 32nd), so one AP fit landing in another local minimum moves them a lot.
  if (s == "p90_m" || s == "p95_m") return {0.05, 0.03};
  if (s == "max_m") return {0.10, 0.10};
  return {0.0, 0.0};  // unknown statistic: exact
}

bool HigherIsBetter(std::string_view s) { return s == "count"; }

const char* ToString(Verdict v) {
  switch (v) {
    case Verdict::kUnchanged: return "unchanged";
    case Verdict::kWithin: return "within";
    case Verdict::kRegressed: return "REGRESSED";
    case Verdict::kImproved: return "IMPROVED";
    case Verdict::kMissing: return "MISSING";
    case Verdict::kNew: return "NEW";
  }
  return "?";
}

Row Judge(const StatKey& key, double old_value, double new_value) {
  Row row;
  row.key = key;
  row.old_value = old_value;
  row.new_value = new_value;
  row.tolerance = ToleranceFor(key.statistic).Allowed(old_value);
  const bool old_ok = std::isfinite(old_value), new_ok = std::isfinite(new_value);
  if (!old_ok || !new_ok) {
    row.delta = kNaN;
    row.verdict = old_ok == new_ok ? Verdict::kUnchanged
                  : old_ok         ? Verdict::kRegressed  // became undefined: no errors left
                                   : Verdict::kImproved;
    return row;
  }
  row.delta = new_value - old_value;
  if (row.delta == 0.0) {
    row.verdict = Verdict::kUnchanged;
  } else if (std::abs(row.delta) <= row.tolerance) {
    row.verdict = Verdict::kWithin;
  } else {
    const bool better = HigherIsBetter(key.statistic) ? row.delta > 0 : row.delta < 0;
    row.verdict = better ? Verdict::kImproved : Verdict::kRegressed;
  }
  return row;
}

GateResult Compare(const Baseline& baseline, const Baseline& current) {
  GateResult result;
  std::vector<bool> matched(current.values.size(), false);
  for (const auto& old : baseline.values) {
    size_t i = 0;
    while (i < current.values.size() && !(current.values[i].key == old.key)) ++i;
    if (i == current.values.size()) {
      Row row = Judge(old.key, old.value, kNaN);
      row.delta = kNaN;
      row.verdict = Verdict::kMissing;
      result.rows.push_back(row);
      continue;
    }
    matched[i] = true;
    result.rows.push_back(Judge(old.key, old.value, current.values[i].value));
  }
  for (size_t i = 0; i < current.values.size(); ++i) {
    if (matched[i]) continue;
    Row row = Judge(current.values[i].key, kNaN, current.values[i].value);
    row.delta = kNaN;
    row.verdict = Verdict::kNew;
    result.rows.push_back(row);
  }
  for (const auto& r : result.rows) {
    switch (r.verdict) {
      case Verdict::kUnchanged: ++result.unchanged; break;
      case Verdict::kWithin: ++result.within; break;
      case Verdict::kRegressed: ++result.regressed; break;
      case Verdict::kImproved: ++result.improved; break;
      case Verdict::kMissing: ++result.missing; break;
      case Verdict::kNew: ++result.added; break;
    }
  }
  return result;
}

// ---- measuring -----------------------------------------------------------------

Result<Baseline> Measure(const est::Registry& registry, const GateOptions& options) {
  if (options.floorplans.empty() || options.seeds.empty()) {
    return MakeError("", 0, "the gate needs at least one floorplan and one seed");
  }
  std::vector<sim::Scenario> scenarios;
  for (const auto& f : options.floorplans) {
    auto s = sim::LoadScenarioFile(options.scenario_dir + "/" + f + ".yaml");
    if (!s.ok()) return s.error();
    scenarios.push_back(std::move(s).value());
  }
  // Default parameters; a scenario's `estimators:` section selects and
  // configures them as in `peeploc paper`.
  const EstimatorSelection selection;
  if (auto s = CheckSelection(registry, scenarios, selection); !s.ok()) return s.error();
  const size_t n_seeds = options.seeds.size();
  const std::vector<RunTask> tasks = ScenarioSeedTasks(scenarios.size(), options.seeds);
  std::vector<analysis::RunErrors> runs(tasks.size());
  RunLoopOptions loop;
  loop.threads = options.threads;
  loop.estimators = selection;
  // Every run is seeded by (scenario, seed) alone and kept by task index, so
  // the result is the same whatever the thread count.
  auto status = RunScenarioSeeds(registry, scenarios, tasks, loop, [&](size_t i, ScenarioRun& run) {
    runs[i] = std::move(run.evaluation.errors);
    runs[i].seed = tasks[i].seed;
    return Status::Ok();
  });
  if (!status.ok()) return status.error();

  Baseline b;
  b.seeds = options.seeds;
  b.floorplans = options.floorplans;
  Group pooled;
  pooled.key = std::string(kPooled);
  for (size_t f = 0; f < scenarios.size(); ++f) {
    Group g;
    g.key = options.floorplans[f];
    for (size_t s = 0; s < n_seeds; ++s) {
      g.Add(runs[f * n_seeds + s]);
      pooled.Add(runs[f * n_seeds + s]);
    }
    g.Emit(b.values);
  }
  pooled.Emit(b.values);
  return b;
}

// ---- output ----------------------------------------------------------------------

std::string GateTable(const GateResult& result, bool all_rows) {
  std::string out;
  char line[256];
  std::snprintf(line, sizeof line, "%-40s %11s %11s %10s %9s  %s\n", "statistic", "old", "new",
                "delta", "tol", "verdict");
  bool any = false;
  for (const auto& r : result.rows) {
    if (!all_rows && r.verdict == Verdict::kUnchanged) continue;
    if (!any) out += line;
    any = true;
    char row[512];
    std::snprintf(row, sizeof row, "%-40s %11s %11s %10s %9s  %s\n", r.key.ToString().c_str(),
                  FormatValue(r.key, r.old_value).c_str(), FormatValue(r.key, r.new_value).c_str(),
                  FormatDelta(r.key, r.delta).c_str(), FormatValue(r.key, r.tolerance).c_str(),
                  ToString(r.verdict));
    out += row;
  }
  if (!any) out += "no statistic moved\n";
  std::snprintf(line, sizeof line,
                "%zu statistics: %d unchanged, %d within tolerance, %d regressed, %d improved, "
                "%d missing, %d new: %s\n",
                result.rows.size(), result.unchanged, result.within, result.regressed,
                result.improved, result.missing, result.added, result.passed() ? "PASS" : "FAIL");
  out += line;
  if (result.added > 0) {
    // NEW rows are not gated (gate.h): say how they become so.
    out += std::to_string(result.added) +
           " new statistic(s) not in the baseline, not gated: record them on purpose with "
           "`peeploc check --update-baseline`\n";
  }
  return out;
}

std::string GateJson(const GateResult& result, const Baseline& current,
                     const std::string& baseline_file) {
  analysis::JsonWriter w;
  w.BeginObject();
  w.Key("schema").String(kCheckSchema);
  w.Key("baseline").String(baseline_file);
  w.Key("seeds").BeginArray();
  for (uint64_t s : current.seeds) w.UInt(s);
  w.EndArray();
  w.Key("floorplans").BeginArray();
  for (const auto& f : current.floorplans) w.String(f);
  w.EndArray();
  w.Key("passed").Bool(result.passed());
  w.Key("summary").BeginObject();
  w.Key("unchanged").Int(result.unchanged);
  w.Key("within").Int(result.within);
  w.Key("regressed").Int(result.regressed);
  w.Key("improved").Int(result.improved);
  w.Key("missing").Int(result.missing);
  w.Key("new").Int(result.added);
  w.EndObject();
  // Rows keyed by statistic ("A/peeploc/client/median_m"), in baseline order.
  w.Key("rows").BeginObject();
  for (const auto& row : result.rows) {
    w.Key(row.key.ToString()).BeginObject();
    w.Key("old").Number(row.old_value);
    w.Key("new").Number(row.new_value);
    w.Key("delta").Number(row.delta);
    w.Key("tolerance").Number(row.tolerance);
    w.Key("verdict").String(ToString(row.verdict));
    w.EndObject();
  }
  w.EndObject();
  // The gate runs every registered estimator with its defaults: no per-run
  // parameters to list.
  analysis::WriteProvenance(w, {});
  w.EndObject();
  return w.str();
}

}  // namespace peeploc::eval::gate
