// The C++ half of the scipy peer comparison (bench/peer/peer_compare.py,
// docs/peer-comparison.md). Simulates one scenario, exports exactly the data
// our fits see as CSV, and times our fits on it:
//
//   AP discovery, Eq. 6:  min over (x, y, c) of sum_i (t_i - (2/c_light ||p_i - a|| + c))^2,
//                         (x, y) in the building box, c in [8, 12] us
//   Client fix,   Eq. 8:  min over p of sum_j (t_j - (alpha_j ||p - a_j|| + c_j))^2, p in the box
//
// Two timings per problem:
//   own      FitApLocation / FitClientPosition with their defaults (grid of start
//            candidates, best local minima plus a weighted centroid refined by LM);
//   2start   the same function reduced to exactly two LM solves from starts the
//            CSV records (one grid cell, i.e. the box centre, plus the centroid),
//            so that scipy can run the same local solves from the same starts.
//            Our time for it includes the fit's fixed overhead (filtering,
//            spread test, covariance), so per start it flatters scipy, not us.
//
// Usage: peer_fits SCENARIO.yaml SEED OUT_DIR [REPEATS]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

#include "peeploc/core/ranging_model.h"
#include "peeploc/estimators/ranging_fit.h"
#include "peeploc/core/statistics.h"
#include "peeploc/sim/scenario_loader.h"
#include "peeploc/sim/simulate.h"

namespace {

using peeploc::est::ApFit;
using peeploc::est::ApFitOptions;
using peeploc::est::ClientAp;
using peeploc::est::ClientFitOptions;
using peeploc::est::ClientPosition;
using peeploc::est::FitStatus;
using peeploc::Median;

// Median seconds per call of `fn` over `repeats` timed batches.
template <typename Fn>
double TimePerCall(int repeats, int calls_per_batch, Fn&& fn) {
  std::vector<double> t;
  for (int r = 0; r < repeats; ++r) {
    const auto a = std::chrono::steady_clock::now();
    for (int k = 0; k < calls_per_batch; ++k) fn();
    const auto b = std::chrono::steady_clock::now();
    t.push_back(std::chrono::duration<double>(b - a).count() / calls_per_batch);
  }
  std::sort(t.begin(), t.end());
  return t[t.size() / 2];
}

// The start c of FitApLocation's profile: the mean of t - k d, clamped to the
// offset bounds (exact with grid_samples >= n, i.e. stride 1).
double ProfileOffset(const std::vector<double>& x, const std::vector<double>& y,
                     const std::vector<double>& t, double px, double py, const ApFitOptions& o) {
  const double ref = t[0];
  double s = 0;
  for (size_t i = 0; i < t.size(); ++i)
    s += t[i] - ref - o.slope_ns_per_m * peeploc::PlanarDistanceM(x[i], y[i], px, py);
  const double c = std::clamp(s / static_cast<double>(t.size()), o.offset_min_ns - ref,
                              o.offset_max_ns - ref);
  return c + ref;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 4) {
    std::fprintf(stderr, "usage: %s SCENARIO.yaml SEED OUT_DIR [REPEATS]\n", argv[0]);
    return 2;
  }
  const std::string out_dir = argv[3];
  const int repeats = argc > 4 ? std::max(1, std::atoi(argv[4])) : 7;
  auto scenario = peeploc::sim::LoadScenarioFile(argv[1]);
  if (!scenario.ok()) {
    std::fprintf(stderr, "%s\n", scenario.error().ToString().c_str());
    return 2;
  }
  peeploc::sim::SimulateOptions sim_options;
  sim_options.seed = std::strtoull(argv[2], nullptr, 10);
  auto dataset = peeploc::sim::Simulate(scenario.value(), sim_options);
  if (!dataset.ok()) {
    std::fprintf(stderr, "%s\n", dataset.error().ToString().c_str());
    return 1;
  }
  const peeploc::Observations& obs = dataset->obs;
  std::filesystem::create_directories(out_dir);
  auto open = [&](const char* name) {
    FILE* f = std::fopen((out_dir + "/" + name).c_str(), "w");
    if (f == nullptr) {
      std::perror(name);
      std::exit(1);
    }
    return f;
  };

  // Our estimator's defaults (estimators/src/ranging_estimators.cc: margin 0).
  ApFitOptions own;
  own.bounds = obs.world.bounds;
  ApFitOptions two = own;  // box centre + RSSI centroid, c exact from all samples
  two.max_grid_cells = 1;
  two.starts = 1;
  two.grid_samples = 1 << 30;

  FILE* problem = open("problem.csv");
  std::fprintf(problem, "xmin,ymin,xmax,ymax,cmin,cmax,slope\n%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g\n",
               own.bounds.min.x, own.bounds.min.y, own.bounds.max.x, own.bounds.max.y,
               own.offset_min_ns, own.offset_max_ns, own.slope_ns_per_m);
  std::fclose(problem);

  // Crowd samples per AP (the scenario has one crowd device model, so no device
  // offsets enter: the peeploc estimator would fit the same problem).
  const size_t m = obs.aps.size();
  std::vector<std::vector<double>> xs(m), ys(m), ts(m), rs(m);
  for (size_t k = 0; k < obs.crowd.size(); ++k) {
    const size_t j = static_cast<size_t>(obs.crowd.ap[k]);
    if (!std::isfinite(obs.crowd.est_x_m[k]) || !std::isfinite(obs.crowd.est_y_m[k]) ||
        !std::isfinite(obs.crowd.rtt_ns[k]))
      continue;
    xs[j].push_back(obs.crowd.est_x_m[k]);
    ys[j].push_back(obs.crowd.est_y_m[k]);
    ts[j].push_back(obs.crowd.rtt_ns[k]);
    rs[j].push_back(obs.crowd.rssi_dbm[k]);
  }
  FILE* samples = open("ap_samples.csv");
  std::fprintf(samples, "ap,x_m,y_m,rtt_ns\n");
  FILE* starts = open("ap_starts.csv");
  std::fprintf(starts, "ap,x_m,y_m,c_ns\n");
  FILE* ours = open("ours_ap.csv");
  std::fprintf(ours,
               "ap,samples,status,x_m,y_m,c_ns,x2_m,y2_m,c2_ns,own_s,two_s,iterations,iterations2\n");
  peeploc::est::FitWorkspace ws;
  std::vector<ApFit> fits(m);
  int n_fitted = 0;
  for (size_t j = 0; j < m; ++j) {
    const size_t n = ts[j].size();
    if (n < 10) continue;
    for (size_t i = 0; i < n; ++i)
      std::fprintf(samples, "%zu,%.17g,%.17g,%.17g\n", j, xs[j][i], ys[j][i], ts[j][i]);
    // The two starts of the reduced fit, as FitApLocation computes them.
    const auto& b = own.bounds;
    const double cx = b.min.x + 0.5 * b.width_m(), cy = b.min.y + 0.5 * b.height_m();
    std::fprintf(starts, "%zu,%.17g,%.17g,%.17g\n", j, cx, cy, ProfileOffset(xs[j], ys[j], ts[j], cx, cy, two));
    double rmax = -std::numeric_limits<double>::infinity();
    for (double r : rs[j])
      if (std::isfinite(r)) rmax = std::max(rmax, r);
    double sw = 0, sx = 0, sy = 0;
    for (size_t i = 0; i < n; ++i) {
      const double w = std::isfinite(rs[j][i]) ? std::pow(10.0, 0.1 * (rs[j][i] - rmax)) : 0.0;
      sw += w;
      sx += w * xs[j][i];
      sy += w * ys[j][i];
    }
    const double px = std::clamp(sx / sw, b.min.x, b.max.x), py = std::clamp(sy / sw, b.min.y, b.max.y);
    std::fprintf(starts, "%zu,%.17g,%.17g,%.17g\n", j, px, py, ProfileOffset(xs[j], ys[j], ts[j], px, py, two));

    ApFit fit, fit2;
    const int batch = std::max(1, static_cast<int>(200000 / n));
    const double own_s = TimePerCall(repeats, batch, [&] {
      fit = peeploc::est::FitApLocation(xs[j], ys[j], ts[j], rs[j], own, &ws);
    });
    const double two_s = TimePerCall(repeats, batch, [&] {
      fit2 = peeploc::est::FitApLocation(xs[j], ys[j], ts[j], rs[j], two, &ws);
    });
    fits[j] = fit;
    // iterations: LM iterations of the winning start (ApFit::iterations).
    std::fprintf(ours, "%zu,%zu,%s,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.9g,%.9g,%d,%d\n", j, n,
                 peeploc::est::ToString(fit.status), fit.x_m, fit.y_m, fit.offset_ns, fit2.x_m,
                 fit2.y_m, fit2.offset_ns, own_s, two_s, fit.iterations, fit2.iterations);
    ++n_fitted;
  }
  std::fclose(samples);
  std::fclose(starts);
  std::fclose(ours);

  // Client problems: our AP map with the Eq. 7 slopes (peeploc's defaults:
  // clamp to [0.5, 5] x 2/c), each AP's median RTT at the test point.
  std::vector<double> slope(m, peeploc::kTwoOverC_ns_per_m);
  for (size_t j = 0; j < m; ++j) {
    if (fits[j].status != FitStatus::kConverged) continue;
    slope[j] = peeploc::est::FitApSlope(xs[j], ys[j], ts[j], fits[j].x_m, fits[j].y_m,
                                        fits[j].offset_ns, 0.5 * peeploc::kTwoOverC_ns_per_m,
                                        5.0 * peeploc::kTwoOverC_ns_per_m);
  }
  const size_t points = obs.test_points.size();
  std::vector<std::vector<std::vector<double>>> readings(points, std::vector<std::vector<double>>(m));
  for (size_t i = 0; i < obs.test.size(); ++i)
    readings[static_cast<size_t>(obs.test.point[i])][static_cast<size_t>(obs.test.ap[i])].push_back(
        obs.test.rtt_ns[i]);
  ClientFitOptions cown;
  cown.bounds = obs.world.bounds;
  ClientFitOptions ctwo = cown;  // grid of one cell (the box centre) + the centroid
  ctwo.grid_cells = 1;
  ctwo.starts = 1;
  FILE* clients = open("clients.csv");
  std::fprintf(clients, "point,ap_x_m,ap_y_m,c_ns,slope,rtt_ns\n");
  FILE* cstarts = open("client_starts.csv");
  std::fprintf(cstarts, "point,x_m,y_m\n");
  FILE* cours = open("ours_client.csv");
  std::fprintf(cours, "point,aps,status,x_m,y_m,x2_m,y2_m,own_s,two_s\n");
  for (size_t p = 0; p < points; ++p) {
    std::vector<ClientAp> heard;
    for (size_t j = 0; j < m; ++j) {
      if (readings[p][j].empty() || fits[j].status != FitStatus::kConverged) continue;
      heard.push_back({fits[j].x_m, fits[j].y_m, fits[j].offset_ns, slope[j], Median(readings[p][j])});
    }
    if (heard.size() < 3) continue;
    double sw = 0, sx = 0, sy = 0;
    for (const ClientAp& a : heard) {
      std::fprintf(clients, "%zu,%.17g,%.17g,%.17g,%.17g,%.17g\n", p, a.x_m, a.y_m, a.offset_ns,
                   a.slope_ns_per_m, a.rtt_ns);
      const double range = std::max((a.rtt_ns - a.offset_ns) / a.slope_ns_per_m, 0.5);
      sw += 1.0 / (range * range);
      sx += a.x_m / (range * range);
      sy += a.y_m / (range * range);
    }
    const auto& b = cown.bounds;
    std::fprintf(cstarts, "%zu,%.17g,%.17g\n", p, b.min.x + 0.5 * b.width_m(), b.min.y + 0.5 * b.height_m());
    std::fprintf(cstarts, "%zu,%.17g,%.17g\n", p, std::clamp(sx / sw, b.min.x, b.max.x),
                 std::clamp(sy / sw, b.min.y, b.max.y));
    ClientPosition fix, fix2;
    const double own_s = TimePerCall(repeats, 2000, [&] { fix = peeploc::est::FitClientPosition(heard, cown); });
    const double two_s = TimePerCall(repeats, 2000, [&] { fix2 = peeploc::est::FitClientPosition(heard, ctwo); });
    std::fprintf(cours, "%zu,%zu,%s,%.17g,%.17g,%.17g,%.17g,%.9g,%.9g\n", p, heard.size(),
                 peeploc::est::ToString(fix.status), fix.x_m, fix.y_m, fix2.x_m, fix2.y_m, own_s, two_s);
  }
  std::fclose(clients);
  std::fclose(cstarts);
  std::fclose(cours);
  std::printf("peer_fits: %d APs, %zu test points exported to %s\n", n_fitted, points, out_dir.c_str());
  return 0;
}
