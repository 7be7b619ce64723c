// The exact greedy tree learner (tree_learner.h): XGBoost 1.7's `exact`
// method, rewritten for small dense fingerprint matrices. Every rounding step
// that decides a split (float gradients, double sums, float gains) follows
// XGBoost's so that the boosted regressors grow the same trees
// (tests/baselines/tree_learner_test.cc compares them with libxgboost).
#include "tree_learner.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "peeploc/core/random.h"

namespace peeploc::baselines {

TreeFeatures::TreeFeatures(const float* rows, size_t n, size_t d)
    : n_(n), d_(d), dense_(rows, rows + n * d), column_begin_(d + 1, 0), forward_(d, 0) {
  std::vector<size_t> count(d, 0);
  for (size_t i = 0; i < n * d; ++i) {
    if (!std::isnan(rows[i])) ++count[i % d];
  }
  for (size_t j = 0; j < d; ++j) column_begin_[j + 1] = column_begin_[j] + count[j];
  entries_.resize(column_begin_[d]);
  std::vector<size_t> next(column_begin_.begin(), column_begin_.end() - 1);
  // Rows enter each column in row order and are then sorted by value alone,
  // as XGBoost builds its sorted column page: equal values keep the order
  // std::sort leaves them in, which only decides the order of their sums.
  for (size_t i = 0; i < n; ++i) {
    for (size_t j = 0; j < d; ++j) {
      const float v = rows[i * d + j];
      if (!std::isnan(v)) entries_[next[j]++] = Entry{static_cast<uint32_t>(i), v};
    }
  }
  for (size_t j = 0; j < d; ++j) {
    const auto b = entries_.begin() + static_cast<std::ptrdiff_t>(column_begin_[j]);
    const auto e = entries_.begin() + static_cast<std::ptrdiff_t>(column_begin_[j + 1]);
    std::sort(b, e, [](const Entry& a, const Entry& c) { return a.value < c.value; });
    // The forward scan (missing values to the right) is only needed for a
    // column with missing values that is not constant; density in float as
    // XGBoost computes it.
    const float density =
        n == 0 ? 0.0f
               : 1.0f - static_cast<float>(n - count[j]) / static_cast<float>(n);
    const bool constant = b != e && b->value == (e - 1)->value;
    forward_[j] = density < 1.0f && !constant ? 1 : 0;
  }
}

std::vector<float> TreeEnsemble::PredictMargin(const float* rows, size_t n, size_t d) const {
  const auto groups = static_cast<size_t>(groups_);
  std::vector<float> out(n * groups, base_margin_);
  for (size_t t = 0; t < roots_.size(); ++t) {
    const TreeNode* tree = nodes_.data() + roots_[t];
    const auto g = static_cast<size_t>(group_[t]);
    for (size_t i = 0; i < n; ++i) {
      const float* row = rows + i * d;
      int32_t k = 0;
      while (tree[k].feature >= 0) {
        const float v = row[tree[k].feature];
        k = std::isnan(v) ? (tree[k].default_left ? tree[k].left : tree[k].right)
                          : (v < tree[k].split ? tree[k].left : tree[k].right);
      }
      out[i * groups + g] += tree[k].leaf;
    }
  }
  return out;
}

namespace {

constexpr float kRtEps = 1e-6f;  // XGBoost's minimum loss change and split gap

struct Stats {
  double g = 0.0, h = 0.0;
};

// G^2 / (H + lambda) for H > 0 (both children of a candidate when
// min_child_weight > 0): both operands rounded to float, a float division.
float GainPositive(const Stats& s, float lambda) {
  return static_cast<float>(s.g * s.g) / static_cast<float>(s.h + static_cast<double>(lambda));
}

// The same, 0 for H <= 0.
float Gain(const Stats& s, float lambda) { return s.h <= 0.0 ? 0.0f : GainPositive(s, lambda); }

// -G / (H + lambda) in double, rounded to float; 0 below min_child_weight.
float Weight(const Stats& s, const TreeLearnerParams& p) {
  if (s.h < p.min_child_weight || s.h <= 0.0) return 0.0f;
  return static_cast<float>(-s.g / (s.h + static_cast<double>(p.lambda)));
}

struct Candidate {
  float loss = 0.0f;
  uint32_t feature = 0;
  float split = 0.0f;
  bool default_left = false;
  // Only a strictly larger loss change replaces the best, so the first in
  // scan order wins ties (features are scanned in ascending order, so this is
  // XGBoost's "lower feature index wins").
  void Offer(float new_loss, uint32_t f, float value, bool left_default) {
    if (std::isinf(new_loss) || !(new_loss > loss)) return;
    loss = new_loss;
    feature = f;
    split = value;
    default_left = left_default;
  }
};

}  // namespace

class TreeTrainer {
 public:
  TreeTrainer(const TreeFeatures& f, const TreeLearnerParams& p)
      : f_(f), p_(p), pos_(f.rows()), features_(f.dims()) {}

  // Grows one tree on (g, h) into `ens` (group `group`, leaves scaled by
  // `lr`) and adds each row's leaf to margin[row * stride + group].
  void Grow(const float* g, const float* h, float lr, RandomStream* rng, int group,
            TreeEnsemble* ens, float* margin, size_t stride) {
    const size_t n = f_.rows();
    nodes_.assign(1, TreeNode{});
    // Every objective here gives h > 0, so no row starts deleted (XGBoost's
    // h < 0 marker); subsampling deletes rows (~0).
    pos_.assign(n, 0);
    if (p_.subsample < 1.0f) {
      for (size_t r = 0; r < n; ++r) {
        if (!rng->Bernoulli(p_.subsample)) pos_[r] = ~pos_[r];
      }
    }
    std::vector<int32_t> expand = {0}, next;
    InitNodes(expand, g, h);
    for (int depth = 0; depth < p_.max_depth; ++depth) {
      LevelFeatures(rng);
      FindSplits(expand, g, h, lr);
      ResetPositions();
      next.clear();
      for (int32_t nid : expand) {
        if (nodes_[nid].feature >= 0) {
          next.push_back(nodes_[nid].left);
          next.push_back(nodes_[nid].right);
        }
      }
      InitNodes(next, g, h);
      expand.swap(next);
      if (expand.empty()) break;
    }
    for (int32_t nid : expand) nodes_[nid].leaf = weight_[nid] * lr;
    for (size_t r = 0; r < n; ++r) {
      const int32_t nid = pos_[r] < 0 ? ~pos_[r] : pos_[r];
      margin[r * stride + static_cast<size_t>(group)] += nodes_[nid].leaf;
    }
    ens->roots_.push_back(static_cast<int32_t>(ens->nodes_.size()));
    ens->group_.push_back(group);
    ens->nodes_.insert(ens->nodes_.end(), nodes_.begin(), nodes_.end());
  }

 private:
  struct Scan {
    Stats s;
    float last = 0.0f;
  };

  // Sums of the rows in each new node (row order), their weights and gains.
  void InitNodes(const std::vector<int32_t>& expand, const float* g, const float* h) {
    const size_t m = nodes_.size();
    stats_.assign(m, Stats{});
    weight_.resize(m, 0.0f);
    root_gain_.resize(m, 0.0f);
    scan_.resize(m);
    best_.resize(m);
    for (size_t r = 0; r < pos_.size(); ++r) {
      const int32_t nid = pos_[r];
      if (nid < 0) continue;
      stats_[nid].g += static_cast<double>(g[r]);
      stats_[nid].h += static_cast<double>(h[r]);
    }
    for (int32_t nid : expand) {
      weight_[nid] = Weight(stats_[nid], p_);
      root_gain_[nid] = Gain(stats_[nid], p_.lambda);
      best_[nid] = Candidate{};
    }
  }

  // ColMaker draws colsample_bynode once per level (GetFeatureSet(depth)):
  // max(1, floor(fraction x d)) features, ascending.
  void LevelFeatures(RandomStream* rng) {
    const size_t d = f_.dims();
    features_.resize(d);
    std::iota(features_.begin(), features_.end(), 0u);
    if (p_.colsample_bynode >= 1.0f || d == 0) return;
    const auto keep = static_cast<size_t>(
        std::max(1, static_cast<int>(p_.colsample_bynode * static_cast<float>(d))));
    for (size_t i = d - 1; i > 0; --i) {
      std::swap(features_[i], features_[rng->UniformInt(i + 1)]);
    }
    features_.resize(keep);
    std::sort(features_.begin(), features_.end());
  }

  // One direction of one column (XGBoost's EnumerateSplit): forward, the
  // accumulated values go left and the rest (with the missing) right;
  // backward, the accumulated values go right and the missing left.
  template <bool kForward>
  void ScanColumn(uint32_t feature, const std::vector<int32_t>& expand, const float* g,
                  const float* h) {
    const float mcw = p_.min_child_weight, lambda = p_.lambda;
    const bool positive = mcw > 0.0f;  // then both sides of a candidate have H > 0
    // Raw pointers: the loop runs some 10^7 times per run (docs/benchmarks.md).
    const int32_t* pos = pos_.data();
    const Stats* node = stats_.data();
    const float* root_gain = root_gain_.data();
    Scan* scan = scan_.data();
    Candidate* best = best_.data();
    for (int32_t nid : expand) scan[nid].s = Stats{};
    const TreeFeatures::Entry* col = f_.entries_.data() + f_.column_begin_[feature];
    const auto len = static_cast<ptrdiff_t>(f_.column_begin_[feature + 1] -
                                            f_.column_begin_[feature]);
    for (ptrdiff_t i = 0; i < len; ++i) {
      const TreeFeatures::Entry& e = col[kForward ? i : len - 1 - i];
      const int32_t nid = pos[e.row];
      if (nid < 0) continue;
      Scan& t = scan[nid];
      const auto gr = static_cast<double>(g[e.row]), hr = static_cast<double>(h[e.row]);
      // A candidate between the previous value and this one, unless this is
      // the node's first row in the column (nothing accumulated yet).
      if (t.s.h != 0.0 && e.value != t.last && t.s.h >= mcw) {
        const Stats c{node[nid].g - t.s.g, node[nid].h - t.s.h};
        if (c.h >= mcw) {
          const float gain = positive ? GainPositive(t.s, lambda) + GainPositive(c, lambda)
                                      : Gain(t.s, lambda) + Gain(c, lambda);
          const float loss = gain - root_gain[nid];
          const float mid = (e.value + t.last) * 0.5f;
          best[nid].Offer(loss, feature, mid == e.value ? t.last : mid, !kForward);
        }
      }
      t.s.g += gr;
      t.s.h += hr;
      t.last = e.value;
    }
    // Every present value on one side, the missing ones on the other.
    for (int32_t nid : expand) {
      const Scan& t = scan[nid];
      const Stats c{node[nid].g - t.s.g, node[nid].h - t.s.h};
      if (t.s.h >= mcw && c.h >= mcw) {
        const float gain = Gain(t.s, lambda) + Gain(c, lambda);
        const float loss = gain - root_gain[nid];
        const float gap = std::abs(t.last) + kRtEps;
        best[nid].Offer(loss, feature, kForward ? t.last + gap : t.last - gap, !kForward);
      }
    }
  }

  void FindSplits(const std::vector<int32_t>& expand, const float* g, const float* h,
                  float lr) {
    for (uint32_t feature : features_) {
      if (f_.forward_[feature] != 0) ScanColumn<true>(feature, expand, g, h);
      ScanColumn<false>(feature, expand, g, h);
    }
    for (int32_t nid : expand) {
      const Candidate& b = best_[nid];
      if (b.loss > kRtEps) {
        const auto left = static_cast<int32_t>(nodes_.size());
        nodes_[nid].feature = static_cast<int32_t>(b.feature);
        nodes_[nid].split = b.split;
        nodes_[nid].default_left = b.default_left;
        nodes_[nid].left = left;
        nodes_[nid].right = left + 1;
        nodes_.resize(nodes_.size() + 2);
      } else {
        nodes_[nid].leaf = weight_[nid] * lr;
      }
    }
  }

  // Rows of a split node move to a child; rows of a node that became a leaf
  // are finished (~nid), as are the rows outside the subsample (negative).
  void ResetPositions() {
    const size_t d = f_.dims();
    for (size_t r = 0; r < pos_.size(); ++r) {
      const bool active = pos_[r] >= 0;
      const int32_t nid = active ? pos_[r] : ~pos_[r];
      const TreeNode& node = nodes_[nid];
      if (node.feature < 0) {
        pos_[r] = ~nid;
        continue;
      }
      const float v = f_.dense_[r * d + static_cast<size_t>(node.feature)];
      const int32_t child = std::isnan(v) ? (node.default_left ? node.left : node.right)
                                          : (v < node.split ? node.left : node.right);
      pos_[r] = active ? child : ~child;
    }
  }

  const TreeFeatures& f_;
  const TreeLearnerParams& p_;
  std::vector<int32_t> pos_;  // node of each row; ~node: not in the statistics
  std::vector<uint32_t> features_;
  std::vector<TreeNode> nodes_;
  std::vector<Stats> stats_;
  std::vector<float> weight_, root_gain_;
  std::vector<Scan> scan_;
  std::vector<Candidate> best_;
};

namespace {

// The logistic function in float, as binary:logistic computes it.
float Sigmoid(float margin) { return 1.0f / (1.0f + std::exp(-margin)); }

// The first and second derivatives of the objective at `margin`, in float as
// XGBoost's objectives compute them (weights 1).
void Gradients(const TreeLearnerParams& p, const std::vector<float>& label,
               const std::vector<float>& margin, size_t groups, std::vector<float>* g,
               std::vector<float>* h) {
  const size_t n = label.size();
  constexpr float kEps = 1e-16f;
  switch (p.objective) {
    case TreeObjective::kSquaredError:
      for (size_t r = 0; r < n; ++r) {
        (*g)[r] = margin[r] - label[r];
        (*h)[r] = 1.0f;
      }
      break;
    case TreeObjective::kLogistic:
      for (size_t r = 0; r < n; ++r) {
        const float s = Sigmoid(margin[r]);
        (*g)[r] = s - label[r];
        (*h)[r] = std::fmax(s * (1.0f - s), kEps);
      }
      break;
    case TreeObjective::kSoftmax:
      // Group k's gradients are stored at [k * n, (k + 1) * n). XGBoost's
      // running maximum starts at FLT_MIN (the smallest positive float).
      for (size_t r = 0; r < n; ++r) {
        const float* m = margin.data() + r * groups;
        float wmax = std::numeric_limits<float>::min();
        for (size_t k = 0; k < groups; ++k) wmax = std::fmax(m[k], wmax);
        double wsum = 0.0;
        for (size_t k = 0; k < groups; ++k) wsum += static_cast<double>(std::exp(m[k] - wmax));
        const auto y = static_cast<size_t>(label[r]);
        for (size_t k = 0; k < groups; ++k) {
          float q = std::exp(m[k] - wmax) / static_cast<float>(wsum);
          const float hk = std::fmax(2.0f * q * (1.0f - q), kEps);
          q = y == k ? q - 1.0f : q;
          (*g)[k * n + r] = q;
          (*h)[k * n + r] = hk;
        }
      }
      break;
  }
}

}  // namespace

TreeEnsemble TrainTrees(const TreeFeatures& features, const std::vector<float>& label,
                        const TreeLearnerParams& params) {
  TreeEnsemble ens;
  const size_t n = features.rows();
  const auto groups =
      static_cast<size_t>(params.objective == TreeObjective::kSoftmax ? std::max(1, params.num_class)
                                                                      : 1);
  ens.objective_ = params.objective;
  ens.groups_ = static_cast<int>(groups);
  ens.base_margin_ = params.objective == TreeObjective::kLogistic
                         ? -std::log(1.0f / params.base_score - 1.0f)
                         : params.base_score;
  if (n == 0 || label.size() != n) return ens;
  std::vector<float> margin(n * groups, ens.base_margin_);
  std::vector<float> g(n * groups), h(n * groups);
  RandomStream rng(params.seed, EntityKind::kRun, params.stream_id, Purpose::kEstimator);
  // The trees of one round share its learning rate (ColMaker: eta / trees).
  const float lr = params.eta / static_cast<float>(std::max(1, params.parallel_trees));
  TreeTrainer trainer(features, params);
  for (int round = 0; round < params.rounds; ++round) {
    Gradients(params, label, margin, groups, &g, &h);
    for (size_t k = 0; k < groups; ++k) {
      for (int t = 0; t < params.parallel_trees; ++t) {
        trainer.Grow(g.data() + k * n, h.data() + k * n, lr, &rng, static_cast<int>(k), &ens,
                     margin.data(), groups);
      }
    }
  }
  return ens;
}

std::vector<double> TreeEnsemble::Predict(const float* rows, size_t n, size_t d) const {
  const std::vector<float> margin = PredictMargin(rows, n, d);
  std::vector<double> out(n, 0.0);
  const auto groups = static_cast<size_t>(groups_);
  for (size_t i = 0; i < n; ++i) {
    if (objective_ == TreeObjective::kSquaredError) {
      out[i] = margin[i];
    } else if (objective_ == TreeObjective::kLogistic) {
      out[i] = Sigmoid(margin[i]);
    } else {  // the first largest margin, as XGBoost's argmax
      const float* m = margin.data() + i * groups;
      out[i] = static_cast<double>(std::max_element(m, m + groups) - m);
    }
  }
  return out;
}

}  // namespace peeploc::baselines
