// Trajectory errors of the crowd's walks and results.h5's /refined_walks
// (walk_errors.h, refined_walks_h5.h; docs/results-schema.md, "Walks").
#include "peeploc/analysis/walk_errors.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <span>
#include <string>
#include <vector>

#include "refined_walks_h5.h"

namespace peeploc::analysis {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

double Rms(double sum_sq, int64_t n) {
  return n > 0 ? std::sqrt(sum_sq / static_cast<double>(n)) : kNaN;
}

}  // namespace

Result<std::optional<WalkErrors>> ComputeWalkErrors(const Dataset& dataset,
                                                    const est::RefinedWalks& walks) {
  const TrajectoryTable& tr = dataset.obs.trajectory;
  if (walks.x_m.size() != tr.size() || walks.y_m.size() != tr.size()) {
    Error e;
    e.key = "refined_walks";
    e.message = "refined walks have " + std::to_string(walks.x_m.size()) + " x and " +
                std::to_string(walks.y_m.size()) + " y values for " + std::to_string(tr.size()) +
                " trajectory rows";
    return e;
  }
  if (!dataset.truth.has_value()) return std::optional<WalkErrors>();
  const Truth& truth = *dataset.truth;
  if (truth.trajectory_x_m.size() != tr.size() || truth.trajectory_y_m.size() != tr.size()) {
    return std::optional<WalkErrors>();  // a truth without the trajectory
  }
  const size_t num_walks = dataset.obs.walks.size();
  // Indoor rows, by walk then time (a stable sort keeps the table's order of
  // equal times), so that the result does not depend on row order.
  std::vector<size_t> rows;
  for (size_t i = 0; i < tr.size(); ++i) {
    const int32_t w = tr.walk[i];
    if (w < 0 || static_cast<size_t>(w) >= num_walks) continue;
    if (tr.time_ns[i] < dataset.obs.walks.switch_ns[static_cast<size_t>(w)]) continue;
    rows.push_back(i);
  }
  std::stable_sort(rows.begin(), rows.end(), [&](size_t a, size_t b) {
    return tr.walk[a] != tr.walk[b] ? tr.walk[a] < tr.walk[b] : tr.time_ns[a] < tr.time_ns[b];
  });

  WalkErrors out;
  double ate_raw = 0.0, ate_ref = 0.0, rte_raw = 0.0, rte_ref = 0.0;
  for (const size_t i : rows) {
    const double gx = truth.trajectory_x_m[i], gy = truth.trajectory_y_m[i];
    ate_raw += std::pow(tr.est_x_m[i] - gx, 2) + std::pow(tr.est_y_m[i] - gy, 2);
    ate_ref += std::pow(walks.x_m[i] - gx, 2) + std::pow(walks.y_m[i] - gy, 2);
    ++out.indoor_samples;
  }
  // RTE: per walk, the true walked distance s along its indoor samples, and
  // for each i the first j with s_j - s_i >= kRteDistanceM (two pointers).
  for (size_t begin = 0; begin < rows.size();) {
    size_t end = begin;
    while (end < rows.size() && tr.walk[rows[end]] == tr.walk[rows[begin]]) ++end;
    std::vector<double> s(end - begin, 0.0);
    for (size_t a = begin + 1; a < end; ++a) {
      const size_t i = rows[a - 1], j = rows[a];
      s[a - begin] = s[a - 1 - begin] + std::hypot(truth.trajectory_x_m[j] - truth.trajectory_x_m[i],
                                                   truth.trajectory_y_m[j] - truth.trajectory_y_m[i]);
    }
    size_t b = begin;
    for (size_t a = begin; a < end; ++a) {
      b = std::max(b, a + 1);
      while (b < end && s[b - begin] - s[a - begin] < kRteDistanceM) ++b;
      if (b >= end) break;
      const size_t i = rows[a], j = rows[b];
      const double gdx = truth.trajectory_x_m[j] - truth.trajectory_x_m[i];
      const double gdy = truth.trajectory_y_m[j] - truth.trajectory_y_m[i];
      rte_raw += std::pow(tr.est_x_m[j] - tr.est_x_m[i] - gdx, 2) +
                 std::pow(tr.est_y_m[j] - tr.est_y_m[i] - gdy, 2);
      rte_ref += std::pow(walks.x_m[j] - walks.x_m[i] - gdx, 2) +
                 std::pow(walks.y_m[j] - walks.y_m[i] - gdy, 2);
      ++out.rte_pairs;
    }
    begin = end;
  }
  out.ate_raw_m = Rms(ate_raw, out.indoor_samples);
  out.ate_refined_m = Rms(ate_ref, out.indoor_samples);
  out.rte_raw_m = Rms(rte_raw, out.rte_pairs);
  out.rte_refined_m = Rms(rte_ref, out.rte_pairs);
  return std::optional<WalkErrors>(out);
}

void WriteWalkErrorsMember(JsonWriter& w, const WalkErrors& e) {
  w.Key("walks").BeginObject();
  w.Key("indoor_samples").Int(e.indoor_samples);
  w.Key("rte_pairs").Int(e.rte_pairs);
  w.Key("ate_m").BeginObject();
  w.Key("raw_pdr").Number(e.ate_raw_m);
  w.Key("refined").Number(e.ate_refined_m);
  w.EndObject();
  w.Key("rte_m").BeginObject();
  w.Key("raw_pdr").Number(e.rte_raw_m);
  w.Key("refined").Number(e.rte_refined_m);
  w.EndObject();
  w.EndObject();
}

Status WriteRefinedWalks(io::H5Writer& w, const Dataset& dataset,
                         const std::vector<NamedOutput>& outputs,
                         const std::vector<EstimatorErrors>& errors) {
  const std::string root = "/refined_walks";
  std::string order;
  const TrajectoryTable& tr = dataset.obs.trajectory;
  for (size_t i = 0; i < outputs.size(); ++i) {
    const std::optional<est::RefinedWalks>& walks = outputs[i].output.refined_walks;
    if (!walks) continue;
    const std::string g = root + "/" + outputs[i].name;
    // walk and time_ns repeat /trajectory's, so that the table reads alone.
    for (const Status& st :
         {w.WriteColumn(g, "walk", std::span<const int32_t>(tr.walk), "1"),
          w.WriteColumn(g, "time_ns", std::span<const int64_t>(tr.time_ns), "ns"),
          w.WriteColumn(g, "x_m", std::span<const double>(walks->x_m), "m"),
          w.WriteColumn(g, "y_m", std::span<const double>(walks->y_m), "m")}) {
      if (!st.ok()) return st;
    }
    if (i < errors.size() && errors[i].walks) {
      const WalkErrors& e = *errors[i].walks;
      for (const Status& st : {w.SetInt64Attribute(g, "indoor_samples", e.indoor_samples),
                               w.SetInt64Attribute(g, "rte_pairs", e.rte_pairs),
                               w.SetDoubleAttribute(g, "ate_raw_pdr_m", e.ate_raw_m),
                               w.SetDoubleAttribute(g, "ate_refined_m", e.ate_refined_m),
                               w.SetDoubleAttribute(g, "rte_raw_pdr_m", e.rte_raw_m),
                               w.SetDoubleAttribute(g, "rte_refined_m", e.rte_refined_m)}) {
        if (!st.ok()) return st;
      }
    }
    order += (order.empty() ? "" : ",") + outputs[i].name;
  }
  if (order.empty()) return Status::Ok();
  return w.SetStringAttribute(root, "order", order);
}

}  // namespace peeploc::analysis
