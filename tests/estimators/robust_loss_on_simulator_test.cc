// The robust losses of `peeploc` on simulator output (issue 15): before the
// exact-Hessian fix of ranging_fit.cc, loss=cauchy with loss_scale_ns=5 ended
// every AP of floorplan A (9 of 9) no_convergence, so no client was fixed.
#include <algorithm>
#include <cmath>
#include <map>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "peeploc/estimators/registry.h"
#include "peeploc/sim/scenario_loader.h"
#include "peeploc/sim/simulate.h"

namespace peeploc::est {
namespace {

TEST(RobustLoss, CauchyConvergesOnFloorplanA) {
  auto scenario = sim::LoadScenarioFile(std::string(PEEPLOC_SOURCE_DIR) + "/scenarios/paper/A.yaml");
  ASSERT_TRUE(scenario.ok()) << scenario.error().ToString();
  auto d = sim::Simulate(scenario.value(), sim::SimulateOptions{});
  ASSERT_TRUE(d.ok()) << d.error().ToString();
  ASSERT_TRUE(d->truth.has_value());
  Registry r;
  RegisterBuiltinEstimators(r);
  for (const std::string loss : {"cauchy", "huber"}) {
    auto est = r.Create("peeploc", {{"loss", loss}, {"loss_scale_ns", "5"}});
    ASSERT_TRUE(est.ok()) << est.error().ToString();
    auto out = est.value()->Run(d->obs, nullptr);
    ASSERT_TRUE(out.ok()) << out.error().ToString();
    std::vector<double> errors_m;
    for (const ApEstimate& a : out->aps) {
      EXPECT_EQ(a.status, FitStatus::kConverged) << loss << " AP " << a.ap;
      const auto& t = *d->truth;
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
