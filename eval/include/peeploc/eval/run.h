// Running estimators and scoring them: one dataset (EvaluateDataset, `peeploc
// run`), one scenario at one seed (RunScenario) and the one scenario x seed
// loop (RunScenarioSeeds) behind `peeploc paper`, `peeploc check` and every
// sweep.
//
// OpenMP policy: the loop runs whole runs in parallel on up to `threads`
// threads (one per run) and keeps every parallel region inside a run
// (estimators fitting APs) serial; with a single run thread (one task, or
// `threads` 1) those regions get the whole budget instead (core/parallel.h,
// SplitThreads), so the process uses about `threads` threads. Every run
// simulates with one thread. A run depends only on its scenario and seed, so results are the same
// whatever the thread count; the loop hands them over by task index.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "peeploc/analysis/errors.h"
#include "peeploc/analysis/report.h"
#include "peeploc/core/dataset.h"
#include "peeploc/core/status.h"
#include "peeploc/estimators/registry.h"
#include "peeploc/eval/configure.h"
#include "peeploc/sim/scenario.h"

namespace peeploc::eval {

// The estimators' outputs on one dataset and their errors (analysis/errors.h).
struct Evaluation {
  std::vector<analysis::NamedOutput> outputs;
  analysis::RunErrors errors;
};

// Runs every estimator on the dataset (oracles get the ApTruthView; they are
// skipped when the dataset has no complete truth: every AP's position and
// offset) and scores them; errors.scenario is `run_name`.
Result<Evaluation> EvaluateDataset(const Dataset& dataset,
                                   std::span<const ConfiguredEstimator> estimators,
                                   const std::string& run_name);

// EvaluateDataset's scoring of outputs already run: the map store's `locate`
// (its locator runs against a stored map, not through an Estimator) is scored
// by exactly the path `run` uses.
Result<Evaluation> ScoreOutputs(const Dataset& dataset, std::vector<analysis::NamedOutput> outputs,
                                const std::string& run_name);

// Which estimators a run configures: EstimatorSelection (configure.h; the
// scenario's own `estimators:` section is one of its levels).

// One run: `scenario` simulated at `seed` with one thread, its estimators
// configured for this run, evaluated under the scenario's name.
struct ScenarioRun {
  Dataset dataset;
  Evaluation evaluation;
};
Result<ScenarioRun> RunScenario(const est::Registry& registry, const sim::Scenario& scenario,
                                uint64_t seed, const EstimatorSelection& selection);

// On multi-floor data (FloorObservations::count() > 1) removes the estimators
// whose registry entry does not support several floors and returns them with
// why (RunErrors::inapplicable); one floor: nothing removed. RunScenario calls it.
std::vector<std::pair<std::string, std::string>> DropTwoDimensional(
    const est::Registry& registry, const Dataset& dataset, std::vector<ConfiguredEstimator>* estimators);

// Configures the estimators of every scenario before any work, so that a bad
// name or parameter fails at once; `label` names the scenario in the error
// (the sweep's "point 3" makes "point 3: ...").
Status CheckSelection(const est::Registry& registry, std::span<const sim::Scenario> scenarios,
                      const EstimatorSelection& selection,
                      const std::function<std::string(size_t scenario)>& label = nullptr);

// One task of the loop: scenarios[scenario] at `seed`.
struct RunTask {
  size_t scenario = 0;
  uint64_t seed = 0;
};

struct RunLoopOptions {
  int threads = 1;  // runs in parallel
  EstimatorSelection estimators;
  // The selection of the runs of scenario i, when they differ (a sweep point's
  // `estimators.<label>.<param>` values); nullptr: `estimators` for all.
  std::function<EstimatorSelection(size_t scenario)> estimators_of;
  // The next task to start (an index into `tasks`; negative or >= tasks.size()
  // when there is none), called serialized; nullptr: the tasks in order. The
  // MPI work queue of the sweep plugs in here.
  std::function<int64_t()> next;
  // Names a task in the error of its failed run ("run 7" makes "run 7: ...");
  // nullptr: the error as it is.
  std::function<std::string(size_t task)> task_label;
};

// Receives a finished run on the worker thread that ran it, concurrently with
// other runs (a consumer guards what it shares). An error stops the loop like
// a failed run.
using RunConsumer = std::function<Status(size_t task, ScenarioRun& run)>;

// Runs every task (RunScenario) and hands each finished run to `consume`. A
// failure (of a run or of its consumer) stops further tasks from starting; the
// runs already started finish, and the error of the lowest failed task index
// is returned, so which error is reported does not depend on the threads.
Status RunScenarioSeeds(const est::Registry& registry, std::span<const sim::Scenario> scenarios,
                        std::span<const RunTask> tasks, const RunLoopOptions& options,
                        const RunConsumer& consume);

// Every (scenario, seed) pair, scenario-major: task i = scenarios[i / seeds.size()]
// at seeds[i % seeds.size()] (the order of `peeploc paper` and `check`).
std::vector<RunTask> ScenarioSeedTasks(size_t num_scenarios, std::span<const uint64_t> seeds);

}  // namespace peeploc::eval
