// Cost of PeepLoc's fits (paper Sections 4.2-4.3) against problem size.
//
//   build-<x>/bench/estimators_benchmark --benchmark_repetitions=5
//       --benchmark_report_aggregates_only=true     (one command line)
//
// BM_ApDiscovery/<samples>/<starts>: Eq. 6 for one AP (grid + starts + 1 LM refinements).
// BM_ApDiscoveryLoss/<samples>/<loss>: the same with loss=huber (0) or cauchy (1).
// BM_ApNlos/<samples>/<excess>: peeploc_nlos's AP fit (FitApNlos: its Eq. 6 start
//   fit plus the 6-parameter likelihood; excess 0 = exponential, 1 = none) on the
//   same samples as BM_ApDiscovery/<samples>/3, so the two compare directly.
// BM_ApNlosExcessData/<samples>/<fit>: both fits on samples with an exponential excess.
// BM_ClientFix/<aps>: Eq. 8 for one test point.
// BM_PeeplocRun/<samples per AP>: the whole estimator on 9 APs and 100 test points.
#include <benchmark/benchmark.h>

#include <cmath>
#include <vector>

#include "peeploc/core/random.h"
#include "peeploc/core/ranging_model.h"
#include "peeploc/estimators/nlos_fit.h"
#include "peeploc/estimators/ranging_fit.h"
#include "peeploc/estimators/registry.h"
#include "ap_samples.h"

namespace peeploc::est {
namespace {

const Rect kBox = bench::kApBox;
using Samples = bench::ApSamples;
Samples Draw(int n) { return bench::DrawApSamples(n); }

// FitApLocation with `o` (the box set here) on range(0) samples.
void RunApDiscovery(benchmark::State& state, ApFitOptions o) {
  const Samples s = Draw(static_cast<int>(state.range(0)));
  o.bounds = kBox;
  FitWorkspace ws;
  for (auto _ : state) {
    ApFit fit = FitApLocation(s.x, s.y, s.t, s.rssi, o, &ws);
    benchmark::DoNotOptimize(fit);
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
}

void BM_ApDiscovery(benchmark::State& state) {
  ApFitOptions o;
  o.starts = static_cast<int>(state.range(1));
  RunApDiscovery(state, o);
}
BENCHMARK(BM_ApDiscovery)
    ->ArgsProduct({{1000, 10000, 100000}, {3}})
    ->ArgsProduct({{1000}, {1, 2, 4, 8, 16}})
    ->Unit(benchmark::kMicrosecond);

// BM_ApDiscoveryLoss/<samples>/<loss>: BM_ApDiscovery/<samples>/3 with the
// robust losses (0 = Huber, 1 = Cauchy, at the default 10 ns scale).
void BM_ApDiscoveryLoss(benchmark::State& state) {
  ApFitOptions o;
  o.loss = state.range(1) == 0 ? Loss::kHuber : Loss::kCauchy;
  RunApDiscovery(state, o);
}
BENCHMARK(BM_ApDiscoveryLoss)->ArgsProduct({{1000, 10000}, {0, 1}})->Unit(benchmark::kMicrosecond);

void BM_ApNlos(benchmark::State& state) {
  const Samples s = Draw(static_cast<int>(state.range(0)));
  NlosFitOptions o;
  o.ap.bounds = kBox;
  o.excess = state.range(1) == 0 ? ExcessModel::kExponential : ExcessModel::kNone;
  FitWorkspace ws;
  for (auto _ : state) {
    NlosApFit fit = FitApNlos(s.x, s.y, s.t, s.rssi, o, &ws);
    benchmark::DoNotOptimize(fit);
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
}
BENCHMARK(BM_ApNlos)->ArgsProduct({{1000, 10000, 100000}, {0, 1}})->Unit(benchmark::kMicrosecond);

// The same two fits on samples with a one-sided excess (Exp, mean 8 ns) on top
// of the 4 ns noise: what the builders see on the paper's scenarios (Gaussian
// data above is peeploc_nlos's worst case: mu goes to its bound and the solver
// needs many iterations). <fit>: 0 = Eq. 6 (FitApLocation), 1 = FitApNlos.
void BM_ApNlosExcessData(benchmark::State& state) {
  const Samples s = bench::DrawApExcessSamples(static_cast<int>(state.range(0)));
  NlosFitOptions o;
  o.ap.bounds = kBox;
  FitWorkspace ws;
  for (auto _ : state) {
    if (state.range(1) == 0) {
      ApFit fit = FitApLocation(s.x, s.y, s.t, s.rssi, o.ap, &ws);
      benchmark::DoNotOptimize(fit);
    } else {
      NlosApFit fit = FitApNlos(s.x, s.y, s.t, s.rssi, o, &ws);
      benchmark::DoNotOptimize(fit);
    }
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
}
BENCHMARK(BM_ApNlosExcessData)
    ->ArgsProduct({{1000, 10000, 100000}, {0, 1}})
    ->Unit(benchmark::kMicrosecond);

void BM_ClientFix(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  RandomStream r(43, EntityKind::kAp, 0, Purpose::kApPlacement);
  std::vector<ClientAp> aps;
  for (int j = 0; j < n; ++j) {
    ClientAp a;
    a.x_m = r.Uniform(0, 60);
    a.y_m = r.Uniform(0, 40);
    a.offset_ns = r.Uniform(9000, 11000);
    a.slope_ns_per_m = kTwoOverC_ns_per_m * r.Uniform(1.0, 1.5);
    a.rtt_ns = PredictRttNs(PlanarDistanceM(31.0, 12.0, a.x_m, a.y_m), a.offset_ns,
                            a.slope_ns_per_m) + r.Normal(0.0, 4.0);
    aps.push_back(a);
  }
  ClientFitOptions o;
  o.bounds = kBox;
  for (auto _ : state) {
    ClientPosition p = FitClientPosition(aps, o);
    benchmark::DoNotOptimize(p);
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
}
BENCHMARK(BM_ClientFix)->Arg(4)->Arg(9)->Unit(benchmark::kMicrosecond);

void BM_PeeplocRun(benchmark::State& state) {
  const int per_ap = static_cast<int>(state.range(0));
  const int m = 9, points = 100, readings = 10;
  Observations obs;
  obs.world.bounds = kBox;
  obs.device_names = {"esp32"};
  obs.walks.device = {0};
  obs.walks.start_ns = obs.walks.switch_ns = obs.walks.end_ns = {0};
  obs.test_points.device.assign(points, 0);
  std::vector<double> ax, ay, ac;
  for (int j = 0; j < m; ++j) {
    RandomStream r(44, EntityKind::kAp, static_cast<uint64_t>(j), Purpose::kApPlacement);
    obs.aps.bssid.push_back("ap" + std::to_string(j));
    ax.push_back(r.Uniform(3, 57));
    ay.push_back(r.Uniform(3, 37));
    ac.push_back(r.Uniform(9000, 11000));
    for (int i = 0; i < per_ap; ++i) {
      const double x = r.Uniform(0, 60), y = r.Uniform(0, 40);
      const double t = PredictRttNs(PlanarDistanceM(x, y, ax[j], ay[j]), ac[j]) + r.Normal(0, 4);
      obs.crowd.time_ns.push_back(i);
      obs.crowd.walk.push_back(0);
      obs.crowd.est_x_m.push_back(x);
      obs.crowd.est_y_m.push_back(y);
      obs.crowd.ap.push_back(j);
      obs.crowd.rtt_cycles.push_back(NsToCyclesFloor(t));
      obs.crowd.rtt_ns.push_back(t);
      obs.crowd.rssi_dbm.push_back(-50.0);
    }
  }
  RandomStream r(45, EntityKind::kTestPoint, 0, Purpose::kTestReadings);
  for (int p = 0; p < points; ++p) {
    const double x = r.Uniform(1, 59), y = r.Uniform(1, 39);
    for (int k = 0; k < readings; ++k) {
      for (int j = 0; j < m; ++j) {
        obs.test.point.push_back(p);
        obs.test.time_ns.push_back(k);
        obs.test.ap.push_back(j);
        const double t = PredictRttNs(PlanarDistanceM(x, y, ax[j], ay[j]), ac[j]) + r.Normal(0, 4);
        obs.test.rtt_cycles.push_back(NsToCyclesFloor(t));
        obs.test.rtt_ns.push_back(t);
        obs.test.rssi_dbm.push_back(-50.0);
      }
    }
  }
  Registry registry;
  RegisterBuiltinEstimators(registry);
  auto est = registry.Create("peeploc", {});
  for (auto _ : state) {
    auto out = est.value()->Run(obs, nullptr);
    benchmark::DoNotOptimize(out);
  }
  state.SetItemsProcessed(state.iterations() * per_ap * m);
}
BENCHMARK(BM_PeeplocRun)->Arg(1000)->Arg(10000)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace peeploc::est

BENCHMARK_MAIN();
