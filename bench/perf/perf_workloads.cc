// Fixed workloads for the perf CI tier (.ci/tiers/perf.sh, docs/benchmarks.md
// "Instruction-count gate"): each one runs once inside peeploc_perf_measured(),
// the only function callgrind collects in (--collect-atstart=no
// --toggle-collect=peeploc_perf_measured), so loading the scenario and drawing
// the samples are not counted. bench/perf/perf_compare.py then keeps only the
// instructions executed in this executable's own object (the project's static
// libraries and the Eigen code inlined into them), not glibc/libm/libstdc++/
// libgomp/hdf5, whose per-CPU code choices would move the baseline.
//
//   perf_workloads <workload> [--slowdown F]
//
// Workloads (all single-threaded, fixed seeds):
//   simulate_a        sim::Simulate of scenarios/paper/A.yaml (crowd rows kept)
//   ap_discovery_10k  FitApLocation (paper Eq. 6, default 3 starts) on 10,000 samples
//   client_fix        FitClientPosition (Eq. 8) with 9 APs, 200 test points
//   tracker_step      RangingEkf: 500 steps of one PDR prediction and 10 ranging updates
// and, not gated by the tier (docs/benchmarks.md "peeploc_nlos's AP fit, session 10"):
//   ap_discovery_1k   FitApLocation on 1,000 samples
//   ap_nlos_1k        FitApNlos on 1,000 / 10,000 samples with an Exp(8 ns) excess
//   ap_nlos_10k       (bench::DrawApExcessSamples), and FitApLocation on the same
//   ap_eq6_excess_1k  samples (ap_eq6_excess_*): the ratio issue 20 bounds
//   ap_eq6_excess_10k
//   ap_huber_10k      FitApLocation with loss=huber / cauchy on 10,000 samples
//   ap_cauchy_10k
//
// --slowdown F (F >= 0) repeats a fraction F of the workload inside the
// measured function: the deliberate slowdown with which the tier's self-check
// and the PerfGate test show that the comparison fails (simulate_a and
// ap_discovery_10k, which are one call, run it twice when F > 0).
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <numbers>
#include <string>
#include <vector>

#include "ap_samples.h"
#include "peeploc/core/random.h"
#include "peeploc/core/ranging_model.h"
#include "peeploc/estimators/nlos_fit.h"
#include "peeploc/estimators/ranging_fit.h"
#include "peeploc/estimators/track_ekf.h"
#include "peeploc/sim/scenario_loader.h"
#include "peeploc/sim/simulate.h"

namespace {

using namespace peeploc;

const Rect kBox = bench::kApBox;

// A checksum of every result, printed, so the optimizer keeps the work.
double g_checksum = 0.0;

using Samples = bench::ApSamples;

// 9 APs as in BM_ClientFix/9, heard from `points` test points.
std::vector<std::vector<est::ClientAp>> DrawClientProblems(int points) {
  RandomStream r(43, EntityKind::kAp, 0, Purpose::kApPlacement);
  std::vector<est::ClientAp> aps(9);
  for (est::ClientAp& a : aps) {
    a.x_m = r.Uniform(0, 60);
    a.y_m = r.Uniform(0, 40);
    a.offset_ns = r.Uniform(9000, 11000);
    a.slope_ns_per_m = kTwoOverC_ns_per_m * r.Uniform(1.0, 1.5);
  }
  std::vector<std::vector<est::ClientAp>> problems;
  for (int p = 0; p < points; ++p) {
    const double px = r.Uniform(2, 58), py = r.Uniform(2, 38);
    for (est::ClientAp& a : aps) {
      a.rtt_ns = PredictRttNs(PlanarDistanceM(px, py, a.x_m, a.y_m), a.offset_ns,
                              a.slope_ns_per_m) + r.Normal(0.0, 4.0);
    }
    problems.push_back(aps);
  }
  return problems;
}

struct Workload {
  std::string name;
  sim::Scenario scenario;
  Samples samples;
  std::vector<std::vector<est::ClientAp>> clients;
  int units = 1;  // calls (simulate_a, ap_discovery_10k), fixes or EKF steps
};

void RunUnits(const Workload& w, int units) {
  if (w.name == "simulate_a") {
    sim::SimulateOptions options;
    options.threads = 1;
    for (int u = 0; u < units; ++u) {
      auto dataset = sim::Simulate(w.scenario, options, nullptr);
      if (!dataset.ok()) {
        std::fprintf(stderr, "perf_workloads: %s\n", dataset.error().ToString().c_str());
        std::exit(1);
      }
      g_checksum += static_cast<double>(dataset.value().obs.crowd.rtt_cycles.size());
    }
  } else if (w.name.starts_with("ap_nlos_")) {
    est::NlosFitOptions o;
    o.ap.bounds = kBox;
    est::FitWorkspace ws;
    for (int u = 0; u < units; ++u) {
      const est::NlosApFit fit = est::FitApNlos(w.samples.x, w.samples.y, w.samples.t,
                                                w.samples.rssi, o, &ws);
      g_checksum += fit.x_m + fit.y_m;
    }
  } else if (w.name.starts_with("ap_")) {  // FitApLocation (ap_discovery_*, ap_eq6_*, robust)
    est::ApFitOptions o;
    o.bounds = kBox;
    if (w.name == "ap_huber_10k") o.loss = est::Loss::kHuber;
    if (w.name == "ap_cauchy_10k") o.loss = est::Loss::kCauchy;
    est::FitWorkspace ws;
    for (int u = 0; u < units; ++u) {
      const est::ApFit fit = est::FitApLocation(w.samples.x, w.samples.y, w.samples.t,
                                                w.samples.rssi, o, &ws);
      g_checksum += fit.x_m + fit.y_m;
    }
  } else if (w.name == "client_fix") {
    est::ClientFitOptions o;
    o.bounds = kBox;
    for (int u = 0; u < units; ++u) {
      const est::ClientPosition p =
          est::FitClientPosition(w.clients[static_cast<size_t>(u) % w.clients.size()], o);
      g_checksum += p.x_m + p.y_m;
    }
  } else {  // tracker_step: BM_EkfUpdate/10's step
    RandomStream rng(3);
    est::RangingEkf ekf;
    ekf.Init(20.0, 10.0, 3.0, 0.0);
    ekf.SetPdrBiasPrior(0.05, 0.03);
    double t = 0.0;
    for (int u = 0; u < units; ++u) {
      t += 0.25;
      ekf.PredictPdr(0.3 * std::cos(0.05 * t), 0.3 * std::sin(0.05 * t));
      for (int j = 0; j < 10; ++j) {
        const double a = 2.0 * std::numbers::pi * j / 10;
        const double ax = 20.0 + 15.0 * std::cos(a), ay = 10.0 + 9.0 * std::sin(a);
        const double d = std::hypot(ekf.state()(0) - ax, ekf.state()(1) - ay);
        ekf.Update(est::ClientAp{ax, ay, 10000.0, kTwoOverC_ns_per_m,
                                 10000.0 + kTwoOverC_ns_per_m * d + 5.0 * rng.Normal()},
                   400.0);
      }
      g_checksum += ekf.state()(0);
    }
  }
}

}  // namespace

// The measured region: callgrind collects from entry to return of this
// function only (extern "C", never inlined, so the tier can name it).
extern "C" __attribute__((noinline)) void peeploc_perf_measured(const Workload* w, int units) {
  RunUnits(*w, units);
}

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr,
                 "usage: perf_workloads simulate_a|ap_discovery_10k|client_fix|tracker_step "
                 "[--slowdown F]\n       (ungated: ap_discovery_1k, ap_nlos_1k|10k, "
                 "ap_eq6_excess_1k|10k, ap_huber_10k, ap_cauchy_10k)\n");
    return 2;
  }
  Workload w;
  w.name = argv[1];
  double slowdown = 0.0;
  for (int i = 2; i < argc; ++i) {
    const std::string arg = argv[i];
    char* end = nullptr;
    if (arg == "--slowdown" && i + 1 < argc) {
      slowdown = std::strtod(argv[++i], &end);
      if (*end != '\0' || !(slowdown >= 0.0)) {
        std::fprintf(stderr, "perf_workloads: --slowdown wants a number >= 0, got '%s'\n", argv[i]);
        return 2;
      }
    } else {
      std::fprintf(stderr, "perf_workloads: unknown argument '%s'\n", arg.c_str());
      return 2;
    }
  }
  if (w.name == "simulate_a") {
    auto scenario = sim::LoadScenarioFile(std::string(PEEPLOC_SOURCE_DIR) + "/scenarios/paper/A.yaml");
    if (!scenario.ok()) {
      std::fprintf(stderr, "perf_workloads: %s\n", scenario.error().ToString().c_str());
      return 1;
    }
    w.scenario = std::move(scenario).value();
  } else if (w.name == "ap_discovery_10k" || w.name == "ap_huber_10k" ||
             w.name == "ap_cauchy_10k") {
    w.samples = bench::DrawApSamples(10000);
  } else if (w.name == "ap_discovery_1k") {
    w.samples = bench::DrawApSamples(1000);
  } else if (w.name == "ap_nlos_1k" || w.name == "ap_eq6_excess_1k") {
    w.samples = bench::DrawApExcessSamples(1000);
  } else if (w.name == "ap_nlos_10k" || w.name == "ap_eq6_excess_10k") {
    w.samples = bench::DrawApExcessSamples(10000);
  } else if (w.name == "client_fix") {
    w.clients = DrawClientProblems(200);
    w.units = 200;
  } else if (w.name == "tracker_step") {
    w.units = 500;
  } else {
    std::fprintf(stderr, "perf_workloads: unknown workload '%s'\n", w.name.c_str());
    return 2;
  }
  int units = w.units;
  if (slowdown > 0.0) {
    units += std::max(1, static_cast<int>(std::lround(slowdown * w.units)));
  }
  peeploc_perf_measured(&w, units);
  std::printf("%s units=%d checksum=%.6f\n", w.name.c_str(), units, g_checksum);
  return 0;
}
