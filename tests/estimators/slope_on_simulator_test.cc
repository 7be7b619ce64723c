// The per-AP slope (paper Eq. 7) on simulator output, not on data drawn from
// Eq. 7 itself: the simulator ranges with 2/c plus physical NLOS excess (walls,
// sim/radio.h), and fitting alpha_j per AP must still give better fixes than
// 2/c -- with the fitted map (peeploc vs naive) and with the true map
// (oracle_slope vs oracle_naive), the mechanism behind the paper's Fig. 9c.
// Also: the robust losses converge on simulator output (RobustLoss).
#include <algorithm>
#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "peeploc/estimators/registry.h"
#include "peeploc/sim/scenario_loader.h"
#include "peeploc/sim/simulate.h"

namespace peeploc::est {
namespace {

double MeanFixError(const Registry& r, const std::string& name, const Dataset& d) {
  auto est = r.Create(name, {});
  EXPECT_TRUE(est.ok());
  auto view = MakeApTruthView(d.obs, *d.truth);
  EXPECT_TRUE(view.ok());
  auto out = est.value()->Run(d.obs, est.value()->needs_ap_truth() ? &view.value() : nullptr);
  EXPECT_TRUE(out.ok()) << (out.ok() ? "" : out.error().ToString());
  if (!out.ok()) return NAN;
  double sum = 0.0;
  size_t n = 0;
  for (const ClientFix& f : out->fixes) {
    EXPECT_EQ(f.status, FitStatus::kConverged) << name << " point " << f.point;
    sum += std::hypot(f.x_m - d.truth->test_x_m[f.point], f.y_m - d.truth->test_y_m[f.point]);
    ++n;
  }
  return sum / static_cast<double>(n);
}

// A paper floorplan simulated at its own seed.
Dataset SimulatePaper(const std::string& floorplan) {
  auto scenario =
      sim::LoadScenarioFile(std::string(PEEPLOC_SOURCE_DIR) + "/scenarios/paper/" + floorplan + ".yaml");
  EXPECT_TRUE(scenario.ok()) << scenario.error().ToString();
  auto d = sim::Simulate(scenario.value(), sim::SimulateOptions{});
  EXPECT_TRUE(d.ok()) << d.error().ToString();
  EXPECT_TRUE(d->truth.has_value());
  return std::move(d).value();
}

TEST(PerApSlope, ImprovesFixesOnSimulatorOutput) {
  const Dataset d = SimulatePaper("C");
  ASSERT_TRUE(d.truth.has_value());
  Registry r;
  RegisterBuiltinEstimators(r);
  const double peeploc = MeanFixError(r, "peeploc", d);
  const double naive = MeanFixError(r, "naive", d);
  const double oracle_slope = MeanFixError(r, "oracle_slope", d);
  const double oracle_naive = MeanFixError(r, "oracle_naive", d);
  // Measured at the scenario's seed: peeploc 1.98 m, naive 2.28 m,
  // oracle_slope 1.05 m, oracle_naive 5.64 m (the check baseline has them too).
  EXPECT_LT(peeploc, naive);
  EXPECT_LT(oracle_slope, 0.5 * oracle_naive);
}

// The robust losses of `peeploc` (issue 15): before the exact-Hessian fix of
// ranging_fit.cc, loss=cauchy with loss_scale_ns=5 ended every AP of
// floorplan A (9 of 9) no_convergence, so no client was fixed.
TEST(RobustLoss, CauchyConvergesOnFloorplanA) {
  const Dataset d = SimulatePaper("A");
  ASSERT_TRUE(d.truth.has_value());
  Registry r;
  RegisterBuiltinEstimators(r);
  for (const std::string loss : {"cauchy", "huber"}) {
    auto est = r.Create("peeploc", {{"loss", loss}, {"loss_scale_ns", "5"}});
    ASSERT_TRUE(est.ok()) << est.error().ToString();
    auto out = est.value()->Run(d.obs, nullptr);
    ASSERT_TRUE(out.ok()) << out.error().ToString();
    std::vector<double> errors_m;
    for (const ApEstimate& a : out->aps) {
      EXPECT_EQ(a.status, FitStatus::kConverged) << loss << " AP " << a.ap;
      const auto& t = *d.truth;
      errors_m.push_back(std::hypot(a.x_m - t.aps.x_m[a.ap], a.y_m - t.aps.y_m[a.ap]));
    }
    ASSERT_EQ(errors_m.size(), 9u);
    std::nth_element(errors_m.begin(), errors_m.begin() + 4, errors_m.end());
    // Measured at the scenario's seed: cauchy 4.80 m, huber 3.94 m, squared 2.92 m. The
    // bound is the scale of the NLOS bias the squared fit shows on the paper's
    // scenarios (docs/results.md: AP median 3.9 m pooled) plus 50%: a converged
    // fit, not one stopped far from its minimum.
    EXPECT_LT(errors_m[4], 6.0) << loss;
    size_t fixed = 0;
    for (const ClientFix& f : out->fixes) fixed += f.status == FitStatus::kConverged ? 1 : 0;
    EXPECT_EQ(fixed, out->fixes.size()) << loss;
  }
}

}  // namespace
}  // namespace peeploc::est
