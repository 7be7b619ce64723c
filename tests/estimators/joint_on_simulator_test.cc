// peeploc_joint on simulator output (issue 16): the refined crowd positions
// are closer to the truth than the phones' own (raw PDR/GPS) ones, and the
// refined walks' ATE is at least 30% below the raw PDR's (the bar).
// JOINT_SCENARIO, JOINT_SEED, JOINT_PRIOR_SCALE, JOINT_ROUNDS and
// JOINT_ITERATIONS (environment)
// run the same measurement on another scenario, seed or prior (the prior
// sensitivity study of docs/estimators.md); the defaults are the test.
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
  if (const char* s = std::getenv("JOINT_ITERATIONS")) o.max_iterations = std::atoi(s);
  auto sol = RefineJoint(d->obs, map.value(), o);
  ASSERT_TRUE(sol.ok()) << sol.error().ToString();
  const Observations& obs = d->obs;
  const double raw = Rms(obs.crowd.est_x_m, obs.crowd.est_y_m, t.crowd_x_m, t.crowd_y_m);
  const double refined = Rms(sol->crowd_x_m, sol->crowd_y_m, t.crowd_x_m, t.crowd_y_m);
  std::printf("crowd rows %zu, RMS raw %.3f m, refined %.3f m, iterations %d, cost %.1f -> %.1f\n",
              obs.crowd.size(), raw, refined, sol->iterations, sol->initial_cost, sol->final_cost);
  // ATE (issue 16): RMS position error over the indoor (PDR) trajectory
  // samples, no alignment (walks are in the building frame).
  double ate_raw = 0.0, ate_refined = 0.0;
  size_t indoor = 0;
  const TrajectoryTable& tr = obs.trajectory;
  for (size_t i = 0; i < tr.size(); ++i) {
    if (tr.source[i] != static_cast<uint8_t>(PositionSource::kPdr)) continue;
    const Vec2 p = RefinedPosition(sol->walks[static_cast<size_t>(tr.walk[i])], o, tr.time_ns[i],
                                   {tr.est_x_m[i], tr.est_y_m[i]});
    ate_raw += std::pow(tr.est_x_m[i] - t.trajectory_x_m[i], 2) +
               std::pow(tr.est_y_m[i] - t.trajectory_y_m[i], 2);
    ate_refined += std::pow(p.x - t.trajectory_x_m[i], 2) + std::pow(p.y - t.trajectory_y_m[i], 2);
    ++indoor;
  }
  ASSERT_GT(indoor, 0u);
  ate_raw = std::sqrt(ate_raw / static_cast<double>(indoor));
  ate_refined = std::sqrt(ate_refined / static_cast<double>(indoor));
  std::vector<double> ap_err;
  for (size_t j = 0; j < obs.aps.size(); ++j) {
    const MappedAp& a = sol->map.aps[j];
    if (a.status == FitStatus::kConverged) {
      ap_err.push_back(std::hypot(a.x_m - t.aps.x_m[j], a.y_m - t.aps.y_m[j]));
    }
  }
  std::sort(ap_err.begin(), ap_err.end());
  std::printf("ATE raw %.3f m refined %.3f m; AP median %.3f m\n", ate_raw, ate_refined,
              ap_err.empty() ? 0.0 : ap_err[ap_err.size() / 2]);
  EXPECT_LT(refined, raw);
  // The bar: the refined walks' ATE at least 30% below the raw PDR's.
  EXPECT_LT(ate_refined, 0.7 * ate_raw);
}

}  // namespace
}  // namespace peeploc::est
