// Part files, sweep.h5, CSV and merging (layout in table.h and docs/sweeps.md).
#include "peeploc/sweep/table.h"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>
#include <tuple>

#include "peeploc/core/provenance.h"
#include "peeploc/io/h5.h"
#include "peeploc/io/provenance.h"
#include "peeploc/sweep/errors.h"

namespace peeploc::sweep {
namespace {

constexpr const char* kPartSchema = "peeploc-sweep-part/1";

Error FileError(const std::string& file, const std::string& message) {
  Error e;
  e.file = file;
  e.message = message;
  return e;
}

std::string Join(const std::vector<std::string>& items, const char* sep) {
  std::string out;
  for (size_t i = 0; i < items.size(); ++i) out += (i ? sep : "") + items[i];
  return out;
}

std::string HexDouble(double v) {
  if (std::isnan(v)) return "nan";
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%a", v);
  return buf;
}

bool ParseDouble(const std::string& s, double& out) {
  if (s == "nan") {
    out = std::nan("");
    return true;
  }
  char* end = nullptr;
  out = std::strtod(s.c_str(), &end);
  return end != s.c_str() && *end == '\0';
}

bool ParseInt(const std::string& s, int64_t& out) {
  auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), out);
  return ec == std::errc() && ptr == s.data() + s.size();
}

// Shortest text that reads back to the same double; "nan" for NaN.
std::string CsvNumber(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char buf[64];
  auto r = std::to_chars(buf, buf + sizeof(buf), v);
  return std::string(buf, r.ptr);
}

std::string CsvQuote(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) {
    if (c == '"') out += "\"\"";
    else out += c;
  }
  return out + "\"";
}

void StatsFromValues(const std::vector<double>& v, size_t offset, analysis::ErrorStats& s) {
  size_t i = offset;
  for (const auto& f : analysis::StatFields()) {
    if (f.kind == analysis::StatKind::kCount) s.*f.count_member = static_cast<int64_t>(v[i]);
    else s.*f.metres_member = v[i];
    ++i;
  }
  s.has_errors = s.count > 0;
}

// "<block>_<statistic>": the /runs and CSV column of one statistic of a block.
std::string ColumnName(const eval::StatBlock& block, const analysis::StatField& field) {
  return std::string(block.name) + "_" + std::string(analysis::StatName(field, block.ap_names));
}

}  // namespace

bool ParamIsNumeric(const SweepPlan& plan, size_t i) {
  if (plan.points.empty()) return false;
  for (const auto& p : plan.points) {
    const std::string& s = p.values[i];
    double v = 0.0;
    auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
    if (s.empty() || ec != std::errc() || ptr != s.data() + s.size() || !std::isfinite(v)) return false;
  }
  return true;
}

// ---- part files ----------------------------------------------------------------

std::string SerializeRun(const RunResult& run, const std::string& fingerprint) {
  std::string out = std::string(kPartSchema) + "\nfingerprint " + fingerprint + "\n";
  out += "run " + std::to_string(run.run) + " " + std::to_string(run.point) + " " +
         std::to_string(run.replicate) + " " + std::to_string(run.seed) + "\n";
  out += "rows " + std::to_string(run.rows.size()) + "\n";
  for (const auto& row : run.rows) {
    out += row.estimator;
    for (const analysis::ErrorStats& s : row.blocks) {
      for (const auto& f : analysis::StatFields()) {
        out += ' ';
        out += f.kind == analysis::StatKind::kCount ? std::to_string(s.*f.count_member)
                                                    : HexDouble(s.*f.metres_member);
      }
    }
    out += '\n';
  }
  AppendErrorsText(run, out);  // nothing without --keep-errors
  out += "end\n";
  return out;
}

Result<RunResult> ParseRun(const std::string& text, const std::string& file,
                           const std::string& fingerprint) {
  std::istringstream in(text);
  std::string line;
  auto bad = [&](const std::string& what) { return FileError(file, "malformed part file: " + what); };
  if (!std::getline(in, line) || line != kPartSchema) return bad("expected " + std::string(kPartSchema));
  if (!std::getline(in, line) || line.rfind("fingerprint ", 0) != 0) return bad("no fingerprint");
  if (line.substr(12) != fingerprint)
    return FileError(file, "part file of another sweep (fingerprint " + line.substr(12) + ", expected " +
                               fingerprint + "); remove the .parts directory or run without --resume");
  RunResult r;
  {
    if (!std::getline(in, line)) return bad("no run line");
    std::istringstream ls(line);
    std::string tag, a, b, c, d;
    ls >> tag >> a >> b >> c >> d;
    int64_t seed = 0;
    if (tag != "run" || !ParseInt(a, r.run) || !ParseInt(b, r.point) || !ParseInt(c, r.replicate) ||
        !ParseInt(d, seed))
      return bad("bad run line");
    r.seed = static_cast<uint64_t>(seed);
  }
  int64_t n = 0;
  if (!std::getline(in, line) || line.rfind("rows ", 0) != 0 || !ParseInt(line.substr(5), n) || n < 0)
    return bad("bad rows line");
  constexpr size_t kValues = eval::kNumStatBlocks * analysis::kNumStatFields;
  for (int64_t i = 0; i < n; ++i) {
    if (!std::getline(in, line)) return bad("truncated");
    std::istringstream ls(line);
    EstimatorRow row;
    ls >> row.estimator;
    std::vector<double> v;
    std::string tok;
    while (ls >> tok) {
      double x = 0.0;
      if (!ParseDouble(tok, x)) return bad("bad number '" + tok + "'");
      v.push_back(x);
    }
    if (row.estimator.empty() || v.size() != kValues) return bad("bad estimator row");
    for (size_t b = 0; b < eval::kNumStatBlocks; ++b)
      StatsFromValues(v, b * analysis::kNumStatFields, row.blocks[b]);
    r.rows.push_back(std::move(row));
  }
  if (!std::getline(in, line)) return bad("truncated (no end marker)");
  if (auto kept = ParseErrorsText(in, line, r, file); !kept.ok()) return kept.error();
  if (line != "end") return bad("truncated (no end marker)");
  return r;
}

// ---- sweep.h5 --------------------------------------------------------------------

namespace {

// /point_estimators (point, label, estimator: one row per point and estimator,
// in run order) and /point_params (point, label, param, value: one row per
// declared parameter, by point, estimator, then parameter name), written when
// the plan was resolved against a registry (always, from `peeploc sweep`).
Status WritePointEstimators(io::H5Writer& w, const SweepPlan& plan) {
  std::vector<int64_t> e_point, p_point;
  std::vector<std::string> e_label, e_estimator, p_label, p_param, p_value;
  for (size_t p = 0; p < plan.points.size(); ++p) {
    for (const ResolvedEstimator& e : plan.points[p].estimators) {
      e_point.push_back(static_cast<int64_t>(p));
      e_label.push_back(e.label);
      e_estimator.push_back(e.estimator);
      for (const auto& [param, value] : e.params) {
        p_point.push_back(static_cast<int64_t>(p));
        p_label.push_back(e.label);
        p_param.push_back(param);
        p_value.push_back(value);
      }
    }
  }
  if (e_point.empty()) return Status::Ok();
  for (const auto& [group, points, label] :
       {std::tuple{"/point_estimators", &e_point, &e_label}, std::tuple{"/point_params", &p_point, &p_label}}) {
    if (Status s = w.CreateGroup(group); !s.ok()) return s;
    if (Status s = w.WriteColumn(group, "point", std::span<const int64_t>(*points), ""); !s.ok()) return s;
    if (Status s = w.WriteColumn(group, "label", *label, ""); !s.ok()) return s;
  }
  if (Status s = w.WriteColumn("/point_estimators", "estimator", e_estimator, ""); !s.ok()) return s;
  if (Status s = w.WriteColumn("/point_params", "param", p_param, ""); !s.ok()) return s;
  return w.WriteColumn("/point_params", "value", p_value, "");
}

// Reads them back into plan->points (a file without them, written before
// sweep.h5 recorded them, leaves every point's list empty).
Status ReadPointEstimators(const io::H5Reader& r, SweepPlan* plan) {
  if (!r.HasGroup("/point_estimators")) return Status::Ok();
  const int64_t n_points = static_cast<int64_t>(plan->points.size());
  auto e_point = r.ReadColumn<int64_t>("/point_estimators/point");
  auto e_label = r.ReadColumn<std::string>("/point_estimators/label");
  auto e_estimator = r.ReadColumn<std::string>("/point_estimators/estimator");
  auto p_point = r.ReadColumn<int64_t>("/point_params/point");
  auto p_label = r.ReadColumn<std::string>("/point_params/label");
  auto p_param = r.ReadColumn<std::string>("/point_params/param");
  auto p_value = r.ReadColumn<std::string>("/point_params/value");
  if (!e_point.ok()) return e_point.error();
  if (!p_point.ok()) return p_point.error();
  for (const auto* column : {&e_label, &e_estimator, &p_label, &p_param, &p_value})
    if (!column->ok()) return column->error();
  if (e_label->size() != e_point->size() || e_estimator->size() != e_point->size())
    return r.MakeError("/point_estimators", "columns of different lengths");
  if (p_label->size() != p_point->size() || p_param->size() != p_point->size() ||
      p_value->size() != p_point->size())
    return r.MakeError("/point_params", "columns of different lengths");
  for (size_t i = 0; i < e_point->size(); ++i) {
    const int64_t p = e_point.value()[i];
    if (p < 0 || p >= n_points)
      return r.MakeError("/point_estimators/point", "row " + std::to_string(i) + ": point " +
                                                        std::to_string(p) + " out of range");
    plan->points[static_cast<size_t>(p)].estimators.push_back({e_label.value()[i], e_estimator.value()[i], {}});
  }
  for (size_t i = 0; i < p_point->size(); ++i) {
    const int64_t p = p_point.value()[i];
    ResolvedEstimator* owner = nullptr;
    if (p >= 0 && p < n_points)
      for (ResolvedEstimator& e : plan->points[static_cast<size_t>(p)].estimators)
        if (e.label == p_label.value()[i]) owner = &e;
    if (owner == nullptr)
      return r.MakeError("/point_params", "row " + std::to_string(i) + ": no estimator \"" +
                                              p_label.value()[i] + "\" at point " + std::to_string(p) +
                                              " in /point_estimators");
    owner->params[p_param.value()[i]] = p_value.value()[i];
  }
  return Status::Ok();
}

}  // namespace

Status WriteSweepH5(const std::string& path, const SweepPlan& plan, std::span<const RunResult> runs,
                    int64_t shard_index, int64_t shard_count) {
  for (size_t i = 1; i < runs.size(); ++i)
    if (runs[i].run <= runs[i - 1].run) return FileError(path, "runs are not in run order");
  auto created = io::H5Writer::Create(path);
  if (!created.ok()) return created.error();
  io::H5Writer& w = created.value();
#define PEEPLOC_TRY(expr)              \
  do {                                 \
    Status status_ = (expr);           \
    if (!status_.ok()) return status_; \
  } while (0)
  PEEPLOC_TRY(w.SetStringAttribute("/", "schema", kSweepSchema));
  PEEPLOC_TRY(w.SetInt64Attribute("/", "schema_version", kSweepSchemaVersion));
  // Provenance of the process writing the file (the sweep, or the merge of
  // its shards); readers ignore it, so the byte-identity across threads,
  // ranks and shards holds for everything else (docs/hdf5-schema.md).
  PEEPLOC_TRY(io::WriteProvenance(w, "/", CurrentProvenance()));
  PEEPLOC_TRY(w.SetStringAttribute("/", "name", plan.name));
  PEEPLOC_TRY(w.SetStringAttribute("/", "spec", plan.spec_text));
  PEEPLOC_TRY(w.SetStringAttribute("/", "fingerprint", plan.fingerprint));
  PEEPLOC_TRY(w.SetStringAttribute("/", "estimators", Join(plan.estimators, ",")));
  PEEPLOC_TRY(w.SetUint64Attribute("/", "base_seed", plan.base_seed));
  PEEPLOC_TRY(w.SetInt64Attribute("/", "replicates", plan.replicates));
  PEEPLOC_TRY(w.SetInt64Attribute("/", "num_points", static_cast<int64_t>(plan.points.size())));
  PEEPLOC_TRY(w.SetInt64Attribute("/", "num_runs", plan.num_runs()));
  PEEPLOC_TRY(w.SetInt64Attribute("/", "shard_index", shard_index));
  PEEPLOC_TRY(w.SetInt64Attribute("/", "shard_count", shard_count));

  // /params
  std::vector<uint8_t> numeric;
  for (size_t i = 0; i < plan.params.size(); ++i) numeric.push_back(ParamIsNumeric(plan, i) ? 1 : 0);
  PEEPLOC_TRY(w.CreateGroup("/params"));
  PEEPLOC_TRY(w.WriteColumn("/params", "name", plan.params, ""));
  PEEPLOC_TRY(w.WriteColumn("/params", "numeric", std::span<const uint8_t>(numeric), ""));

  // /points
  std::vector<int64_t> point_index;
  std::vector<std::string> scenario;
  for (size_t p = 0; p < plan.points.size(); ++p) {
    point_index.push_back(static_cast<int64_t>(p));
    scenario.push_back(plan.points[p].scenario_text);
  }
  PEEPLOC_TRY(w.CreateGroup("/points"));
  PEEPLOC_TRY(w.WriteColumn("/points", "point", std::span<const int64_t>(point_index), ""));
  PEEPLOC_TRY(w.WriteColumn("/points", "scenario", scenario, ""));
  for (size_t i = 0; i < plan.params.size(); ++i) {
    std::vector<std::string> values;
    for (const auto& p : plan.points) values.push_back(p.values[i]);
    PEEPLOC_TRY(w.WriteColumn("/points", plan.params[i], values, ""));
  }

  PEEPLOC_TRY(WritePointEstimators(w, plan));

  // /runs
  std::vector<int64_t> run, point, replicate, seed;
  std::vector<std::string> estimator;
  std::vector<std::vector<double>> param_num(plan.params.size());
  std::vector<std::vector<std::string>> param_text(plan.params.size());
  const auto& fields = analysis::StatFields();
  std::vector<std::vector<int64_t>> counts(2 * fields.size());
  std::vector<std::vector<double>> metres(2 * fields.size());
  for (const auto& r : runs) {
    if (r.point < 0 || r.point >= static_cast<int64_t>(plan.points.size()))
      return FileError(path, "run " + std::to_string(r.run) + ": point out of range");
    for (const auto& row : r.rows) {
      run.push_back(r.run);
      point.push_back(r.point);
      replicate.push_back(r.replicate);
      seed.push_back(static_cast<int64_t>(r.seed));
      estimator.push_back(row.estimator);
      for (size_t i = 0; i < plan.params.size(); ++i) {
        const std::string& v = plan.points[static_cast<size_t>(r.point)].values[i];
        if (numeric[i]) param_num[i].push_back(std::strtod(v.c_str(), nullptr));
        else param_text[i].push_back(v);
      }
      for (size_t b = 0; b < eval::kNumStatBlocks; ++b) {
        const analysis::ErrorStats& s = row.blocks[b];
        for (size_t f = 0; f < fields.size(); ++f) {
          if (fields[f].kind == analysis::StatKind::kCount)
            counts[b * fields.size() + f].push_back(s.*fields[f].count_member);
          else
            metres[b * fields.size() + f].push_back(s.*fields[f].metres_member);
        }
      }
    }
  }
  PEEPLOC_TRY(w.CreateGroup("/runs"));
  PEEPLOC_TRY(w.WriteColumn("/runs", "run", std::span<const int64_t>(run), ""));
  PEEPLOC_TRY(w.WriteColumn("/runs", "point", std::span<const int64_t>(point), ""));
  PEEPLOC_TRY(w.WriteColumn("/runs", "replicate", std::span<const int64_t>(replicate), ""));
  PEEPLOC_TRY(w.WriteColumn("/runs", "seed", std::span<const int64_t>(seed), ""));
  PEEPLOC_TRY(w.WriteColumn("/runs", "estimator", estimator, ""));
  for (size_t i = 0; i < plan.params.size(); ++i) {
    if (numeric[i]) PEEPLOC_TRY(w.WriteColumn("/runs", plan.params[i], std::span<const double>(param_num[i]), ""));
    else PEEPLOC_TRY(w.WriteColumn("/runs", plan.params[i], param_text[i], ""));
  }
  for (size_t b = 0; b < eval::kNumStatBlocks; ++b) {
    for (size_t f = 0; f < fields.size(); ++f) {
      const std::string name = ColumnName(eval::StatBlocks()[b], fields[f]);
      const size_t k = b * fields.size() + f;
      if (fields[f].kind == analysis::StatKind::kCount)
        PEEPLOC_TRY(w.WriteColumn("/runs", name, std::span<const int64_t>(counts[k]), "1"));
      else
        PEEPLOC_TRY(w.WriteColumn("/runs", name, std::span<const double>(metres[k]), "m"));
    }
  }
  PEEPLOC_TRY(WriteErrorsGroup(w, path, runs));  // --keep-errors only
#undef PEEPLOC_TRY
  return w.Commit();
}

Result<SweepFile> ReadSweepH5(const std::string& path) {
  auto opened = io::H5Reader::Open(path);
  if (!opened.ok()) return opened.error();
  const io::H5Reader& r = opened.value();
  SweepFile out;
  SweepPlan& plan = out.plan;
#define PEEPLOC_READ(var, expr)          \
  auto var##_r = (expr);                 \
  if (!var##_r.ok()) return var##_r.error(); \
  auto var = std::move(var##_r).value()
  PEEPLOC_READ(schema, r.ReadStringAttribute("/", "schema"));
  if (schema != kSweepSchema)
    return r.MakeError("/", "attribute schema: expected " + std::string(kSweepSchema) + ", got " + schema);
  // Files from before schema_version existed are version 1.
  if (r.HasAttribute("/", "schema_version")) {
    PEEPLOC_READ(version, r.ReadInt64Attribute("/", "schema_version"));
    if (version != kSweepSchemaVersion)
      return r.MakeError("/", "schema_version " + std::to_string(version) + " is not supported (this build reads " +
                                  std::to_string(kSweepSchemaVersion) + ")");
  }
  PEEPLOC_READ(name, r.ReadStringAttribute("/", "name"));
  PEEPLOC_READ(spec, r.ReadStringAttribute("/", "spec"));
  PEEPLOC_READ(fingerprint, r.ReadStringAttribute("/", "fingerprint"));
  PEEPLOC_READ(estimators, r.ReadStringAttribute("/", "estimators"));
  PEEPLOC_READ(base_seed, r.ReadUint64Attribute("/", "base_seed"));
  PEEPLOC_READ(replicates, r.ReadInt64Attribute("/", "replicates"));
  PEEPLOC_READ(shard_index, r.ReadInt64Attribute("/", "shard_index"));
  PEEPLOC_READ(shard_count, r.ReadInt64Attribute("/", "shard_count"));
  PEEPLOC_READ(params, r.ReadColumn<std::string>("/params/name"));
  PEEPLOC_READ(scenarios, r.ReadColumn<std::string>("/points/scenario"));
  plan.name = name;
  plan.spec_text = spec;
  plan.base_seed = base_seed;
  plan.replicates = replicates;
  plan.params = params;
  if (!estimators.empty()) {  // entries in -e syntax: commas inside parentheses are theirs
    auto entries = eval::SplitEstimatorList("", estimators);
    if (!entries.ok()) return r.MakeError("/", "attribute estimators: " + entries.error().message);
    plan.estimators = std::move(entries).value();
  }
  plan.points.resize(scenarios.size());
  for (size_t p = 0; p < scenarios.size(); ++p) plan.points[p].scenario_text = scenarios[p];
  for (const auto& param : params) {
    PEEPLOC_READ(values, r.ReadColumn<std::string>("/points/" + param));
    if (values.size() != scenarios.size()) return r.MakeError("/points/" + param, "length differs from /points/scenario");
    for (size_t p = 0; p < values.size(); ++p) plan.points[p].values.push_back(values[p]);
  }
  if (Status s = ReadPointEstimators(r, &plan); !s.ok()) return s.error();
  plan.fingerprint = Fingerprint(plan);
  if (plan.fingerprint != fingerprint)
    return r.MakeError("/", "fingerprint " + fingerprint + " does not match the content (" + plan.fingerprint + ")");
  out.shard_index = shard_index;
  out.shard_count = shard_count;

  PEEPLOC_READ(run, r.ReadColumn<int64_t>("/runs/run"));
  PEEPLOC_READ(point, r.ReadColumn<int64_t>("/runs/point"));
  PEEPLOC_READ(replicate, r.ReadColumn<int64_t>("/runs/replicate"));
  PEEPLOC_READ(seed, r.ReadColumn<int64_t>("/runs/seed"));
  PEEPLOC_READ(estimator, r.ReadColumn<std::string>("/runs/estimator"));
  const auto& fields = analysis::StatFields();
  const size_t n = run.size();
  std::vector<std::vector<double>> cols;
  for (const eval::StatBlock& block : eval::StatBlocks()) {
    for (const auto& f : fields) {
      const std::string col = "/runs/" + ColumnName(block, f);
      if (f.kind == analysis::StatKind::kCount) {
        PEEPLOC_READ(v, r.ReadColumn<int64_t>(col));
        cols.emplace_back(v.begin(), v.end());
      } else {
        PEEPLOC_READ(v, r.ReadColumn<double>(col));
        cols.push_back(std::move(v));
      }
      if (cols.back().size() != n) return r.MakeError(col, "length differs from /runs/run");
    }
  }
  if (point.size() != n || replicate.size() != n || seed.size() != n || estimator.size() != n)
    return r.MakeError("/runs", "columns of different lengths");
  for (size_t i = 0; i < n; ++i) {
    if (out.runs.empty() || out.runs.back().run != run[i]) {
      RunResult rr;
      rr.run = run[i];
      rr.point = point[i];
      rr.replicate = replicate[i];
      rr.seed = static_cast<uint64_t>(seed[i]);
      out.runs.push_back(std::move(rr));
    }
    EstimatorRow row;
    row.estimator = estimator[i];
    std::vector<double> v;
    for (const auto& c : cols) v.push_back(c[i]);
    for (size_t b = 0; b < eval::kNumStatBlocks; ++b)
      StatsFromValues(v, b * analysis::kNumStatFields, row.blocks[b]);
    out.runs.back().rows.push_back(std::move(row));
  }
  if (auto kept = ReadErrorsGroup(r, out.runs); !kept.ok()) return kept.error();
#undef PEEPLOC_READ
  return out;
}

// ---- CSV ------------------------------------------------------------------------

Status WriteSweepCsv(const std::string& path, const SweepPlan& plan, std::span<const RunResult> runs) {
  std::string text = "run,point,replicate,seed,estimator";
  for (const auto& p : plan.params) {
    text += ',';
    text += CsvQuote(p);
  }
  const auto& fields = analysis::StatFields();
  for (const eval::StatBlock& block : eval::StatBlocks())
    for (const auto& f : fields) {
      text += ',';
      text += ColumnName(block, f);
    }
  text += '\n';
  std::vector<bool> numeric;
  for (size_t i = 0; i < plan.params.size(); ++i) numeric.push_back(ParamIsNumeric(plan, i));
  for (const auto& r : runs) {
    for (const auto& row : r.rows) {
      text += std::to_string(r.run) + "," + std::to_string(r.point) + "," + std::to_string(r.replicate) +
              "," + std::to_string(r.seed) + "," + CsvQuote(row.estimator);
      for (size_t i = 0; i < plan.params.size(); ++i) {
        const std::string& v = plan.points[static_cast<size_t>(r.point)].values[i];
        text += ',';
        text += numeric[i] ? CsvNumber(std::strtod(v.c_str(), nullptr)) : CsvQuote(v);
      }
      for (const analysis::ErrorStats& s : row.blocks)
        for (const auto& f : fields) {
          text += ',';
          text += f.kind == analysis::StatKind::kCount ? std::to_string(s.*f.count_member)
                                                       : CsvNumber(s.*f.metres_member);
        }
      text += '\n';
    }
  }
  const std::string tmp = path + ".tmp." + std::to_string(getpid());
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) return FileError(path, "cannot write CSV");
    out << text;
    if (!out.flush()) {
      std::remove(tmp.c_str());
      return FileError(path, "cannot write CSV");
    }
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    std::remove(tmp.c_str());
    return FileError(path, "cannot rename the temporary CSV into place");
  }
  return Status::Ok();
}

// ---- merge -----------------------------------------------------------------------

Result<SweepFile> MergeSweepFiles(const std::vector<std::string>& paths) {
  if (paths.empty()) return FileError("", "no shard files to merge");
  SweepFile merged;
  std::map<int64_t, RunResult> by_run;
  for (size_t i = 0; i < paths.size(); ++i) {
    auto f = ReadSweepH5(paths[i]);
    if (!f.ok()) return f.error();
    if (i == 0) {
      merged.plan = f->plan;
    } else if (f->plan.fingerprint != merged.plan.fingerprint) {
      return FileError(paths[i], "belongs to another sweep (fingerprint " + f->plan.fingerprint + ", " +
                                     paths[0] + " has " + merged.plan.fingerprint + ")");
    }
    for (auto& r : f->runs) {
      const int64_t id = r.run;
      if (!by_run.emplace(id, std::move(r)).second)
        return FileError(paths[i], "run " + std::to_string(id) + " is in more than one shard file");
    }
  }
  const int64_t n = merged.plan.num_runs();
  for (int64_t run = 0; run < n; ++run) {
    auto it = by_run.find(run);
    if (it == by_run.end())
      return FileError("", "merge: run " + std::to_string(run) + " of " + std::to_string(n) +
                               " is in none of the shard files (a shard missing?)");
    merged.runs.push_back(std::move(it->second));
  }
  if (static_cast<int64_t>(by_run.size()) != n) return FileError("", "merge: run index out of range");
  return merged;
}

}  // namespace peeploc::sweep
