// `peeploc sweep` and `peeploc merge`: parameter sweeps (docs/sweeps.md, issue 5).
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <string>
#include <vector>

#include "commands.h"
#include "peeploc/app/pipeline.h"
#include "peeploc/sim/scenario_loader.h"
#include "peeploc/sweep/errors.h"
#include "peeploc/sweep/runner.h"
#include "peeploc/sweep/spec.h"
#include "peeploc/sweep/table.h"
#ifdef PEEPLOC_WITH_MPI
#include "peeploc/sweep/mpi.h"
#endif

namespace peeploc::app {
namespace {

constexpr int kMaxShardFiles = 4096;

// Progress on stderr: a \r-updated line on a terminal, a plain line every ~10%
// (and at the end) otherwise, nothing with --quiet.
class Progress {
 public:
  Progress(bool quiet, const char* label) : quiet_(quiet), tty_(isatty(fileno(stderr)) != 0), label_(label) {}
  void Report(int64_t done, int64_t total, int64_t resumed) {
    if (quiet_) return;
    const auto now = std::chrono::steady_clock::now();
    const double elapsed = std::chrono::duration<double>(now - start_).count();
    const double rate = elapsed > 0 ? static_cast<double>(done - resumed) / elapsed : 0.0;
    const double eta = rate > 0 ? static_cast<double>(total - done) / rate : 0.0;
    if (tty_) {
      if (done != total && std::chrono::duration<double>(now - last_).count() < 0.1) return;
      last_ = now;
      std::fprintf(stderr, "\r%s: %lld/%lld runs, %.2f runs/s, ETA %.0f s   ", label_,
                   static_cast<long long>(done), static_cast<long long>(total), rate, eta);
      if (done == total) std::fputc('\n', stderr);
    } else {
      const int64_t step = std::max<int64_t>(1, total / 10);
      if (done != total && done % step != 0) return;
      std::fprintf(stderr, "%s: %lld/%lld runs, %.2f runs/s, ETA %.0f s\n", label_,
                   static_cast<long long>(done), static_cast<long long>(total), rate, eta);
    }
  }

 private:
  bool quiet_;
  bool tty_;
  const char* label_;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
  std::chrono::steady_clock::time_point last_ = start_;
};

// --shard I/N with 0 <= I < N.
Result<std::pair<int64_t, int64_t>> ParseShard(const std::string& text) {
  const size_t slash = text.find('/');
  Error e = UsageError("option --shard: expected I/N with 0 <= I < N, got '" + text + "'");
  if (slash == std::string::npos) return e;
  auto i = ParseUnsigned("shard", text.substr(0, slash));
  auto n = ParseUnsigned("shard", text.substr(slash + 1));
  if (!i.ok() || !n.ok() || n.value() < 1 || i.value() >= n.value() || n.value() > 1000000) return e;
  return std::make_pair(static_cast<int64_t>(i.value()), static_cast<int64_t>(n.value()));
}

// --overlay on a sweep: merged over every point's resolved scenario (the
// point's text and the fingerprint change with it, so parts of the sweep
// without the overlay are refused); a key the sweep varies would silently
// lose its swept values, so that is an error.
Status ApplySweepOverlays(const std::vector<std::string>& overlays, sweep::SweepPlan* plan) {
  if (overlays.empty()) return {};
  for (size_t i = 0; i < plan->scenarios.size(); ++i) {
    std::vector<std::string> written;
    auto merged = sim::ApplyOverlayFiles(plan->scenarios[i], overlays, &written);
    if (!merged.ok()) return merged.error();
    for (const std::string& param : plan->params) {
      for (const std::string& key : written) {
        const bool leaf = std::none_of(written.begin(), written.end(), [&](const std::string& other) {
          return other.rfind(key + ".", 0) == 0;
        });
        if (!leaf) continue;
        if (key == param || key.rfind(param + ".", 0) == 0 || param.rfind(key + ".", 0) == 0) {
          return UsageError("option --overlay: the overlay sets " + key + ", which the sweep varies (" +
                            param + ")");
        }
      }
    }
    plan->scenarios[i] = std::move(merged).value();
    plan->points[i].scenario_text = plan->scenarios[i].text;
  }
  plan->fingerprint = sweep::Fingerprint(*plan);
  return {};
}

CommandSpec SweepSpec() {
  return {"sweep",
          "run a parameter sweep (grid x replicates) into one sweep.h5",
          "SPEC -o sweep.h5 [--threads N] [--resume] [--csv FILE] [--quiet] [--shard I/N] [--keep-errors]",
          "Expands the sweep YAML SPEC (docs/sweeps.md: a base scenario, a grid of\n"
          "scenario key paths -> values and/or explicit cases, replicates, estimators),\n"
          "validates every point like a scenario file (keys estimators.LABEL.PARAM set\n"
          "an estimator entry's parameter), and runs every (point x\n"
          "replicate) in parallel. Each run's seed derives from (base seed, point,\n"
          "replicate) only, so the output is identical byte for byte whatever the\n"
          "thread count, rank count or sharding. The output holds one row per run and\n"
          "estimator (swept values, seed, client_* and ap_* statistics) and the\n"
          "resolved scenario of every point. Every finished run is committed to\n"
          "FILE.parts/ first; after a crash or kill, --resume skips those runs.\n"
          "Under mpirun (build with -DPEEPLOC_WITH_MPI=ON) the runs are shared out\n"
          "over the ranks by a dynamic queue and rank 0 writes the file.",
          {"SPEC"},
          {{"output", 'o', "FILE", "sweep.h5 to write (required; via a temporary file)"},
           {"threads", 'j', "N", "runs in parallel (default: all cores, divided by the MPI ranks)"},
           {"resume", 'r', "", "keep the finished runs in FILE.parts/ and run only the rest"},
           {"csv", 0, "FILE", "also write the table as CSV"},
           {"quiet", 'q', "", "no progress on stderr"},
           {"shard", 0, "I/N", "run only runs with run % N == I into FILE (join with `peeploc merge`)"},
           {"keep-errors", 0, "", "also keep every run's per-point errors in FILE (/errors)"},
           {"overlay", 0, "FILE", "apply a model-level overlay (radio, materials, ap_models, client_models) to every point; repeatable; a key the sweep varies is an error"}}};
}

int RunSweepCommand(const ParsedArgs& args) {
  const auto output = args.Get("output");
  if (!output)
    return FailCommand("sweep", UsageError("missing -o FILE (see `peeploc sweep --help`)"), 2);
  int64_t shard_index = 0, shard_count = 1;
  if (auto s = args.Get("shard")) {
    auto v = ParseShard(*s);
    if (!v.ok()) return FailCommand("sweep", v.error(), 2);
    std::tie(shard_index, shard_count) = v.value();
  }
  [[maybe_unused]] int ranks = 1;
  int ranks_here = 1, rank = 0;
#ifdef PEEPLOC_WITH_MPI
  // Collective on every rank (same place in every process); one rank and no
  // MPI at all without a launcher (sweep/mpi.h).
  ranks = sweep::MpiSize();
  rank = sweep::MpiRank();
  ranks_here = sweep::MpiLocalSize();
#endif
  // Input errors are the same on every rank: rank 0 reports them.
  auto fail_input = [rank](const Error& e) { return rank == 0 ? FailCommand("sweep", e, 2) : 2; };
  // The cores of this node shared by the ranks on it.
  auto threads = ParseThreadsOption(
      args, std::max(1, static_cast<int>(sysconf(_SC_NPROCESSORS_ONLN)) / std::max(1, ranks_here)));
  if (!threads.ok()) return fail_input(threads.error());
  auto plan = sweep::LoadSweepFile(args.positionals[0], &BuiltinRegistry());
  if (!plan.ok()) return fail_input(plan.error());
  if (auto s = ApplySweepOverlays(args.GetAll("overlay"), &plan.value()); !s.ok()) {
    return fail_input(s.error());
  }
  if (auto s = sweep::CheckEstimators(plan.value(), BuiltinRegistry()); !s.ok()) return fail_input(s.error());

  Progress progress(args.Has("quiet"), "sweep");
  int64_t resumed = -1;
  sweep::RunnerOptions options;
  options.threads = threads.value();
  options.keep_errors = args.Has("keep-errors");
  options.progress = [&](int64_t done, int64_t total) {
    if (resumed < 0) resumed = done - 1;
    progress.Report(done, total, resumed);
  };
  bool writer = true;
  Result<std::vector<sweep::RunResult>> runs = std::vector<sweep::RunResult>{};
#ifdef PEEPLOC_WITH_MPI
  if (ranks > 1) {
    writer = rank == 0;
    if (!writer) options.progress = nullptr;
    runs = sweep::RunSweepMpi(plan.value(), BuiltinRegistry(), *output, args.Has("resume"), shard_index,
                              shard_count, options);
  } else
#endif
  {
    runs = sweep::RunSweep(plan.value(), BuiltinRegistry(), *output, args.Has("resume"), shard_index,
                           shard_count, options);
  }
  if (!runs.ok()) return FailCommand("sweep", runs.error(), 1);
  if (!writer) return 0;
  // Resumed parts must match the option (sweep/errors.h).
  if (auto s = sweep::MatchKeptErrors(runs.value(), options.keep_errors); !s.ok())
    return FailCommand("sweep", s.error(), 2);
  if (auto s = sweep::WriteSweepH5(*output, plan.value(), runs.value(), shard_index, shard_count); !s.ok())
    return FailCommand("sweep", s.error(), 1);
  if (auto csv = args.Get("csv")) {
    if (auto s = sweep::WriteSweepCsv(*csv, plan.value(), runs.value()); !s.ok())
      return FailCommand("sweep", s.error(), 1);
  }
  sweep::RemoveParts(sweep::PartsDir(*output));
  return 0;
}

CommandSpec MergeSpec() {
  CommandSpec spec{"merge",
                   "join the shard files of one sweep into the final sweep.h5",
                   "-o sweep.h5 [--csv FILE] SHARD.h5 [SHARD.h5 ...]",
                   "Reads shard files written by `peeploc sweep SPEC --shard I/N -o SHARD.h5`,\n"
                   "checks that they belong to the same sweep (fingerprint) and hold every run\n"
                   "exactly once, and writes the file a single `peeploc sweep SPEC` would have\n"
                   "written, byte for byte.",
                   {"SHARD"},
                   {{"output", 'o', "FILE", "merged sweep.h5 (required; via a temporary file)"},
                    {"csv", 0, "FILE", "also write the table as CSV"}}};
  for (int i = 1; i < kMaxShardFiles; ++i) spec.optional_positionals.push_back("SHARD");
  return spec;
}

int RunMerge(const ParsedArgs& args) {
  const auto output = args.Get("output");
  if (!output)
    return FailCommand("merge", UsageError("missing -o FILE (see `peeploc merge --help`)"), 2);
  auto merged = sweep::MergeSweepFiles(args.positionals);
  if (!merged.ok()) return FailCommand("merge", merged.error(), 2);
  if (auto s = sweep::WriteSweepH5(*output, merged->plan, merged->runs); !s.ok())
    return FailCommand("merge", s.error(), 1);
  if (auto csv = args.Get("csv")) {
    if (auto s = sweep::WriteSweepCsv(*csv, merged->plan, merged->runs); !s.ok())
      return FailCommand("merge", s.error(), 1);
  }
  return 0;
}

}  // namespace

void AddSweepCommands(const AddCommand& add) {
  add(SweepSpec(), RunSweepCommand);
  add(MergeSpec(), RunMerge);
}

}  // namespace peeploc::app
