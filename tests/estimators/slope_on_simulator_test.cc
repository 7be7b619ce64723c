// The per-AP slope (paper Eq. 7) on simulator output, not on data drawn from
// Eq. 7 itself: the simulator ranges with 2/c plus physical NLOS excess (walls,
// sim/radio.h), and fitting alpha_j per AP must still give better fixes than
// 2/c -- with the fitted map (peeploc vs naive) and with the true map
// (oracle_slope vs oracle_naive), the mechanism behind the paper's Fig. 9c.
#include <cmath>
#include <string>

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

TEST(PerApSlope, ImprovesFixesOnSimulatorOutput) {
  auto scenario = sim::LoadScenarioFile(std::string(PEEPLOC_SOURCE_DIR) + "/scenarios/paper/C.yaml");
  ASSERT_TRUE(scenario.ok()) << scenario.error().ToString();
  auto d = sim::Simulate(scenario.value(), sim::SimulateOptions{});
  ASSERT_TRUE(d.ok()) << d.error().ToString();
  ASSERT_TRUE(d->truth.has_value());
  Registry r;
  RegisterBuiltinEstimators(r);
  const double peeploc = MeanFixError(r, "peeploc", d.value());
  const double naive = MeanFixError(r, "naive", d.value());
  const double oracle_slope = MeanFixError(r, "oracle_slope", d.value());
  const double oracle_naive = MeanFixError(r, "oracle_naive", d.value());
  // Measured at the scenario's seed: peeploc 1.98 m, naive 2.28 m,
  // oracle_slope 1.05 m, oracle_naive 5.64 m (the check baseline has them too).
  EXPECT_LT(peeploc, naive);
  EXPECT_LT(oracle_slope, 0.5 * oracle_naive);
}

}  // namespace
}  // namespace peeploc::est
