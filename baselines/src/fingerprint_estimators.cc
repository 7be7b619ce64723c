// fingerprint_knn, fingerprint_xgb, fingerprint_rf: the fingerprint baselines
// (paper Section 6.3; models in fingerprints.cc). They train on labelled
// fingerprints (Observations::fingerprints: a site survey or crowd-labelled
// scans, chosen by the scenario's fingerprints.training) and localize every
// test point from its own scan. They map no APs (has_ap_map = false).
//
// Floors (issue 19; docs/baselines.md "Floors"): when the labelled training
// fingerprints carry two or more floor labels, every fix also gets the floor
// the model classifies (kNN: the neighbours' vote; XGBoost/RF: a classifier)
// and, on a building with /floors, the phone's height on it (b_f plus the
// building's phone height, /floors phone_height_m, as estimators/floor_fit.h).
// The test points' own floor labels (Observations::test_point_floor) are never
// read: the floor is an output.
// One training floor (every single-floor dataset) decides none, so those
// fixes are unchanged (floor -1).
#include <cmath>
#include <limits>
#include <utility>

#include "internal.h"
#include "peeploc/core/units.h"

namespace peeploc::baselines {
namespace {

class FingerprintEstimator final : public est::Estimator {
 public:
  explicit FingerprintEstimator(FingerprintConfig config) : config_(std::move(config)) {}
  std::string_view name() const override { return config_.name; }

  Result<est::EstimatorOutput> Run(const Observations& obs,
                                   const est::ApTruthView* /*oracle*/) const override {
    est::EstimatorOutput out;
    out.has_ap_map = false;
    for (size_t j = 0; j < obs.aps.size(); ++j) {
      est::ApEstimate a;
      a.ap = static_cast<int32_t>(j);
      a.slope_ns_per_m = kTwoOverC_ns_per_m;
      out.aps.push_back(a);
    }
    out.device_offset_ns.assign(obs.device_names.size(), 0.0);
    out.device_offset_known.assign(obs.device_names.size(), 0);
    const FingerprintMatrix train = TrainingFingerprints(obs, config_.crowd_window_s);
    const FingerprintMatrix test = TestFingerprints(obs);
    std::vector<double> x, y;
    std::vector<int32_t> floor;
    const bool floors = TrainingFloors(train).size() >= 2;
    if (config_.model == FingerprintConfig::Model::kKnn) {
      KnnPredict(train, test, config_.knn, &x, &y, floors ? &floor : nullptr);
    } else {
      XgbParams xgb = config_.xgb;
      xgb.run_seed = obs.meta.seed;  // the own forest's stream (baselines.h)
      if (Status s = XgbFitPredict(train, test, xgb, &x, &y, floors ? &floor : nullptr);
          !s.ok()) {
        return s.error();
      }
    }
    const std::vector<double>& base_z_m = obs.floors.floor_base_z_m;
    size_t fixed = 0;
    for (size_t k = 0; k < obs.test_points.size(); ++k) {
      est::ClientFix f;
      f.point = static_cast<int32_t>(k);
      f.aps_used = k < test.rows ? test.heard[k] : 0;
      // An empty scan or an empty training set gives no fix.
      if (f.aps_used > 0 && train.rows > 0 && k < x.size()) {
        f.x_m = x[k];
        f.y_m = y[k];
        if (k < floor.size() && floor[k] >= 0) {
          f.floor = floor[k];
          f.z_m = static_cast<size_t>(f.floor) < base_z_m.size()
                      ? base_z_m[f.floor] + obs.floors.phone_height_m
                      : std::numeric_limits<double>::quiet_NaN();
        }
        f.status = est::FitStatus::kConverged;
        ++fixed;
      }
      out.fixes.push_back(f);
    }
    out.note = config_.name + ": " + std::to_string(train.rows) + " training fingerprints, " +
               std::to_string(fixed) + "/" + std::to_string(obs.test_points.size()) + " fixes";
    return out;
  }

 private:
  FingerprintConfig config_;
};

}  // namespace

std::unique_ptr<est::Estimator> MakeFingerprintEstimator(FingerprintConfig config) {
  return std::make_unique<FingerprintEstimator>(std::move(config));
}

}  // namespace peeploc::baselines
