// Unit tests of the fits of paper Sections 4.2-4.3 (ranging_fit.h).
#include "peeploc/estimators/ranging_fit.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <vector>

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include "peeploc/core/random.h"
#include "peeploc/core/ranging_model.h"

namespace peeploc::est {
namespace {

struct Samples {
  std::vector<double> x, y, t, rssi;
};

// n samples uniform over `box` from t = alpha * d + c + N(0, noise^2) (Eq. 6/7).
Samples Draw(uint64_t seed, const Rect& box, int n, double ap_x, double ap_y, double c,
             double noise_ns, double alpha = kTwoOverC_ns_per_m) {
  RandomStream r(seed, EntityKind::kAp, 0, Purpose::kRanging);
  Samples s;
  for (int i = 0; i < n; ++i) {
    const double x = r.Uniform(box.min.x, box.max.x), y = r.Uniform(box.min.y, box.max.y);
    const double d = PlanarDistanceM(x, y, ap_x, ap_y);
    s.x.push_back(x);
    s.y.push_back(y);
    s.t.push_back(PredictRttNs(d, c, alpha) + (noise_ns > 0 ? r.Normal(0.0, noise_ns) : 0.0));
    s.rssi.push_back(-40.0 - 20.0 * std::log10(std::max(d, 1.0)));
  }
  return s;
}

ApFitOptions Options(const Rect& box) {
  ApFitOptions o;
  o.bounds = box;
  return o;
}

const Rect kBox{{0.0, 0.0}, {40.0, 25.0}};

TEST(ApResidual, JacobianMatchesCentralDifferences) {
  RandomStream r(7, EntityKind::kRun, 0, Purpose::kEstimator);
  for (int trial = 0; trial < 200; ++trial) {
    const double sx = r.Uniform(0, 40), sy = r.Uniform(0, 25), t = r.Uniform(9000, 11000);
    const double th[3] = {r.Uniform(0, 40), r.Uniform(0, 25), r.Uniform(8000, 12000)};
    const double slope = r.Uniform(6.0, 12.0);
    double res, jac[3];
    ApResidualAndJacobian(sx, sy, t, th[0], th[1], th[2], slope, &res, jac);
    EXPECT_DOUBLE_EQ(res, t - PredictRttNs(PlanarDistanceM(sx, sy, th[0], th[1]), th[2], slope));
    for (int k = 0; k < 3; ++k) {
      // Central differences, h = 1e-5: truncation error ~ h^2 * f''' ~ 1e-10 * slope / d^2.
      const double h = 1e-5;
      double p[3] = {th[0], th[1], th[2]}, m[3] = {th[0], th[1], th[2]};
      p[k] += h;
      m[k] -= h;
      double rp, rm, unused[3];
      ApResidualAndJacobian(sx, sy, t, p[0], p[1], p[2], slope, &rp, unused);
      ApResidualAndJacobian(sx, sy, t, m[0], m[1], m[2], slope, &rm, unused);
      // Jacobian is of the prediction: d(prediction) = -d(residual).
      const double numeric = -(rp - rm) / (2 * h);
      EXPECT_NEAR(jac[k], numeric, 1e-5 * (1.0 + std::abs(numeric))) << "k=" << k;
    }
  }
}

// Checks the solver's model `at(theta)` at theta against central differences:
// jtr = -gradient(cost) / 2 and the Hessian of cost / 2 = d(-jtr) / d theta.
// h = 1e-5: truncation ~h^2 times the third derivative (~slope / d^2 for a
// sample at d from the iterate) and rounding ~eps * cost / h, both below 1e-6
// of the gradient and of the Hessian here.
template <int N, typename At>
void ExpectModelMatchesCentralDifferences(const At& at, const double (&theta)[N]) {
  const NormalEquations<N> ne = at(theta);
  for (int k = 0; k < N; ++k) {
    double p[N], m[N];
    std::copy(theta, theta + N, p);
    std::copy(theta, theta + N, m);
    const double h = 1e-5;
    p[k] += h;
    m[k] -= h;
    const NormalEquations<N> np = at(p), nm = at(m);
    const double grad_half = (np.cost - nm.cost) / (4 * h);
    EXPECT_NEAR(ne.jtr[k], -grad_half, 1e-6 * (1.0 + std::abs(grad_half))) << "k=" << k;
    for (int row = 0; row < N; ++row) {
      const double numeric = -(np.jtr[row] - nm.jtr[row]) / (2 * h);
      EXPECT_NEAR(ne.hessian[row * N + k], numeric, 1e-6 * (1.0 + std::abs(numeric)))
          << "row=" << row << " k=" << k;
    }
  }
}

// The solver's own model (ApFitNormalEquations runs ApProblem::Normal, the
// code inside FitApLocation's LM): jtr = -gradient(cost) / 2 and the Hessian
// of cost / 2 (squared loss) against central differences of the cost and of
// jtr, and jtj = sum_i J_i J_i^T from the checked ApResidualAndJacobian.
TEST(ApFitNormalEquations, GradientAndHessianMatchCentralDifferences) {
  RandomStream r(9, EntityKind::kRun, 0, Purpose::kEstimator);
  for (int trial = 0; trial < 50; ++trial) {
    const double ax = r.Uniform(5, 35), ay = r.Uniform(5, 20), c = r.Uniform(9000, 11000);
    const double slope = r.Uniform(6.0, 12.0);
    const Samples s = Draw(100 + trial, kBox, 30, ax, ay, c, 5.0, slope);
    // An iterate off the minimum, so residuals and curvature terms are not small.
    const double th[3] = {ax + r.Uniform(-3, 3), ay + r.Uniform(-3, 3), c + r.Uniform(-20, 20)};
    auto at = [&](const double* p) {
      return ApFitNormalEquations(s.x, s.y, s.t, p[0], p[1], p[2], slope);
    };
    const NormalEquations<3> ne = at(th);
    double cost = 0.0, jtj[9] = {};
    for (size_t i = 0; i < s.x.size(); ++i) {
      const double res =
          s.t[i] - PredictRttNs(PlanarDistanceM(s.x[i], s.y[i], th[0], th[1]), th[2], slope);
      cost += res * res;
      double unused, jac[3];
      ApResidualAndJacobian(s.x[i], s.y[i], s.t[i], th[0], th[1], th[2], slope, &unused, jac);
      for (int a = 0; a < 3; ++a) {
        for (int b = 0; b < 3; ++b) jtj[a * 3 + b] += jac[a] * jac[b];
      }
    }
    EXPECT_NEAR(ne.cost, cost, 1e-9 * cost);
    for (int k = 0; k < 9; ++k) EXPECT_NEAR(ne.jtj[k], jtj[k], 1e-9 * (1.0 + std::abs(jtj[k])));
    ExpectModelMatchesCentralDifferences<3>(at, th);
  }
}

// A pass check's case: n samples of a random AP with `noise_ns`, an iterate
// th off it, and with at least 3 samples one sample at th (d = 0: no distance
// gradient) and the last 1e-10 m from it (a gradient, no curvature term:
// d > 1e-9), the guards of the vectorized passes.
struct PassCase {
  Samples s;
  std::array<double, 3> th;
};
PassCase DrawPassCase(RandomStream& r, uint64_t seed, int n, double noise_ns) {
  const double ax = r.Uniform(5, 35), ay = r.Uniform(5, 20), c = r.Uniform(9000, 11000);
  PassCase out{Draw(seed, kBox, n, ax, ay, c, noise_ns),
               {ax + r.Uniform(-3, 3), ay + r.Uniform(-3, 3), c + r.Uniform(-20, 20)}};
  if (n >= 3) {
    out.s.x[n / 2] = out.th[0];
    out.s.y[n / 2] = out.th[1];
    out.s.x[n - 1] = out.th[0] + 1e-10;
    out.s.y[n - 1] = out.th[1];
  }
  return out;
}

// The squared loss's vectorized pass (SquaredPass: samples side by side, the
// slope factored out of 12 moments) against the robust losses' pass
// (RobustPass, checked against a per-sample reference by the next test):
// Huber with a scale far above every residual is the
// squared loss term by term (rho = r^2, w = 1, rho''/2 = 1), so the two must
// agree to rounding. An odd count exercises the tail after the last full
// block of lanes; a sample at the AP (d = 0: no distance gradient) and one
// 1e-10 m from it (gradient, no curvature term: NormalFor's d > 1e-9) exercise
// the guards.
TEST(ApFitNormalEquations, VectorizedSquaredPassMatchesTheScalarLoop) {
  RandomStream r(29, EntityKind::kRun, 0, Purpose::kEstimator);
  for (const int n : {1, 2, 3, 31, 64, 257}) {
    SCOPED_TRACE(n);
    const PassCase pc = DrawPassCase(r, 500 + n, n, 5.0);
    const Samples& s = pc.s;
    const std::array<double, 3>& th = pc.th;
    const NormalEquations<3> fast =
        ApFitNormalEquations(s.x, s.y, s.t, th[0], th[1], th[2], kTwoOverC_ns_per_m);
    const NormalEquations<3> scalar = ApFitNormalEquations(
        s.x, s.y, s.t, th[0], th[1], th[2], kTwoOverC_ns_per_m, Loss::kHuber, 1e9);
    // Sums of n terms of either sign: rounding ~ n eps times the largest term.
    const double tol = 1e-13 * n;
    EXPECT_NEAR(fast.cost, scalar.cost, tol * (1.0 + scalar.cost));
    for (int k = 0; k < 3; ++k) {
      EXPECT_NEAR(fast.jtr[k], scalar.jtr[k], tol * (1.0 + std::abs(scalar.jtr[k]) + scalar.cost));
    }
    for (int k = 0; k < 9; ++k) {
      EXPECT_NEAR(fast.jtj[k], scalar.jtj[k], tol * (1.0 + std::abs(scalar.jtj[k])));
      EXPECT_NEAR(fast.hessian[k], scalar.hessian[k], tol * (1.0 + std::abs(scalar.hessian[k])) * 1e3);
    }
  }
}

// The robust losses' pass (RobustPass: two samples side by side, the loss's
// branches as selects) against a per-sample reference written here from the
// definitions: rho, w = rho' / (2 r) and rho'' / 2 of Huber and Cauchy, the
// prediction's Jacobian from ApResidualAndJacobian and the curvature term
// w r slope (I - u u^T) / d beyond d = 1e-9 m. Scale 5 ns against 10 ns noise
// puts samples on both sides of Huber's kink; odd counts exercise the
// one-lane tail, a sample at the AP and one 1e-10 m from it the guards.
TEST(ApFitNormalEquations, RobustPassMatchesThePerSampleReference) {
  RandomStream r(31, EntityKind::kRun, 0, Purpose::kEstimator);
  const double scale = 5.0, k = kTwoOverC_ns_per_m;
  for (const Loss loss : {Loss::kHuber, Loss::kCauchy}) {
    for (const int n : {1, 2, 3, 31, 64, 257}) {
      SCOPED_TRACE(n);
      const PassCase pc = DrawPassCase(r, 700 + n, n, 10.0);
      const Samples& s = pc.s;
      const std::array<double, 3>& th = pc.th;
      double cost = 0.0, jtr[3] = {}, jtj[9] = {}, hess[9] = {};
      int beyond = 0;
      for (int i = 0; i < n; ++i) {
        double res, j[3];
        ApResidualAndJacobian(s.x[i], s.y[i], s.t[i], th[0], th[1], th[2], k, &res, j);
        const double u2 = (res / scale) * (res / scale);
        double rho, w, v;
        if (loss == Loss::kHuber) {
          const bool inside = std::abs(res) <= scale;
          beyond += inside ? 0 : 1;
          rho = inside ? res * res : 2.0 * scale * std::abs(res) - scale * scale;
          w = inside ? 1.0 : scale / std::abs(res);
          v = inside ? 1.0 : 0.0;
        } else {
          rho = scale * scale * std::log1p(u2);
          w = 1.0 / (1.0 + u2);
          v = (1.0 - u2) / ((1.0 + u2) * (1.0 + u2));
        }
        cost += rho;
        for (int a = 0; a < 3; ++a) {
          jtr[a] += w * j[a] * res;
          for (int b = 0; b < 3; ++b) {
            jtj[a * 3 + b] += w * j[a] * j[b];
            hess[a * 3 + b] += v * j[a] * j[b];
          }
        }
        const double dx = th[0] - s.x[i], dy = th[1] - s.y[i], d = std::hypot(dx, dy);
        if (d > 1e-9) {  // - w r d^2 f, d^2 f = slope (I - u u^T) / d
          const double q = w * res * k / d;
          const double ux = dx / d, uy = dy / d;
          hess[0] -= q * (1.0 - ux * ux);
          hess[1] += q * ux * uy;
          hess[3] += q * ux * uy;
          hess[4] -= q * (1.0 - uy * uy);
        }
      }
      if (loss == Loss::kHuber && n >= 31) {
        EXPECT_GT(beyond, 0) << "no sample beyond the kink";
      }
      const NormalEquations<3> fast =
          ApFitNormalEquations(s.x, s.y, s.t, th[0], th[1], th[2], k, loss, scale);
      const double tol = 1e-13 * n;
      EXPECT_NEAR(fast.cost, cost, tol * (1.0 + cost));
      for (int a = 0; a < 3; ++a) EXPECT_NEAR(fast.jtr[a], jtr[a], tol * (1.0 + std::abs(jtr[a]) + cost));
      for (int a = 0; a < 9; ++a) {
        EXPECT_NEAR(fast.jtj[a], jtj[a], tol * (1.0 + std::abs(jtj[a])));
        EXPECT_NEAR(fast.hessian[a], hess[a], tol * (1.0 + std::abs(hess[a])) * 1e3);
      }
    }
  }
}

// The robust losses' model is the exact Hessian too: with the IRLS weights
// held fixed (the model before the Cauchy convergence fix) the J^T J term is
// off by (1 + u^2) / (1 - u^2) per sample and this check fails; the solver
// then converged linearly and ended every AP of the paper scenarios
// no_convergence at 50 iterations. Scale 5 ns against residuals of tens of ns:
// most samples are beyond the scale, where the Cauchy curvature is negative.
TEST(ApFitNormalEquations, RobustLossHessianMatchesCentralDifferences) {
  RandomStream r(19, EntityKind::kRun, 0, Purpose::kEstimator);
  for (const Loss loss : {Loss::kCauchy, Loss::kHuber}) {
    for (int trial = 0; trial < 30; ++trial) {
      const double ax = r.Uniform(5, 35), ay = r.Uniform(5, 20), c = r.Uniform(9000, 11000);
      const Samples s = Draw(300 + trial, kBox, 30, ax, ay, c, 10.0);
      const double th[3] = {ax + r.Uniform(-3, 3), ay + r.Uniform(-3, 3), c + r.Uniform(-20, 20)};
      auto at = [&](const double* p) {
        return ApFitNormalEquations(s.x, s.y, s.t, p[0], p[1], p[2], kTwoOverC_ns_per_m, loss,
                                    5.0);
      };
      ExpectModelMatchesCentralDifferences<3>(at, th);
    }
  }
}

// The same for the client fit's model (ClientProblem::Normal, inside
// FitClientPosition's LM).
TEST(ClientFitNormalEquations, GradientAndHessianMatchCentralDifferences) {
  RandomStream r(10, EntityKind::kRun, 0, Purpose::kEstimator);
  for (int trial = 0; trial < 50; ++trial) {
    std::vector<ClientAp> aps;
    const double qx = r.Uniform(5, 35), qy = r.Uniform(5, 20);
    for (int j = 0; j < 6; ++j) {
      ClientAp a{r.Uniform(0, 40), r.Uniform(0, 25), r.Uniform(8000, 12000), r.Uniform(6.0, 12.0),
                 0.0};
      a.rtt_ns = PredictRttNs(PlanarDistanceM(qx, qy, a.x_m, a.y_m), a.offset_ns,
                              a.slope_ns_per_m) +
                 r.Normal(0.0, 20.0);
      aps.push_back(a);
    }
    const double q[2] = {qx + r.Uniform(-3, 3), qy + r.Uniform(-3, 3)};
    const NormalEquations<2> ne = ClientFitNormalEquations(aps, q[0], q[1]);
    double cost = 0.0;
    for (const ClientAp& a : aps) {
      const double res = a.rtt_ns - PredictRttNs(PlanarDistanceM(q[0], q[1], a.x_m, a.y_m),
                                                 a.offset_ns, a.slope_ns_per_m);
      cost += res * res;
    }
    EXPECT_NEAR(ne.cost, cost, 1e-9 * (1.0 + cost));
    ExpectModelMatchesCentralDifferences<2>(
        [&](const double* p) { return ClientFitNormalEquations(aps, p[0], p[1]); }, q);
  }
}

TEST(ClientResidual, JacobianMatchesCentralDifferences) {
  RandomStream r(8, EntityKind::kRun, 0, Purpose::kEstimator);
  for (int trial = 0; trial < 200; ++trial) {
    const ClientAp ap{r.Uniform(0, 40), r.Uniform(0, 25), r.Uniform(8000, 12000),
                      r.Uniform(6.0, 12.0), r.Uniform(9000, 11000)};
    const double x = r.Uniform(0, 40), y = r.Uniform(0, 25);
    double res, jac[2];
    ClientResidualAndJacobian(ap, x, y, &res, jac);
    const double h = 1e-5;
    double rp, rm, unused[2];
    ClientResidualAndJacobian(ap, x + h, y, &rp, unused);
    ClientResidualAndJacobian(ap, x - h, y, &rm, unused);
    EXPECT_NEAR(jac[0], -(rp - rm) / (2 * h), 1e-5);
    ClientResidualAndJacobian(ap, x, y + h, &rp, unused);
    ClientResidualAndJacobian(ap, x, y - h, &rm, unused);
    EXPECT_NEAR(jac[1], -(rp - rm) / (2 * h), 1e-5);
  }
}

TEST(FitApLocation, RecoversNoiseFreeApExactly) {
  const Samples s = Draw(1, kBox, 300, 13.3, 17.9, 10234.5, 0.0);
  const ApFit fit = FitApLocation(s.x, s.y, s.t, s.rssi, Options(kBox));
  ASSERT_EQ(fit.status, FitStatus::kConverged);
  EXPECT_NEAR(fit.x_m, 13.3, 1e-6);
  EXPECT_NEAR(fit.y_m, 17.9, 1e-6);
  EXPECT_NEAR(fit.offset_ns, 10234.5, 1e-5);
  EXPECT_EQ(fit.samples, 300);
}

// From 2,048 samples FitApLocation refines each start on a ~512-sample subset
// first and polishes the subset's optimum on all samples (ranging_fit.cc,
// "Subset first"). The result must be the optimum of Eq. 6 on all samples, not
// the subset's: the undamped Newton step of the full problem at the fit is
// below a micrometre (the subset's optimum is centimetres away at 4 ns noise:
// sigma_xy ~ 4 ns / (2/c) / sqrt(512) ~ 3 cm). 3,000 and 10,000 samples, so
// the subset strides 5 and 19; about 30 ms under load 12.
TEST(FitApLocation, SubsetFirstEndsAtTheOptimumOnAllSamples) {
  for (const int n : {3000, 10000}) {
    SCOPED_TRACE(n);
    const Samples s = Draw(61, kBox, n, 17.0, 9.0, 10100.0, 4.0);
    ApFitOptions o = Options(kBox);
    o.starts = 4;
    const ApFit fit = FitApLocation(s.x, s.y, s.t, s.rssi, o);
    ASSERT_EQ(fit.status, FitStatus::kConverged);
    const NormalEquations<3> ne =
        ApFitNormalEquations(s.x, s.y, s.t, fit.x_m, fit.y_m, fit.offset_ns, o.slope_ns_per_m);
    const Eigen::Matrix3d h =
        Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(ne.hessian.data());
    const Eigen::Vector3d step = h.ldlt().solve(Eigen::Vector3d(ne.jtr[0], ne.jtr[1], ne.jtr[2]));
    EXPECT_LT(std::abs(step[0]), 1e-6);
    EXPECT_LT(std::abs(step[1]), 1e-6);
    EXPECT_LT(std::abs(step[2]), 1e-5);
    // And the subset alone (every 5th sample, below 2,048: no subset stage) is
    // measurably elsewhere, so the check above can tell the two apart.
    Samples sub;
    for (size_t i = 0; i < s.x.size(); i += 5) {
      sub.x.push_back(s.x[i]);
      sub.y.push_back(s.y[i]);
      sub.t.push_back(s.t[i]);
      sub.rssi.push_back(s.rssi[i]);
    }
    const ApFit coarse = FitApLocation(sub.x, sub.y, sub.t, sub.rssi, o);
    EXPECT_GT(std::hypot(coarse.x_m - fit.x_m, coarse.y_m - fit.y_m), 1e-4);
  }
}

// The covariance sigma^2 (J^T J)^-1 predicts the scatter: over 300 seeds the
// true (x, y, c) falls inside the 95% ellipsoid (chi-square, 3 dof: 7.815) with
// rate 0.95 +- 3.2 binomial standard errors (SE = sqrt(.95 * .05 / 300) = 0.0126).
TEST(FitApLocation, CovarianceEllipseCoversTheTruthAt95Percent) {
  const int seeds = 300;
  int inside = 0;
  for (int seed = 0; seed < seeds; ++seed) {
    RandomStream r(static_cast<uint64_t>(seed), EntityKind::kAp, 1, Purpose::kApPlacement);
    const double ax = r.Uniform(5, 35), ay = r.Uniform(5, 20), ac = r.Uniform(9000, 11000);
    const Samples s = Draw(static_cast<uint64_t>(seed), kBox, 300, ax, ay, ac, 3.0);
    const ApFit fit = FitApLocation(s.x, s.y, s.t, s.rssi, Options(kBox));
    ASSERT_EQ(fit.status, FitStatus::kConverged);
    Eigen::Matrix3d cov;
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) cov(i, j) = fit.covariance[i * 3 + j];
    }
    const Eigen::Vector3d e(fit.x_m - ax, fit.y_m - ay, fit.offset_ns - ac);
    const double chi2 = e.dot(cov.ldlt().solve(e));
    inside += chi2 <= 7.815;
  }
  const double rate = static_cast<double>(inside) / seeds;
  RecordProperty("coverage_permille", static_cast<int>(1000 * rate));
  EXPECT_GE(rate, 0.95 - 3.2 * 0.0126);
  EXPECT_LE(rate, 0.95 + 3.2 * 0.0126);
}

TEST(FitApLocation, ApOutsideTheOutlineIsClampedToTheBox) {
  // True AP 5 m left of the outline: the bounded optimum lies on x = min.x.
  const Samples s = Draw(2, kBox, 300, -5.0, 12.0, 10000.0, 0.0);
  const ApFit fit = FitApLocation(s.x, s.y, s.t, s.rssi, Options(kBox));
  EXPECT_EQ(fit.status, FitStatus::kConverged);
  EXPECT_EQ(fit.x_m, kBox.min.x);
  EXPECT_GE(fit.y_m, kBox.min.y);
  EXPECT_LE(fit.y_m, kBox.max.y);
  EXPECT_GE(fit.offset_ns, 8000.0);
  EXPECT_LE(fit.offset_ns, 12000.0);
}

TEST(FitApLocation, OffsetOutsideItsRangeIsClamped) {
  const Samples s = Draw(3, kBox, 300, 20.0, 12.0, 7000.0, 0.0);
  const ApFit fit = FitApLocation(s.x, s.y, s.t, s.rssi, Options(kBox));
  EXPECT_EQ(fit.status, FitStatus::kConverged);
  EXPECT_EQ(fit.offset_ns, 8000.0);
}

TEST(FitApLocation, OffsetRangeIsAParameterSoFtmDataWorks) {
  // FTM reports nearly offset-free RTTs: c ~ 50 ns is outside [8, 12] us.
  const Samples s = Draw(4, kBox, 300, 22.0, 9.0, 50.0, 0.0);
  ApFitOptions o = Options(kBox);
  o.offset_min_ns = -100.0;
  o.offset_max_ns = 500.0;
  const ApFit fit = FitApLocation(s.x, s.y, s.t, s.rssi, o);
  ASSERT_EQ(fit.status, FitStatus::kConverged);
  EXPECT_NEAR(fit.x_m, 22.0, 1e-6);
  EXPECT_NEAR(fit.y_m, 9.0, 1e-6);
  EXPECT_NEAR(fit.offset_ns, 50.0, 1e-5);
}

TEST(FitApLocation, TooFewSamplesAndDegenerateGeometryHaveZeroCoordinates) {
  const Samples few = Draw(5, kBox, 9, 20.0, 12.0, 10000.0, 0.0);
  const ApFit a = FitApLocation(few.x, few.y, few.t, few.rssi, Options(kBox));  // min_samples 10
  EXPECT_EQ(a.status, FitStatus::kTooFewSamples);
  EXPECT_EQ(a.samples, 9);
  EXPECT_EQ(a.x_m, 0.0);
  // Samples within a 0.5 m square: spread < min_spread_m = 1 m.
  Samples tight = Draw(6, Rect{{10, 10}, {10.5, 10.5}}, 200, 20.0, 12.0, 10000.0, 1.0);
  const ApFit b = FitApLocation(tight.x, tight.y, tight.t, tight.rssi, Options(kBox));
  EXPECT_EQ(b.status, FitStatus::kDegenerateGeometry);
  EXPECT_EQ(b.x_m, 0.0);
  EXPECT_EQ(b.y_m, 0.0);
  EXPECT_EQ(b.offset_ns, 0.0);
  for (double c : b.covariance) EXPECT_EQ(c, 0.0);
}

TEST(FitApLocation, RobustLossesMatchSquaredWithoutOutliersAndResistThem) {
  Samples s = Draw(9, kBox, 400, 15.0, 10.0, 10000.0, 3.0);
  ApFitOptions o = Options(kBox);
  const ApFit sq = FitApLocation(s.x, s.y, s.t, s.rssi, o);
  o.loss = Loss::kHuber;
  o.loss_scale_ns = 1e6;  // scale far above every residual: identical to squared
  const ApFit hub = FitApLocation(s.x, s.y, s.t, s.rssi, o);
  EXPECT_NEAR(hub.x_m, sq.x_m, 1e-6);
  EXPECT_NEAR(hub.offset_ns, sq.offset_ns, 1e-5);
  // 25% of samples get a +150 ns NLOS-like excess (22 m of range). The squared
  // fit is pulled by metres; Cauchy at 10 ns treats them as outliers and stays
  // within 5 predicted standard errors of the truth.
  RandomStream r(10, EntityKind::kRun, 0, Purpose::kEstimator);
  for (double& t : s.t) {
    if (r.Bernoulli(0.25)) t += 150.0;
  }
  o.loss = Loss::kSquared;
  const ApFit bad = FitApLocation(s.x, s.y, s.t, s.rssi, o);
  o.loss = Loss::kCauchy;
  o.loss_scale_ns = 10.0;
  const ApFit robust = FitApLocation(s.x, s.y, s.t, s.rssi, o);
  ASSERT_EQ(robust.status, FitStatus::kConverged);
  const double se = std::sqrt(sq.covariance[0] + sq.covariance[4]);
  EXPECT_LT(std::hypot(robust.x_m - 15.0, robust.y_m - 10.0), 5.0 * se);
  EXPECT_GT(std::hypot(bad.x_m - 15.0, bad.y_m - 10.0) + std::abs(bad.offset_ns - 10000.0),
            50.0 * se);
}

TEST(FitApSlope, RecoversPerApSlopeAndClamps) {
  const double alpha = 1.37 * kTwoOverC_ns_per_m;
  const Samples s = Draw(11, kBox, 300, 12.0, 8.0, 9500.0, 0.0, alpha);
  EXPECT_NEAR(FitApSlope(s.x, s.y, s.t, 12.0, 8.0, 9500.0, 0.0, 100.0), alpha, 1e-9);
  EXPECT_EQ(FitApSlope(s.x, s.y, s.t, 12.0, 8.0, 9500.0, 0.0, 8.0), 8.0);
  EXPECT_EQ(FitApSlope(s.x, s.y, s.t, 12.0, 8.0, 9500.0, 10.0, 20.0), 10.0);
  // No sample away from the AP: the naive slope.
  const std::vector<double> x{12.0}, y{8.0}, t{9500.0};
  EXPECT_EQ(FitApSlope(x, y, t, 12.0, 8.0, 9500.0, 0.0, 100.0), kTwoOverC_ns_per_m);
}

std::vector<ClientAp> Heard(double x, double y, const std::vector<Vec2>& aps) {
  std::vector<ClientAp> out;
  for (size_t j = 0; j < aps.size(); ++j) {
    const double alpha = kTwoOverC_ns_per_m * (1.0 + 0.1 * static_cast<double>(j));
    const double c = 9000.0 + 100.0 * static_cast<double>(j);
    out.push_back({aps[j].x, aps[j].y, c, alpha,
                   PredictRttNs(PlanarDistanceM(x, y, aps[j].x, aps[j].y), c, alpha)});
  }
  return out;
}

TEST(FitClientPosition, RecoversNoiseFreeFixAndReportsFailures) {
  ClientFitOptions o;
  o.bounds = kBox;
  const std::vector<Vec2> aps{{3, 3}, {37, 4}, {20, 22}, {30, 15}};
  const auto heard = Heard(11.5, 7.25, aps);
  const ClientPosition p = FitClientPosition(heard, o);
  ASSERT_EQ(p.status, FitStatus::kConverged);
  EXPECT_NEAR(p.x_m, 11.5, 1e-6);
  EXPECT_NEAR(p.y_m, 7.25, 1e-6);

  const ClientPosition two = FitClientPosition(std::span(heard).first(2), o);
  EXPECT_EQ(two.status, FitStatus::kTooFewAps);
  EXPECT_EQ(two.x_m, 0.0);

  // Three collinear APs and the client on their line: the y direction is
  // unobservable to first order, the 2x2 normal matrix is singular.
  const auto line = Heard(12.0, 5.0, {{2, 5}, {20, 5}, {35, 5}});
  const ClientPosition deg = FitClientPosition(line, o);
  EXPECT_EQ(deg.status, FitStatus::kDegenerateGeometry);
  EXPECT_EQ(deg.x_m, 0.0);
  EXPECT_EQ(deg.y_m, 0.0);
}

TEST(FitClientPosition, StaysInsideTheBox) {
  ClientFitOptions o;
  o.bounds = kBox;
  const auto heard = Heard(45.0, 12.0, {{3, 3}, {37, 4}, {20, 22}});  // client outside
  const ClientPosition p = FitClientPosition(heard, o);
  EXPECT_EQ(p.status, FitStatus::kConverged);
  EXPECT_EQ(p.x_m, kBox.max.x);
  EXPECT_GE(p.y_m, kBox.min.y);
  EXPECT_LE(p.y_m, kBox.max.y);
}

// ---- Inconsistent data: the iteration limit must not discard a usable minimum.

// The Eq. 8 cost on a fine grid over `box` (spacing h), refined by a second
// grid of spacing h / 50 around the best node: the brute-force least-squares
// minimum, to compare the LM result against.
struct GridMin {
  double x, y, cost;
};
double ClientCost(const std::vector<ClientAp>& aps, double x, double y) {
  double c = 0.0;
  for (const ClientAp& a : aps) {
    const double r = a.rtt_ns - PredictRttNs(PlanarDistanceM(x, y, a.x_m, a.y_m), a.offset_ns,
                                             a.slope_ns_per_m);
    c += r * r;
  }
  return c;
}
GridMin BruteForceClient(const std::vector<ClientAp>& aps, const Rect& box, double h) {
  GridMin best{0, 0, std::numeric_limits<double>::infinity()};
  auto scan = [&](double x0, double x1, double y0, double y1, double step) {
    for (double x = x0; x <= x1 + 1e-12; x += step) {
      for (double y = y0; y <= y1 + 1e-12; y += step) {
        const double c = ClientCost(aps, x, y);
        if (c < best.cost) best = {x, y, c};
      }
    }
  };
  scan(box.min.x, box.max.x, box.min.y, box.max.y, h);
  scan(std::max(best.x - h, box.min.x), std::min(best.x + h, box.max.x),
       std::max(best.y - h, box.min.y), std::min(best.y + h, box.max.y), h / 50.0);
  return best;
}

// The AP map of paper run D2 (seed 3), rounded: seven APs whose positions are
// metres off and whose offsets carry the NLOS bias of the map fit. Readings
// are set per test below.
std::vector<ClientAp> InconsistentSevenAps() {
  return {
      {14.978937, 70.033240, 9571.1077, 7.2625029, 0.0},
      {16.138025, 49.786588, 10137.4802, 7.1285361, 0.0},
      {11.383972, 43.590131, 9786.5604, 7.0666910, 0.0},
      {9.848971, 11.784854, 10529.8105, 6.9086625, 0.0},
      {11.830200, 32.893636, 10184.6248, 7.0836580, 0.0},
      {18.748215, 37.614058, 9953.7992, 7.0805241, 0.0},
      {17.102445, 32.555651, 9967.0581, 7.1794170, 0.0},
  };
}

TEST(FitClientPosition, InconsistentRangesConvergeToTheLeastSquaresMinimum) {
  const Rect box{{0.0, 0.0}, {30.24, 78.45}};
  ClientFitOptions o;
  o.bounds = box;
  // Random clients; each reading is computed from a true AP 0-3 m per axis
  // away from the mapped one, with an NLOS-like excess of 20-45 ns and
  // +-10 ns of noise, so no position fits all readings. Whatever the LM
  // needs to get there, it must end at the least-squares minimum.
  RandomStream r(31, EntityKind::kRun, 0, Purpose::kEstimator);
  int checked = 0;
  for (int trial = 0; trial < 40; ++trial) {
    std::vector<ClientAp> aps = InconsistentSevenAps();
    const double cx = r.Uniform(2.0, 28.0), cy = r.Uniform(5.0, 75.0);
    for (ClientAp& a : aps) {
      // The truth is 1-4 m away from the mapped AP: the map error of the paper runs.
      const double d = PlanarDistanceM(cx, cy, a.x_m + r.Uniform(-3, 3), a.y_m + r.Uniform(-3, 3));
      a.rtt_ns = PredictRttNs(d, a.offset_ns, kTwoOverC_ns_per_m) + r.Uniform(20.0, 45.0) +
                 r.Uniform(-10.0, 10.0);
    }
    const ClientPosition p = FitClientPosition(aps, o);
    ASSERT_EQ(p.status, FitStatus::kConverged) << "trial " << trial;
    const GridMin g = BruteForceClient(aps, box, 0.25);
    // The LM's minimum is at least as good as the refined grid's (grid spacing
    // 5 mm: its own cost excess is at most ~ H h^2 ~ 1e-2 ns^2) and lies at
    // the same place: within one refined cell plus the grid's own error.
    const double lm_cost = ClientCost(aps, p.x_m, p.y_m);
    EXPECT_LE(lm_cost, g.cost + 1e-9 * g.cost) << "trial " << trial;
    EXPECT_LT(std::hypot(p.x_m - g.x, p.y_m - g.y), 0.02) << "trial " << trial;
    ++checked;
  }
  EXPECT_EQ(checked, 40);
}

TEST(FitClientPosition, OneIterationLimitIsJudgedByFirstOrderConditions) {
  // Noise-free readings from a client at (12, 30): the starting grid's best
  // cell is within one cell; with max_iterations = 1 the iterate is not yet at
  // the minimum, so it must be reported kNoConvergence (a truly failed fit),
  // and with the default limit the same data converge.
  const Rect box{{0.0, 0.0}, {30.24, 78.45}};
  std::vector<ClientAp> aps = InconsistentSevenAps();
  for (ClientAp& a : aps) {
    a.rtt_ns = PredictRttNs(PlanarDistanceM(12.0, 30.0, a.x_m, a.y_m), a.offset_ns, a.slope_ns_per_m) + 30.0;
  }
  ClientFitOptions o;
  o.bounds = box;
  o.max_iterations = 1;
  o.starts = 1;
  const ClientPosition one = FitClientPosition(aps, o);
  EXPECT_EQ(one.status, FitStatus::kNoConvergence);
  EXPECT_EQ(one.termination, LmTermination::kIterationLimit);
  o.max_iterations = 50;
  const ClientPosition full = FitClientPosition(aps, o);
  ASSERT_EQ(full.status, FitStatus::kConverged);
  EXPECT_LT(full.iterations, 20);  // quadratic convergence with the full Hessian
  const GridMin g = BruteForceClient(aps, box, 0.25);
  EXPECT_LT(std::hypot(full.x_m - g.x, full.y_m - g.y), 0.02);
}

TEST(FitClientPosition, MinimumAtAnApPositionIsAKinkAndConverges) {
  // Test point 7 of the same run: the reading of AP 2 is 30 ns below its
  // offset (t_j < c_j), so the cost is a cone with its apex on AP 2 and the
  // least-squares minimum sits exactly there, where no smooth method
  // converges. The subgradient test accepts the apex.
  const Rect box{{0.0, 0.0}, {30.24, 78.45}};
  std::vector<ClientAp> aps = InconsistentSevenAps();
  for (ClientAp& a : aps) {
    a.rtt_ns = PredictRttNs(PlanarDistanceM(11.0, 44.0, a.x_m, a.y_m), a.offset_ns, a.slope_ns_per_m);
  }
  aps[2].rtt_ns = aps[2].offset_ns - 30.0;
  ClientFitOptions o;
  o.bounds = box;
  const ClientPosition p = FitClientPosition(aps, o);
  ASSERT_EQ(p.status, FitStatus::kConverged);
  EXPECT_EQ(p.termination, LmTermination::kKink);
  EXPECT_DOUBLE_EQ(p.x_m, aps[2].x_m);
  EXPECT_DOUBLE_EQ(p.y_m, aps[2].y_m);
  const GridMin g = BruteForceClient(aps, box, 0.25);
  EXPECT_LE(ClientCost(aps, p.x_m, p.y_m), g.cost);
  // Without the short reading, the smooth minimum is the true position.
  aps[2].rtt_ns = PredictRttNs(PlanarDistanceM(11.0, 44.0, aps[2].x_m, aps[2].y_m),
                               aps[2].offset_ns, aps[2].slope_ns_per_m);
  const ClientPosition q = FitClientPosition(aps, o);
  ASSERT_EQ(q.status, FitStatus::kConverged);
  EXPECT_NE(q.termination, LmTermination::kKink);
  EXPECT_NEAR(q.x_m, 11.0, 1e-6);
  EXPECT_NEAR(q.y_m, 44.0, 1e-6);
}

// The AP fit on inconsistent data, in the geometry of the paper runs that
// failed before the fix (29 of 410 APs, each with 5k-19k samples, reported
// no_convergence): the crowd walks a corridor (samples on a line, 0.5 m
// across), the AP sits in a room 1.5-9.5 m off it, and every RTT carries an
// NLOS excess of 0.3 x 2d/c plus 20 ns of noise, so Eq. 6 (slope 2/c) cannot
// fit and the residuals are tens of ns. Across the corridor the Gauss-Newton
// matrix is weak and the neglected curvature sum r_i d^2 f_i strong: the old
// LM oscillated across the minimum and hit its 50 iterations. The result must
// be the least-squares minimum: compared with a brute-force grid over (x, y)
// with c in closed form (the profile of the cost over c).
TEST(FitApLocation, InconsistentCorridorDataConvergeToTheLeastSquaresMinimum) {
  const Rect box{{0.0, 0.0}, {40.0, 25.0}};
  RandomStream r(41, EntityKind::kRun, 0, Purpose::kEstimator);
  for (int trial = 0; trial < 12; ++trial) {
    const double ax = r.Uniform(5, 35), ay = r.Uniform(14, 22);
    Samples s;
    for (int i = 0; i < 1000; ++i) {
      const double x = r.Uniform(0.0, 40.0), y = 12.5 + r.Normal(0.0, 0.5);
      const double d = PlanarDistanceM(x, y, ax, ay);
      s.x.push_back(x);
      s.y.push_back(y);
      s.t.push_back(PredictRttNs(d, 10000.0, 1.3 * kTwoOverC_ns_per_m) + r.Normal(0.0, 20.0));
      s.rssi.push_back(-40.0 - 20.0 * std::log10(std::max(d, 1.0)));
    }
    ApFitOptions o = Options(box);
    o.min_spread_m = 0.25;  // a 0.5 m line: the spread gate would stop it before the fit
    const ApFit fit = FitApLocation(s.x, s.y, s.t, s.rssi, o);
    ASSERT_EQ(fit.status, FitStatus::kConverged) << "trial " << trial;
    auto cost = [&](double x, double y) {  // profile over c (closed form, clamped)
      double s1 = 0;
      for (size_t i = 0; i < s.x.size(); ++i) {
        s1 += s.t[i] - kTwoOverC_ns_per_m * PlanarDistanceM(s.x[i], s.y[i], x, y);
      }
      const double c = std::clamp(s1 / static_cast<double>(s.x.size()), 8000.0, 12000.0);
      double sum = 0;
      for (size_t i = 0; i < s.x.size(); ++i) {
        const double res = s.t[i] - PredictRttNs(PlanarDistanceM(s.x[i], s.y[i], x, y), c);
        sum += res * res;
      }
      return sum;
    };
    double bx = 0, by = 0, bc = std::numeric_limits<double>::infinity();
    for (double x = 0; x <= 40.0; x += 1.0) {
      for (double y = 0; y <= 25.0; y += 1.0) {
        const double c = cost(x, y);
        if (c < bc) bc = c, bx = x, by = y;
      }
    }
    const double x0 = bx, y0 = by;  // refine: 4 cm over +-1 m
    for (double x = x0 - 1.0; x <= x0 + 1.0 + 1e-12; x += 0.04) {
      for (double y = y0 - 1.0; y <= y0 + 1.0 + 1e-12; y += 0.04) {
        const double c = cost(x, y);
        if (c < bc) bc = c, bx = x, by = y;
      }
    }
    // No grid node is better than the LM optimum, and the two coincide within
    // the refined cell (the minimum is elongated along the corridor: a 4 cm
    // cell plus the cost's flatness along it).
    EXPECT_LE(cost(fit.x_m, fit.y_m), bc * (1.0 + 1e-12)) << "trial " << trial;
    EXPECT_LT(std::hypot(fit.x_m - bx, fit.y_m - by), 0.1) << "trial " << trial;
  }
}

// Test points of the paper run D2 (seed 3) that the old LM reported
// no_convergence although they have 5-7 APs: the AP map that run estimated and
// the median RTT of each AP at the point (quantised to the 25/6 ns counter).
// Each must now converge to the brute-force least-squares minimum.
TEST(FitClientPosition, RecordedNoConvergencePointsNowConverge) {
  const Rect box{{0.0, 0.0}, {30.24, 78.45}};
  const std::vector<ClientAp> map = {
      {14.978936995649796, 70.033240250335595, 9571.1076912980734, 7.2625028536490817, 0.0},
      {16.138024672067058, 49.786588279414794, 10137.480215019186, 7.1285361052062219, 0.0},
      {11.383971827407217, 43.5901307784995, 9786.5603912742881, 7.0666910012084925, 0.0},
      {9.8489707021130091, 11.784854040942019, 10529.810496979415, 6.9086625101795489, 0.0},
      {11.830199746318455, 32.89363555422208, 10184.624754229821, 7.0836580476741293, 0.0},
      {18.748215432441437, 37.61405759403484, 9953.7991720667251, 7.0805241339528564, 0.0},
      {17.102444675959436, 32.555651249965166, 9967.0580668534403, 7.1794170399571984, 0.0},
  };
  constexpr double kNone = -1.0;
  const std::vector<std::vector<double>> readings = {
      {9895.833333333334, 10291.666666666666, 9900.0, 10629.166666666666, 10216.666666666666,
       10025.0, 9987.5},
      {9662.5, 10179.166666666666, 9816.666666666666, kNone, 10320.833333333334,
       10083.333333333334, 10116.666666666666},
      {kNone, 10212.5, 9762.5, kNone, 10212.5, 10064.583333333332, 10058.333333333334},
      {9779.166666666666, 10187.5, 9750.0, 10775.0, 10216.666666666666, 10033.333333333334,
       10050.0},
      {kNone, kNone, 10025.0, 10495.833333333334, 10312.5, 10187.5, 10137.5},
  };
  ClientFitOptions o;
  o.bounds = box;
  for (size_t p = 0; p < readings.size(); ++p) {
    std::vector<ClientAp> aps;
    for (size_t j = 0; j < map.size(); ++j) {
      if (readings[p][j] == kNone) continue;
      ClientAp a = map[j];
      a.rtt_ns = readings[p][j];
      aps.push_back(a);
    }
    const ClientPosition fix = FitClientPosition(aps, o);
    ASSERT_EQ(fix.status, FitStatus::kConverged) << "point " << p;
    const GridMin g = BruteForceClient(aps, box, 0.25);
    EXPECT_LE(ClientCost(aps, fix.x_m, fix.y_m), g.cost * (1.0 + 1e-12)) << "point " << p;
    EXPECT_LT(std::hypot(fix.x_m - g.x, fix.y_m - g.y), 0.02) << "point " << p;
  }
}
}  // namespace
}  // namespace peeploc::est
