// peeploc_joint on simulator output (issue 16): the refined crowd positions
// are closer to the truth than the phones' own (raw PDR/GPS) ones.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "peeploc/estimators/joint_refine.h"
#include "peeploc/estimators/registry.h"
#include "peeploc/sim/scenario_loader.h"
#include "peeploc/sim/simulate.h"

namespace peeploc::est {
namespace {

double Rms(const std::vector<double>& x, const std::vector<double>& y, const std::vector<double>& tx,
           const std::vector<double>& ty) {
  double s = 0.0;
  for (size_t k = 0; k < x.size(); ++k) s += std::pow(x[k] - tx[k], 2) + std::pow(y[k] - ty[k], 2);
  return std::sqrt(s / static_cast<double>(x.size()));
}

TEST(JointOnSimulator, RefinedCrowdPositionsBeatRawOnFloorplanA) {
  const char* env = std::getenv("JOINT_SCENARIO");
  const std::string file = env ? env : std::string(PEEPLOC_SOURCE_DIR) + "/scenarios/paper/A.yaml";
  auto scenario = sim::LoadScenarioFile(file);
  ASSERT_TRUE(scenario.ok()) << scenario.error().ToString();
  if (const char* seed = std::getenv("JOINT_SEED")) scenario->seed = std::strtoull(seed, nullptr, 10);
  auto d = sim::Simulate(scenario.value(), sim::SimulateOptions{});
  ASSERT_TRUE(d.ok()) << d.error().ToString();
  const Truth& t = *d->truth;
  Registry r;
  RegisterBuiltinEstimators(r);
  auto init = r.CreateBuilder("peeploc_nlos", {});
  ASSERT_TRUE(init.ok());
  auto map = init.value()->Build(d->obs, nullptr);
  ASSERT_TRUE(map.ok());
  JointOptions o;
  o.bounds = d->obs.world.bounds;
  if (const char* s = std::getenv("JOINT_PRIOR_SCALE")) o.prior_scale = std::atof(s);
  if (const char* s = std::getenv("JOINT_ROUNDS")) o.rounds = std::atoi(s);
  auto sol = RefineJoint(d->obs, map.value(), o);
  ASSERT_TRUE(sol.ok()) << sol.error().ToString();
  const Observations& obs = d->obs;
  const double raw = Rms(obs.crowd.est_x_m, obs.crowd.est_y_m, t.crowd_x_m, t.crowd_y_m);
  const double refined = Rms(sol->crowd_x_m, sol->crowd_y_m, t.crowd_x_m, t.crowd_y_m);
  std::printf("crowd rows %zu, RMS raw %.3f m, refined %.3f m, iterations %d, cost %.1f -> %.1f\n",
              obs.crowd.size(), raw, refined, sol->iterations, sol->initial_cost, sol->final_cost);
  for (size_t j = 0; j < obs.aps.size(); ++j) {
    const MappedAp& a0 = map->aps[j];
    const MappedAp& a1 = sol->map.aps[j];
    std::printf("AP %zu: nlos %.2f m joint %.2f m  sigma %.2f->%.2f mu %.2f->%.2f alpha %.3f->%.3f\n", j,
                std::hypot(a0.x_m - t.aps.x_m[j], a0.y_m - t.aps.y_m[j]),
                std::hypot(a1.x_m - t.aps.x_m[j], a1.y_m - t.aps.y_m[j]), a0.model.noise_sigma_ns,
                a1.model.noise_sigma_ns, a0.model.excess_mean_ns, a1.model.excess_mean_ns,
                a0.model.slope_ns_per_m, a1.model.slope_ns_per_m);
  }
  for (const WalkCorrection& w : sol->walks) {
    std::printf("walk %d: d (%.2f, %.2f) theta %.2f deg k %.3f\n", w.walk, w.dx_m, w.dy_m,
                w.heading_rad * 180 / 3.14159265, w.scale);
  }
  EXPECT_LT(refined, raw);
}

}  // namespace
}  // namespace peeploc::est
