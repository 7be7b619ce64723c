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
#include "lane_sums.h"
#include "lm_solver.h"

namespace peeploc::est {
namespace {

using lm::BoundedLm;
using lm::Grid;
using lm::LmResult;
using lm::Mat;
using lm::Vec;
using lm::kMaxStarts;
using lm::MakeGrid;
using lm::BestLocalMinima;

// rho(r), the loss of a residual: squared r^2 (the paper's maximum-likelihood
// loss, Eq. 6); Huber r^2 for |r| <= s, 2 s |r| - s^2 beyond; Cauchy
// s^2 log1p((r / s)^2). Its IRLS weight is w(r) = rho'(r) / (2 r), so that
// squared gives w = 1.

// rho''(r) / 2: the curvature of the loss in r, which the Hessian of
// sum_i rho(r_i) / 2 needs (d^2 rho(r(theta)) / 2 = rho''/2 J J^T - rho'/2 d^2 f).
// IRLS holds w fixed and uses w J J^T instead; for the squared loss both are 1,
// but for Cauchy w = 1 / (1 + u^2) overstates the curvature 1 - u^2 / (1 + u^2)^2
// by a factor (1 + u^2) / (1 - u^2), so the IRLS step converges only linearly
// (observed on the paper's scenarios: > 100 iterations, the 50-iteration limit
// ended every AP no_convergence). The exact Hessian restores Newton's quadratic
// convergence; where it is indefinite (residuals beyond the scale pull towards
// concavity) ModelMatrix falls back to the IRLS matrix J^T W J. The weight
// and the curvature are computed lane-wise in RobustLanes below:
//   Huber:  w = 1 (|r| <= s), s / |r| beyond;  rho''/2 = 1 (|r| <= s), 0 beyond
//   Cauchy: w = 1 / (1 + u^2);  rho''/2 = (1 - u^2) / (1 + u^2)^2,  u = r / s

// The squared loss's pass over the samples (the paper's Eq. 6 as shipped:
// Loss::kSquared), vectorized over samples: kSimdLanes samples side by side in
// Eigen arrays (SSE2/AVX packets), one lane-wise accumulator per sum, reduced
// across lanes at the end. With u = dx / d, v = dy / d the prediction's
// Jacobian row is (k u, k v, 1) and the curvature term of the Hessian is
// k r (I - (u, v)(u, v)^T) / d (ApProblem::NormalFor), so the pass sums the 12
// k-free moments below and scales by k once. The sums run in a different order
// (per lane) and with the slope factored out, so they differ from the scalar
// loop's in the last bits: the LM converges to the same optimum within its
// tolerances (kStepTolerance), not bit for bit. The LM iterations were 55 % of
// a 1k-sample fit (docs/benchmarks.md "AP discovery round 2").
enum Moment {
  kSu2, kSuv, kSv2, kSu, kSv,  // J^T J / k^2, / k
  kSur, kSvr, kSr, kSrr,       // J^T r / k, sum r, sum r^2
  kSv2q, kSuvq, kSu2q,         // sum r (v^2, uv, u^2) / d
  kMoments
};
using SquaredMoments = Eigen::Array<double, 1, kMoments>;

constexpr int kSimdLanes = 2;

// One block of L samples at theta (ax, ay, c): adds its moments lane-wise,
// one column of `s` per moment.
template <int L>
struct MomentLanes {
  using A = Eigen::Array<double, L, 1>;
  Eigen::Array<double, L, kMoments> s = Eigen::Array<double, L, kMoments>::Zero();

  void Add(const double* x, const double* y, const double* t, double ax, double ay, double c,
           double k) {
    const A dx = ax - Eigen::Map<const A>(x);
    const A dy = ay - Eigen::Map<const A>(y);
    const A d = (dx * dx + dy * dy).sqrt();
    const A r = Eigen::Map<const A>(t) - (k * d + c);
    // g = 0 at d = 0 (as ApResidualAndJacobian); the curvature term only beyond
    // 1e-9 m (NormalFor).
    const A inv = (d > 0.0).select(d.inverse(), A::Zero());
    const A u = dx * inv, v = dy * inv;
    const A q = (d > 1e-9).select(r * inv, A::Zero());
    s.col(kSu2) += u * u;
    s.col(kSuv) += u * v;
    s.col(kSv2) += v * v;
    s.col(kSu) += u;
    s.col(kSv) += v;
    s.col(kSur) += u * r;
    s.col(kSvr) += v * r;
    s.col(kSr) += r;
    s.col(kSrr) += r * r;
    s.col(kSv2q) += q * v * v;
    s.col(kSuvq) += q * u * v;
    s.col(kSu2q) += q * u * u;
  }
  void ReduceInto(SquaredMoments* m) const { *m += s.colwise().sum(); }
};

SquaredMoments SquaredPass(const double* x, const double* y, const double* t, size_t n,
                           double ax, double ay, double c, double k) {
  SquaredMoments m = SquaredMoments::Zero();
  MomentLanes<kSimdLanes> lanes;
  size_t i = 0;
  for (; i + kSimdLanes <= n; i += kSimdLanes) lanes.Add(x + i, y + i, t + i, ax, ay, c, k);
  lanes.ReduceInto(&m);
  MomentLanes<1> tail;
  for (; i < n; ++i) tail.Add(x + i, y + i, t + i, ax, ay, c, k);
  tail.ReduceInto(&m);
  return m;
}

// The robust losses' pass (Huber, Cauchy: ApProblem::NormalFor), vectorized
// over samples as SquaredPass is: kSimdLanes samples side by side in Eigen
// arrays, one lane-wise accumulator per sum, reduced across lanes at the end.
// Lane for lane the arithmetic is that of the scalar loop it replaced
// (ApResidualAndJacobian's term; rho, w and rho''/2 above, as selects: Huber's
// |r| <= s, Cauchy's log1p), so only the order of the sums differs (per lane): the LM converges to the
// same optimum within its tolerances, not bit for bit. The scalar loop took
// 2.3x (Huber) and 2.7x (Cauchy) the squared fit's instructions at 10k
// samples (docs/benchmarks.md, "The robust losses vectorized").
enum RobustSum {
  kRa00, kRa01, kRa02, kRa11, kRa12, kRa22,  // J^T W J
  kRb0, kRb1, kRb2,                          // J^T W r
  kRCost, kRWeighted,                        // sum rho, sum w r^2
  kRh00, kRh01, kRh11,                       // -sum w r d^2 f on (x, y)
  kRv00, kRv01, kRv02, kRv11, kRv12, kRv22,  // J^T V J, V = diag(rho'' / 2)
  kRobustSums
};

template <Loss kLoss, int L>
struct RobustLanes {
  using A = Eigen::Array<double, L, 1>;
  Eigen::Array<double, L, kRobustSums> s = Eigen::Array<double, L, kRobustSums>::Zero();

  void Add(const double* x, const double* y, const double* t, double ax, double ay, double c,
           double slope, double scale) {
    static_assert(kLoss == Loss::kHuber || kLoss == Loss::kCauchy);
    const A dx = ax - Eigen::Map<const A>(x);
    const A dy = ay - Eigen::Map<const A>(y);
    const A d = (dx * dx + dy * dy).sqrt();
    const A r = Eigen::Map<const A>(t) - (slope * d + c);
    const A g = (d > 0.0).select(slope / d, A::Zero());  // 0 at d = 0, as ApResidualAndJacobian
    const A j0 = g * dx, j1 = g * dy;
    A rho, w, v;
    if constexpr (kLoss == Loss::kHuber) {
      // Without selects (Eigen 3.4 evaluates a select lane by lane, and the
      // scalar loop's well-predicted branch was faster than three of them):
      // with m = min(|r|, s), rho = m (2 |r| - m) is r^2 inside and
      // 2 s |r| - s^2 beyond; w = s / max(|r|, s) is exactly 1 inside
      // (s / s) and s / |r| beyond, so floor(w) is rho''/2 (1 inside, 0 beyond).
      const A a = r.abs();
      const A m = a.min(scale);
      rho = m * (2.0 * a - m);
      w = scale / a.max(scale);
      v = w.floor();
    } else {
      const A u = r / scale;
      const A u2 = u * u;
      rho = scale * scale * u2.log1p();
      w = (1.0 + u2).inverse();
      v = (1.0 - u2) / ((1.0 + u2) * (1.0 + u2));
    }
    // slope (I - u u^T) / d = slope (d^2 I - delta delta^T) / d^3, beyond 1e-9 m.
    const A q = (d > 1e-9).select(w * r * slope / (d * d * d), A::Zero());
    // J^T W J and J^T V J: the lower triangle of (j0, j1, 1)(j0, j1, 1)^T.
    const std::array<A, 3> jac = {j0, j1, A::Ones()};
    lanes::AddLowerTriangle<3>(s, kRa00, w, jac);
    lanes::AddLowerTriangle<3>(s, kRv00, v, jac);
    s.col(kRb0) += w * j0 * r;
    s.col(kRb1) += w * j1 * r;
    s.col(kRb2) += w * r;
    s.col(kRCost) += rho;
    s.col(kRWeighted) += w * r * r;
    s.col(kRh00) -= q * dy * dy;
    s.col(kRh01) += q * dx * dy;
    s.col(kRh11) -= q * dx * dx;
  }
};

template <Loss kLoss>
Eigen::Array<double, 1, kRobustSums> RobustPass(const double* x, const double* y, const double* t,
                                                size_t n, double ax, double ay, double c,
                                                double slope, double scale) {
  RobustLanes<kLoss, kSimdLanes> lanes;
  size_t i = 0;
  for (; i + kSimdLanes <= n; i += kSimdLanes) lanes.Add(x + i, y + i, t + i, ax, ay, c, slope, scale);
  RobustLanes<kLoss, 1> rest;
  for (; i < n; ++i) rest.Add(x + i, y + i, t + i, ax, ay, c, slope, scale);
  return lanes.s.colwise().sum() + rest.s;
}

// Eq. 6 over one AP's samples. The squared loss (the paper's default) runs
// the vectorized SquaredPass, the robust losses the vectorized RobustPass
// (NormalFor), with the loss a template argument so that the per-sample
// switch is resolved at compile time.
struct ApProblem {
  const double* x;
  const double* y;
  const double* t;
  size_t n;
  double slope;
  Loss loss;
  double scale;
  // BoundedLm evaluates trial points with Normal (FusedTrial, lm_solver.h): an
  // accepted step then needs no second pass over the samples, and nearly every
  // step of Eq. 6 is accepted (a rejected one costs a Normal instead of a
  // Cost). Normal's cost is the same sum in the same order as Cost's, so the
  // iterates are the same as with a separate trial pass, bit for bit.
  static constexpr bool fused_trial = true;

  // BoundedLm's trial cost for a problem without fused_trial: never called
  // here (fused_trial is true), kept so that ApProblem meets the solver's
  // interface; the same sum as Normal's.
  double Cost(const Vec<3>& th) const {
    Mat<3> jtj;
    Vec<3> jtr;
    return Normal(th, &jtj, &jtr, nullptr);
  }

  double Normal(const Vec<3>& th, Mat<3>* jtj, Vec<3>* jtr, Mat<3>* hessian,
                double* wrss = nullptr) const {
    switch (loss) {
      case Loss::kHuber:
        return NormalFor<Loss::kHuber>(th, jtj, jtr, hessian, wrss);
      case Loss::kCauchy:
        return NormalFor<Loss::kCauchy>(th, jtj, jtr, hessian, wrss);
      case Loss::kSquared:
        break;
    }
    return NormalSquared(th, jtj, jtr, hessian, wrss);
  }

  // NormalFor<kSquared> from the vectorized moments (SquaredPass).
  double NormalSquared(const Vec<3>& th, Mat<3>* jtj, Vec<3>* jtr, Mat<3>* hessian,
                       double* wrss) const {
    const SquaredMoments m = SquaredPass(x, y, t, n, th[0], th[1], th[2], slope);
    const double k = slope, k2 = slope * slope;
    *jtj << k2 * m[kSu2], k2 * m[kSuv], k * m[kSu], k2 * m[kSuv], k2 * m[kSv2], k * m[kSv],
        k * m[kSu], k * m[kSv], static_cast<double>(n);
    *jtr << k * m[kSur], k * m[kSvr], m[kSr];
    if (hessian != nullptr) {
      *hessian = *jtj;
      (*hessian)(0, 0) -= k * m[kSv2q];
      (*hessian)(0, 1) += k * m[kSuvq];
      (*hessian)(1, 0) += k * m[kSuvq];
      (*hessian)(1, 1) -= k * m[kSu2q];
    }
    if (wrss != nullptr) *wrss = m[kSrr];
    return m[kSrr];
  }

  // hessian (optional) = J^T V J - sum_i w_i r_i d^2 f_i, the exact Hessian of
  // sum rho / 2 (V = diag(rho_i'' / 2), LossCurvature), with
  // d^2 f_i / d(x, y)^2 = slope (I - u_i u_i^T) / d_i (u_i the unit vector
  // from the sample to the AP) and no second derivative in c. The robust
  // losses only (the squared loss runs NormalSquared), by RobustPass.
  template <Loss kLoss>
  double NormalFor(const Vec<3>& th, Mat<3>* jtj, Vec<3>* jtr, Mat<3>* hessian,
                   double* wrss) const {
    const Eigen::Array<double, 1, kRobustSums> m =
        RobustPass<kLoss>(x, y, t, n, th[0], th[1], th[2], slope, scale);
    *jtj << m[kRa00], m[kRa01], m[kRa02], m[kRa01], m[kRa11], m[kRa12], m[kRa02], m[kRa12],
        m[kRa22];
    *jtr << m[kRb0], m[kRb1], m[kRb2];
    if (hessian != nullptr) {
      *hessian << m[kRv00], m[kRv01], m[kRv02], m[kRv01], m[kRv11], m[kRv12], m[kRv02], m[kRv12],
          m[kRv22];
      (*hessian)(0, 0) += m[kRh00];
      (*hessian)(0, 1) += m[kRh01];
      (*hessian)(1, 0) += m[kRh01];
      (*hessian)(1, 1) += m[kRh11];
    }
    if (wrss != nullptr) *wrss = m[kRWeighted];
    return m[kRCost];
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
  // One sample's term of Eq. 6 at theta = (a_x, a_y, c): r = t - (slope d + c)
  // and the prediction's Jacobian (g dx, g dy, 1), g = slope / d (0 at d = 0).
  const double dx = ap_x_m - sample_x_m;
  const double dy = ap_y_m - sample_y_m;
  const double d = std::sqrt(dx * dx + dy * dy);  // PlanarDistanceM(ax, ay, sx, sy)
  *residual = rtt_ns - PredictRttNs(d, offset_ns, slope_ns_per_m);
  const double g = d > 0.0 ? slope_ns_per_m / d : 0.0;
  jacobian[0] = g * dx;
  jacobian[1] = g * dy;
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

namespace {

// A strided subset (every `stride`-th filtered sample) gathered into the
// contiguous arrays ws.gx, gy, gt, with t - ref: the start grid's (ref = t[0],
// to avoid cancellation in sum r^2) and then the subset-first LM's (ref = 0).
void GatherSubset(FitWorkspace& ws, size_t n, size_t stride, double ref) {
  ws.gx.clear();
  ws.gy.clear();
  ws.gt.clear();
  for (size_t i = 0; i < n; i += stride) {
    ws.gx.push_back(ws.x[i]);
    ws.gy.push_back(ws.y[i]);
    ws.gt.push_back(ws.t[i] - ref);
  }
}

// The start grid's cost (the profile of FitApLocation below: the closed-form
// best offset at each cell centre, Eq. 6) over every `sub`-th sample of the
// gathered subset, for the cells (i, j) of the block [i0, i1) x [j0, j1),
// cost[(i - i0) * (j1 - j0) + j - j0]. The same arithmetic as the per-cell
// profile, in the same order for each cell, so with sub = 1 the costs are
// bit-identical to it: kLanes cells of one grid column (same x, so dx^2 is
// shared) are evaluated side by side, one accumulator pair per cell, which the
// compiler keeps in SIMD registers (sqrt is correctly rounded in every lane).
// One sqrt per cell and sample: the grid was 70 % of a 1k-sample fit before
// it was vectorized and 60 % after the LM was (docs/benchmarks.md, "AP discovery").
void GridCosts(const FitWorkspace& ws, size_t sub, double k, double c_lo, double c_hi,
               const Grid& grid, int i0, int i1, int j0, int j1, double* cost) {
  const size_t m_count = ws.gx.size();
  const auto m = static_cast<double>((m_count + sub - 1) / sub);  // samples used, exact
  constexpr int kLanes = 4;
  using Lanes = Eigen::Array<double, kLanes, 1>;
  const int width = j1 - j0;
  for (int i = i0; i < i1; ++i) {
    const double px = grid.cx(i);
    for (int jb = j0; jb < j1; jb += kLanes) {
      const int lanes = std::min(kLanes, j1 - jb);
      Lanes py;
      for (int l = 0; l < kLanes; ++l) py[l] = grid.cy(jb + std::min(l, lanes - 1));
      Lanes s1 = Lanes::Zero(), s2 = Lanes::Zero();
      for (size_t s = 0; s < m_count; s += sub) {
        const double dx = ws.gx[s] - px;
        const double dx2 = dx * dx;
        const Lanes dy = ws.gy[s] - py;
        const Lanes r = ws.gt[s] - k * (dx2 + dy * dy).sqrt();
        s1 += r;
        s2 += r * r;
      }
      for (int l = 0; l < lanes; ++l) {
        const double c = std::clamp(s1[l] / m, c_lo, c_hi);
        cost[(i - i0) * width + jb - j0 + l] = s2[l] - 2.0 * c * s1[l] + m * c * c;
      }
    }
  }
}

// Coarse-to-fine starts of Eq. 6 (the grid should cost what its information
// is worth, issue 20): the local minima of a coarse grid (cells of twice
// grid_cell_m, at most a quarter of max_grid_cells) ranked on every
// kCoarseSub-th sample of the subset, then each refined to the best cell of
// the fine grid (grid_cell_m, max_grid_cells) in the 4 x 4 block of fine cells
// around the coarse centre, ranked on the whole subset. A coarse cell spans
// about 2 x 2 fine cells, so the block is the coarse cell plus half of each
// neighbour. Evaluates about max_grid_cells / 4 cells on a quarter of the
// samples plus 16 cells per start: 1/16 + 16 starts / max_grid_cells of the
// full fine grid. Writes the fine cells (i * ny + j, distinct, in the coarse
// minima's order) to `out` and returns their number.
constexpr size_t kCoarseSub = 4;

int CoarseToFineStarts(FitWorkspace& ws, const ApFitOptions& options, double k, double c_lo,
                       double c_hi, const Grid& fine, int* out) {
  const Grid coarse =
      MakeGrid(options.bounds, 2.0 * options.grid_cell_m, std::max(options.max_grid_cells / 4, 1));
  ws.grid_cost.resize(static_cast<size_t>(coarse.nx) * coarse.ny);
  GridCosts(ws, kCoarseSub, k, c_lo, c_hi, coarse, 0, coarse.nx, 0, coarse.ny,
            ws.grid_cost.data());
  int coarse_cells[kMaxStarts];
  const int n_coarse = BestLocalMinima(ws.grid_cost.data(), coarse,
                                       std::clamp(options.starts, 1, kMaxStarts), coarse_cells);
  int found = 0;
  for (int s = 0; s < n_coarse; ++s) {
    const double px = coarse.cx(coarse_cells[s] / coarse.ny);
    const double py = coarse.cy(coarse_cells[s] % coarse.ny);
    // Fine cells whose centres are within 2 fine cells of (px, py).
    auto first = [](double p, double p0, double d, int cells) {
      const int c = d > 0.0 ? static_cast<int>(std::floor((p - p0) / d + 0.5)) - 2 : 0;
      return std::clamp(c, 0, std::max(cells - 4, 0));
    };
    const int i0 = first(px, fine.x0, fine.dx, fine.nx), i1 = std::min(i0 + 4, fine.nx);
    const int j0 = first(py, fine.y0, fine.dy, fine.ny), j1 = std::min(j0 + 4, fine.ny);
    double block[16];
    GridCosts(ws, 1, k, c_lo, c_hi, fine, i0, i1, j0, j1, block);
    int best = 0;
    for (int b = 1; b < (i1 - i0) * (j1 - j0); ++b) {
      if (block[b] < block[best]) best = b;
    }
    const int cell = (i0 + best / (j1 - j0)) * fine.ny + j0 + best % (j1 - j0);
    if (std::find(out, out + found, cell) == out + found) out[found++] = cell;
  }
  return found;
}

}  // namespace

ApFit FitApLocation(std::span<const double> x_m, std::span<const double> y_m,
                    std::span<const double> rtt_ns, std::span<const double> rssi_dbm,
                    const ApFitOptions& options, FitWorkspace* workspace) {
  FitWorkspace local;
  FitWorkspace& ws = workspace != nullptr ? *workspace : local;
  ApFit fit;
  const size_t n_in = std::min({x_m.size(), y_m.size(), rtt_ns.size()});
  const bool have_rssi = rssi_dbm.size() >= n_in;

  // Filter non-finite samples once; the RSSI becomes a linear centroid weight.
  // Sized once and written by index (not push_back: its capacity check per
  // element was a tenth of a 1k-sample fit once the grid and the LM were cut).
  ws.x.resize(n_in);
  ws.y.resize(n_in);
  ws.t.resize(n_in);
  ws.w.resize(n_in);
  double rssi_max = -std::numeric_limits<double>::infinity();
  size_t kept = 0;
  for (size_t i = 0; i < n_in; ++i) {
    if (!std::isfinite(x_m[i]) || !std::isfinite(y_m[i]) || !std::isfinite(rtt_ns[i])) continue;
    ws.x[kept] = x_m[i];
    ws.y[kept] = y_m[i];
    ws.t[kept] = rtt_ns[i];
    const double r = have_rssi ? rssi_dbm[i] : 0.0;
    ws.w[kept] = r;
    if (std::isfinite(r)) rssi_max = std::max(rssi_max, r);
    ++kept;
  }
  ws.x.resize(kept);
  ws.y.resize(kept);
  ws.t.resize(kept);
  ws.w.resize(kept);
  const size_t n = ws.x.size();
  fit.samples = static_cast<int32_t>(n);
  if (n < static_cast<size_t>(std::max(options.min_samples, 4))) {
    fit.status = FitStatus::kTooFewSamples;
    return fit;
  }

  // Spatial spread: sqrt of the smaller eigenvalue of the sample covariance,
  // in one pass over the samples (issue 20: the fixed cost of a per-start fit;
  // the mean-then-deviations form took two). Shifted by the first sample so that
  // the moments do not cancel (coordinates within a building, tens of metres:
  // the shifted sums lose nothing that matters to the min_spread_m test).
  {
    const double x0 = ws.x[0], y0 = ws.y[0];
    double sx = 0, sy = 0, sxx = 0, syy = 0, sxy = 0;
    for (size_t i = 0; i < n; ++i) {
      const double dx = ws.x[i] - x0, dy = ws.y[i] - y0;
      sx += dx;
      sy += dy;
      sxx += dx * dx;
      syy += dy * dy;
      sxy += dx * dy;
    }
    const double inv_n = 1.0 / static_cast<double>(n);
    const double mx = sx * inv_n, my = sy * inv_n;
    sxx = sxx * inv_n - mx * mx;
    syy = syy * inv_n - my * my;
    sxy = sxy * inv_n - mx * my;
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
  int best_cells[kMaxStarts];
  int n_grid = 1;
  best_cells[0] = 0;
  // A one-cell grid (max_grid_cells = 1: the box centre as the only grid
  // start, peer_compare.py's per-start setup) has nothing to rank: its one
  // cell is the start whatever the costs, so neither the subset nor the costs
  // are computed (they were 17 % of that fit's instructions, a 4-lane padded
  // block over all samples).
  if (grid.nx * grid.ny > 1) {
    GatherSubset(ws, n, stride, ref);
    n_grid = CoarseToFineStarts(ws, options, k, options.offset_min_ns - ref,
                                options.offset_max_ns - ref, grid, best_cells);
  }

  std::array<Vec<3>, kMaxStarts + 1> starts;
  int n_starts = 0;
  for (int s = 0; s < n_grid; ++s) {
    const int i = best_cells[s] / grid.ny, j = best_cells[s] % grid.ny;
    double c;
    profile(grid.cx(i), grid.cy(j), &c);
    starts[n_starts++] = Vec<3>(grid.cx(i), grid.cy(j), c);
  }
  {  // RSSI-weighted centroid (weights in linear power, relative to the strongest).
    // 10^(x / 10) as exp(x ln(10) / 10) in Eigen's vectorized exp (glibc's
    // pow was 15 % of a 1k-sample fit and scalar exp still a quarter of the
    // fixed cost per start); the weights move by an ulp or so, the start by
    // ~1e-15 m, and the LM ends at the same optimum. In place: ws.w holds the
    // RSSI until here and the weights after.
    constexpr double kLn10Over10 = 0.23025850929940456840;
    Eigen::Map<Eigen::ArrayXd> w(ws.w.data(), static_cast<Eigen::Index>(n));
    const Eigen::Map<const Eigen::ArrayXd> wx(ws.x.data(), static_cast<Eigen::Index>(n));
    const Eigen::Map<const Eigen::ArrayXd> wy(ws.y.data(), static_cast<Eigen::Index>(n));
    // exp first, on its own (Eigen vectorizes it there, not inside a select);
    // a finite RSSI gives a weight in (0, 1], a non-finite one NaN, inf or 0,
    // which the select (no exp in it) sets to 0.
    w = (kLn10Over10 * (w - rssi_max)).exp();
    w = w.isFinite().select(w, 0.0);
    double sw = w.sum(), sx = (w * wx).sum(), sy = (w * wy).sum();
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
  // Subset first (fewer passes over all samples, issue 20): with at least
  // 4 kLmSubset samples each start is first refined on a strided subset of
  // about kLmSubset samples, and the subset's optimum (about one standard
  // error of a 512-sample fit from the full optimum, centimetres at 4 ns
  // noise: well inside its basin) is then polished on all samples in a few
  // Newton iterations; the starts' 5-9 iterations from tens of metres away
  // run on the subset. Starts whose subset optima coincide (to kSameOptimum, 1e-3 m
  // and 1e-3 ns: the same basin, e.g. a grid minimum next to the centroid) are
  // polished once. The subset LM stops on its step or decrement test, so two
  // starts that reach the same subset optimum differ by up to ~2e-6 there (A,
  // seed 1: 3 of 9 APs above the former 1e-6, which polished them twice);
  // distinct minima of Eq. 6 lie metres apart (a grid cell at least).
  // The polish runs to the same tolerances, so the fit is the same optimum of
  // Eq. 6 on all samples; iterations counts both stages of the winning start.
  constexpr size_t kLmSubset = 512;
  constexpr double kSameOptimum = 1e-3;
  const bool subset_first = n >= 4 * kLmSubset;
  std::array<Vec<3>, kMaxStarts + 1> seeds;
  std::array<int, kMaxStarts + 1> seed_iterations{};
  int n_seeds = 0;
  if (subset_first) {
    // The grid's subset arrays are free again; they now hold the LM subset (t as is).
    GatherSubset(ws, n, n / kLmSubset, 0.0);
    const ApProblem subset{ws.gx.data(), ws.gy.data(), ws.gt.data(), ws.gx.size(), k,
                           problem.loss, problem.scale};
    for (int s = 0; s < n_starts; ++s) {
      const LmResult<3> r = BoundedLm<3>(subset, starts[s], lo, hi, options.max_iterations);
      bool same = false;
      for (int q = 0; q < n_seeds && !same; ++q) {
        same = (seeds[q] - r.theta).cwiseAbs().maxCoeff() <= kSameOptimum;
      }
      if (same) continue;
      seeds[n_seeds] = r.theta;
      seed_iterations[n_seeds++] = r.iterations;
    }
  } else {
    for (int s = 0; s < n_starts; ++s) seeds[n_seeds++] = starts[s];
  }
  LmResult<3> best;
  best.cost = std::numeric_limits<double>::infinity();
  for (int s = 0; s < n_seeds; ++s) {
    LmResult<3> r = BoundedLm<3>(problem, seeds[s], lo, hi, options.max_iterations);
    r.iterations += seed_iterations[s];
    if (r.cost < best.cost) best = r;
  }
  if (!std::isfinite(best.cost)) {
    fit.status = FitStatus::kNoConvergence;
    return fit;
  }

  // The LM result carries Normal's J^T W J at its theta; for the squared loss
  // the weighted RSS is the cost itself, so no further pass over the samples.
  Mat<3> jtj = best.jtj;
  double wrss = best.cost;
  if (options.loss != Loss::kSquared) {
    Vec<3> jtr;
    problem.Normal(best.theta, &jtj, &jtr, nullptr, &wrss);
  }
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
  LmResult<2> best = lm::ClientMultiStart(problem, aps, options);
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
    lm::AcceptKink(problem, Vec<2>(a.x_m, a.y_m), &best);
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
