// Fingerprint models: RADAR kNN and DumbLoc's XGBoost regressors.
//
//   kNN (RADAR, Bahl and Padmanabhan 2000):
//     D_i = sqrt( sum_j (s_j - f_ij)^2 ),  unheard s_j, f_ij = floor_dbm
//     p = sum_{i in kNN} w_i p_i / sum w_i,  w_i = 1 / (D_i + eps)  or 1
//   DumbLoc (paper Section 6.3): features = RSSI of the 5 strongest APs (others
//     missing), one XGBoost regressor for x and one for y (reg:squarederror);
//     the random forest is XGBoost with num_parallel_tree trees, row and column
//     subsampling, eta = 1 and a single round (XGBoost's documented RF recipe).
#include <xgboost/c_api.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <numeric>
#include <optional>
#include <string>
#include <utility>

#include "peeploc/baselines/baselines.h"
#include "peeploc/core/text.h"
#include "tree_learner.h"

namespace peeploc::baselines {
namespace {

constexpr float kMissing = std::numeric_limits<float>::quiet_NaN();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Accumulates per-(row, AP) RSSI sums and turns them into a dense matrix.
struct Accumulator {
  size_t dims = 0;
  std::vector<double> sum;
  std::vector<int32_t> count;
  std::vector<double> x_sum, y_sum;
  std::vector<int32_t> pos_count;
  std::vector<int32_t> floor;

  size_t AddRow() {
    sum.resize(sum.size() + dims, 0.0);
    count.resize(count.size() + dims, 0);
    x_sum.push_back(0.0);
    y_sum.push_back(0.0);
    pos_count.push_back(0);
    floor.push_back(0);
    return x_sum.size() - 1;
  }
  FingerprintMatrix Finish() const {
    FingerprintMatrix m;
    m.rows = x_sum.size();
    m.dims = dims;
    m.rssi_dbm.assign(m.rows * dims, kMissing);
    for (size_t i = 0; i < m.rows; ++i) {
      int32_t heard = 0;
      for (size_t j = 0; j < dims; ++j) {
        const size_t k = i * dims + j;
        if (count[k] > 0) {
          m.rssi_dbm[k] = static_cast<float>(sum[k] / count[k]);
          ++heard;
        }
      }
      m.heard.push_back(heard);
      m.x_m.push_back(pos_count[i] > 0 ? x_sum[i] / pos_count[i] : kNaN);
      m.y_m.push_back(pos_count[i] > 0 ? y_sum[i] / pos_count[i] : kNaN);
      m.floor.push_back(floor[i]);
    }
    return m;
  }
};

bool ValidAp(int32_t ap, size_t m) { return ap >= 0 && static_cast<size_t>(ap) < m; }

FingerprintMatrix FromTable(const FingerprintTable& t, size_t dims, size_t min_rows) {
  Accumulator acc;
  acc.dims = dims;
  std::map<int32_t, size_t> row_of;
  for (size_t r = 0; r < min_rows; ++r) row_of[static_cast<int32_t>(r)] = acc.AddRow();
  for (size_t i = 0; i < t.size(); ++i) {
    auto [it, inserted] = row_of.try_emplace(t.scan[i], 0);
    if (inserted) it->second = acc.AddRow();
    const size_t row = it->second;
    if (std::isfinite(t.x_m[i]) && std::isfinite(t.y_m[i]) && acc.pos_count[row] == 0) {
      acc.x_sum[row] = t.x_m[i];
      acc.y_sum[row] = t.y_m[i];
      acc.pos_count[row] = 1;
    }
    if (i < t.floor.size()) acc.floor[row] = t.floor[i];
    if (!ValidAp(t.ap[i], dims) || !std::isfinite(t.rssi_dbm[i])) continue;
    acc.sum[row * dims + t.ap[i]] += t.rssi_dbm[i];
    acc.count[row * dims + t.ap[i]] += 1;
  }
  return acc.Finish();
}

}  // namespace

FingerprintMatrix TrainingFingerprints(const Observations& obs, double crowd_window_s) {
  const size_t m = obs.aps.size();
  if (obs.fingerprints.size() > 0) return FromTable(obs.fingerprints, m, 0);
  // Crowd fallback: the ACK RSSI of one walk within one window is one scan.
  Accumulator acc;
  acc.dims = m;
  const CrowdTable& c = obs.crowd;
  const auto window_ns = static_cast<int64_t>(std::max(1e-3, crowd_window_s) * 1e9);
  std::map<std::pair<int32_t, int64_t>, size_t> row_of;
  for (size_t i = 0; i < c.size(); ++i) {
    if (c.rssi_dbm.size() != c.size() || !ValidAp(c.ap[i], m)) continue;
    if (!std::isfinite(c.rssi_dbm[i]) || !std::isfinite(c.est_x_m[i]) ||
        !std::isfinite(c.est_y_m[i])) {
      continue;
    }
    auto [it, inserted] = row_of.try_emplace({c.walk[i], c.time_ns[i] / window_ns}, 0);
    if (inserted) it->second = acc.AddRow();
    const size_t row = it->second;
    acc.x_sum[row] += c.est_x_m[i];
    acc.y_sum[row] += c.est_y_m[i];
    acc.pos_count[row] += 1;
    acc.sum[row * m + c.ap[i]] += c.rssi_dbm[i];
    acc.count[row * m + c.ap[i]] += 1;
  }
  return acc.Finish();
}

FingerprintMatrix TestFingerprints(const Observations& obs) {
  const size_t m = obs.aps.size();
  const size_t points = obs.test_points.size();
  if (obs.test_scans.size() > 0) {
    FingerprintMatrix f = FromTable(obs.test_scans, m, points);
    // Scans naming points outside the table were appended after them: drop.
    f.rows = std::min(f.rows, points);
    f.rssi_dbm.resize(f.rows * m);
    f.x_m.resize(f.rows);
    f.y_m.resize(f.rows);
    f.floor.resize(f.rows);
    f.heard.resize(f.rows);
    if (obs.test_point_floor.size() == points) f.floor = obs.test_point_floor;
    return f;
  }
  Accumulator acc;
  acc.dims = m;
  for (size_t k = 0; k < points; ++k) acc.AddRow();
  const TestReadingTable& t = obs.test;
  for (size_t i = 0; i < t.size(); ++i) {
    if (t.rssi_dbm.size() != t.size() || !ValidAp(t.ap[i], m)) continue;
    if (t.point[i] < 0 || static_cast<size_t>(t.point[i]) >= points) continue;
    if (!std::isfinite(t.rssi_dbm[i])) continue;
    acc.sum[t.point[i] * m + t.ap[i]] += t.rssi_dbm[i];
    acc.count[t.point[i] * m + t.ap[i]] += 1;
  }
  FingerprintMatrix f = acc.Finish();
  if (obs.test_point_floor.size() == points) f.floor = obs.test_point_floor;
  return f;
}

float RepresentRss(float rssi_dbm, const KnnOptions& o) {
  const double min = o.floor_dbm;
  if (o.representation == RssRepresentation::kRaw) {
    return std::isnan(rssi_dbm) ? static_cast<float>(min) : rssi_dbm;
  }
  if (std::isnan(rssi_dbm)) return 0.0f;
  const double p = std::max(0.0, static_cast<double>(rssi_dbm) - min);
  switch (o.representation) {
    case RssRepresentation::kPositive:
      return static_cast<float>(p);
    case RssRepresentation::kExponential:
      return static_cast<float>(std::exp(p / o.exponential_alpha) /
                                std::exp(-min / o.exponential_alpha));
    case RssRepresentation::kPowed:
      return static_cast<float>(std::pow(p, o.powed_beta) / std::pow(-min, o.powed_beta));
    case RssRepresentation::kRaw:
      break;
  }
  return rssi_dbm;
}

void KnnPredict(const FingerprintMatrix& train, const FingerprintMatrix& test, int k,
                double floor_dbm, bool inverse_distance, std::vector<double>* x_m,
                std::vector<double>* y_m) {
  KnnOptions o;
  o.k = k;
  o.floor_dbm = floor_dbm;
  o.inverse_distance = inverse_distance;
  KnnPredict(train, test, o, x_m, y_m);
}

std::vector<int32_t> TrainingFloors(const FingerprintMatrix& train) {
  std::vector<int32_t> floors;
  for (size_t i = 0; i < train.rows && i < train.floor.size(); ++i) {
    if (std::isfinite(train.x_m[i]) && std::isfinite(train.y_m[i])) floors.push_back(train.floor[i]);
  }
  std::sort(floors.begin(), floors.end());
  floors.erase(std::unique(floors.begin(), floors.end()), floors.end());
  return floors;
}

namespace {

// The neighbours' floor vote (baselines.h FloorVote): `nearest` sorted by
// distance, `weight` aligned with it. Ties go to the floor whose first voter
// is nearest, i.e. the earlier entry of `votes`.
int32_t VoteFloor(const FingerprintMatrix& train,
                  const std::vector<std::pair<double, int32_t>>& nearest, size_t k,
                  const std::vector<double>& weight) {
  std::vector<std::pair<int32_t, double>> votes;  // (floor, sum), in order of first voter
  for (size_t n = 0; n < k; ++n) {
    const int32_t f = train.floor[nearest[n].second];
    auto it = std::find_if(votes.begin(), votes.end(), [f](const auto& v) { return v.first == f; });
    if (it == votes.end()) {
      votes.emplace_back(f, weight[n]);
    } else {
      it->second += weight[n];
    }
  }
  if (votes.empty()) return -1;
  size_t best = 0;
  for (size_t i = 1; i < votes.size(); ++i) {
    if (votes[i].second > votes[best].second) best = i;
  }
  return votes[best].first;
}

}  // namespace

void KnnPredict(const FingerprintMatrix& train, const FingerprintMatrix& test,
                const KnnOptions& options, std::vector<double>* x_m, std::vector<double>* y_m,
                std::vector<int32_t>* floor) {
  x_m->assign(test.rows, 0.0);
  y_m->assign(test.rows, 0.0);
  if (floor != nullptr) floor->assign(test.rows, -1);
  const bool vote = floor != nullptr && train.floor.size() == train.rows;
  const size_t d = train.dims;
  // Train rows represented once, so the inner loop has no branch.
  std::vector<float> filled(train.rssi_dbm.size());
  for (size_t i = 0; i < filled.size(); ++i) filled[i] = RepresentRss(train.rssi_dbm[i], options);
  std::vector<int32_t> labelled;
  for (size_t i = 0; i < train.rows; ++i) {
    if (std::isfinite(train.x_m[i]) && std::isfinite(train.y_m[i])) {
      labelled.push_back(static_cast<int32_t>(i));
    }
  }
  const size_t kk =
      std::min<size_t>(static_cast<size_t>(std::max(1, options.k)), labelled.size());
  if (kk == 0) return;
  std::vector<float> q(d);
  std::vector<std::pair<double, int32_t>> dist(labelled.size());
  std::vector<double> weight(vote ? kk : 0);
  for (size_t t = 0; t < test.rows; ++t) {
    const float* row = test.row(t);
    for (size_t j = 0; j < d; ++j) q[j] = RepresentRss(row[j], options);
    for (size_t n = 0; n < labelled.size(); ++n) {
      const float* f = filled.data() + static_cast<size_t>(labelled[n]) * d;
      double s = 0.0, total = 0.0;
      switch (options.distance) {
        case SignalDistance::kEuclidean:
          for (size_t j = 0; j < d; ++j) {
            const double e = static_cast<double>(q[j]) - static_cast<double>(f[j]);
            s += e * e;
          }
          s = std::sqrt(s);
          break;
        case SignalDistance::kManhattan:
          for (size_t j = 0; j < d; ++j) s += std::abs(static_cast<double>(q[j]) - f[j]);
          break;
        case SignalDistance::kSorensen:
          for (size_t j = 0; j < d; ++j) {
            s += std::abs(static_cast<double>(q[j]) - f[j]);
            total += static_cast<double>(q[j]) + f[j];
          }
          // Two empty fingerprints are identical.
          s = total > 0.0 ? s / total : 0.0;
          break;
      }
      dist[n] = {s, labelled[n]};
    }
    // Ties broken by row index, so the result does not depend on the sort.
    std::partial_sort(dist.begin(), dist.begin() + static_cast<std::ptrdiff_t>(kk), dist.end());
    double wsum = 0.0, xs = 0.0, ys = 0.0;
    for (size_t n = 0; n < kk; ++n) {
      const double w = options.inverse_distance ? 1.0 / (dist[n].first + 1e-6) : 1.0;
      wsum += w;
      xs += w * train.x_m[dist[n].second];
      ys += w * train.y_m[dist[n].second];
      if (vote) weight[n] = options.floor_vote == FloorVote::kMajority ? 1.0 : w;
    }
    (*x_m)[t] = xs / wsum;
    (*y_m)[t] = ys / wsum;
    if (vote) (*floor)[t] = VoteFloor(train, dist, kk, weight);
  }
}

std::vector<float> StrongestApFeatures(const FingerprintMatrix& m, int strongest) {
  std::vector<float> out(m.rows * m.dims, kMissing);
  std::vector<std::pair<float, size_t>> heard;
  for (size_t i = 0; i < m.rows; ++i) {
    heard.clear();
    const float* row = m.row(i);
    for (size_t j = 0; j < m.dims; ++j) {
      if (!std::isnan(row[j])) heard.push_back({-row[j], j});  // strongest first
    }
    const size_t keep = std::min(heard.size(), static_cast<size_t>(std::max(0, strongest)));
    std::partial_sort(heard.begin(), heard.begin() + static_cast<std::ptrdiff_t>(keep),
                      heard.end());
    for (size_t n = 0; n < keep; ++n) out[i * m.dims + heard[n].second] = row[heard[n].second];
  }
  return out;
}

namespace {

Error XgbError(const std::string& what) {
  Error e;
  e.key = "xgboost";
  e.message = what + ": " + XGBGetLastError();
  return e;
}

// Owns the XGBoost handles of one fit: the x and y regressors and the floor
// classifier.
struct XgbHandles {
  DMatrixHandle train = nullptr, test = nullptr;
  BoosterHandle booster[3] = {nullptr, nullptr, nullptr};
  ~XgbHandles() {
    for (BoosterHandle b : booster)
      if (b != nullptr) XGBoosterFree(b);
    if (train != nullptr) XGDMatrixFree(train);
    if (test != nullptr) XGDMatrixFree(test);
  }
};

std::string Num(double v) { return FormatNumber(v); }

// One XGBoost model on h.train with `label`, predicting h.test into `out`
// (test_rows values). `objective` and `model_kv` (base_score for a regressor,
// num_class for the classifier) are the only settings that differ per model.
Status TrainAndPredict(XgbHandles& h, int slot, const XgbParams& params,
                       const std::vector<float>& label, const std::string& objective,
                       const std::pair<std::string, std::string>& model_kv, size_t test_rows,
                       std::vector<double>* out) {
  if (XGDMatrixSetFloatInfo(h.train, "label", label.data(), label.size()) != 0) {
    return XgbError("setting labels");
  }
  if (XGBoosterCreate(&h.train, 1, &h.booster[slot]) != 0) return XgbError("creating a booster");
  BoosterHandle b = h.booster[slot];
  const std::vector<std::pair<std::string, std::string>> kv = {
      {"objective", objective},
      {"booster", "gbtree"},
      {"tree_method", "exact"},
      {"nthread", "1"},  // determinism and the 2-core machine
      {"seed", std::to_string(params.seed)},
      {"max_depth", std::to_string(params.max_depth)},
      {"eta", Num(params.eta)},
      {"subsample", Num(params.subsample)},
      {"colsample_bynode", Num(params.colsample_bynode)},
      {"min_child_weight", Num(params.min_child_weight)},
      {"lambda", Num(params.lambda)},
      {"num_parallel_tree", std::to_string(params.parallel_trees)},
      model_kv,
      {"verbosity", "0"},
  };
  for (const auto& [key, value] : kv) {
    if (XGBoosterSetParam(b, key.c_str(), value.c_str()) != 0) {
      return XgbError("setting " + key + "=" + value);
    }
  }
  for (int r = 0; r < params.rounds; ++r) {
    if (XGBoosterUpdateOneIter(b, r, h.train) != 0) return XgbError("training");
  }
  bst_ulong len = 0;
  const float* pred = nullptr;
  if (XGBoosterPredict(b, h.test, 0, 0, 0, &len, &pred) != 0) return XgbError("predicting");
  if (len != test_rows) {
    Error e;
    e.key = "xgboost";
    e.message = "predicted " + std::to_string(len) + " values for " + std::to_string(test_rows) +
                " rows";
    return e;
  }
  out->assign(pred, pred + test_rows);
  return Status::Ok();
}

// A number as libxgboost 1.7 reads a float parameter (dmlc-core's fast
// strtof): the integer digits accumulated in float, plus the first 19
// fraction digits divided in double and rounded to float, the sum rounded to
// float, then scaled by the exponent in float. This is not always the float
// nearest the text (20.725890141415015 reads as 20.72589111, one ulp up), and
// base_score = the mean of x is such a text, so our learner reads it the same
// way to start from the same margin.
float XgbParamFloat(const std::string& text) {
  const char* c = text.c_str();
  const bool negative = *c == '-';
  if (*c == '-' || *c == '+') ++c;
  float value = 0.0f;
  for (; *c >= '0' && *c <= '9'; ++c) value = value * 10.0f + static_cast<float>(*c - '0');
  if (*c == '.') {
    uint64_t digits = 0, scale = 1;
    int read = 0;
    for (++c; *c >= '0' && *c <= '9'; ++c, ++read) {
      if (read >= 19) continue;
      digits = digits * 10 + static_cast<uint64_t>(*c - '0');
      scale *= 10;
    }
    value += static_cast<float>(static_cast<double>(digits) / static_cast<double>(scale));
  }
  if (*c == 'e' || *c == 'E') {
    ++c;
    const bool down = *c == '-';
    if (*c == '-' || *c == '+') ++c;
    unsigned exponent = 0;
    for (; *c >= '0' && *c <= '9'; ++c) exponent = exponent * 10 + static_cast<unsigned>(*c - '0');
    exponent = std::min(exponent, 38u);
    float factor = 1.0f;
    for (; exponent >= 8; exponent -= 8) factor = static_cast<float>(factor * 1e8);
    for (; exponent > 0; --exponent) factor = static_cast<float>(factor * 10.0);
    value = down ? value / factor : value * factor;
  }
  return negative ? -value : value;
}

// The models of one XgbFitPredict call, trained by either engine on the same
// features: libxgboost's handles, or our learner's sorted columns.
class FitEngine {
 public:
  FitEngine(const XgbParams& params, const std::vector<float>& ftrain, size_t train_rows,
            const std::vector<float>& ftest, size_t test_rows, size_t dims)
      : params_(params), ftrain_(ftrain), ftest_(ftest), train_rows_(train_rows),
        test_rows_(test_rows), dims_(dims) {}

  Status Init() {
    if (params_.engine == TreeEngine::kOwn) {
      own_.emplace(ftrain_.data(), train_rows_, dims_);
      return Status::Ok();
    }
    const auto dims = static_cast<bst_ulong>(dims_);
    if (XGDMatrixCreateFromMat(ftrain_.data(), train_rows_, dims, kMissing, &h_.train) != 0) {
      return XgbError("creating the training matrix");
    }
    if (XGDMatrixCreateFromMat(ftest_.data(), test_rows_, dims, kMissing, &h_.test) != 0) {
      return XgbError("creating the test matrix");
    }
    return Status::Ok();
  }

  // One model: `objective` with base_score `base` (a regressor's mean, the
  // logistic model's 0.5) or `classes` (softmax). `out`: libxgboost's
  // prediction, i.e. the value, the probability or the class index.
  Status Fit(int slot, const std::vector<float>& label, TreeObjective objective,
             const std::string& base, int classes, std::vector<double>* out) {
    if (params_.engine == TreeEngine::kXgboost) {
      const char* name = objective == TreeObjective::kSquaredError ? "reg:squarederror"
                         : objective == TreeObjective::kLogistic   ? "binary:logistic"
                                                                   : "multi:softmax";
      return TrainAndPredict(h_, slot, params_, label, name,
                             objective == TreeObjective::kSoftmax
                                 ? std::pair<std::string, std::string>{"num_class",
                                                                       std::to_string(classes)}
                                 : std::pair<std::string, std::string>{"base_score", base},
                             test_rows_, out);
    }
    TreeLearnerParams p;
    p.objective = objective;
    p.num_class = classes;
    p.rounds = params_.rounds;
    p.parallel_trees = params_.parallel_trees;
    p.max_depth = params_.max_depth;
    // The parameters as libxgboost reads the text TrainAndPredict passes it.
    p.eta = XgbParamFloat(Num(params_.eta));
    p.subsample = XgbParamFloat(Num(params_.subsample));
    p.colsample_bynode = XgbParamFloat(Num(params_.colsample_bynode));
    p.min_child_weight = XgbParamFloat(Num(params_.min_child_weight));
    p.lambda = XgbParamFloat(Num(params_.lambda));
    p.base_score = XgbParamFloat(base);  // "0.5" for both classifiers
    p.seed = params_.run_seed;
    p.stream_id = params_.seed;
    *out = TrainTrees(*own_, label, p).Predict(ftest_.data(), test_rows_, dims_);
    return Status::Ok();
  }

 private:
  const XgbParams& params_;
  const std::vector<float>& ftrain_;
  const std::vector<float>& ftest_;
  size_t train_rows_, test_rows_, dims_;
  XgbHandles h_;
  std::optional<TreeFeatures> own_;
};

}  // namespace

Status XgbFitPredict(const FingerprintMatrix& train, const FingerprintMatrix& test,
                     const XgbParams& params, std::vector<double>* x_m,
                     std::vector<double>* y_m, std::vector<int32_t>* floor) {
  x_m->assign(test.rows, 0.0);
  y_m->assign(test.rows, 0.0);
  if (floor != nullptr) floor->assign(test.rows, -1);
  // Only labelled rows train.
  FingerprintMatrix labelled;
  labelled.dims = train.dims;
  for (size_t i = 0; i < train.rows; ++i) {
    if (!std::isfinite(train.x_m[i]) || !std::isfinite(train.y_m[i])) continue;
    labelled.rssi_dbm.insert(labelled.rssi_dbm.end(), train.row(i), train.row(i) + train.dims);
    labelled.x_m.push_back(train.x_m[i]);
    labelled.y_m.push_back(train.y_m[i]);
    labelled.floor.push_back(i < train.floor.size() ? train.floor[i] : 0);
    ++labelled.rows;
  }
  if (labelled.rows == 0 || test.rows == 0 || train.dims == 0) return Status::Ok();
  const std::vector<float> ftrain = StrongestApFeatures(labelled, params.strongest);
  const std::vector<float> ftest = StrongestApFeatures(test, params.strongest);
  FitEngine engine(params, ftrain, labelled.rows, ftest, test.rows, train.dims);
  if (Status s = engine.Init(); !s.ok()) return s;
  for (int axis = 0; axis < 2; ++axis) {
    const std::vector<double>& target = axis == 0 ? labelled.x_m : labelled.y_m;
    const std::vector<float> label(target.begin(), target.end());
    const double mean = std::accumulate(target.begin(), target.end(), 0.0) /
                        static_cast<double>(target.size());
    if (Status s = engine.Fit(axis, label, TreeObjective::kSquaredError, Num(mean), 1,
                              axis == 0 ? x_m : y_m);
        !s.ok()) {
      return s;
    }
  }
  const std::vector<int32_t> floors = TrainingFloors(labelled);
  if (floor == nullptr || floors.size() < 2) return Status::Ok();
  // Classes are indices into the ascending training floors.
  std::vector<float> label(labelled.rows);
  for (size_t i = 0; i < labelled.rows; ++i) {
    label[i] = static_cast<float>(
        std::lower_bound(floors.begin(), floors.end(), labelled.floor[i]) - floors.begin());
  }
  // Two floors: one logistic model (one tree per round, half of softmax's two),
  // class 1 when its probability exceeds 0.5; more: multi:softmax's class.
  const bool binary = floors.size() == 2;
  std::vector<double> cls;
  if (Status s = engine.Fit(2, label, binary ? TreeObjective::kLogistic : TreeObjective::kSoftmax,
                            "0.5", static_cast<int>(floors.size()), &cls);
      !s.ok()) {
    return s;
  }
  for (size_t i = 0; i < test.rows; ++i) {
    const long c = binary ? (cls[i] > 0.5 ? 1L : 0L) : std::lround(cls[i]);
    (*floor)[i] = floors[static_cast<size_t>(std::clamp(c, 0L, static_cast<long>(floors.size()) - 1))];
  }
  return Status::Ok();
}

}  // namespace peeploc::baselines
