// Factories of the baseline estimators (private to baselines/).
#pragma once

#include <map>
#include <memory>
#include <string>

#include "peeploc/baselines/baselines.h"
#include "peeploc/estimators/registry.h"
#include "peeploc/estimators/stages.h"

namespace peeploc::baselines {

struct FingerprintConfig {
  std::string name;
  enum class Model { kKnn, kXgb, kRf } model = Model::kKnn;
  KnnOptions knn;
  double crowd_window_s = 1.0;
  XgbParams xgb;
};
std::unique_ptr<est::Estimator> MakeFingerprintEstimator(FingerprintConfig config);

struct RangingBaselineConfig {
  std::string name;
  std::map<std::string, std::string> params;  // resolved, for the map's provenance
  bool ftm = true;              // ftm_openlocate; false: rss_ranging
  double margin_m = 0.0;
  int min_samples = 10;         // rss_ranging: crowd samples per AP
  double exponent_min = 1.5;    // rss_ranging: clamp of the fitted path-loss exponent
  double exponent_max = 6.0;
  double grid_cell_m = 1.0;     // rss_ranging: AP search grid
  double max_range_m = 200.0;   // rss_ranging: ranges clamped to [1, max_range_m]
  double sample_bin_m = 0.0;    // rss_ranging: crowd samples binned per AP (0: none)
};
// ftm_openlocate's (config.ftm) or rss_ranging's stages.
std::unique_ptr<est::MapBuilder> MakeRangingBaselineBuilder(RangingBaselineConfig config);
std::unique_ptr<est::Locator> MakeRangingBaselineLocator(RangingBaselineConfig config);

}  // namespace peeploc::baselines
