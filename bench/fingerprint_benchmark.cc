// Fingerprint baselines: XGBoost training and prediction time, and kNN
// prediction time against the number of training fingerprints; rss_ranging on
// floorplan A (seed 1) with per-sample fitting (bin 0) and 1 m binning.
//   build-base/bench/fingerprint_benchmark
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "peeploc/app/pipeline.h"
#include "peeploc/sim/scenario_loader.h"
#include "peeploc/sim/simulate.h"

#include "peeploc/baselines/baselines.h"
#include "peeploc/core/random.h"
#include "source_dir.h"

namespace {

using peeploc::baselines::FingerprintMatrix;

// n fingerprints over `aps` APs placed on a 100 m x 50 m floor, log-distance
// RSSI with 4 dB noise, unheard below -90 dBm.
FingerprintMatrix Synthetic(size_t n, size_t aps, uint64_t seed) {
  peeploc::RandomStream rng(seed);
  std::vector<double> ax(aps), ay(aps);
  for (size_t j = 0; j < aps; ++j) {
    ax[j] = rng.Uniform(0, 100);
    ay[j] = rng.Uniform(0, 50);
  }
  FingerprintMatrix m;
  m.dims = aps;
  m.rows = n;
  for (size_t i = 0; i < n; ++i) {
    const double x = rng.Uniform(0, 100), y = rng.Uniform(0, 50);
    int heard = 0;
    for (size_t j = 0; j < aps; ++j) {
      const double d = std::max(1.0, std::hypot(x - ax[j], y - ay[j]));
      const double r = -40.0 - 30.0 * std::log10(d) + rng.Normal(0.0, 4.0);
      m.rssi_dbm.push_back(r >= -90.0 ? static_cast<float>(r) : NAN);
      heard += r >= -90.0;
    }
    m.x_m.push_back(x);
    m.y_m.push_back(y);
    m.floor.push_back(0);
    m.heard.push_back(heard);
  }
  return m;
}

void BM_KnnPredict(benchmark::State& state) {
  const auto train = Synthetic(static_cast<size_t>(state.range(0)), 50, 1);
  const auto test = Synthetic(100, 50, 2);
  std::vector<double> x, y;
  for (auto _ : state) {
    peeploc::baselines::KnnPredict(train, test, 3, -100.0, true, &x, &y);
    benchmark::DoNotOptimize(x.data());
  }
  state.SetItemsProcessed(state.iterations() * 100);  // test fingerprints
  state.counters["train"] = static_cast<double>(state.range(0));
}
BENCHMARK(BM_KnnPredict)->RangeMultiplier(4)->Range(256, 16384)->Unit(benchmark::kMillisecond);

void BM_XgbTrainPredict(benchmark::State& state) {
  const auto train = Synthetic(static_cast<size_t>(state.range(0)), 50, 1);
  const auto test = Synthetic(100, 50, 2);
  // Boosting with the defaults, or a forest of 100 bootstrap trees (one round,
  // no shrinkage, 80 % of rows and of columns per node).
  const peeploc::baselines::XgbParams p =
      state.range(1) == 1 ? peeploc::baselines::XgbParams{.random_forest = true, .rounds = 1, .parallel_trees = 100,
                                                          .max_depth = 8, .eta = 1.0, .subsample = 0.8,
                                                          .colsample_bynode = 0.8}
                          : peeploc::baselines::XgbParams{};
  std::vector<double> x, y;
  for (auto _ : state) {
    benchmark::DoNotOptimize(peeploc::baselines::XgbFitPredict(train, test, p, &x, &y).ok());
  }
  state.counters["train"] = static_cast<double>(state.range(0));
}
// Arg 1: 0 = boosted (100 rounds), 1 = forest (100 trees). Training dominates;
// the prediction share is what BM_XgbPredictOnly isolates below.
BENCHMARK(BM_XgbTrainPredict)->ArgsProduct({{256, 1024, 4096}, {0, 1}})->Unit(benchmark::kMillisecond);

// Prediction time: the same fit on 1 training row set, predicting many rows,
// minus nothing: reported per predicted fingerprint via items/s.
void BM_XgbPredictScaling(benchmark::State& state) {
  const auto train = Synthetic(1024, 50, 1);
  const auto test = Synthetic(static_cast<size_t>(state.range(0)), 50, 2);
  peeploc::baselines::XgbParams p;
  std::vector<double> x, y;
  for (auto _ : state) {
    benchmark::DoNotOptimize(peeploc::baselines::XgbFitPredict(train, test, p, &x, &y).ok());
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
}
BENCHMARK(BM_XgbPredictScaling)->Arg(100)->Arg(10000)->Unit(benchmark::kMillisecond);

using peeploc::bench::SourceDir;

// Arg: sample_bin_m in metres (0 = the per-sample grid search of before).
void BM_RssRanging(benchmark::State& state) {
  static const peeploc::Dataset dataset = [] {
    auto s = peeploc::sim::LoadScenarioFile(SourceDir() + "/scenarios/paper/A.yaml");
    if (!s.ok()) {
      std::fprintf(stderr, "%s\n", s.error().ToString().c_str());
      std::abort();
    }
    peeploc::sim::SimulateOptions options;
    options.seed = 1;
    auto d = peeploc::sim::Simulate(s.value(), options);
    if (!d.ok()) {
      std::fprintf(stderr, "%s\n", d.error().ToString().c_str());
      std::abort();
    }
    return std::move(d).value();
  }();
  auto e = peeploc::app::BuiltinRegistry().Create(
      "rss_ranging", {{"sample_bin_m", std::to_string(state.range(0))}});
  if (!e.ok()) {
    state.SkipWithError(e.error().message.c_str());
    return;
  }
  for (auto _ : state) {
    auto out = e.value()->Run(dataset.obs, nullptr);
    benchmark::DoNotOptimize(out.ok());
  }
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(dataset.obs.crowd.size()));
  state.counters["crowd_rows"] = static_cast<double>(dataset.obs.crowd.size());
}
BENCHMARK(BM_RssRanging)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

}  // namespace
BENCHMARK_MAIN();
