// Our own exact greedy tree learner: the algorithm of XGBoost 1.7's `exact`
// tree method (ColMaker, Chen and Guestrin 2016, Alg. 1 and 3), written for
// DumbLoc's data (a few hundred to a few thousand dense rows, <= `strongest`
// present features per row) so that fingerprint_xgb and fingerprint_rf train
// without libxgboost (docs/baselines.md "Tree engines").
//
// What it reproduces (deterministic settings, subsample = colsample = 1):
//   - gradients per objective in float (reg:squarederror g = p - y, h = 1;
//     binary:logistic g = s(m) - y, h = max(s(1 - s), 1e-16); multi:softmax
//     g = p_k - [y = k], h = max(2 p_k (1 - p_k), 1e-16)), summed in double;
//   - depth-wise growth; per level every feature's sorted column scanned
//     forward (missing to the right) when it has missing values and is not
//     constant, and always backward (missing to the left): the learned default
//     direction;
//   - the gain of a split: G_L^2/(H_L + lambda) + G_R^2/(H_R + lambda), each
//     term a float division of values rounded to float, minus the node's own
//     G^2/(H + lambda) (the loss change of Chen and Guestrin's Eq. 7 without
//     gamma); both children need H >= min_child_weight; a split is taken
//     only if its loss change exceeds 1e-6;
//   - ties: a candidate replaces the best only if strictly better, so the
//     first in scan order (feature ascending, forward before backward, then
//     scan position) wins;
//   - split values: the float midpoint of adjacent distinct values (the lower
//     value when the midpoint rounds onto the upper one); past the last value
//     |v| + 1e-6 beyond it;
//   - leaf weights -G/(H + lambda) in double, rounded to float, times
//     eta / trees (num_parallel_tree trees share one round, so a forest with
//     eta = 1 averages its trees); margins accumulated in float from
//     base_score.
// Row subsampling and per-level feature sampling use our own random stream
// (XGBoost's std::mt19937 draws cannot be reproduced), so a forest has other
// realizations than libxgboost's, with the same distribution.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace peeploc::baselines {

enum class TreeObjective { kSquaredError, kLogistic, kSoftmax };

struct TreeLearnerParams {
  TreeObjective objective = TreeObjective::kSquaredError;
  int num_class = 1;       // kSoftmax: classes (one tree per class and round)
  int rounds = 100;
  int parallel_trees = 1;  // trees per class and round (a forest: 100, one round)
  int max_depth = 6;
  float eta = 0.3f;
  float subsample = 1.0f;         // row fraction per tree
  float colsample_bynode = 1.0f;  // feature fraction, drawn once per level as ColMaker does
  float min_child_weight = 1.0f;
  float lambda = 1.0f;
  // kSquaredError: the starting margin; kLogistic: a probability (margin
  // log(p / (1 - p))); kSoftmax: every class's starting margin.
  float base_score = 0.5f;
  // The random stream of subsample / colsample_bynode (core/random.h).
  uint64_t seed = 0;
  uint64_t stream_id = 0;
};

// The training features, each column sorted once by value (XGBoost's sorted
// column page) and shared by every model trained on them.
class TreeFeatures {
 public:
  // `rows` is row-major, n x d, NaN = missing.
  TreeFeatures(const float* rows, size_t n, size_t d);
  size_t rows() const { return n_; }
  size_t dims() const { return d_; }

 private:
  friend class TreeTrainer;
  struct Entry {
    uint32_t row;
    float value;
  };
  size_t n_ = 0, d_ = 0;
  std::vector<float> dense_;             // the rows as given
  std::vector<Entry> entries_;           // columns back to back, ascending value
  std::vector<size_t> column_begin_;     // d + 1 offsets into entries_
  std::vector<uint8_t> forward_;         // 1: scan forward too (missing values, not constant)
};

struct TreeNode {
  int32_t feature = -1;  // -1: leaf
  float split = 0.0f;    // go left when value < split
  bool default_left = false;
  int32_t left = -1, right = -1;
  float leaf = 0.0f;     // leaf value (weight x eta / trees)
};

class TreeEnsemble {
 public:
  // Margins, n x groups (groups = num_class for kSoftmax, else 1), in float as
  // XGBoost accumulates them: base, then every tree in training order.
  std::vector<float> PredictMargin(const float* rows, size_t n, size_t d) const;
  // libxgboost's prediction per row: kSquaredError the margin, kLogistic the
  // probability, kSoftmax the class index (the first largest margin).
  std::vector<double> Predict(const float* rows, size_t n, size_t d) const;
  const std::vector<TreeNode>& nodes() const { return nodes_; }

 private:
  friend class TreeTrainer;
  friend TreeEnsemble TrainTrees(const TreeFeatures&, const std::vector<float>&,
                                 const TreeLearnerParams&);
  TreeObjective objective_ = TreeObjective::kSquaredError;
  int groups_ = 1;
  float base_margin_ = 0.0f;
  std::vector<TreeNode> nodes_;   // all trees, back to back
  std::vector<int32_t> roots_;    // first node of each tree
  std::vector<int32_t> group_;    // class of each tree
};

// Trains on `features` with one label per row (kSoftmax: class index
// 0..num_class-1; kLogistic: 0 or 1).
TreeEnsemble TrainTrees(const TreeFeatures& features, const std::vector<float>& label,
                        const TreeLearnerParams& params);

}  // namespace peeploc::baselines
