// The eval library (eval/configure.h, run.h, blocks.h).
#include <gtest/gtest.h>

#include <atomic>
#include <string>
#include <vector>

#include "peeploc/app/pipeline.h"
#include "peeploc/eval/blocks.h"
#include "peeploc/eval/configure.h"
#include "peeploc/eval/run.h"
#include "peeploc/core/parallel.h"
#include "peeploc/sim/scenario_loader.h"

#ifdef _OPENMP
#include <omp.h>
#endif

namespace peeploc::eval {
namespace {

const std::string kMinimal = std::string(PEEPLOC_SOURCE_DIR) + "/scenarios/examples/minimal.yaml";

sim::Scenario Minimal() {
  auto s = sim::LoadScenarioFile(kMinimal);
  EXPECT_TRUE(s.ok()) << s.error().ToString();
  return std::move(s).value();
}

TEST(EvalConfigure, NamesThenSectionThenRegistryAndOverrides) {
  const auto& registry = app::BuiltinRegistry();
  // Explicit names win, in their order (a repeated one is an error:
  // configure_test.cc).
  auto named = ConfigureEstimators(registry, nullptr, {"naive", "peeploc"});
  ASSERT_TRUE(named.ok()) << named.error().ToString();
  ASSERT_EQ(named->size(), 2u);
  EXPECT_EQ(named.value()[0].name, "naive");
  EXPECT_EQ(named.value()[1].name, "peeploc");
  // Nothing named, no scenario: the whole registry in its order.
  auto all = ConfigureEstimators(registry, nullptr, EstimatorSelection{});
  ASSERT_TRUE(all.ok());
  ASSERT_EQ(all->size(), registry.names().size());
  for (size_t i = 0; i < all->size(); ++i) EXPECT_EQ(all.value()[i].name, registry.names()[i]);
  // An unknown name is an error naming it.
  auto unknown = ConfigureEstimators(registry, nullptr, {"no_such_estimator"});
  ASSERT_FALSE(unknown.ok());
  EXPECT_NE(unknown.error().ToString().find("no_such_estimator"), std::string::npos);
  // Overrides outside the parameter's range are the registry's error, located
  // at the scenario's estimators section.
  sim::Scenario scenario = Minimal();
  EstimatorOverrides bad;
  bad.offset_bounds_ns = std::make_pair(-2e7, 2e7);
  auto out_of_range = ConfigureEstimators(registry, &scenario, {"peeploc"}, bad);
  ASSERT_FALSE(out_of_range.ok());
  EXPECT_EQ(out_of_range.error().file, scenario.source_file);
  EXPECT_EQ(out_of_range.error().key, "estimators.peeploc");
}

// The loop hands results over by task index, so 1 and 2 threads give the same
// statistics in the same places.
TEST(EvalRunLoop, ResultsByTaskIndexWhateverTheThreadCount) {
  const std::vector<sim::Scenario> scenarios = {Minimal()};
  const std::vector<uint64_t> seeds = {1, 2, 3, 4};
  const std::vector<RunTask> tasks = ScenarioSeedTasks(scenarios.size(), seeds);
  ASSERT_EQ(tasks.size(), 4u);
  EXPECT_EQ(tasks[2].seed, 3u);
  auto measure = [&](int threads) {
    std::vector<std::string> text(tasks.size());
    RunLoopOptions options;
    options.threads = threads;
    options.estimators.entries =
        ParseEstimatorList("", "peeploc,peeploc_huber=peeploc(loss=huber),naive").value();
    auto status = RunScenarioSeeds(app::BuiltinRegistry(), scenarios, tasks, options,
                                   [&](size_t i, ScenarioRun& run) {
                                     text[i] = analysis::RunJson(run.evaluation.errors);
                                     return Status::Ok();
                                   });
    EXPECT_TRUE(status.ok()) << status.error().ToString();
    return text;
  };
  const auto one = measure(1);
  const auto two = measure(2);
  EXPECT_EQ(one, two);
  EXPECT_NE(one[0], one[1]);  // other seeds, other data
  EXPECT_NE(one[0].find("\"seed\": 1,"), std::string::npos);
  EXPECT_NE(one[3].find("\"seed\": 4,"), std::string::npos);
}

// A failure stops new tasks; the error reported is the lowest failed task's,
// labelled, whatever finished first.
TEST(EvalRunLoop, FailureReportsTheLowestFailedTask) {
  const std::vector<sim::Scenario> scenarios = {Minimal()};
  const std::vector<uint64_t> seeds = {1, 2, 3, 4, 5, 6};
  const std::vector<RunTask> tasks = ScenarioSeedTasks(scenarios.size(), seeds);
  for (int threads : {1, 2}) {
    std::atomic<int> consumed{0};
    RunLoopOptions options;
    options.threads = threads;
    options.estimators.entries = ParseEstimatorList("", "peeploc").value();
    auto status = RunScenarioSeeds(app::BuiltinRegistry(), scenarios, tasks, options,
                                   [&](size_t i, ScenarioRun&) -> Status {
                                     ++consumed;
                                     if (i != 1 && i != 2) return Status::Ok();
                                     Error e;
                                     e.message = "consumer failed at " + std::to_string(i);
                                     return e;
                                   });
    ASSERT_FALSE(status.ok());
    EXPECT_EQ(status.error().message, "consumer failed at 1") << threads;
    EXPECT_LT(consumed.load(), 6) << threads;  // the loop stopped starting tasks
  }
  // A failed run (not its consumer) carries the task label.
  RunLoopOptions options;
  options.estimators.entries = ParseEstimatorList("", "no_such_estimator").value();
  options.task_label = [](size_t k) { return "run " + std::to_string(k); };
  auto status = RunScenarioSeeds(app::BuiltinRegistry(), scenarios, tasks, options, nullptr);
  ASSERT_FALSE(status.ok());
  EXPECT_EQ(status.error().message.rfind("run 0: ", 0), 0u) << status.error().message;
}

#ifdef _OPENMP
// An estimator that fixes nobody and records the size of the team its own
// parallel region gets: what an estimator's inner region (APs fitted in
// parallel) would use.
std::atomic<int> g_inner_team{0};
class TeamProbe final : public est::Estimator {
 public:
  std::string_view name() const override { return "team_probe"; }
  Result<est::EstimatorOutput> Run(const Observations& obs, const est::ApTruthView*) const override {
    int team = 0;
#pragma omp parallel
    {
#pragma omp single
      team = omp_get_num_threads();
    }
    int seen = g_inner_team.load();
    while (team > seen && !g_inner_team.compare_exchange_weak(seen, team)) {
    }
    est::EstimatorOutput out;
    out.fixes.resize(obs.test_points.size());
    for (size_t p = 0; p < out.fixes.size(); ++p) out.fixes[p].point = static_cast<int32_t>(p);
    return out;
  }
};

// -j N caps the whole process at about N threads (core/parallel.h): runs in
// parallel first, each run's inner regions serial; a single run thread gives
// its inner regions the whole budget. Before, a one-task loop's inner regions
// (and `peeploc run -j N`'s) took every core. Asserted against the machine's
// core count, so it can fail only where there are 2 or more cores; the byte
// identity across N is run_cli_test's.
TEST(EvalRunLoop, InnerRegionsGetWhatIsLeftOfTheBudget) {
  est::Registry registry;
  ASSERT_TRUE(registry
                  .Register("team_probe", "probe", {},
                            [](const est::ParamValues&) -> Result<std::unique_ptr<est::Estimator>> {
                              return std::unique_ptr<est::Estimator>(new TeamProbe());
                            })
                  .ok());
  const std::vector<sim::Scenario> scenarios = {Minimal()};
  auto inner_team = [&](int threads, std::vector<uint64_t> seeds) {
    g_inner_team = 0;
    RunLoopOptions options;
    options.threads = threads;
    options.estimators.entries = ParseEstimatorList("", "team_probe").value();
    const auto tasks = ScenarioSeedTasks(1, seeds);
    auto status = RunScenarioSeeds(registry, scenarios, tasks, options, nullptr);
    EXPECT_TRUE(status.ok()) << status.error().ToString();
    return g_inner_team.load();
  };
  const int cores = omp_get_num_procs();
  omp_set_num_threads(cores);  // what OpenMP defaults to: every core
  EXPECT_EQ(inner_team(1, {1}), 1);
  EXPECT_EQ(inner_team(2, {1, 2}), 1);  // two runs at once, each serial inside
  EXPECT_EQ(inner_team(2, {1}), 2);        // one run: the whole budget inside
  EXPECT_EQ(inner_team(3, {1}), 3);
  // LimitThreads (what `peeploc run -j N` calls) caps the regions this thread starts.
  LimitThreads(1);
  EXPECT_EQ(omp_get_max_threads(), 1);
  int team = 0;
#pragma omp parallel
  {
#pragma omp single
    team = omp_get_num_threads();
  }
  EXPECT_EQ(team, 1);
  omp_set_num_threads(cores);
  const ThreadSplit split = SplitThreads(8, 3);
  EXPECT_EQ(split.outer, 3);
  EXPECT_EQ(split.inner, 1);
  EXPECT_EQ(SplitThreads(8, 1).inner, 8);
  EXPECT_EQ(SplitThreads(0, 0).outer, 1);
}
#endif

TEST(EvalBlocks, ClientThenApAndWhoHasThem) {
  ASSERT_EQ(StatBlocks().size(), 2u);
  EXPECT_EQ(StatBlocks()[0].name, "client");
  EXPECT_EQ(StatBlocks()[1].name, "ap");
  EXPECT_FALSE(StatBlocks()[0].ap_names);
  EXPECT_TRUE(StatBlocks()[1].ap_names);
  analysis::EstimatorErrors fingerprint;  // maps no APs
  fingerprint.client_errors_m = {1.0, 3.0};
  fingerprint.client_fixed = 2;
  fingerprint.client_discarded = 1;
  EXPECT_TRUE(StatBlocks()[0].present(fingerprint));
  EXPECT_FALSE(StatBlocks()[1].present(fingerprint));
  fingerprint.maps_aps = true;
  EXPECT_TRUE(StatBlocks()[1].present(fingerprint));
  const BlockStats stats = ComputeBlockStats(fingerprint, /*has_truth=*/true);
  EXPECT_EQ(stats[0].count, 2);
  EXPECT_EQ(stats[0].discarded, 1);
  EXPECT_DOUBLE_EQ(stats[0].mean_m, 2.0);
  EXPECT_EQ(stats[1].count, 0);
  // Without truth: counts only.
  const BlockStats counts = ComputeBlockStats(fingerprint, /*has_truth=*/false);
  EXPECT_EQ(counts[0].count, 2);
  EXPECT_FALSE(counts[0].has_errors);
}

}  // namespace
}  // namespace peeploc::eval
