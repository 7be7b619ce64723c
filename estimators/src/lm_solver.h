// The bounded Levenberg-Marquardt solver and the start-grid helpers shared by
// the ranging fits (ranging_fit.cc: Eq. 6 and Eq. 8) and the NLOS-aware fits
// (nlos_fit.cc). Internal to the estimators library.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <span>
#include <vector>

#include <Eigen/Dense>

#include "peeploc/core/geometry.h"
#include "peeploc/estimators/ranging_fit.h"

namespace peeploc::est::lm {

template <int N>
using Vec = Eigen::Matrix<double, N, 1>;
template <int N>
using Mat = Eigen::Matrix<double, N, N>;

template <int N>
struct LmResult {
  Vec<N> theta = Vec<N>::Zero();
  double cost = 0.0;
  int iterations = 0;
  bool converged = false;
  LmTermination termination = LmTermination::kIterationLimit;
  // The problem's matrices at theta (Normal's jtj and hessian), so that a
  // covariance at the optimum needs no further pass over the data.
  Mat<N> jtj = Mat<N>::Zero(), hessian = Mat<N>::Zero();
};

template <int N>
Vec<N> Clamp(const Vec<N>& v, const Vec<N>& lo, const Vec<N>& hi) {
  return v.cwiseMax(lo).cwiseMin(hi);
}

// Tolerances of BoundedLm. Relative to the parameter (1 + |theta_k|) or to
// the cost; the values follow common practice (Ceres' defaults are
// function 1e-6, parameter 1e-8, gradient 1e-10) and are tighter where the
// quadratic convergence of the Newton model makes that cheap.
inline constexpr double kStepTolerance = 1e-10;   // |step_k| <= tol (1 + |theta_k|)
inline constexpr double kCostTolerance = 1e-13;   // accepted decrease <= tol * cost
inline constexpr double kDecrementTolerance = 1e-14;  // Newton decrement <= tol * cost
// At the iteration limit (or when no damping gives descent) the last iterate
// is judged by the first-order conditions at a usable tolerance instead: its
// undamped projected Newton step is below kUsableStepTolerance (1 + |theta_k|)
// on every free parameter, i.e. the local quadratic model puts the minimum
// within ~1e-4 m of a 50 m coordinate and ~0.01 ns of a 10 us offset.
inline constexpr double kUsableStepTolerance = 1e-6;

// The model matrix of the step: the full Hessian (of cost / 2) when it is
// positive definite, else the Gauss-Newton matrix J^T W J. With inconsistent
// data (large residuals: NLOS-biased ranges, GPS-biased sample positions) the
// Gauss-Newton model ignores the curvature sum r_i d^2 f_i, overshoots and
// converges only linearly (observed: ~0.86 per iteration on a 7-AP client
// fix, so 50 iterations end 1e-3 m from the minimum). The exact Hessian gives
// quadratic convergence there; far from the minimum, where it may be
// indefinite, Gauss-Newton is the safe fallback.
template <int N>
Mat<N> ModelMatrix(const Mat<N>& jtj, const Mat<N>& hessian) {
  Eigen::SelfAdjointEigenSolver<Mat<N>> eig;
  if constexpr (N <= 3) {
    eig.computeDirect(hessian, Eigen::EigenvaluesOnly);
  } else {
    eig.compute(hessian, Eigen::EigenvaluesOnly);
  }
  const double ev_min = eig.eigenvalues()[0], ev_max = eig.eigenvalues()[N - 1];
  if (std::isfinite(ev_min) && ev_max > 0.0 && ev_min > 1e-12 * ev_max) return hessian;
  return jtj;
}

// The model matrix of a problem whose positive semi-definite fallback misses
// couplings that its exact Hessian has (FitApNlos: the Gauss-Newton block of
// (x, y, c, alpha) and the BHHH block of (sigma, mu) are fitted separately,
// without the strong coupling of the offset c and the excess mean mu, whose
// sum is the readings' mean). Where the Hessian is not positive definite the
// step takes the Hessian shifted along the fallback's diagonal D,
//   H + tau D,  tau = 2 max(0, -lambda_min(D^-1/2 H D^-1/2)) + 1e-9 lambda_max,
// the smallest shift of that form that makes the model positive definite,
// doubled so that the curvature along the most negative direction becomes
// |lambda_min| (Nocedal & Wright, "Numerical Optimization", 2006, Sec. 3.4,
// modified Newton by a multiple of a positive diagonal). Near a saddle or a
// flat valley it keeps the Hessian's couplings and so follows the valley;
// the block-diagonal fallback zig-zags across it instead (a noise-free
// crowd: 190 iterations from the subset optimum, ending at the iteration
// limit; 14-19 with the shift, to the same optimum). Returns the fallback when
// the shift cannot be formed (a non-finite or non-positive spectrum).
template <int N>
Mat<N> ShiftedHessian(const Mat<N>& jtj, const Mat<N>& hessian) {
  const Vec<N> diag = jtj.diagonal();
  if (!(diag.minCoeff() > 0.0) || !diag.allFinite() || !hessian.allFinite()) return jtj;
  const Vec<N> scale = diag.cwiseSqrt().cwiseInverse();
  const Mat<N> scaled = scale.asDiagonal() * hessian * scale.asDiagonal();
  Eigen::SelfAdjointEigenSolver<Mat<N>> eig;
  eig.compute(scaled, Eigen::EigenvaluesOnly);
  const double ev_min = eig.eigenvalues()[0], ev_max = eig.eigenvalues()[N - 1];
  if (!std::isfinite(ev_min) || !(ev_max > 0.0)) return jtj;
  const double tau = 2.0 * std::max(-ev_min, 0.0) + 1e-9 * ev_max;
  Mat<N> a = hessian;
  a.diagonal() += tau * diag;
  return a;
}

// FlatLikelihood: a problem with a true `flat_likelihood` member (a cost with nearly flat
// directions: FitApNlos in the EMG's Gaussian limit, mu << sigma) has
// BoundedLm (a) use ShiftedHessian instead of its jtj where the Hessian is not
// positive definite, and (b) go on iterating after an accepted step whose
// decrease is below kCostTolerance unless the point passes the first-order
// test: along a direction where the cost is quartic rather than quadratic
// Newton converges only linearly (the step halves each iteration), so the
// decrease falls below the cost's resolution while the step is still far above
// kUsableStepTolerance; the Newton decrement test at the top of the loop, not
// the cost change, then says when it is done (a noise-free crowd: mu creeping
// to its 0.1 ns bound, 0.137, 0.122, 0.115, 0.109, 0.107 ns, ended
// no_convergence by the decrease test).
// (Read at the top of BoundedLm as `flat`.)

// Undamped step of `a` on the free parameters, projected on the box: the
// local model's estimate of the way to the (bound-constrained) minimum.
template <int N>
Vec<N> ProjectedStep(const Mat<N>& a, const Vec<N>& jtr, const std::array<bool, N>& frozen,
                     const Vec<N>& theta, const Vec<N>& lo, const Vec<N>& hi, double lambda) {
  Mat<N> m = a;
  Vec<N> rhs = jtr;
  for (int k = 0; k < N; ++k) m(k, k) += lambda * std::max(a(k, k), 1e-12);
  for (int k = 0; k < N; ++k) {
    if (!frozen[k]) continue;
    m.row(k).setZero();
    m.col(k).setZero();
    m(k, k) = 1.0;
    rhs[k] = 0.0;
  }
  const Vec<N> delta = m.ldlt().solve(rhs);
  return Clamp<N>(theta + delta, lo, hi) - theta;
}

template <int N>
bool StepBelow(const Vec<N>& step, const Vec<N>& theta, double tol) {
  for (int k = 0; k < N; ++k) {
    if (!(std::abs(step[k]) <= tol * (1.0 + std::abs(theta[k])))) return false;
  }
  return true;
}

// A problem with a true `fused_trial` member has BoundedLm evaluate trial
// points with Normal instead of Cost, so that an accepted step needs no second
// pass over the data (worth it where one pass is expensive and nearly every
// step is accepted: FitApNlos's polish on all samples).
template <typename Problem>
bool FusedTrial(const Problem& problem) {
  if constexpr (requires { problem.fused_trial; }) {
    return problem.fused_trial;
  } else {
    return false;
  }
}

// DecrementFloor: a problem with a `decrement_floor` member (>= 0, in cost
// units) also ends,
// on the exact Hessian, with a Newton decrement below that floor, by taking
// that last Newton step without evaluating it. For a likelihood (cost = 2 NLL)
// the decrement is the squared Newton step in the metric of the observed
// information: a floor of 1e-4 is a step of 1e-2 standard errors, after which
// Newton's error is ~1e-6 of them (FitApNlos's polish on all samples, where
// the relative kDecrementTolerance cost one more pass over every reading).

// Bounded Levenberg-Marquardt. `problem` provides
//   double Cost(const Vec<N>&) const
//   double Normal(const Vec<N>&, Mat<N>* jtj, Vec<N>* jtr, Mat<N>* hessian) const
// (returns the cost), with J the Jacobian of the prediction, r = observation -
// prediction, jtr = J^T W r (= -gradient(cost) / 2) and hessian the Hessian of
// cost / 2 with the IRLS weights held fixed, J^T W J - sum_i w_i r_i d^2 f_i.
// Bounds by projection plus an active set: a parameter on a bound whose
// descent direction points out of the box is frozen for the step. Damping by
// the gain ratio (Nielsen 1999 / Madsen, Nielsen & Tingleff, "Methods for
// non-linear least squares problems", 2004, Sec. 3.2).
//
// Termination (converged): the projected gradient vanishes (every free
// component zero: a stationary point or a KKT point on the box); the undamped
// projected step is below kStepTolerance; or the Newton decrement jtr . step
// is below kDecrementTolerance * |cost| (|cost|: a negative log-likelihood,
// nlos_fit.cc, can be negative; the squared costs are not). When an accepted step is below
// kStepTolerance or decreased the cost by less than kCostTolerance relative,
// at the iteration limit, or when no damping gives descent, the iterate is
// judged by the first-order test at kUsableStepTolerance; only if that fails
// is the fit kNoConvergence (a flat_likelihood problem iterates on after a
// small decrease that fails it, see FlatLikelihood).
template <int N, typename Problem>
LmResult<N> BoundedLm(const Problem& problem, Vec<N> theta, const Vec<N>& lo,
                      const Vec<N>& hi, int max_iterations) {
  LmResult<N> out;
  bool flat = false;  // FlatLikelihood above
  if constexpr (requires { problem.flat_likelihood; }) flat = problem.flat_likelihood;
  theta = Clamp<N>(theta, lo, hi);
  Mat<N> jtj, hessian;
  Vec<N> jtr;
  double cost = problem.Normal(theta, &jtj, &jtr, &hessian);
  double lambda = 1e-3, nu = 2.0;
  std::array<bool, N> frozen{};
  Mat<N> a;
  // Active set and model at the current iterate; false when the projected
  // gradient is zero.
  auto prepare = [&]() {
    bool any_free_gradient = false;
    for (int k = 0; k < N; ++k) {
      const double tol_lo = 1e-12 * (1.0 + std::abs(lo[k]));
      const double tol_hi = 1e-12 * (1.0 + std::abs(hi[k]));
      frozen[k] = (theta[k] <= lo[k] + tol_lo && jtr[k] < 0.0) ||
                  (theta[k] >= hi[k] - tol_hi && jtr[k] > 0.0);
      if (!frozen[k] && jtr[k] != 0.0) any_free_gradient = true;
    }
    a = ModelMatrix<N>(jtj, hessian);
    if (flat && a != hessian) a = ShiftedHessian<N>(jtj, hessian);
    return any_free_gradient;
  };
  auto finish = [&](bool converged, LmTermination why) {
    out.theta = theta;
    out.cost = cost;
    out.converged = converged;
    out.termination = why;
    out.jtj = jtj;
    out.hessian = hessian;
    return out;
  };
  // First-order judgement of an iterate that stopped for another reason.
  auto judge = [&](LmTermination why) {
    if (!prepare()) return finish(true, LmTermination::kGradient);
    const Vec<N> step = ProjectedStep<N>(a, jtr, frozen, theta, lo, hi, 0.0);
    return finish(StepBelow<N>(step, theta, kUsableStepTolerance), why);
  };
  for (int it = 0; it < max_iterations; ++it) {
    out.iterations = it + 1;
    if (!prepare()) return finish(true, LmTermination::kGradient);
    {
      const Vec<N> newton = ProjectedStep<N>(a, jtr, frozen, theta, lo, hi, 0.0);
      if (StepBelow<N>(newton, theta, kStepTolerance)) {
        return finish(true, LmTermination::kStep);
      }
      const double decrement = jtr.dot(newton);
      if (decrement >= 0.0 && decrement <= kDecrementTolerance * std::abs(cost)) {
        return finish(true, LmTermination::kCost);
      }
      // DecrementFloor (above), compiled only for a problem that has one, so the
      // other problems' iterations run no extra test.
      if constexpr (requires { problem.decrement_floor; }) {
        if (decrement >= 0.0 && decrement <= problem.decrement_floor && a == hessian) {
          // The last Newton step, taken without a pass to verify it: from here
          // Newton's quadratic convergence leaves a decrement of ~1e-11 (FitApNlos
          // at 1k and 10k samples: 1.4e-5 -> 4.6e-12, 4.3e-6 -> 9.5e-14), so theta
          // is the converged optimum to ~1e-6 standard errors; the cost is the
          // quadratic model's (cost - decrement), the matrices those before the step.
          theta = Clamp<N>(theta + newton, lo, hi);
          cost -= decrement;
          return finish(true, LmTermination::kCost);
        }
      }
    }
    bool accepted = false;
    while (!accepted) {
      const Vec<N> step = ProjectedStep<N>(a, jtr, frozen, theta, lo, hi, lambda);
      const Vec<N> trial = theta + step;
      const bool fused = FusedTrial(problem);
      Mat<N> trial_jtj, trial_hessian;
      Vec<N> trial_jtr;
      const double trial_cost = fused ? problem.Normal(trial, &trial_jtj, &trial_jtr, &trial_hessian)
                                      : problem.Cost(trial);
      // Predicted decrease of cost = sum r^2 under the quadratic model.
      const double predicted = 2.0 * jtr.dot(step) - step.dot(a * step);
      const double actual = cost - trial_cost;
      if (std::isfinite(trial_cost) && actual >= 0.0) {
        // Gain ratio of the step; a model that predicts no decrease (floating-
        // point floor) leaves the damping unchanged.
        const double rho = predicted > 0.0 ? actual / predicted : 0.5;
        const bool small_step = StepBelow<N>(step, theta, kStepTolerance);
        const bool small_decrease = actual <= kCostTolerance * std::abs(cost);
        theta = trial;
        if (fused) {
          cost = trial_cost;
          jtj = trial_jtj;
          jtr = trial_jtr;
          hessian = trial_hessian;
        } else {
          cost = problem.Normal(theta, &jtj, &jtr, &hessian);
        }
        const double f = 2.0 * rho - 1.0;
        lambda = std::max(lambda * std::max(1.0 / 3.0, 1.0 - f * f * f), 1e-15);
        nu = 2.0;
        accepted = true;
        // No measurable progress (a tiny, possibly heavily damped step, or no
        // decrease): accept the point only if it is first-order stationary (a
        // creeping iteration towards a kink is not).
        if (small_step) return judge(LmTermination::kStep);
        if (small_decrease) {
          if (!flat) return judge(LmTermination::kCost);
          if (!prepare()) return finish(true, LmTermination::kGradient);
          const Vec<N> newton = ProjectedStep<N>(a, jtr, frozen, theta, lo, hi, 0.0);
          if (StepBelow<N>(newton, theta, kUsableStepTolerance)) {
            return finish(true, LmTermination::kCost);
          }
        }
      } else {
        lambda *= nu;
        nu *= 2.0;
        if (lambda > 1e16) return judge(LmTermination::kNoDescent);
      }
    }
  }
  return judge(LmTermination::kIterationLimit);
}

// Grid layout over a box: nx * ny cells no bigger than cell_m where possible,
// enlarged so that nx * ny <= max_cells.
struct Grid {
  int nx = 1, ny = 1;
  double x0 = 0, y0 = 0, dx = 0, dy = 0;
  double cx(int i) const { return x0 + (i + 0.5) * dx; }
  double cy(int j) const { return y0 + (j + 0.5) * dy; }
};

inline Grid MakeGrid(const Rect& box, double cell_m, int max_cells) {
  Grid g;
  const double w = std::max(box.width_m(), 0.0), h = std::max(box.height_m(), 0.0);
  double cell = std::max(cell_m, 1e-6);
  // Cells per side, at least 1. A non-finite box or cell size (bad options) gives
  // one cell, and a huge count is capped before the cast: converting NaN or a
  // value beyond int's range is UB (clang's UBSan, float-cast-overflow). The
  // cap (2^30) is far above any max_cells, so the loop below still grows the cell.
  auto count = [&](double extent) {
    const double n = std::ceil(extent / cell - 1e-9);
    if (!(n >= 1.0)) return 1;
    return static_cast<int>(std::min(n, 1073741824.0));
  };
  g.nx = count(w);
  g.ny = count(h);
  while (static_cast<int64_t>(g.nx) * g.ny > max_cells) {
    cell *= 1.05;
    g.nx = count(w);
    g.ny = count(h);
  }
  g.x0 = box.min.x;
  g.y0 = box.min.y;
  g.dx = w / g.nx;
  g.dy = h / g.ny;
  return g;
}

// The best `k` local minima of a grid cost (<= all 8 neighbours), by cost then index.
inline int BestLocalMinima(const double* cost, const Grid& g, int k, int* out) {
  int found = 0;
  for (int i = 0; i < g.nx; ++i) {
    for (int j = 0; j < g.ny; ++j) {
      const int idx = i * g.ny + j;
      const double c = cost[idx];
      bool is_min = true;
      for (int di = -1; di <= 1 && is_min; ++di) {
        for (int dj = -1; dj <= 1; ++dj) {
          const int ii = i + di, jj = j + dj;
          if ((di == 0 && dj == 0) || ii < 0 || jj < 0 || ii >= g.nx || jj >= g.ny) continue;
          if (cost[ii * g.ny + jj] < c) {
            is_min = false;
            break;
          }
        }
      }
      if (!is_min) continue;
      // Insert into the sorted top-k list (ties keep the earlier index first).
      int pos = found;
      while (pos > 0 && cost[out[pos - 1]] > c) --pos;
      if (pos >= k) continue;
      const int last = std::min(found, k - 1);
      for (int m = last; m > pos; --m) out[m] = out[m - 1];
      out[pos] = idx;
      if (found < k) ++found;
    }
  }
  return found;
}

inline constexpr int kMaxStarts = 64;

// The start points of a client fit (Eq. 8, FitClientPosition, and
// peeploc_nlos's FitClientNlos): the best `starts` local minima of
// problem.Cost over a grid of about `grid_cells` square-ish cells on `box`,
// then the centroid of the readings' APs weighted by 1 / range^2 (range from
// the inverted model t = c + alpha d, at least 0.5 m). `Reading` has x_m, y_m,
// offset_ns, slope_ns_per_m and rtt_ns. Writes at most kMaxStarts + 1 points
// to `out` and returns their number.
template <typename Problem, typename Reading>
int ClientStarts(const Problem& problem, std::span<const Reading> readings, const Rect& box,
                 int grid_cells, int starts, Vec<2>* out) {
  const double w = std::max(box.width_m(), 0.0), h = std::max(box.height_m(), 0.0);
  const int cells = std::max(grid_cells, 1);
  // Square-ish cells: cell = sqrt(area / cells).
  const double cell = (w > 0 && h > 0) ? std::sqrt(w * h / cells) : std::max(w, h) / cells + 1e-9;
  const Grid grid = MakeGrid(box, cell, cells);

  // Grid costs live on the stack for the common sizes to keep the fix allocation-free.
  std::array<double, 1024> stack_cost;
  std::vector<double> heap_cost;
  const size_t n_cells = static_cast<size_t>(grid.nx) * grid.ny;
  double* cost = stack_cost.data();
  if (n_cells > stack_cost.size()) {
    heap_cost.resize(n_cells);
    cost = heap_cost.data();
  }
  for (int i = 0; i < grid.nx; ++i) {
    for (int j = 0; j < grid.ny; ++j) cost[i * grid.ny + j] = problem.Cost(Vec<2>(grid.cx(i), grid.cy(j)));
  }
  int best_cells[kMaxStarts];
  const int n_grid =
      BestLocalMinima(cost, grid, std::clamp(starts, 1, kMaxStarts), best_cells);

  int n_starts = 0;
  for (int s = 0; s < n_grid; ++s) {
    out[n_starts++] = Vec<2>(grid.cx(best_cells[s] / grid.ny), grid.cy(best_cells[s] % grid.ny));
  }
  {  // Centroid of the APs weighted by 1 / range^2 (range from the inverted model).
    double sw = 0, sx = 0, sy = 0;
    for (const Reading& a : readings) {
      const double range = std::max((a.rtt_ns - a.offset_ns) / a.slope_ns_per_m, 0.5);
      const double wt = std::isfinite(range) ? 1.0 / (range * range) : 0.0;
      sw += wt;
      sx += wt * a.x_m;
      sy += wt * a.y_m;
    }
    if (sw > 0.0) {
      out[n_starts++] = Vec<2>(std::clamp(sx / sw, box.min.x, box.max.x),
                             std::clamp(sy / sw, box.min.y, box.max.y));
    }
  }

  return n_starts;
}

// The client fit's multi-start: bounded LM from every ClientStarts point, the
// lowest cost wins (ties keep the earlier start).
template <typename Problem, typename Reading>
LmResult<2> ClientMultiStart(const Problem& problem, std::span<const Reading> readings,
                             const ClientFitOptions& options) {
  const Rect& box = options.bounds;
  std::array<Vec<2>, kMaxStarts + 1> starts;
  const int n_starts =
      ClientStarts(problem, readings, box, options.grid_cells, options.starts, starts.data());
  const Vec<2> lo(box.min.x, box.min.y), hi(box.max.x, box.max.y);
  LmResult<2> best;
  best.cost = std::numeric_limits<double>::infinity();
  for (int s = 0; s < n_starts; ++s) {
    const LmResult<2> r = BoundedLm<2>(problem, starts[s], lo, hi, options.max_iterations);
    if (r.cost < best.cost) best = r;
  }
  return best;
}

// A client fit's candidate at the apex `p` of a cone of its cost (an AP
// position where the subgradient test held): it replaces the best LM result
// when it costs less (an LM run creeping towards the apex costs more).
template <typename Problem>
void AcceptKink(const Problem& problem, const Vec<2>& p, LmResult<2>* best) {
  const double c = problem.Cost(p);
  if (c < best->cost) {
    best->theta = p;
    best->cost = c;
    best->iterations = 0;
    best->converged = true;
    best->termination = LmTermination::kKink;
  }
}

}  // namespace peeploc::est::lm
