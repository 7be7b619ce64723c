// The paper's baselines (Section 6.3, Table 3) as estimators of the common
// interface (estimators/estimator.h), registered by RegisterBaselineEstimators:
//
//   fingerprint_knn  RADAR: weighted k nearest neighbours in RSSI space
//   fingerprint_xgb  DumbLoc: gradient-boosted trees on the 5 strongest APs' RSSI
//   fingerprint_rf   DumbLoc: a random forest (XGBoost, one round of parallel trees)
//   ftm_openlocate   Fused Location Provider + OpenLocate: FTM ranges (Eq. 2) to APs
//                    at their self-reported GPS positions, naive multilateration
//   rss_ranging      RSS crowdsourcing: per-AP log-distance model and position fitted
//                    to the crowd's RSSI, ranges from RSSI, multilateration
//
// The fingerprint helpers below are public so that tests and benchmarks can
// drive the models directly on a known grid.
#pragma once

#include <cstdint>
#include <vector>

#include "peeploc/core/dataset.h"
#include "peeploc/core/status.h"
#include "peeploc/estimators/registry.h"

namespace peeploc::baselines {

void RegisterBaselineEstimators(est::Registry& registry);

// Dense fingerprints: row i of `rssi_dbm` (rows x dims, row-major) is one
// fingerprint over the AP directory; NaN = AP not heard.
struct FingerprintMatrix {
  size_t rows = 0;
  size_t dims = 0;
  std::vector<float> rssi_dbm;
  std::vector<double> x_m, y_m;   // labels (NaN for test fingerprints)
  std::vector<int32_t> floor;     // 0 when unknown
  std::vector<int32_t> heard;     // APs heard per row
  const float* row(size_t i) const { return rssi_dbm.data() + i * dims; }
};

// Training fingerprints: Observations::fingerprints when present (rows of one
// scan averaged per AP in dBm); otherwise the crowd's ACK RSSI grouped per walk
// into windows of crowd_window_s, labelled with the mean estimated position.
FingerprintMatrix TrainingFingerprints(const Observations& obs, double crowd_window_s);
// One fingerprint per test point: Observations::test_scans when present,
// otherwise the mean ACK RSSI of the point's test readings per AP.
FingerprintMatrix TestFingerprints(const Observations& obs);

// RADAR (Bahl and Padmanabhan 2000): Euclidean distance in dBm over all APs,
// unheard = floor_dbm; the k nearest are averaged with weights 1/(distance + eps)
// (inverse_distance) or equally (uniform). Writes x, y for each test row.
void KnnPredict(const FingerprintMatrix& train, const FingerprintMatrix& test, int k,
                double floor_dbm, bool inverse_distance, std::vector<double>* x_m,
                std::vector<double>* y_m);

// The RSS data representations and distances of Torres-Sospedra et al. 2015
// ("Comprehensive analysis of distance and similarity measures for Wi-Fi
// fingerprinting indoor positioning systems", Expert Syst. Appl. 42(23)),
// with min = floor_dbm (their "lowest RSS of the database minus one"):
//   raw          s                                  (unheard: floor_dbm; RADAR)
//   positive     p = max(0, s - min)                (unheard: 0)
//   exponential  exp(p / alpha) / exp(-min / alpha) (unheard: 0), alpha = 24
//   powed        p^beta / (-min)^beta               (unheard: 0), beta = e
// Sorensen (Bray-Curtis) sum|a - b| / sum(a + b) needs a non-negative
// representation (not raw).
enum class RssRepresentation { kRaw, kPositive, kExponential, kPowed };
enum class SignalDistance { kEuclidean, kManhattan, kSorensen };
// Floor classification by the k nearest neighbours' floor labels (issue 19;
// docs/baselines.md "Floors"): every neighbour votes for its floor with its
// position weight w_i (weighted: 1 / (D_i + eps), or 1 with uniform weighting)
// or with 1 (majority); the floor with the largest sum wins, a tie goes to the
// tied floor of the nearest neighbour.
enum class FloorVote { kWeighted, kMajority };
struct KnnOptions {
  int k = 3;
  double floor_dbm = -100.0;
  bool inverse_distance = true;
  RssRepresentation representation = RssRepresentation::kRaw;
  SignalDistance distance = SignalDistance::kEuclidean;
  double exponential_alpha = 24.0;
  double powed_beta = 2.718281828459045;
  FloorVote floor_vote = FloorVote::kWeighted;
};
// With `floor`: each test row's floor by the neighbours' vote (above), -1
// without neighbours.
void KnnPredict(const FingerprintMatrix& train, const FingerprintMatrix& test,
                const KnnOptions& options, std::vector<double>* x_m, std::vector<double>* y_m,
                std::vector<int32_t>* floor = nullptr);

// The distinct floor labels of the labelled training rows, ascending. With two
// or more the fingerprint baselines classify the floor of every test scan; with
// one (every simulated single-floor survey: all 0) they decide none, so
// single-floor outputs are what they were.
std::vector<int32_t> TrainingFloors(const FingerprintMatrix& train);
// One fingerprint's representation (NaN = unheard), as KnnPredict uses it.
float RepresentRss(float rssi_dbm, const KnnOptions& options);

// DumbLoc's features: the RSSI of the `strongest` strongest APs heard, every
// other entry NaN (missing for XGBoost), so an AP keeps its column.
std::vector<float> StrongestApFeatures(const FingerprintMatrix& m, int strongest);

// Who trains the trees: our own exact greedy learner (baselines/src/
// tree_learner.h; the same trees as libxgboost for the deterministic boosted
// regressors) or libxgboost itself (the reference, kept linked and testable).
enum class TreeEngine { kOwn, kXgboost };

struct XgbParams {
  TreeEngine engine = TreeEngine::kOwn;
  bool random_forest = false;
  int rounds = 100;            // boosting rounds (1 for the forest)
  int parallel_trees = 1;      // num_parallel_tree (100 for the forest)
  int max_depth = 6;
  double eta = 0.3;
  double subsample = 1.0;
  double colsample_bynode = 1.0;
  double min_child_weight = 1.0;
  double lambda = 1.0;
  int strongest = 5;
  uint64_t seed = 0;
  // The run's seed (Meta::seed): with the own engine, subsample and
  // colsample_bynode draw from a stream keyed by (run_seed, seed), so every
  // run has its own forest and the same run the same one. libxgboost ignores it.
  uint64_t run_seed = 0;
};

// Trains one regressor for x and one for y on `train` and predicts `test`.
// With `floor` and two or more TrainingFloors, also a floor classifier on the
// same features and parameters (binary:logistic for two floors, else
// multi:softmax over the training floors, as
// DumbLoc-style systems classify the floor before or beside the position);
// otherwise `floor` is -1 throughout. Errors carry XGBoost's message.
Status XgbFitPredict(const FingerprintMatrix& train, const FingerprintMatrix& test,
                     const XgbParams& params, std::vector<double>* x_m, std::vector<double>* y_m,
                     std::vector<int32_t>* floor = nullptr);

}  // namespace peeploc::baselines
