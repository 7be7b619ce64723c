// PeepLoc's ranging fits (paper Sections 4.2-4.3):
//
//   Eq. 6 (AP discovery): (x_j, y_j, c_j) = argmin sum_i rho(t_i - (2/c ||p_i - a|| + c)),
//                         a in the building box, c in [c_min, c_max]
//   Eq. 7 (slope):        alpha_j = sum_i d_i (t_i - c_j) / sum_i d_i^2
//   Eq. 8 (client):       p = argmin sum_j (t_j - (alpha_j ||p - a_j|| + c_j))^2, p in the box
//
// t in ns, positions in m, alpha in ns/m. The prediction is PredictRttNs /
// PlanarDistanceM of core/ranging_model.h, the function the simulator samples.
#include "peeploc/estimators/ranging_fit.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include <Eigen/Dense>

#include "peeploc/core/ranging_model.h"

namespace peeploc::est {
namespace {

// rho(r) and its IRLS weight w(r) = rho'(r) / (2 r), so that squared gives
// rho = r^2, w = 1 (the paper's maximum-likelihood loss, Eq. 6).
inline double LossRho(Loss loss, double r, double s) {
  switch (loss) {
    case Loss::kSquared:
      return r * r;
    case Loss::kHuber: {
      const double a = std::abs(r);
      return a <= s ? r * r : 2.0 * s * a - s * s;
    }
    case Loss::kCauchy:
      return s * s * std::log1p((r / s) * (r / s));
  }
  return r * r;
}

inline double LossWeight(Loss loss, double r, double s) {
  switch (loss) {
    case Loss::kSquared:
      return 1.0;
    case Loss::kHuber: {
      const double a = std::abs(r);
      return a <= s ? 1.0 : s / a;
    }
    case Loss::kCauchy:
      return 1.0 / (1.0 + (r / s) * (r / s));
  }
  return 1.0;
}

// rho''(r) / 2: the curvature of the loss in r, which the Hessian of
// sum_i rho(r_i) / 2 needs (d^2 rho(r(theta)) / 2 = rho''/2 J J^T - rho'/2 d^2 f).
// IRLS holds w fixed and uses w J J^T instead; for the squared loss both are 1,
// but for Cauchy w = 1 / (1 + u^2) overstates the curvature 1 - u^2 / (1 + u^2)^2
// by a factor (1 + u^2) / (1 - u^2), so the IRLS step converges only linearly
// (observed on the paper's scenarios: > 100 iterations, the 50-iteration limit
// ended every AP no_convergence). The exact Hessian restores Newton's quadratic
// convergence; where it is indefinite (residuals beyond the scale pull towards
// concavity) ModelMatrix falls back to the IRLS matrix J^T W J.
inline double LossCurvature(Loss loss, double r, double s) {
  switch (loss) {
    case Loss::kSquared:
      return 1.0;
    case Loss::kHuber:
      return std::abs(r) <= s ? 1.0 : 0.0;
    case Loss::kCauchy: {
      const double u2 = (r / s) * (r / s);
      return (1.0 - u2) / ((1.0 + u2) * (1.0 + u2));
    }
  }
  return 1.0;
}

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
};

template <int N>
Vec<N> Clamp(const Vec<N>& v, const Vec<N>& lo, const Vec<N>& hi) {
  return v.cwiseMax(lo).cwiseMin(hi);
}

// Tolerances of BoundedLm. Relative to the parameter (1 + |theta_k|) or to
// the cost; the values follow common practice (Ceres' defaults are
// function 1e-6, parameter 1e-8, gradient 1e-10) and are tighter where the
// quadratic convergence of the Newton model makes that cheap.
constexpr double kStepTolerance = 1e-10;   // |step_k| <= tol (1 + |theta_k|)
constexpr double kCostTolerance = 1e-13;   // accepted decrease <= tol * cost
constexpr double kDecrementTolerance = 1e-14;  // Newton decrement <= tol * cost
// At the iteration limit (or when no damping gives descent) the last iterate
// is judged by the first-order conditions at a usable tolerance instead: its
// undamped projected Newton step is below kUsableStepTolerance (1 + |theta_k|)
// on every free parameter, i.e. the local quadratic model puts the minimum
// within ~1e-4 m of a 50 m coordinate and ~0.01 ns of a 10 us offset.
constexpr double kUsableStepTolerance = 1e-6;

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
// is below kDecrementTolerance * cost. When an accepted step is below
// kStepTolerance or decreased the cost by less than kCostTolerance relative,
// at the iteration limit, or when no damping gives descent, the iterate is
// judged by the first-order test at kUsableStepTolerance; only if that fails
// is the fit kNoConvergence.
template <int N, typename Problem>
LmResult<N> BoundedLm(const Problem& problem, Vec<N> theta, const Vec<N>& lo,
                      const Vec<N>& hi, int max_iterations) {
  LmResult<N> out;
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
    return any_free_gradient;
  };
  auto finish = [&](bool converged, LmTermination why) {
    out.theta = theta;
    out.cost = cost;
    out.converged = converged;
    out.termination = why;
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
      if (decrement >= 0.0 && decrement <= kDecrementTolerance * cost) {
        return finish(true, LmTermination::kCost);
      }
    }
    bool accepted = false;
    while (!accepted) {
      const Vec<N> step = ProjectedStep<N>(a, jtr, frozen, theta, lo, hi, lambda);
      const Vec<N> trial = theta + step;
      const double trial_cost = problem.Cost(trial);
      // Predicted decrease of cost = sum r^2 under the quadratic model.
      const double predicted = 2.0 * jtr.dot(step) - step.dot(a * step);
      const double actual = cost - trial_cost;
      if (std::isfinite(trial_cost) && actual >= 0.0) {
        // Gain ratio of the step; a model that predicts no decrease (floating-
        // point floor) leaves the damping unchanged.
        const double rho = predicted > 0.0 ? actual / predicted : 0.5;
        const bool small_step = StepBelow<N>(step, theta, kStepTolerance);
        const bool small_decrease = actual <= kCostTolerance * cost;
        theta = trial;
        cost = problem.Normal(theta, &jtj, &jtr, &hessian);
        const double f = 2.0 * rho - 1.0;
        lambda = std::max(lambda * std::max(1.0 / 3.0, 1.0 - f * f * f), 1e-15);
        nu = 2.0;
        accepted = true;
        // No measurable progress (a tiny, possibly heavily damped step, or no
        // decrease): accept the point only if it is first-order stationary (a
        // creeping iteration towards a kink is not).
        if (small_step) return judge(LmTermination::kStep);
        if (small_decrease) return judge(LmTermination::kCost);
      } else {
        lambda *= nu;
        nu *= 2.0;
        if (lambda > 1e16) return judge(LmTermination::kNoDescent);
      }
    }
  }
  return judge(LmTermination::kIterationLimit);
}

// Eq. 6 over one AP's samples.
struct ApProblem {
  const double* x;
  const double* y;
  const double* t;
  size_t n;
  double slope;
  Loss loss;
  double scale;

  double Cost(const Vec<3>& th) const {
    double cost = 0.0;
    for (size_t i = 0; i < n; ++i) {
      const double d = PlanarDistanceM(x[i], y[i], th[0], th[1]);
      const double r = t[i] - PredictRttNs(d, th[2], slope);
      cost += LossRho(loss, r, scale);
    }
    return cost;
  }

  // hessian (optional) = J^T V J - sum_i w_i r_i d^2 f_i, the exact Hessian of
  // sum rho / 2 (V = diag(rho_i'' / 2), LossCurvature; V = W = I when squared), with
  // d^2 f_i / d(x, y)^2 = slope (I - u_i u_i^T) / d_i (u_i the unit vector
  // from the sample to the AP) and no second derivative in c.
  double Normal(const Vec<3>& th, Mat<3>* jtj, Vec<3>* jtr, Mat<3>* hessian,
                double* wrss = nullptr) const {
    // Accumulate the distinct entries in scalars (no allocation, vectorisable).
    double a00 = 0, a01 = 0, a02 = 0, a11 = 0, a12 = 0, a22 = 0, b0 = 0, b1 = 0, b2 = 0;
    double h00 = 0, h01 = 0, h11 = 0;
    // J^T diag(rho''/2) J of the exact Hessian (robust losses only; for the
    // squared loss it is J^T J and the sums above are used as they are).
    const bool robust = loss != Loss::kSquared;
    double c00 = 0, c01 = 0, c02 = 0, c11 = 0, c12 = 0, c22 = 0;
    double cost = 0.0, weighted = 0.0;
    for (size_t i = 0; i < n; ++i) {
      // The residual and Jacobian the tests check against central differences
      // (ApResidualAndJacobian), so the solver runs the tested function.
      double r, jac[3];
      ApResidualAndJacobian(x[i], y[i], t[i], th[0], th[1], th[2], slope, &r, jac);
      const double dx = th[0] - x[i];
      const double dy = th[1] - y[i];
      const double d = std::sqrt(dx * dx + dy * dy);
      const double j0 = jac[0], j1 = jac[1];
      const double w = LossWeight(loss, r, scale);
      if (d > 1e-9) {
        // slope (I - u u^T) / d = slope (d^2 I - delta delta^T) / d^3.
        const double q = w * r * slope / (d * d * d);
        h00 -= q * dy * dy;
        h01 += q * dx * dy;
        h11 -= q * dx * dx;
      }
      if (robust && hessian != nullptr) {
        const double v = LossCurvature(loss, r, scale);
        c00 += v * j0 * j0;
        c01 += v * j0 * j1;
        c02 += v * j0;
        c11 += v * j1 * j1;
        c12 += v * j1;
        c22 += v;
      }
      a00 += w * j0 * j0;
      a01 += w * j0 * j1;
      a02 += w * j0;
      a11 += w * j1 * j1;
      a12 += w * j1;
      a22 += w;
      b0 += w * j0 * r;
      b1 += w * j1 * r;
      b2 += w * r;
      cost += LossRho(loss, r, scale);
      weighted += w * r * r;
    }
    *jtj << a00, a01, a02, a01, a11, a12, a02, a12, a22;
    *jtr << b0, b1, b2;
    if (hessian != nullptr) {
      if (robust) {
        *hessian << c00, c01, c02, c01, c11, c12, c02, c12, c22;
      } else {
        *hessian = *jtj;
      }
      (*hessian)(0, 0) += h00;
      (*hessian)(0, 1) += h01;
      (*hessian)(1, 0) += h01;
      (*hessian)(1, 1) += h11;
    }
    if (wrss != nullptr) *wrss = weighted;
    return cost;
  }
};

// Eq. 8 over the APs heard at one test point.
struct ClientProblem {
  std::span<const ClientAp> aps;

  double Cost(const Vec<2>& p) const {
    double cost = 0.0;
    for (const ClientAp& a : aps) {
      const double d = PlanarDistanceM(p[0], p[1], a.x_m, a.y_m);
      const double r = a.rtt_ns - PredictRttNs(d, a.offset_ns, a.slope_ns_per_m);
      cost += r * r;
    }
    return cost;
  }

  // hessian = J^T J - sum_j r_j alpha_j (I - u_j u_j^T) / d_j (see ApProblem).
  double Normal(const Vec<2>& p, Mat<2>* jtj, Vec<2>* jtr, Mat<2>* hessian) const {
    double a00 = 0, a01 = 0, a11 = 0, b0 = 0, b1 = 0, cost = 0;
    double h00 = 0, h01 = 0, h11 = 0;
    for (const ClientAp& a : aps) {
      double r, j[2];
      ClientResidualAndJacobian(a, p[0], p[1], &r, j);
      const double dx = p[0] - a.x_m, dy = p[1] - a.y_m;
      const double d = std::sqrt(dx * dx + dy * dy);
      if (d > 1e-9) {
        const double q = r * a.slope_ns_per_m / (d * d * d);
        h00 -= q * dy * dy;
        h01 += q * dx * dy;
        h11 -= q * dx * dx;
      }
      a00 += j[0] * j[0];
      a01 += j[0] * j[1];
      a11 += j[1] * j[1];
      b0 += j[0] * r;
      b1 += j[1] * r;
      cost += r * r;
    }
    *jtj << a00, a01, a01, a11;
    *jtr << b0, b1;
    if (hessian != nullptr) *hessian << a00 + h00, a01 + h01, a01 + h01, a11 + h11;
    return cost;
  }
};

// Grid layout over a box: nx * ny cells no bigger than cell_m where possible,
// enlarged so that nx * ny <= max_cells.
struct Grid {
  int nx = 1, ny = 1;
  double x0 = 0, y0 = 0, dx = 0, dy = 0;
  double cx(int i) const { return x0 + (i + 0.5) * dx; }
  double cy(int j) const { return y0 + (j + 0.5) * dy; }
};

Grid MakeGrid(const Rect& box, double cell_m, int max_cells) {
  Grid g;
  const double w = std::max(box.width_m(), 0.0), h = std::max(box.height_m(), 0.0);
  double cell = std::max(cell_m, 1e-6);
  auto count = [&](double extent) {
    return std::max(1, static_cast<int>(std::ceil(extent / cell - 1e-9)));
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
int BestLocalMinima(const double* cost, const Grid& g, int k, int* out) {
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

constexpr int kMaxStarts = 64;

}  // namespace

namespace {
template <int N>
NormalEquations<N> ToNormalEquations(double cost, const Mat<N>& jtj, const Vec<N>& jtr,
                                     const Mat<N>& hessian) {
  NormalEquations<N> out;
  out.cost = cost;
  for (int r = 0; r < N; ++r) {
    out.jtr[r] = jtr[r];
    for (int c = 0; c < N; ++c) {
      out.jtj[r * N + c] = jtj(r, c);
      out.hessian[r * N + c] = hessian(r, c);
    }
  }
  return out;
}
}  // namespace

NormalEquations<3> ApFitNormalEquations(std::span<const double> x_m, std::span<const double> y_m,
                                        std::span<const double> rtt_ns, double ap_x_m,
                                        double ap_y_m, double offset_ns, double slope_ns_per_m,
                                        Loss loss, double loss_scale) {
  const ApProblem problem{x_m.data(), y_m.data(), rtt_ns.data(),
                          std::min({x_m.size(), y_m.size(), rtt_ns.size()}),
                          slope_ns_per_m, loss, loss_scale};
  Mat<3> jtj, hessian;
  Vec<3> jtr;
  const double cost = problem.Normal(Vec<3>(ap_x_m, ap_y_m, offset_ns), &jtj, &jtr, &hessian);
  return ToNormalEquations<3>(cost, jtj, jtr, hessian);
}

NormalEquations<2> ClientFitNormalEquations(std::span<const ClientAp> aps, double x_m,
                                            double y_m) {
  const ClientProblem problem{aps};
  Mat<2> jtj, hessian;
  Vec<2> jtr;
  const double cost = problem.Normal(Vec<2>(x_m, y_m), &jtj, &jtr, &hessian);
  return ToNormalEquations<2>(cost, jtj, jtr, hessian);
}

void ApResidualAndJacobian(double sample_x_m, double sample_y_m, double rtt_ns,
                           double ap_x_m, double ap_y_m, double offset_ns,
                           double slope_ns_per_m, double* residual, double jacobian[3]) {
  const double d = PlanarDistanceM(ap_x_m, ap_y_m, sample_x_m, sample_y_m);
  *residual = rtt_ns - PredictRttNs(d, offset_ns, slope_ns_per_m);
  const double g = d > 0.0 ? slope_ns_per_m / d : 0.0;
  jacobian[0] = g * (ap_x_m - sample_x_m);
  jacobian[1] = g * (ap_y_m - sample_y_m);
  jacobian[2] = 1.0;
}

void ClientResidualAndJacobian(const ClientAp& ap, double x_m, double y_m, double* residual,
                               double jacobian[2]) {
  const double d = PlanarDistanceM(x_m, y_m, ap.x_m, ap.y_m);
  *residual = ap.rtt_ns - PredictRttNs(d, ap.offset_ns, ap.slope_ns_per_m);
  const double g = d > 0.0 ? ap.slope_ns_per_m / d : 0.0;
  jacobian[0] = g * (x_m - ap.x_m);
  jacobian[1] = g * (y_m - ap.y_m);
}

ApFit FitApLocation(std::span<const double> x_m, std::span<const double> y_m,
                    std::span<const double> rtt_ns, std::span<const double> rssi_dbm,
                    const ApFitOptions& options, FitWorkspace* workspace) {
  FitWorkspace local;
  FitWorkspace& ws = workspace != nullptr ? *workspace : local;
  ApFit fit;
  const size_t n_in = std::min({x_m.size(), y_m.size(), rtt_ns.size()});
  const bool have_rssi = rssi_dbm.size() >= n_in;

  // Filter non-finite samples once; the RSSI becomes a linear centroid weight.
  ws.x.clear();
  ws.y.clear();
  ws.t.clear();
  ws.w.clear();
  double rssi_max = -std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < n_in; ++i) {
    if (!std::isfinite(x_m[i]) || !std::isfinite(y_m[i]) || !std::isfinite(rtt_ns[i])) continue;
    ws.x.push_back(x_m[i]);
    ws.y.push_back(y_m[i]);
    ws.t.push_back(rtt_ns[i]);
    const double r = have_rssi ? rssi_dbm[i] : 0.0;
    ws.w.push_back(r);
    if (std::isfinite(r)) rssi_max = std::max(rssi_max, r);
  }
  const size_t n = ws.x.size();
  fit.samples = static_cast<int32_t>(n);
  if (n < static_cast<size_t>(std::max(options.min_samples, 4))) {
    fit.status = FitStatus::kTooFewSamples;
    return fit;
  }

  // Spatial spread: sqrt of the smaller eigenvalue of the sample covariance.
  {
    double mx = 0, my = 0;
    for (size_t i = 0; i < n; ++i) {
      mx += ws.x[i];
      my += ws.y[i];
    }
    mx /= static_cast<double>(n);
    my /= static_cast<double>(n);
    double sxx = 0, syy = 0, sxy = 0;
    for (size_t i = 0; i < n; ++i) {
      const double dx = ws.x[i] - mx, dy = ws.y[i] - my;
      sxx += dx * dx;
      syy += dy * dy;
      sxy += dx * dy;
    }
    sxx /= static_cast<double>(n);
    syy /= static_cast<double>(n);
    sxy /= static_cast<double>(n);
    const double half_trace = 0.5 * (sxx + syy);
    const double root = std::sqrt(0.25 * (sxx - syy) * (sxx - syy) + sxy * sxy);
    const double spread = std::sqrt(std::max(half_trace - root, 0.0));
    if (!(spread >= options.min_spread_m) || !(spread > 0.0)) {
      fit.status = FitStatus::kDegenerateGeometry;
      return fit;
    }
  }

  const double k = options.slope_ns_per_m;
  const Rect& box = options.bounds;
  const Vec<3> lo(box.min.x, box.min.y, options.offset_min_ns);
  const Vec<3> hi(box.max.x, box.max.y, options.offset_max_ns);

  // Closed-form best c at a candidate position over a strided subset, residuals
  // taken relative to the first RTT to avoid cancellation in sum r^2.
  const double ref = ws.t[0];
  const size_t stride =
      std::max<size_t>(1, (n + static_cast<size_t>(std::max(options.grid_samples, 1)) - 1) /
                              static_cast<size_t>(std::max(options.grid_samples, 1)));
  auto profile = [&](double px, double py, double* best_c) {
    double s1 = 0, s2 = 0, m = 0;
    for (size_t i = 0; i < n; i += stride) {
      const double r = ws.t[i] - ref - k * PlanarDistanceM(ws.x[i], ws.y[i], px, py);
      s1 += r;
      s2 += r * r;
      m += 1.0;
    }
    const double c = std::clamp(s1 / m, options.offset_min_ns - ref, options.offset_max_ns - ref);
    *best_c = c + ref;
    return s2 - 2.0 * c * s1 + m * c * c;
  };

  const Grid grid = MakeGrid(box, options.grid_cell_m, std::max(options.max_grid_cells, 1));
  ws.grid_cost.resize(static_cast<size_t>(grid.nx) * grid.ny);
  for (int i = 0; i < grid.nx; ++i) {
    for (int j = 0; j < grid.ny; ++j) {
      double c;
      ws.grid_cost[i * grid.ny + j] = profile(grid.cx(i), grid.cy(j), &c);
    }
  }
  int best_cells[kMaxStarts];
  const int n_grid = BestLocalMinima(ws.grid_cost.data(), grid, std::clamp(options.starts, 1, kMaxStarts),
                                     best_cells);

  std::array<Vec<3>, kMaxStarts + 1> starts;
  int n_starts = 0;
  for (int s = 0; s < n_grid; ++s) {
    const int i = best_cells[s] / grid.ny, j = best_cells[s] % grid.ny;
    double c;
    profile(grid.cx(i), grid.cy(j), &c);
    starts[n_starts++] = Vec<3>(grid.cx(i), grid.cy(j), c);
  }
  {  // RSSI-weighted centroid (weights in linear power, relative to the strongest).
    double sw = 0, sx = 0, sy = 0;
    for (size_t i = 0; i < n; ++i) {
      const double w = std::isfinite(ws.w[i]) ? std::pow(10.0, 0.1 * (ws.w[i] - rssi_max)) : 0.0;
      sw += w;
      sx += w * ws.x[i];
      sy += w * ws.y[i];
    }
    if (!(sw > 0.0)) {
      sw = static_cast<double>(n);
      sx = sy = 0;
      for (size_t i = 0; i < n; ++i) {
        sx += ws.x[i];
        sy += ws.y[i];
      }
    }
    const double px = std::clamp(sx / sw, box.min.x, box.max.x);
    const double py = std::clamp(sy / sw, box.min.y, box.max.y);
    double c;
    profile(px, py, &c);
    starts[n_starts++] = Vec<3>(px, py, c);
  }

  const ApProblem problem{ws.x.data(), ws.y.data(), ws.t.data(), n, k, options.loss,
                          std::max(options.loss_scale_ns, 1e-12)};
  LmResult<3> best;
  best.cost = std::numeric_limits<double>::infinity();
  for (int s = 0; s < n_starts; ++s) {
    const LmResult<3> r = BoundedLm<3>(problem, starts[s], lo, hi, options.max_iterations);
    if (r.cost < best.cost) best = r;
  }
  if (!std::isfinite(best.cost)) {
    fit.status = FitStatus::kNoConvergence;
    return fit;
  }

  Mat<3> jtj;
  Vec<3> jtr;
  double wrss = 0.0;
  problem.Normal(best.theta, &jtj, &jtr, nullptr, &wrss);
  Eigen::SelfAdjointEigenSolver<Mat<3>> eig;
  eig.computeDirect(jtj);
  const double ev_min = eig.eigenvalues()[0], ev_max = eig.eigenvalues()[2];
  if (!(ev_max > 0.0) || !(ev_min > 1e-12 * ev_max)) {
    fit.status = FitStatus::kDegenerateGeometry;
    return fit;
  }
  const double sigma2 = wrss / static_cast<double>(n - 3);
  const Mat<3> cov = sigma2 * jtj.inverse();
  fit.x_m = best.theta[0];
  fit.y_m = best.theta[1];
  fit.offset_ns = best.theta[2];
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) fit.covariance[r * 3 + c] = cov(r, c);
  }
  fit.rms_ns = std::sqrt(wrss / static_cast<double>(n));
  fit.iterations = best.iterations;
  fit.termination = best.termination;
  fit.status = best.converged ? FitStatus::kConverged : FitStatus::kNoConvergence;
  return fit;
}

double FitApSlope(std::span<const double> x_m, std::span<const double> y_m,
                  std::span<const double> rtt_ns, double ap_x_m, double ap_y_m,
                  double offset_ns, double slope_min_ns_per_m, double slope_max_ns_per_m) {
  const size_t n = std::min({x_m.size(), y_m.size(), rtt_ns.size()});
  double sdt = 0.0, sdd = 0.0;
  for (size_t i = 0; i < n; ++i) {
    if (!std::isfinite(x_m[i]) || !std::isfinite(y_m[i]) || !std::isfinite(rtt_ns[i])) continue;
    const double d = PlanarDistanceM(x_m[i], y_m[i], ap_x_m, ap_y_m);
    sdt += d * (rtt_ns[i] - offset_ns);
    sdd += d * d;
  }
  const double slope = sdd > 0.0 && std::isfinite(sdt) ? sdt / sdd : kTwoOverC_ns_per_m;
  return std::clamp(slope, slope_min_ns_per_m, slope_max_ns_per_m);
}

ClientPosition FitClientPosition(std::span<const ClientAp> aps, const ClientFitOptions& options) {
  ClientPosition out;
  if (aps.size() < 3) {
    out.status = FitStatus::kTooFewAps;
    return out;
  }
  const Rect& box = options.bounds;
  const ClientProblem problem{aps};
  const double w = std::max(box.width_m(), 0.0), h = std::max(box.height_m(), 0.0);
  const int cells = std::max(options.grid_cells, 1);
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
      BestLocalMinima(cost, grid, std::clamp(options.starts, 1, kMaxStarts), best_cells);

  std::array<Vec<2>, kMaxStarts + 1> starts;
  int n_starts = 0;
  for (int s = 0; s < n_grid; ++s) {
    starts[n_starts++] = Vec<2>(grid.cx(best_cells[s] / grid.ny), grid.cy(best_cells[s] % grid.ny));
  }
  {  // Centroid of the APs weighted by 1 / range^2 (range from the inverted model).
    double sw = 0, sx = 0, sy = 0;
    for (const ClientAp& a : aps) {
      const double range = std::max((a.rtt_ns - a.offset_ns) / a.slope_ns_per_m, 0.5);
      const double wt = std::isfinite(range) ? 1.0 / (range * range) : 0.0;
      sw += wt;
      sx += wt * a.x_m;
      sy += wt * a.y_m;
    }
    if (sw > 0.0) {
      starts[n_starts++] = Vec<2>(std::clamp(sx / sw, box.min.x, box.max.x),
                                  std::clamp(sy / sw, box.min.y, box.max.y));
    }
  }

  const Vec<2> lo(box.min.x, box.min.y), hi(box.max.x, box.max.y);
  LmResult<2> best;
  best.cost = std::numeric_limits<double>::infinity();
  for (int s = 0; s < n_starts; ++s) {
    const LmResult<2> r = BoundedLm<2>(problem, starts[s], lo, hi, options.max_iterations);
    if (r.cost < best.cost) best = r;
  }
  // Non-smooth minima at the AP positions (see ranging_fit.h). At p = a_j the
  // directional derivative of cost / 2 along a unit vector v is
  //   -alpha_j r_j - g . v,   r_j = t_j - c_j,   g = sum_{k != j} J_k r_k,
  // which is >= 0 for every v iff r_j < 0 and |g| <= alpha_j |r_j|. On the
  // box boundary this is sufficient (feasible directions are a subset).
  for (size_t j = 0; j < aps.size(); ++j) {
    const ClientAp& a = aps[j];
    if (!(a.x_m >= box.min.x && a.x_m <= box.max.x && a.y_m >= box.min.y && a.y_m <= box.max.y)) {
      continue;
    }
    const double rj = a.rtt_ns - a.offset_ns;
    if (!(rj < 0.0)) continue;
    double g0 = 0.0, g1 = 0.0;
    for (size_t k = 0; k < aps.size(); ++k) {
      if (k == j) continue;
      double r, jac[2];
      ClientResidualAndJacobian(aps[k], a.x_m, a.y_m, &r, jac);
      g0 += jac[0] * r;
      g1 += jac[1] * r;
    }
    if (std::hypot(g0, g1) > a.slope_ns_per_m * -rj) continue;
    const Vec<2> p(a.x_m, a.y_m);
    const double c = problem.Cost(p);
    if (c < best.cost) {  // an LM run creeping towards this apex costs more
      best.theta = p;
      best.cost = c;
      best.iterations = 0;
      best.converged = true;
      best.termination = LmTermination::kKink;
    }
  }
  if (!std::isfinite(best.cost)) {
    out.status = FitStatus::kNoConvergence;
    return out;
  }
  if (best.termination == LmTermination::kKink) {
    // The Hessian is undefined at the cone's apex; the minimum is isolated.
    out.x_m = best.theta[0];
    out.y_m = best.theta[1];
    out.status = FitStatus::kConverged;
    out.termination = best.termination;
    return out;
  }
  Mat<2> jtj;
  Vec<2> jtr;
  problem.Normal(best.theta, &jtj, &jtr, nullptr);
  Eigen::SelfAdjointEigenSolver<Mat<2>> eig;
  eig.computeDirect(jtj);
  const double ev_min = eig.eigenvalues()[0], ev_max = eig.eigenvalues()[1];
  if (!(ev_max > 0.0) || !(ev_min > 1e-10 * ev_max)) {
    out.status = FitStatus::kDegenerateGeometry;
    return out;
  }
  out.x_m = best.theta[0];
  out.y_m = best.theta[1];
  out.iterations = best.iterations;
  out.termination = best.termination;
  out.status = best.converged ? FitStatus::kConverged : FitStatus::kNoConvergence;
  return out;
}

}  // namespace peeploc::est
