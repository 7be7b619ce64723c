// `peeploc run`, `peeploc paper`, `peeploc report`: the evaluation pipeline.
#include "peeploc/app/pipeline.h"

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <mutex>
#include <set>
#include <span>

#include "commands.h"
#include "peeploc/analysis/results_h5.h"
#include "peeploc/baselines/baselines.h"
#include "peeploc/core/parallel.h"
#include "peeploc/eval/crlb.h"
#include "peeploc/eval/run.h"
#include "peeploc/eval/tracking.h"
#include "peeploc/io/dataset_io.h"
#include "peeploc/io/h5.h"
#include "peeploc/sim/scenario_loader.h"
#include "peeploc/sim/simulate.h"

#ifndef PEEPLOC_SOURCE_DIR
#define PEEPLOC_SOURCE_DIR "."
#endif

namespace peeploc::app {

const est::Registry& BuiltinRegistry() {
  static const est::Registry registry = [] {
    est::Registry r;
    est::RegisterBuiltinEstimators(r);
    baselines::RegisterBaselineEstimators(r);
    return r;
  }();
  return registry;
}

Result<std::vector<std::string>> SplitList(const std::string& option, const std::string& text) {
  std::vector<std::string> out;
  size_t start = 0;
  while (start <= text.size()) {
    const size_t comma = text.find(',', start);
    const std::string item = text.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    if (item.empty()) {
      return UsageError("option --" + option + ": empty item in '" + text + "'");
    }
    out.push_back(item);
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return out;
}

Result<std::pair<double, double>> ParseOffsetBounds(const std::string& text) {
  const size_t comma = text.find(',');
  if (comma != std::string::npos && text.find(',', comma + 1) == std::string::npos) {
    const std::string a = text.substr(0, comma), b = text.substr(comma + 1);
    char* end_a = nullptr;
    char* end_b = nullptr;
    const double lo = std::strtod(a.c_str(), &end_a);
    const double hi = std::strtod(b.c_str(), &end_b);
    // [-1e7, 1e7] is the registry range of offset_min_ns / offset_max_ns.
    if (!a.empty() && !b.empty() && *end_a == '\0' && *end_b == '\0' && std::isfinite(lo) &&
        std::isfinite(hi) && lo <= hi && lo >= -1e7 && hi <= 1e7) {
      return std::pair<double, double>{lo, hi};
    }
  }
  return UsageError(
      "option --offset-bounds-ns: expected LO,HI in ns with LO <= HI within "
      "[-1e7, 1e7] (e.g. -50,50 for FTM ranges), got '" +
      text + "'");
}

std::optional<std::string> InapplicableReason(const eval::ConfiguredEstimator& estimator,
                                              const Dataset& dataset) {
  // Decided from what the registry entry declares it reads (est::DataNeed).
  auto needs = BuiltinRegistry().needs(estimator.registry_name);
  if (!needs.ok()) return needs.error().message;
  if (auto why = est::UnmetDataNeed(needs.value(), dataset.obs,
                                    dataset.truth ? &*dataset.truth : nullptr)) {
    return why;
  }
  // Multi-floor data (core/dataset.h FloorObservations) only for estimators
  // that declare they handle it: never a silent 2-D answer.
  if (const int32_t floors = dataset.obs.floors.count(); floors > 1) {
    auto supports = BuiltinRegistry().supports_floors(estimator.registry_name);
    if (!supports.ok()) return supports.error().message;
    if (!supports.value()) {
      return "the dataset has " + std::to_string(floors) + " floors and " +
             estimator.registry_name + " is a 2-D estimator (does not support several floors)";
    }
  }
  return std::nullopt;
}

namespace {

// ---- run --------------------------------------------------------------------

// The default `run` table's note on the fingerprint baselines whose training
// fingerprints come from a site survey (fingerprints.training: survey, the
// default): they are labelled with true positions, which no crowd has, so
// those rows are not crowdsourced results (docs/baselines.md). `scenario` is
// the simulated one; for --data the dataset's own scenario text decides.
std::string SurveyTrainingNote(const analysis::RunErrors& run, const Dataset& dataset,
                               const sim::Scenario* scenario) {
  if (dataset.obs.fingerprints.size() == 0) return "";  // trained on crowd RSSI
  std::optional<sim::Scenario> loaded;
  if (scenario == nullptr && !dataset.obs.meta.scenario_text.empty()) {
    auto s = sim::LoadScenarioText(dataset.obs.meta.scenario_text, "dataset scenario");
    if (s.ok()) loaded = std::move(s).value();
    scenario = loaded ? &*loaded : nullptr;
  }
  if (scenario == nullptr || scenario->fingerprints.training != sim::FingerprintTraining::kSurvey) return "";
  std::string names;
  for (const auto& e : run.estimators) {
    auto needs = BuiltinRegistry().needs(e.name);
    if (needs.ok() && (needs.value() & est::kNeedTrainingScans) != 0) names += (names.empty() ? "" : ", ") + e.name;
  }
  if (names.empty()) return "";
  return "note: " + names +
         " trained on the site survey (fingerprints labelled with true positions, "
         "fingerprints.training: survey), not on the crowd\n";
}

CommandSpec RunSpec() {
  return {"run",
          "simulate a scenario (or read a dataset) and evaluate estimators",
          "[SCENARIO | --data FILE] [--config YAML] [-o results.h5] [-e LIST] [--trackers LIST]\n"
          "       [--offset-bounds-ns LO,HI] [--seed N | --seeds N | --seed-list LIST] [--json]",
          "Simulates SCENARIO (or reads the dataset FILE given with --data), runs the\n"
          "estimators on it and scores them against the ground truth: a table of\n"
          "client (and AP) error statistics per estimator on stdout, or with --json\n"
          "the 'peeploc-results/1' document (docs/results-schema.md). With -o the\n"
          "dataset, every estimate, per-point errors, statistics and CDFs go to an\n"
          "HDF5 file. Estimators: --estimators, else --config's `estimators:` section,\n"
          "else the scenario's, else every registered one (`peeploc estimators` lists\n"
          "them). An entry is [LABEL=]NAME[(KEY=VALUE,...)], e.g.\n"
          "-e 'peeploc,peeploc_huber=peeploc(loss=huber)'; results are keyed by label\n"
          "(docs/estimators.md, variants and labels).\n"
          "With --seeds N (seeds 1..N) or --seed-list LIST, SCENARIO is run at every\n"
          "seed and pooled as `peeploc paper` pools: the pooled statistics, per-seed\n"
          "means and their 95% confidence interval, as a table or the 'peeploc-paper/1'\n"
          "JSON; -o then names a directory with one results.h5 per seed\n"
          "(SCENARIO_seedN.h5: each holds its own simulated dataset, which a pooled\n"
          "file could not).\n"
          "Estimators the data cannot feed (ranging ones on RSS-only data, fingerprint\n"
          "ones without RSSI, ftm_openlocate without /ftm, oracles without a complete\n"
          "truth) are skipped with a notice on stderr; one named with --estimators is\n"
          "an error instead (exit 2). Where the scenario is known (SCENARIO, or a\n"
          "simulated --data file) the Cramer-Rao bound of every fix and AP is added:\n"
          "an `efficiency` block (rmse_over_crlb) per estimator and crlb_m columns\n"
          "in the HDF5 file (docs/crlb.md).\n"
          "With tracking walks (a scenario's `tracking:`) every registered tracker runs\n"
          "on every RTT map (`tracking.<map>.<tracker>`, docs/tracking.md); --trackers\n"
          "sets tracker parameters, e.g. --trackers 'smoother(lag_s=5),ekf(huber_k=2)'\n"
          "(the others keep their defaults; `peeploc estimators` lists the parameters).",
          {},
          {{"data", 'd', "FILE", "evaluate this dataset (HDF5) instead of simulating"},
           {"config", 'c', "YAML",
            "a file with an `estimators:` section (alone, or a whole scenario): configures them"},
           {"offset-bounds-ns", 0, "LO,HI",
            "offset bounds of peeploc/naive in ns (FTM ranges ~-50,50; one-way 8000,12000)"},
           {"output", 'o', "FILE", "write results.h5 (via a temporary file)"},
           {"estimators", 'e', "LIST",
            "entries [LABEL=]NAME[(K=V,...)], comma-separated (default: all)"},
           {"trackers", 0, "LIST", "tracker parameters NAME(K=V,...), comma-separated (docs/tracking.md)"},
           {"seed", 's', "N", "random seed (default: the scenario's seed)"},
           {"seeds", 'n', "N", "run seeds 1..N and pool them (95% intervals); -o is a directory"},
           {"seed-list", 0, "LIST", "run these comma-separated seeds and pool them (as --seeds)"},
           {"threads", 'j', "N",
            "cores it may use: with --seeds parallel runs, else the simulation and the "
            "estimators (default: all cores; results do not depend on it)"},
           {"json", 0, "", "print the results as JSON instead of a table"},
           {"no-measurements", 0, "", "leave raw /crowd and /test rows out of results.h5"},
           {"overlay", 0, "FILE", "apply a model-level overlay to SCENARIO (radio, materials, ap_models, client_models; e.g. from `peeploc calibrate`); repeatable, later wins"}},
          {"SCENARIO"}};
}

// The estimator selection of `run` and `paper`: -e entries, --config's section.
Result<eval::EstimatorSelection> ParseSelection(const ParsedArgs& args) {
  eval::EstimatorSelection selection;
  if (auto list = args.Get("estimators")) {
    auto v = eval::ParseEstimatorList("option --estimators", *list);
    if (!v.ok()) return v.error();
    selection.entries = std::move(v).value();
  }
  if (auto config = args.Get("config")) {
    auto specs = sim::LoadEstimatorsFile(*config);
    if (!specs.ok()) return specs.error();
    selection.config = eval::EntriesFromSpecs(specs.value(), *config);
  }
  if (auto list = args.Get("trackers")) {
    auto params = ParseTrackersOption(*list);
    if (!params.ok()) return params.error();
    selection.tracker_params = std::move(params).value();
  }
  if (auto bounds = args.Get("offset-bounds-ns")) {
    auto b = ParseOffsetBounds(*bounds);
    if (!b.ok()) return b.error();
    selection.overrides.offset_bounds_ns = b.value();
  }
  return selection;
}

}  // namespace

Result<std::map<std::string, std::map<std::string, std::string>>> ParseTrackersOption(
    const std::string& list) {
  // The -e syntax without labels: a tracker is keyed by its name. Checked
  // here, before any simulation, by creating each one.
  std::map<std::string, std::map<std::string, std::string>> out;
  auto v = eval::ParseEstimatorList("option --trackers", list);
  if (!v.ok()) return v.error();
  for (const eval::EstimatorEntry& e : v.value()) {
    if (e.label != e.name) {
      return MakeError("option --trackers: \"" + e.label + "=" + e.name +
                       "\": trackers take no label (they are keyed by name)");
    }
    if (out.count(e.name) != 0) {
      return MakeError("option --trackers: tracker \"" + e.name + "\" given twice");
    }
    auto made = BuiltinRegistry().CreateTracker(e.name, e.params);
    if (!made.ok()) return MakeError("option --trackers: " + made.error().message);
    out[e.name] = e.params;
  }
  return out;
}

namespace {

// --seeds N (1..N) or --seed-list LIST; empty when neither is given.
Result<std::vector<uint64_t>> ParseSeedsOption(const ParsedArgs& args,
                                               unsigned long long default_count) {
  std::vector<uint64_t> seeds;
  if (auto list = args.Get("seed-list")) {
    auto items = SplitList("seed-list", *list);
    if (!items.ok()) return items.error();
    for (const auto& item : items.value()) {
      auto v = ParseUnsigned("seed-list", item);
      if (!v.ok()) return v.error();
      seeds.push_back(v.value());
    }
    return seeds;
  }
  unsigned long long n = default_count;
  if (auto text = args.Get("seeds")) {
    auto v = ParseUnsignedIn("seeds", *text, 1, 100000);
    if (!v.ok()) return v.error();
    n = v.value();
  }
  for (unsigned long long s = 1; s <= n; ++s) seeds.push_back(s);
  return seeds;
}

int RunRunSeeds(const ParsedArgs& args, const sim::Scenario& scenario,
                const eval::EstimatorSelection& selection, std::span<const uint64_t> seeds);

int RunRun(const ParsedArgs& args) {
  const auto data = args.Get("data");
  if (data.has_value() == !args.positionals.empty()) {
    return FailCommand(
        "run", UsageError("give exactly one of SCENARIO or --data FILE (see `peeploc run --help`)"),
        2);
  }
  const bool many_seeds = args.Has("seeds") || args.Has("seed-list");
  if (data && args.Has("overlay")) {
    return FailCommand("run", UsageError("option --overlay: only with a SCENARIO (a dataset is not simulated)"), 2);
  }
  if (many_seeds && (data || args.Has("seed"))) {
    const std::string option = args.Has("seeds") ? "seeds" : "seed-list";
    return FailCommand(
        "run", UsageError("option --" + option + ": only with a SCENARIO and without --seed"), 2);
  }
  auto threads = ParseThreadsOption(args, AllCores());
  if (!threads.ok()) return FailCommand("run", threads.error(), 2);
  LimitThreads(threads.value());  // the estimators' inner regions too (core/parallel.h)
  auto parsed_selection = ParseSelection(args);
  if (!parsed_selection.ok()) return FailCommand("run", parsed_selection.error(), 2);
  const eval::EstimatorSelection& selection = parsed_selection.value();
  std::optional<sim::Scenario> scenario;
  if (!args.positionals.empty()) {
    auto s = sim::LoadScenarioFileWithOverlays(args.positionals[0], args.GetAll("overlay"));
    if (!s.ok()) return FailCommand("run", s.error(), 2);
    scenario = std::move(s).value();
  }
  if (many_seeds) {
    auto seeds = ParseSeedsOption(args, 0);
    if (!seeds.ok()) return FailCommand("run", seeds.error(), 2);
    return RunRunSeeds(args, *scenario, selection, seeds.value());
  }
  auto configured =
      eval::ConfigureEstimators(BuiltinRegistry(), scenario ? &*scenario : nullptr, selection);
  if (!configured.ok()) return FailCommand("run", configured.error(), 2);
  const bool named = !selection.entries.empty();

  Dataset dataset;
  if (!data) {
    sim::SimulateOptions options;
    options.threads = threads.value();
    if (auto seed = args.Get("seed")) {
      auto v = ParseUnsigned("seed", *seed);
      if (!v.ok()) return FailCommand("run", v.error(), 2);
      options.seed = v.value();
    }
    auto d = sim::Simulate(*scenario, options);
    if (!d.ok()) return FailCommand("run", d.error(), 1);
    dataset = std::move(d).value();
  } else {
    auto d = io::ReadDataset(*data);
    if (!d.ok()) return FailCommand("run", d.error(), 2);
    dataset = std::move(d).value();
  }
  // Every applicable estimator runs; the others are skipped with a notice, or
  // fail the run when the user named them (asking for one that cannot run is
  // a mistake worth an error, not a silently missing row).
  std::vector<eval::ConfiguredEstimator> estimators;
  std::vector<std::pair<std::string, std::string>> inapplicable;
  for (auto& e : configured.value()) {
    if (auto why = InapplicableReason(e, dataset)) {
      inapplicable.emplace_back(e.name, *why);
      if (named) {
        return FailCommand(
            "run", UsageError("estimator " + e.name + " cannot run on this dataset: " + *why), 2);
      }
      std::fprintf(stderr, "peeploc run: skipping %s: %s\n", e.name.c_str(), why->c_str());
      continue;
    }
    estimators.push_back(std::move(e));
  }
  if (estimators.empty() && dataset.obs.floors.count() <= 1) {
    return FailCommand("run", UsageError("no estimator applies to this dataset"), 2);
  }
  const std::string run_name = dataset.obs.meta.scenario_name;
  auto outcome = eval::EvaluateDataset(dataset, estimators, run_name);
  if (!outcome.ok()) return FailCommand("run", outcome.error(), 1);
  outcome->errors.inapplicable = std::move(inapplicable);
  // Cramér-Rao bounds (docs/crlb.md) where the scenario is known (2-D bounds:
  // none on multi-floor data).
  if (dataset.obs.floors.count() <= 1) {
    if (auto s = eval::AttachCrlb(data ? nullptr : &*scenario, dataset, &outcome->errors); !s.ok())
      return FailCommand("run", s.error(), 1);
  }
  // Walking clients (docs/tracking.md): `tracking` per map and tracker.
  if (auto s = eval::EvaluateTracking(BuiltinRegistry(), dataset, outcome->outputs, &outcome->errors,
                                      selection.tracker_params);
      !s.ok())
    return FailCommand("run", s.error(), 1);
  if (auto out = args.Get("output")) {
    analysis::ResultsWriteOptions options;
    options.include_measurements = !args.Has("no-measurements");
    options.crlb = &outcome->errors.crlb;
    options.tracking = &outcome->errors.tracking;
    if (auto s = analysis::WriteResults(*out, dataset, outcome->outputs, options); !s.ok())
      return FailCommand("run", s.error(), 1);
  }
  if (args.Has("json")) {
    std::fputs(analysis::RunJson(outcome->errors).c_str(), stdout);
    std::fputc('\n', stdout);
  } else {
    std::fputs(analysis::RunTable(outcome->errors).c_str(), stdout);
    std::fputs(SurveyTrainingNote(outcome->errors, dataset, !data && scenario ? &*scenario : nullptr).c_str(), stdout);
  }
  return 0;
}

// ---- paper ------------------------------------------------------------------

CommandSpec PaperSpec() {
  return {"paper",
          "reproduce the paper's evaluation on floorplans A, B, C, D1, D2",
          "[--seeds N | --seed-list a,b,...] [--json] [-o DIR] [--threads N]",
          "Simulates every floorplan of scenarios/paper/ (the paper's Table 2) over\n"
          "several seeds, runs every registered estimator and prints: per floorplan\n"
          "and pooled (over the concatenated per-point errors of all floorplans and\n"
          "seeds, as the paper pools its floorplans into one CDF) the AP and client\n"
          "error statistics, the per-seed means with a 95% confidence interval across\n"
          "seeds, and the paper's own figures beside ours (AP median and Table 3, from\n"
          "analysis/paper_numbers.csv), and each estimator's efficiency against the Cramer-Rao bound (docs/crlb.md).\n"
          "Writes no file unless -o DIR is given (one results.h5 per floorplan and seed)\n"
          "or --csv-dir DIR (the tables' rows and the pooled CDFs as CSV,\n"
          "docs/results-schema.md).",
          {},
          {{"seeds", 'n', "N", "number of seeds, 1..N (default 10)"},
           {"seed-list", 0, "LIST", "explicit comma-separated seeds (overrides --seeds)"},
           {"scenarios", 0, "DIR", "directory with A.yaml ... D2.yaml (default scenarios/paper)"},
           {"floorplans", 'f', "LIST", "floorplans to run (default A,B,C,D1,D2)"},
           {"estimators", 'e', "LIST",
            "entries [LABEL=]NAME[(K=V,...)], comma-separated (default: all)"},
           {"threads", 'j', "N", "runs in parallel (default: all cores)"},
           {"output", 'o', "DIR", "write one results.h5 per floorplan and seed into DIR"},
           {"csv-dir", 0, "DIR", "also write paper_table.csv and paper_cdf.csv (pooled CDFs) into DIR"},
           {"json", 0, "", "print the 'peeploc-paper/1' JSON document instead of tables"},
           {"quiet", 'q', "", "no progress on stderr"}}};
}

std::string DefaultScenarioDir() {
  namespace fs = std::filesystem;
  if (fs::exists("scenarios/paper/A.yaml")) return "scenarios/paper";
  return std::string(PEEPLOC_SOURCE_DIR) + "/scenarios/paper";
}

// The scenario x seed runs of `paper` and `run --seeds` (eval::RunScenarioSeeds,
// scenario-major), each run's errors under `stems[scenario]`, by task index so
// nothing depends on `threads`; with `output_dir`, one results.h5 per run
// (STEM_seedN.h5, raw /crowd and /test rows only with `include_measurements`).
// Progress on stderr unless `quiet`.
Result<std::vector<analysis::RunErrors>> RunPooled(
    const char* command, const std::vector<sim::Scenario>& scenarios,
    const std::vector<std::string>& stems, std::span<const uint64_t> seeds,
    const eval::EstimatorSelection& selection, int threads,
    const std::optional<std::string>& output_dir, bool include_measurements, bool quiet) {
  if (output_dir) {
    std::error_code ec;
    std::filesystem::create_directories(*output_dir, ec);
    if (ec) {
      Error e;
      e.file = *output_dir;
      e.message = "cannot create output directory: " + ec.message();
      return e;
    }
  }
  const std::vector<eval::RunTask> tasks = eval::ScenarioSeedTasks(scenarios.size(), seeds);
  const size_t n_runs = tasks.size();
  std::vector<analysis::RunErrors> runs(n_runs);
  std::atomic<size_t> done{0};
  const bool tty = isatty(fileno(stderr)) != 0;
  std::mutex progress_mutex;
  const auto start = std::chrono::steady_clock::now();
  auto report_progress = [&]() {
    if (quiet) return;
    std::lock_guard<std::mutex> lock(progress_mutex);
    const size_t d = done.load();
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    const double rate = elapsed > 0 ? static_cast<double>(d) / elapsed : 0.0;
    const double eta = rate > 0 ? static_cast<double>(n_runs - d) / rate : 0.0;
    if (tty) {
      std::fprintf(stderr, "\r%s: %zu/%zu runs, %.1f runs/s, ETA %.0f s   ", command, d, n_runs,
                   rate, eta);
      if (d == n_runs) std::fputc('\n', stderr);
    } else if (d == n_runs || d % std::max<size_t>(1, n_runs / 10) == 0) {
      std::fprintf(stderr, "%s: %zu/%zu runs, %.1f runs/s, ETA %.0f s\n", command, d, n_runs, rate,
                   eta);
    }
  };

  eval::RunLoopOptions loop;
  loop.threads = threads;
  loop.estimators = selection;
  auto status = eval::RunScenarioSeeds(
      BuiltinRegistry(), scenarios, tasks, loop, [&](size_t i, eval::ScenarioRun& run) -> Status {
        const std::string& floorplan = stems[tasks[i].scenario];
        runs[i] = std::move(run.evaluation.errors);
        runs[i].scenario = floorplan;
        Status written = Status::Ok();
        if (output_dir) {
          const std::string path =
              *output_dir + "/" + floorplan + "_seed" + std::to_string(tasks[i].seed) + ".h5";
          analysis::ResultsWriteOptions write_options;
          write_options.include_measurements = include_measurements;
          write_options.crlb = &runs[i].crlb;
          write_options.tracking = &runs[i].tracking;
          written =
              analysis::WriteResults(path, run.dataset, run.evaluation.outputs, write_options);
        }
        ++done;
        report_progress();
        return written;
      });
  if (!status.ok()) return status.error();
  return runs;
}

// `run SCENARIO --seeds N | --seed-list LIST`: the runs of `paper` for one
// scenario, pooled by the same code (analysis::PaperJson, PaperTableText; the
// table without the paper's Table 3 columns, which belong to its floorplans).
int RunRunSeeds(const ParsedArgs& args, const sim::Scenario& scenario,
                const eval::EstimatorSelection& selection, std::span<const uint64_t> seeds) {
  const std::vector<sim::Scenario> scenarios = {scenario};
  if (auto s = eval::CheckSelection(BuiltinRegistry(), scenarios, selection); !s.ok())
    return FailCommand("run", s.error(), 2);
  auto threads = ParseThreadsOption(args, AllCores());
  if (!threads.ok()) return FailCommand("run", threads.error(), 2);
  auto pooled = RunPooled("run", scenarios, {scenario.name}, seeds, selection, threads.value(),
                          args.Get("output"), !args.Has("no-measurements"), true);
  if (!pooled.ok()) return FailCommand("run", pooled.error(), 1);
  if (args.Has("json")) {
    std::fputs(analysis::PaperJson(pooled.value()).c_str(), stdout);
    std::fputc('\n', stdout);
  } else {
    std::printf("== %s, %zu seeds\n%s", scenario.name.c_str(), seeds.size(),
                analysis::PaperTableText(pooled.value(), false).c_str());
  }
  return 0;
}

int RunPaper(const ParsedArgs& args) {
  auto seeds_option = ParseSeedsOption(args, 10);
  if (!seeds_option.ok()) return FailCommand("paper", seeds_option.error(), 2);
  const std::vector<uint64_t>& seeds = seeds_option.value();
  std::vector<std::string> floorplans = {"A", "B", "C", "D1", "D2"};
  if (auto list = args.Get("floorplans")) {
    auto v = SplitList("floorplans", *list);
    if (!v.ok()) return FailCommand("paper", v.error(), 2);
    floorplans = v.value();
  }
  auto parsed_selection = ParseSelection(args);
  if (!parsed_selection.ok()) return FailCommand("paper", parsed_selection.error(), 2);
  const eval::EstimatorSelection& selection = parsed_selection.value();
  auto threads_option =
      ParseThreadsOption(args, static_cast<int>(std::max(1L, sysconf(_SC_NPROCESSORS_ONLN))));
  if (!threads_option.ok()) return FailCommand("paper", threads_option.error(), 2);
  const int threads = threads_option.value();
  const std::string dir = args.Get("scenarios").value_or(DefaultScenarioDir());
  const auto output_dir = args.Get("output");
  const auto csv_dir = args.Get("csv-dir");
  if (csv_dir) {
    if (Status s = PreparePaperCsvDir(*csv_dir); !s.ok()) return FailCommand("paper", s.error(), 2);
  }

  // Load and validate everything before any work.
  std::vector<sim::Scenario> scenarios;
  for (const auto& f : floorplans) {
    auto s = sim::LoadScenarioFile(dir + "/" + f + ".yaml");
    if (!s.ok()) return FailCommand("paper", s.error(), 2);
    scenarios.push_back(std::move(s).value());
  }
  // The estimators of every floorplan are configured before any work; each
  // run then configures its own (eval/run.h).
  if (auto s = eval::CheckSelection(BuiltinRegistry(), scenarios, selection); !s.ok())
    return FailCommand("paper", s.error(), 2);
  auto pooled = RunPooled("paper", scenarios, floorplans, seeds, selection, threads, output_dir,
                          false, args.Has("quiet"));
  if (!pooled.ok()) return FailCommand("paper", pooled.error(), 1);
  const std::vector<analysis::RunErrors>& runs = pooled.value();
  if (csv_dir) {
    if (Status s = WritePaperCsvs(*csv_dir, runs); !s.ok()) return FailCommand("paper", s.error(), 1);
  }

  if (args.Has("json")) {
    std::fputs(analysis::PaperJson(runs).c_str(), stdout);
    std::fputc('\n', stdout);
  } else {
    for (size_t f = 0; f < scenarios.size(); ++f) {
      std::vector<analysis::RunErrors> of_floorplan(runs.begin() + static_cast<long>(f * seeds.size()),
                                                    runs.begin() + static_cast<long>((f + 1) * seeds.size()));
      std::printf("== floorplan %s (%zu seeds)\n%s\n", floorplans[f].c_str(), seeds.size(),
                  analysis::PaperTableText(of_floorplan).c_str());
    }
    std::printf("== pooled over %zu floorplans x %zu seeds\n%s", scenarios.size(), seeds.size(),
                analysis::PaperTableText(runs).c_str());
  }
  return 0;
}

// ---- estimators ---------------------------------------------------------------

CommandSpec EstimatorsSpec() {
  return {"estimators", "list the registered estimators and their parameters", "",
          "Lists every registered estimator (the names used in scenarios' `estimators:`\n"
          "sections, --estimators, tables and JSON) with its parameters: default, unit,\n"
          "valid range and help; then the map builders and locators, which\n"
          "--estimators MAP:LOCATOR composes (parameters map.NAME and locate.NAME).\n"
          "An entry of --estimators is [LABEL=]NAME[(KEY=VALUE,...)]: one estimator\n"
          "under several labels with different parameters (docs/estimators.md).",
          {}, {}};
}

int RunEstimators(const ParsedArgs&) {
  const auto& registry = BuiltinRegistry();
  auto print_specs = [](const std::vector<est::ParamSpec>& specs) {
    for (const auto& p : specs) {
      std::printf("  %-20s %s: %s\n", p.name.c_str(), est::DescribeParam(p).c_str(), p.help.c_str());
    }
  };
  std::printf("Estimators (run by default):\n");
  for (const auto& name : registry.names()) {
    std::string stages;
    if (auto s = registry.stages_of(name)) {
      stages = " [map " + s->first + ", locate " + s->second + "]";
    }
    std::printf("%s: %s%s\n", name.c_str(), registry.help(name).value().c_str(), stages.c_str());
    print_specs(registry.specs(name).value());
  }
  auto print_stages = [&](const char* title, const std::vector<std::string>& names,
                          auto info_of, const char* model_word) {
    std::printf("\n%s\n", title);
    for (const auto& name : names) {
      const est::StageInfo info = info_of(name).value();
      std::printf("%s: %s [%s %s map; reads %s]\n", name.c_str(), info.help.c_str(), model_word,
                  ToString(info.model), est::DescribeDataNeeds(info.needs).c_str());
      print_specs(info.specs);
    }
  };
  print_stages("Map builders (MAP of --estimators MAP:LOCATOR; parameters map.NAME):",
               registry.builder_names(),
               [&](const std::string& n) { return registry.builder_info(n); }, "makes a");
  print_stages("Locators (LOCATOR of MAP:LOCATOR; parameters locate.NAME):",
               registry.locator_names(),
               [&](const std::string& n) { return registry.locator_info(n); }, "needs a");
  return 0;
}

// ---- report -------------------------------------------------------------------

constexpr int kMaxReportFiles = 4096;

CommandSpec ReportSpec() {
  CommandSpec spec{
      "report", "write figures and tables from one or more results.h5",
      "RESULTS [RESULTS ...] -o DIR [--format png,pdf,svg] [--dpi N] [--paper-overlay]",
      "Runs analysis/python/peeploc_report.py with Debian's /usr/bin/python3\n"
      "(numpy, scipy, pandas, h5py, matplotlib): several files are pooled, with\n"
      "95% intervals over the files. CDFs of AP and client errors, the per-AP\n"
      "slope ablation, per-file intervals, floorplans with walls, true and\n"
      "estimated APs, clients and walks, and for multi-floor files one panel per\n"
      "floor with its true and mapped APs and fixes (wrong floors ringed);\n"
      "summary.md, summary.csv and summary.tex\n"
      "(booktabs). One colour per estimator label in every figure. The paper's\n"
      "numbers and figure numbers are overlaid only when every file is one of\n"
      "scenarios/paper/ (or with --paper-overlay).",
      {"RESULTS"},
      {{"output", 'o', "DIR", "output directory (required)"},
       {"format", 0, "LIST", "figure formats, comma-separated: png, pdf, svg (default png)"},
       {"dpi", 0, "N", "raster resolution (default 120)"},
       {"paper-overlay", 0, "", "overlay the paper's numbers whatever the scenarios"},
       {"no-paper-overlay", 0, "", "never overlay the paper's numbers"}}};
  for (int i = 1; i < kMaxReportFiles; ++i) spec.optional_positionals.push_back("RESULTS");
  return spec;
}

std::string ShellQuote(const std::string& s) {
  std::string out = "'";
  for (char c : s) {
    if (c == '\'') out += "'\\''";
    else out += c;
  }
  return out + "'";
}

// The report reads results files: a dataset or a sweep file given instead is
// named as such, with the command that makes (or plots) the right thing.
Status CheckReportInput(const std::string& path) {
  auto opened = io::H5Reader::Open(path);
  if (!opened.ok()) return opened.error();
  const io::H5Reader& r = opened.value();
  if (r.HasGroup("/estimators")) return Status::Ok();
  Error e;
  e.file = path;
  if (r.HasGroup("/meta") && r.HasAttribute("/meta", "schema")) {
    e.message = "a dataset file (" + r.ReadStringAttribute("/meta", "schema").value() +
                "), not a results file: evaluate it first with `peeploc run --data " + path +
                " -o results.h5`, then `peeploc report results.h5 -o DIR`";
  } else if (r.HasAttribute("/", "schema")) {
    e.message = "a " + r.ReadStringAttribute("/", "schema").value() +
                " file, not a results file: plot a sweep with `/usr/bin/python3 "
                "analysis/python/peeploc_sweep_plot.py " + path + " -o sweep.png`";
  } else {
    e.message = "not a results file (no /estimators group): `peeploc run SCENARIO -o results.h5` writes one";
  }
  return e;
}

int RunReport(const ParsedArgs& args) {
  const auto out = args.Get("output");
  if (!out) {
    return FailCommand("report", UsageError("missing -o DIR (see `peeploc report --help`)"), 2);
  }
  for (const std::string& input : args.positionals) {
    if (Status s = CheckReportInput(input); !s.ok()) return FailCommand("report", s.error(), 2);
  }
  const std::string script = std::string(PEEPLOC_SOURCE_DIR) + "/analysis/python/peeploc_report.py";
  std::string command = "/usr/bin/python3 " + ShellQuote(script);
  for (const auto& results : args.positionals) {
    command += ' ';
    command += ShellQuote(results);
  }
  command += " -o ";
  command += ShellQuote(*out);
  for (const std::string option : {"format", "dpi"}) {
    if (const auto value = args.Get(option)) {
      command += " --";
      command += option;
      command += " ";
      command += ShellQuote(*value);
    }
  }
  for (const std::string flag : {"paper-overlay", "no-paper-overlay"}) {
    if (args.Has(flag)) {
      command += " --";
      command += flag;
    }
  }
  const int status = std::system(command.c_str());
  if (status == -1) return 1;
  return WIFEXITED(status) ? WEXITSTATUS(status) : 1;
}

}  // namespace

void AddPipelineCommands(const AddCommand& add) {
  add(RunSpec(), RunRun);
  add(PaperSpec(), RunPaper);
  add(EstimatorsSpec(), RunEstimators);
  add(ReportSpec(), RunReport);
}

}  // namespace peeploc::app
