// A locator written outside the PeepLoc tree: it implements est::Locator,
// registers only that (one declared parameter) in an est::Registry and runs
// behind the built-in `peeploc` map builder as "peeploc:nearest", on a tiny
// hand-made Observations. Exit 0 when the output is what the model says.
//
// "nearest": a test point is fixed at the map AP whose reading, less that AP's
// offset c_j, is the shortest (optionally shifted by `bias_m` in x, to show
// parameters reach the factory as locate.bias_m).
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <string>

#include "peeploc/core/ap_map.h"
#include "peeploc/core/ranging_model.h"
#include "peeploc/core/version.h"
#include "peeploc/estimators/registry.h"
#include "peeploc/estimators/stages.h"

namespace {

using peeploc::Observations;
using peeploc::Result;
namespace est = peeploc::est;

class NearestLocator final : public est::Locator {
 public:
  explicit NearestLocator(double bias_m) : bias_m_(bias_m) {}
  std::string_view name() const override { return "nearest"; }
  peeploc::RangingModelKind required_model() const override {
    return peeploc::RangingModelKind::kRttFixedSlope;  // uses c_j
  }
  Result<std::vector<est::ClientFix>> Locate(const peeploc::ApMap& map,
                                             const Observations& obs) const override {
    if (peeploc::Status s = est::ValidateTestReadings(obs); !s.ok()) return s.error();
    const auto aligned = est::AlignMap(map, obs.aps);
    std::vector<est::ClientFix> fixes(obs.test_points.size());
    std::vector<double> shortest(fixes.size(), INFINITY);
    for (size_t i = 0; i < obs.test.size(); ++i) {
      const auto p = static_cast<size_t>(obs.test.point[i]);
      const peeploc::MappedAp* a = aligned[static_cast<size_t>(obs.test.ap[i])];
      est::ClientFix& fix = fixes[p];
      fix.point = static_cast<int32_t>(p);
      if (a == nullptr || a->status != est::FitStatus::kConverged) continue;
      ++fix.aps_used;
      const double excess_ns = obs.test.rtt_ns[i] - a->offset_ns;
      if (excess_ns < shortest[p]) {
        shortest[p] = excess_ns;
        fix.x_m = a->x_m + bias_m_;
        fix.y_m = a->y_m;
        fix.status = est::FitStatus::kConverged;
      }
    }
    return fixes;
  }

 private:
  double bias_m_;
};

// Three APs heard by a crowd on a 1 m grid with noise-free RTTs (Eq. 5 with
// c_j = 10 us), so the `peeploc` builder finds them; one test point next to AP 1.
Observations TinyObservations() {
  Observations obs;
  obs.world.bounds = peeploc::Rect{{0.0, 0.0}, {20.0, 10.0}};
  obs.aps.bssid = {"02:00:00:00:00:01", "02:00:00:00:00:02", "02:00:00:00:00:03"};
  const double ap_x[3] = {3.0, 16.0, 9.0}, ap_y[3] = {2.0, 8.0, 7.0};
  obs.device_names = {"esp32"};
  obs.walks.device = {0};
  obs.walks.start_ns = {0};
  obs.walks.switch_ns = {0};
  obs.walks.end_ns = {1000000};
  int64_t t = 0;
  for (int gx = 0; gx <= 20; gx += 2) {
    for (int gy = 0; gy <= 10; gy += 2) {
      for (int j = 0; j < 3; ++j) {
        const double d = std::hypot(gx - ap_x[j], gy - ap_y[j]);
        obs.crowd.time_ns.push_back(t += 100);
        obs.crowd.walk.push_back(0);
        obs.crowd.est_x_m.push_back(gx);
        obs.crowd.est_y_m.push_back(gy);
        obs.crowd.ap.push_back(j);
        obs.crowd.rtt_cycles.push_back(0);
        obs.crowd.rtt_ns.push_back(peeploc::PredictRttNs(d, 10000.0));
        obs.crowd.rssi_dbm.push_back(-40.0 - d);
      }
    }
  }
  obs.test_points.device = {0};
  for (int j = 0; j < 3; ++j) {
    const double d = std::hypot(15.0 - ap_x[j], 8.0 - ap_y[j]);
    obs.test.point.push_back(0);
    obs.test.time_ns.push_back(t + 1000 + j);
    obs.test.ap.push_back(j);
    obs.test.rtt_cycles.push_back(0);
    obs.test.rtt_ns.push_back(peeploc::PredictRttNs(d, 10000.0));
    obs.test.rssi_dbm.push_back(-40.0 - d);
  }
  return obs;
}

}  // namespace

int main() {
  est::Registry registry;
  est::RegisterBuiltinEstimators(registry);  // the installed built-ins are there too
  est::ParamSpec bias;
  bias.name = "bias_m";
  bias.unit = "m";
  bias.help = "shift every fix by this much in x";
  bias.default_value = 0.0;
  bias.min = -10.0;
  bias.max = 10.0;
  auto status = registry.RegisterLocator(
      "nearest", "fix at the AP with the shortest reading", {bias}, est::kNeedTestRtt,
      peeploc::RangingModelKind::kRttFixedSlope,
      [](const est::ParamValues& v) -> Result<std::unique_ptr<est::Locator>> {
        return std::unique_ptr<est::Locator>(std::make_unique<NearestLocator>(v.Number("bias_m")));
      });
  if (!status.ok()) {
    std::fprintf(stderr, "register: %s\n", status.error().ToString().c_str());
    return 1;
  }
  auto estimator = registry.Create("peeploc:nearest", {{"locate.bias_m", "0.5"}});
  if (!estimator.ok()) {
    std::fprintf(stderr, "create: %s\n", estimator.error().ToString().c_str());
    return 1;
  }
  auto out = estimator.value()->Run(TinyObservations(), nullptr);
  if (!out.ok()) {
    std::fprintf(stderr, "run: %s\n", out.error().ToString().c_str());
    return 1;
  }
  const auto& o = out.value();
  const bool map_ok = o.map.has_value() && o.map->provenance.builder == "peeploc" &&
                      o.aps.size() == 3 && o.aps[1].status == est::FitStatus::kConverged &&
                      std::abs(o.aps[1].x_m - 16.0) < 1e-3 && std::abs(o.aps[1].y_m - 8.0) < 1e-3;
  const bool fix_ok = o.fixes.size() == 1 && o.fixes[0].status == est::FitStatus::kConverged &&
                      o.fixes[0].x_m == o.aps[1].x_m + 0.5 && o.fixes[0].y_m == o.aps[1].y_m &&
                      o.fixes[0].aps_used == 3;
  // A bad parameter is reported through the installed registry's messages.
  auto bad = registry.Create("peeploc:nearest", {{"locate.bias_m", "40"}});
  const bool bad_ok = !bad.ok() && bad.error().message ==
                                       "parameter \"bias_m\" of estimator \"peeploc:nearest\": 40 "
                                       "is out of range [-10, 10]";
  const bool ok = map_ok && fix_ok && bad_ok;
  std::printf("peeploc %s: %zu estimators, %zu locators registered; peeploc:nearest: AP1 "
              "(%.3f, %.3f), fix (%.3f, %.3f): %s\n",
              peeploc::SoftwareVersion(), registry.names().size(), registry.locator_names().size(),
              o.aps.size() > 1 ? o.aps[1].x_m : 0.0, o.aps.size() > 1 ? o.aps[1].y_m : 0.0,
              o.fixes.empty() ? 0.0 : o.fixes[0].x_m, o.fixes.empty() ? 0.0 : o.fixes[0].y_m,
              ok ? "ok" : "WRONG");
  if (!bad_ok) std::fprintf(stderr, "unexpected: %s\n", bad.ok() ? "accepted" : bad.error().message.c_str());
  return ok ? 0 : 1;
}
