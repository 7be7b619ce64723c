// Per-point errors of a sweep (errors.h).
#include "peeploc/sweep/errors.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <sstream>

#include "peeploc/eval/blocks.h"

namespace peeploc::sweep {
namespace {

constexpr const char* kErrorsTag = "errors";

// The block's index in eval::StatBlocks(), or kNumStatBlocks.
size_t BlockIndex(const std::string& name) {
  const auto& blocks = eval::StatBlocks();
  for (size_t b = 0; b < blocks.size(); ++b)
    if (blocks[b].name == name) return b;
  return blocks.size();
}

}  // namespace

void AttachErrors(RunResult& run, const analysis::RunErrors& errors) {
  run.errors_m.clear();
  for (const auto& e : errors.estimators) {
    std::array<std::vector<double>, eval::kNumStatBlocks> per_block;
    // Without truth the error lists are empty (analysis/report.h): nothing is kept.
    for (size_t b = 0; b < eval::kNumStatBlocks; ++b)
      if (errors.has_truth && eval::StatBlocks()[b].present(e)) per_block[b] = eval::StatBlocks()[b].errors_m(e);
    run.errors_m.push_back(std::move(per_block));
  }
  run.has_errors = true;
}

void AppendErrorsText(const RunResult& run, std::string& out) {
  if (!run.has_errors) return;
  out += kErrorsTag;
  out += '\n';
  for (const auto& per_block : run.errors_m) {
    for (size_t b = 0; b < eval::kNumStatBlocks; ++b) {
      out += eval::StatBlocks()[b].name;
      out += ' ';
      out += std::to_string(per_block[b].size());
      for (double v : per_block[b]) {
        char buf[64];
        std::snprintf(buf, sizeof(buf), " %a", v);
        out += buf;
      }
      out += '\n';
    }
  }
}

Status ParseErrorsText(std::istream& in, std::string& line, RunResult& run, const std::string& file) {
  if (line != kErrorsTag) return Status::Ok();
  auto bad = [&](const std::string& what) { return MakeError("malformed part file: " + what, "", file); };
  run.errors_m.assign(run.rows.size(), {});
  for (size_t row = 0; row < run.rows.size(); ++row) {
    for (size_t b = 0; b < eval::kNumStatBlocks; ++b) {
      if (!std::getline(in, line)) return bad("truncated errors section");
      std::istringstream ls(line);
      std::string block, tok;
      long long n = -1;
      ls >> block >> n;
      if (block != eval::StatBlocks()[b].name || n < 0)
        return bad("bad errors line for " + run.rows[row].estimator + " (expected block " +
                   std::string(eval::StatBlocks()[b].name) + ")");
      auto& values = run.errors_m[row][b];
      while (ls >> tok) {
        char* end = nullptr;
        const double v = std::strtod(tok.c_str(), &end);
        if (end == tok.c_str() || *end != '\0') return bad("bad number '" + tok + "'");
        values.push_back(v);
      }
      if (static_cast<long long>(values.size()) != n) return bad("errors line count differs");
    }
  }
  run.has_errors = true;
  if (!std::getline(in, line)) line.clear();
  return Status::Ok();
}

Status WriteErrorsGroup(io::H5Writer& w, const std::string& path, std::span<const RunResult> runs) {
  const RunResult* with = nullptr;
  const RunResult* without = nullptr;
  for (const auto& r : runs) {
    if (r.has_errors && !with) with = &r;
    if (!r.has_errors && !without) without = &r;
  }
  if (!with) return Status::Ok();
  if (without)
    return MakeError("run " + std::to_string(with->run) + " keeps per-point errors and run " +
                         std::to_string(without->run) +
                         " does not: sweep every shard with --keep-errors or none",
                     "", path);
  std::vector<int64_t> run;
  std::vector<std::string> estimator, block;
  std::vector<double> error_m;
  for (const auto& r : runs) {
    if (r.errors_m.size() != r.rows.size())
      return MakeError("run " + std::to_string(r.run) + ": errors of " +
                           std::to_string(r.errors_m.size()) + " rows for " +
                           std::to_string(r.rows.size()) + " estimators",
                       "", path);
    for (size_t i = 0; i < r.rows.size(); ++i) {
      for (size_t b = 0; b < eval::kNumStatBlocks; ++b) {
        for (double v : r.errors_m[i][b]) {
          run.push_back(r.run);
          estimator.push_back(r.rows[i].estimator);
          block.emplace_back(eval::StatBlocks()[b].name);
          error_m.push_back(v);
        }
      }
    }
  }
  if (auto s = w.CreateGroup("/errors"); !s.ok()) return s;
  if (auto s = w.WriteColumn("/errors", "run", std::span<const int64_t>(run), ""); !s.ok()) return s;
  if (auto s = w.WriteColumn("/errors", "estimator", estimator, ""); !s.ok()) return s;
  if (auto s = w.WriteColumn("/errors", "block", block, ""); !s.ok()) return s;
  return w.WriteColumn("/errors", "error_m", std::span<const double>(error_m), "m");
}

Status ReadErrorsGroup(const io::H5Reader& r, std::vector<RunResult>& runs) {
  if (!r.HasGroup("/errors")) return Status::Ok();
  auto run_r = r.ReadColumn<int64_t>("/errors/run");
  if (!run_r.ok()) return run_r.error();
  auto estimator_r = r.ReadColumn<std::string>("/errors/estimator");
  if (!estimator_r.ok()) return estimator_r.error();
  auto block_r = r.ReadColumn<std::string>("/errors/block");
  if (!block_r.ok()) return block_r.error();
  auto error_r = r.ReadColumn<double>("/errors/error_m");
  if (!error_r.ok()) return error_r.error();
  const std::vector<int64_t>& run = run_r.value();
  const std::vector<std::string>& estimator = estimator_r.value();
  const std::vector<std::string>& block = block_r.value();
  const std::vector<double>& error_m = error_r.value();
  const size_t n = run.size();
  if (estimator.size() != n || block.size() != n || error_m.size() != n)
    return r.MakeError("/errors", "columns of different lengths");
  std::map<int64_t, size_t> index;
  for (size_t i = 0; i < runs.size(); ++i) {
    index[runs[i].run] = i;
    runs[i].errors_m.assign(runs[i].rows.size(), {});
    runs[i].has_errors = true;
  }
  for (size_t k = 0; k < n; ++k) {
    const auto it = index.find(run[k]);
    if (it == index.end())
      return r.MakeError("/errors/run", "row " + std::to_string(k) + ": run " +
                                            std::to_string(run[k]) + " is not in /runs");
    RunResult& rr = runs[it->second];
    size_t row = 0;
    while (row < rr.rows.size() && rr.rows[row].estimator != estimator[k]) ++row;
    const size_t b = BlockIndex(block[k]);
    if (row == rr.rows.size() || b == eval::kNumStatBlocks)
      return r.MakeError("/errors", "row " + std::to_string(k) + ": no estimator '" + estimator[k] +
                                        "' / block '" + block[k] + "' in run " +
                                        std::to_string(rr.run));
    rr.errors_m[row][b].push_back(error_m[k]);
  }
  return Status::Ok();
}

Status MatchKeptErrors(std::vector<RunResult>& runs, bool keep) {
  for (auto& r : runs) {
    if (keep && !r.has_errors) {
      return MakeError("run " + std::to_string(r.run) +
                       " was resumed from a part written without --keep-errors; rerun without --resume");
    }
    if (!keep) {
      r.has_errors = false;
      r.errors_m.clear();
    }
  }
  return Status::Ok();
}

}  // namespace peeploc::sweep
