// The whole paper reproduction as `peeploc paper` runs it, without HDF5 output:
// for floorplans A, B, C, D1, D2 (scenarios/paper, Table 2) and seeds 1..10,
// ConfigureEstimators + sim::Simulate + EvaluateDataset (eval/configure.h, run.h), all
// on one thread. Also one floorplan at a time, split into its simulation and
// its estimation, to show where the time goes.
//
//   BM_PaperReproduction: items = runs (50 per iteration).
//   BM_PaperFloorplan/<k>/<stage>: floorplan k (0 = A ... 4 = D2), seeds 1..10;
//     stage 0 = simulate only, 1 = simulate + estimate.
//
//   build-perf/bench/paper_benchmark --benchmark_repetitions=5
//     --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "peeploc/app/pipeline.h"
#include "peeploc/eval/run.h"
#include "peeploc/sim/scenario_loader.h"
#include "peeploc/sim/simulate.h"
#include "source_dir.h"

namespace {

constexpr std::array<const char*, 5> kFloorplans = {"A", "B", "C", "D1", "D2"};
constexpr uint64_t kSeeds = 10;

using peeploc::bench::SourceDir;

// One run of the paper loop; false (and the state marked) on any error.
bool RunOne(benchmark::State& state, const peeploc::sim::Scenario& scenario, uint64_t seed,
            bool estimate, int64_t* measurements) {
  peeploc::sim::SimulateOptions options;
  options.seed = seed;
  options.threads = 1;
  peeploc::sim::SimulateStats stats;
  auto dataset = peeploc::sim::Simulate(scenario, options, &stats);
  if (!dataset.ok()) {
    state.SkipWithError(dataset.error().ToString().c_str());
    return false;
  }
  *measurements += stats.crowd_measurements + stats.test_measurements;
  if (!estimate) return true;
  // The paper's own ranging estimators (the end-to-end time target of
  // docs/benchmarks.md is defined for them); the fingerprint/FTM/RSS baselines
  // have their own benchmarks.
  static const std::vector<std::string> kPaperEstimators = {"peeploc", "naive", "oracle_naive",
                                                            "oracle_slope"};
  auto estimators = peeploc::eval::ConfigureEstimators(peeploc::app::BuiltinRegistry(), &scenario,
                                                       kPaperEstimators);
  if (!estimators.ok()) {
    state.SkipWithError(estimators.error().ToString().c_str());
    return false;
  }
  auto outcome = peeploc::eval::EvaluateDataset(dataset.value(), estimators.value(), scenario.name);
  if (!outcome.ok()) {
    state.SkipWithError(outcome.error().ToString().c_str());
    return false;
  }
  benchmark::DoNotOptimize(outcome.value().errors);
  return true;
}

std::vector<peeploc::sim::Scenario> LoadAll(benchmark::State& state) {
  std::vector<peeploc::sim::Scenario> out;
  for (const char* name : kFloorplans) {
    auto s = peeploc::sim::LoadScenarioFile(SourceDir() + "/scenarios/paper/" + name + ".yaml");
    if (!s.ok()) {
      state.SkipWithError(s.error().ToString().c_str());
      return {};
    }
    out.push_back(std::move(s).value());
  }
  return out;
}

void BM_PaperReproduction(benchmark::State& state) {
  const auto scenarios = LoadAll(state);
  if (scenarios.empty()) return;
  int64_t runs = 0;
  int64_t measurements = 0;
  for (auto _ : state) {
    for (const auto& scenario : scenarios) {
      for (uint64_t seed = 1; seed <= kSeeds; ++seed) {
        if (!RunOne(state, scenario, seed, true, &measurements)) return;
        ++runs;
      }
    }
  }
  state.SetItemsProcessed(runs);
  state.counters["measurements_per_s"] =
      benchmark::Counter(static_cast<double>(measurements), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_PaperReproduction)->Unit(benchmark::kSecond)->MeasureProcessCPUTime()->UseRealTime();

void BM_PaperFloorplan(benchmark::State& state) {
  const auto scenarios = LoadAll(state);
  if (scenarios.empty()) return;
  const auto& scenario = scenarios[static_cast<size_t>(state.range(0))];
  const bool estimate = state.range(1) != 0;
  int64_t runs = 0;
  int64_t measurements = 0;
  for (auto _ : state) {
    for (uint64_t seed = 1; seed <= kSeeds; ++seed) {
      if (!RunOne(state, scenario, seed, estimate, &measurements)) return;
      ++runs;
    }
  }
  state.SetItemsProcessed(runs);
  state.SetLabel(kFloorplans[static_cast<size_t>(state.range(0))]);
  state.counters["measurements_per_s"] =
      benchmark::Counter(static_cast<double>(measurements), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_PaperFloorplan)
    ->ArgNames({"floorplan", "estimate"})
    ->ArgsProduct({{0, 1, 2, 3, 4}, {0, 1}})
    ->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
