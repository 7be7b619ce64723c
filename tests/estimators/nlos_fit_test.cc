// Unit tests of peeploc_nlos's fits (nlos_fit.h): the EMG log density and its
// derivatives, the AP likelihood's gradient and Hessian, recovery on data drawn
// from the model itself within tolerances from the fit's own covariance, the
// excess=none ablation against an independent 4-parameter least-squares fit,
// and the client fix.
#include "peeploc/estimators/nlos_fit.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <span>
#include <vector>

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include "peeploc/core/random.h"
#include "peeploc/core/ranging_model.h"
#include "peeploc/estimators/registry.h"
#include "synthetic.h"

namespace peeploc::est {
namespace {

const Rect kBox{{0.0, 0.0}, {40.0, 25.0}};

struct Samples {
  std::vector<double> x, y, t, rssi;
};

// n crowd samples uniform over the box from t = c + alpha d + N(0, sigma^2) + Exp(mu)
// (mu = 0: no excess).
Samples Draw(uint64_t seed, int n, double ax, double ay, double c, double alpha, double sigma,
             double mu) {
  RandomStream r(seed, EntityKind::kAp, 0, Purpose::kRanging);
  Samples s;
  for (int i = 0; i < n; ++i) {
    const double x = r.Uniform(kBox.min.x, kBox.max.x), y = r.Uniform(kBox.min.y, kBox.max.y);
    const double d = PlanarDistanceM(x, y, ax, ay);
    double t = c + alpha * d + r.Normal(0.0, sigma);
    if (mu > 0.0) t += -mu * std::log(1.0 - r.Uniform(0.0, 1.0));
    s.x.push_back(x);
    s.y.push_back(y);
    s.t.push_back(t);
    s.rssi.push_back(-40.0 - 20.0 * std::log10(std::max(d, 1.0)));
  }
  return s;
}

NlosFitOptions Options() {
  NlosFitOptions o;
  o.ap.bounds = kBox;
  return o;
}

// Central differences of log f in (r, sigma, mu) against the analytic
// derivatives, over z = r / sigma - sigma / mu from +8 to about -90 (both
// branches of log Phi, and across the switch at z = -5).
TEST(EmgLogDensity, DerivativesMatchCentralDifferences) {
  const double sigmas[] = {0.5, 1.0, 3.0};
  const double mus[] = {0.05, 0.5, 2.0, 20.0};
  for (double s : sigmas) {
    for (double m : mus) {
      // sigma / mu <= 20: beyond it the central differences of the mu
      // derivatives lose more than 1e-5 to rounding (terms ~ sigma^2 / mu^3).
      if (s / m > 20.0) continue;
      for (double r = -30.0; r <= 60.0; r += 1.7) {
        const EmgTerms e = EmgLogDensity(r, s, m);
        ASSERT_TRUE(std::isfinite(e.log_f)) << r << " " << s << " " << m;
        // Steps relative to each variable's scale (mu = 0.05 varies on 1e-2):
        // truncation ~ (h / scale)^2 = 1e-12, rounding ~ eps |f| / h.
        const double hr = 1e-5 * s, hs = 1e-5 * s, hm = 1e-5 * m;
        auto f = [&](double dr, double ds, double dm) { return EmgLogDensity(r + dr, s + ds, m + dm); };
        const EmgTerms rp = f(hr, 0, 0), rm = f(-hr, 0, 0), sp = f(0, hs, 0), sm = f(0, -hs, 0),
                       mp = f(0, 0, hm), mm = f(0, 0, -hm);
        auto near = [&](double analytic, double numeric, const char* what) {
          EXPECT_NEAR(analytic, numeric, 1e-5 * (1.0 + std::abs(numeric)))
              << what << " r=" << r << " sigma=" << s << " mu=" << m;
        };
        near(e.d_r, (rp.log_f - rm.log_f) / (2 * hr), "r");
        near(e.d_s, (sp.log_f - sm.log_f) / (2 * hs), "s");
        near(e.d_m, (mp.log_f - mm.log_f) / (2 * hm), "m");
        near(e.d_rr, (rp.d_r - rm.d_r) / (2 * hr), "rr");
        near(e.d_rs, (sp.d_r - sm.d_r) / (2 * hs), "rs");
        near(e.d_rm, (mp.d_r - mm.d_r) / (2 * hm), "rm");
        near(e.d_ss, (sp.d_s - sm.d_s) / (2 * hs), "ss");
        near(e.d_sm, (mp.d_s - mm.d_s) / (2 * hm), "sm");
        near(e.d_mm, (mp.d_m - mm.d_m) / (2 * hm), "mm");
        // Log-concave in r: each reading's loss is convex.
        EXPECT_LE(e.d_rr, 0.0);
      }
    }
  }
}

// The density integrates to 1 and has mean mu (the excess) and variance
// sigma^2 + mu^2; log Phi's branches (nlos_fit.cc: z >= 0; erfcx's intervals
// for z < 0, which meet at w = -z / sqrt 2 = 0.5 and 4) join continuously.
TEST(EmgLogDensity, IsTheConvolutionDensity) {
  for (const double mu : {0.3, 2.0, 15.0}) {
    const double sigma = 1.5, dr = 1e-3;
    double mass = 0.0, mean = 0.0, second = 0.0;
    for (double r = -20.0; r < 40.0 * mu + 20.0; r += dr) {
      const double f = std::exp(EmgLogDensity(r, sigma, mu).log_f) * dr;
      mass += f;
      mean += r * f;
      second += r * r * f;
    }
    EXPECT_NEAR(mass, 1.0, 1e-6) << mu;
    EXPECT_NEAR(mean, mu, 1e-5 * (1.0 + mu)) << mu;
    EXPECT_NEAR(second - mean * mean, sigma * sigma + mu * mu, 1e-4 * (1.0 + mu * mu)) << mu;
  }
  // z = r / sigma - sigma / mu = r - 5 for sigma = 1, mu = 0.2: the branches
  // switch at z = 0, -0.5 sqrt 2 and -4 sqrt 2.
  for (const double z_edge : {0.0, -0.5 * std::sqrt(2.0), -4.0 * std::sqrt(2.0)}) {
    const double r = z_edge + 5.0;
    const EmgTerms below = EmgLogDensity(r - 1e-9, 1.0, 0.2), above = EmgLogDensity(r + 1e-9, 1.0, 0.2);
    // The two sides differ by the derivative times the 2e-9 step in r.
    EXPECT_NEAR(below.log_f, above.log_f, 2e-9 * std::abs(above.d_r) + 1e-13) << z_edge;
    EXPECT_NEAR(below.d_r, above.d_r, 2e-9 * std::abs(above.d_rr) + 1e-13) << z_edge;
    EXPECT_NEAR(below.d_mm, above.d_mm, 2e-9 * 1e3 + 1e-12 * std::abs(above.d_mm)) << z_edge;
  }
}

// log Phi by Cody's erfcx (nlos_fit.cc) against the C library's erfc in long
// double, over every branch (w = -z / sqrt 2 below 0.5, on [0.5, 4], above 4;
// z >= 0 below and above u = 0.5) down to z = -37, where Phi is 1e-300: with
// mu >> sigma the EMG density is Phi(r / sigma) / mu up to terms computed
// exactly here, so log Phi(z) = log f + log mu - sigma^2 / (2 mu^2) + r / mu
// at z = r / sigma - sigma / mu.
// Cody's approximations are good to ~1e-16 relative; the bound 1e-14 relative
// (plus 1e-14 absolute near log Phi = 0) allows for the few roundings around it.
TEST(EmgLogDensity, LogPhiMatchesTheErrorFunction) {
  const double sigma = 1.0, mu = 1e8;
  for (double r = -37.0; r <= 9.0; r += 0.0137) {
    const double log_f = EmgLogDensity(r, sigma, mu).log_f;
    const double log_phi = log_f + std::log(mu) - 0.5 / (mu * mu) + r / mu;
    const long double z = static_cast<long double>(r) / sigma - static_cast<long double>(sigma) / mu;
    const long double ref = std::log(0.5L * std::erfc(-z / std::sqrt(2.0L)));
    EXPECT_NEAR(log_phi, static_cast<double>(ref), 1e-14 * std::abs(static_cast<double>(ref)) + 2e-14)
        << "z=" << z;
  }
}

// Central differences of the NLL and of its gradient against the solver's
// gradient and Hessian at `th` (with FitApNlos's optional weights).
void ExpectDerivativesMatch(const Samples& s, const std::array<double, 6>& th,
                            std::span<const double> w) {
  const NlosApModel m = NlosApNegLogLikelihood(s.x, s.y, s.t, th, w);
  for (int k = 0; k < 6; ++k) {
    std::array<double, 6> p = th, q = th;
    const double h = 1e-5 * (1.0 + std::abs(th[k]) * (k == 2 ? 1e-3 : 1.0));
    p[k] += h;
    q[k] -= h;
    const NlosApModel mp = NlosApNegLogLikelihood(s.x, s.y, s.t, p, w);
    const NlosApModel mq = NlosApNegLogLikelihood(s.x, s.y, s.t, q, w);
    const double g = (mp.neg_log_likelihood - mq.neg_log_likelihood) / (2 * h);
    EXPECT_NEAR(m.gradient[k], g, 1e-5 * (1.0 + std::abs(g))) << "k=" << k;
    for (int row = 0; row < 6; ++row) {
      const double numeric = (mp.gradient[row] - mq.gradient[row]) / (2 * h);
      EXPECT_NEAR(m.hessian[row * 6 + k], numeric, 1e-5 * (1.0 + std::abs(numeric)))
          << "row=" << row << " k=" << k;
    }
  }
}

// An iterate off the optimum of an AP at (ax, ay) with offset c.
std::array<double, 6> OffOptimum(RandomStream& r, double ax, double ay, double c) {
  return {ax + r.Uniform(-2, 2), ay + r.Uniform(-2, 2), c + r.Uniform(-5, 5),
          r.Uniform(6.5, 9.0),   r.Uniform(1.0, 3.0),   r.Uniform(2.0, 10.0)};
}

// The solver's model of the AP likelihood: gradient and Hessian of the NLL
// over (x, y, c, alpha, sigma, mu) against central differences of the NLL and
// of the gradient, at iterates off the optimum.
TEST(FitApNlos, GradientAndHessianMatchCentralDifferences) {
  RandomStream r(29, EntityKind::kRun, 0, Purpose::kEstimator);
  for (int trial = 0; trial < 20; ++trial) {
    const double ax = r.Uniform(5, 35), ay = r.Uniform(5, 20), c = r.Uniform(9000, 11000);
    const Samples s = Draw(400 + trial, 40, ax, ay, c, 7.5, 1.5, 6.0);
    ExpectDerivativesMatch(s, OffOptimum(r, ax, ay, c), {});
  }
}

// The solver's pass runs two readings side by side (nlos_fit.cc, NlosLanes),
// with LogNormalCdf's branches as selects over the lanes. Its NLL and gradient
// must equal the per-reading sum of EmgLogDensity by the chain rule (the
// scalar reference, independent of the lanes) to rounding, on readings whose
// z = r / sigma - sigma / mu covers every branch: w = -z / sqrt 2 above 4, in
// [0.5, 4] and below 0.5, and z >= 0 below and above u = 0.5; an odd count
// (the one-lane tail) and one reading at the AP (d = 0: the distance gradient
// is 0 there), with and without weights.
TEST(FitApNlos, LanePassEqualsThePerReadingSumOnEveryBranch) {
  const std::array<double, kNlosApParams> theta = {12.0, 7.0, 10000.0, 7.0, 2.0, 5.0};
  const double sigma = theta[4], mu = theta[5];
  std::vector<double> x, y, t, w;
  std::vector<double> zs;
  for (double z = -14.0; z <= 7.0; z += 0.37) zs.push_back(z);  // 57 readings: odd
  for (size_t i = 0; i < zs.size(); ++i) {
    const double ang = 0.7 * static_cast<double>(i);
    const double d = i == 5 ? 0.0 : 1.0 + 0.4 * static_cast<double>(i);
    x.push_back(theta[0] + d * std::cos(ang));
    y.push_back(theta[1] + d * std::sin(ang));
    // r = sigma (z + sigma / mu)
    t.push_back(theta[2] + theta[3] * d + sigma * (zs[i] + sigma / mu));
    w.push_back(0.5 + 0.03 * static_cast<double>(i));
  }
  ASSERT_EQ(zs.size() % 2, 1u);
  for (const bool weighted : {false, true}) {
    double nll = 0.0;
    std::array<double, kNlosApParams> grad{};
    for (size_t i = 0; i < x.size(); ++i) {
      const double dx = theta[0] - x[i], dy = theta[1] - y[i];
      const double d = std::sqrt(dx * dx + dy * dy);
      const double r = t[i] - theta[2] - theta[3] * d;
      const EmgTerms e = EmgLogDensity(r, sigma, mu);
      const double wi = weighted ? w[i] : 1.0;
      const double ux = d > 1e-9 ? dx / d : 0.0, uy = d > 1e-9 ? dy / d : 0.0;
      const double g[4] = {-theta[3] * ux, -theta[3] * uy, -1.0, -d};  // dr / d(x, y, c, alpha)
      nll -= wi * e.log_f;
      for (int a = 0; a < 4; ++a) grad[a] -= wi * e.d_r * g[a];
      grad[4] -= wi * e.d_s;
      grad[5] -= wi * e.d_m;
    }
    const NlosApModel m =
        NlosApNegLogLikelihood(x, y, t, theta, weighted ? std::span<const double>(w)
                                                        : std::span<const double>());
    EXPECT_NEAR(m.neg_log_likelihood, nll, 1e-12 * std::abs(nll)) << "weighted " << weighted;
    double scale = 0.0;
    for (const double g : grad) scale = std::max(scale, std::abs(g));
    for (int a = 0; a < kNlosApParams; ++a) {
      EXPECT_NEAR(m.gradient[a], grad[a], 1e-11 * scale) << "component " << a << ", weighted " << weighted;
    }
  }
}

// Data drawn from the model itself: every parameter within 4.5 standard
// errors of the fit's own covariance (the inverse observed information), over
// several seeds and a slope above 2/c; 54 comparisons at 4.5 sd fail by
// chance with probability < 4e-4.
TEST(FitApNlos, RecoversItsOwnModelWithinTheCovariance) {
  const double truth[6] = {14.0, 9.0, 10000.0, 1.3 * kTwoOverC_ns_per_m, 2.0, 8.0};
  for (uint64_t seed = 1; seed <= 9; ++seed) {
    const Samples s = Draw(seed, 3000, truth[0], truth[1], truth[2], truth[3], truth[4], truth[5]);
    const NlosApFit fit = FitApNlos(s.x, s.y, s.t, s.rssi, Options());
    ASSERT_EQ(fit.status, FitStatus::kConverged) << seed;
    const double got[6] = {fit.x_m,          fit.y_m,  fit.offset_ns, fit.slope_ns_per_m,
                           fit.sigma_ns,     fit.excess_mean_ns};
    for (int k = 0; k < 6; ++k) {
      const double sd = std::sqrt(fit.covariance[k * 6 + k]);
      ASSERT_GT(sd, 0.0) << k;
      EXPECT_LT(std::abs(got[k] - truth[k]), 4.5 * sd) << "seed " << seed << " k=" << k;
    }
    // The covariance is the NLL Hessian's inverse: symmetric positive definite.
    Eigen::Matrix<double, 6, 6> cov;
    for (int a = 0; a < 36; ++a) cov(a / 6, a % 6) = fit.covariance[a];
    EXPECT_LT((cov - cov.transpose()).norm(), 1e-9 * cov.norm());
    using Mat6 = Eigen::Matrix<double, 6, 6>;
    EXPECT_GT(Eigen::SelfAdjointEigenSolver<Mat6>(cov).eigenvalues()[0], 0.0);
  }
}

// Noise at the sigma floor (1 ns) with a small excess: sigma lands on its
// floor and the AP is placed to < 1 cm with 20000 samples (covariance-predicted
// position sd ~ 2 mm).
TEST(FitApNlos, NoiseAtTheSigmaFloorPlacesTheApWithinACentimetre) {
  const Samples s = Draw(77, 20000, 21.0, 13.0, 9500.0, kTwoOverC_ns_per_m, 1.0, 0.5);
  NlosFitOptions o = Options();
  o.sigma_floor_ns = 1.0;
  const NlosApFit fit = FitApNlos(s.x, s.y, s.t, s.rssi, o);
  ASSERT_EQ(fit.status, FitStatus::kConverged);
  EXPECT_LT(std::hypot(fit.x_m - 21.0, fit.y_m - 13.0), 0.01);
  EXPECT_GE(fit.sigma_ns, 1.0);
  EXPECT_LT(std::sqrt(fit.covariance[0] + fit.covariance[7]), 0.004);
}

// Noise-free readings: sigma on its floor, mu on its lower bound, the AP exact.
TEST(FitApNlos, NoiseFreeReadingsAreExact) {
  const Samples s = Draw(5, 300, 12.0, 7.0, 10000.0, 1.2 * kTwoOverC_ns_per_m, 0.0, 0.0);
  const NlosApFit fit = FitApNlos(s.x, s.y, s.t, s.rssi, Options());
  ASSERT_EQ(fit.status, FitStatus::kConverged) << static_cast<int>(fit.termination) << " it " << fit.iterations << " " << fit.x_m << " " << fit.y_m << " " << fit.offset_ns << " " << fit.slope_ns_per_m << " " << fit.sigma_ns << " " << fit.excess_mean_ns;
  EXPECT_LT(std::hypot(fit.x_m - 12.0, fit.y_m - 7.0), 1e-6);
  EXPECT_NEAR(fit.slope_ns_per_m, 1.2 * kTwoOverC_ns_per_m, 1e-7);
  EXPECT_NEAR(fit.sigma_ns, Options().sigma_floor_ns, 1e-12);
  EXPECT_NEAR(fit.excess_mean_ns, Options().excess_mean_min_ns, 1e-12);
}

// The EMG's Gaussian limit, mu << sigma, with sigma at its floor: what a
// noise-free simulated crowd gives (the error-budget study `ideal`: no timing
// noise, no NLOS, exact positions; the RTT's dithered quantisation to the
// 25/6 ns grid leaves an unskewed error of sd ~1.7 ns, and the fitted mu was
// 0.1-0.3 ns). There the likelihood is nearly flat along c + mu = const and
// its Hessian indefinite around the subset optimum; stepping on the solver's
// block-diagonal fallback instead of the shifted Hessian crawled across that
// valley and ended 2 of 9 APs of `ideal`'s floorplan A (seed 1) at the
// iteration limit (no_convergence), and 9 of 40 model draws of 6000 readings
// at sigma 1.7 ns, mu 0.3 ns; this test's first seed fails the same way. Every AP must converge, to < 1 cm (the covariance puts the
// position sd at 2-3 mm here) and within 4.5 of its own standard deviations.
// ~0.15 s: 8 fits of 15000 readings, the count that the 1 cm needs.
TEST(FitApNlos, GaussianLimitAtTheSigmaFloorConvergesWithinACentimetre) {
  const double aps[4][2] = {{11.0, 8.0}, {21.0, 13.0}, {29.0, 17.0}, {14.0, 16.0}};
  int worst_iterations = 0;
  for (uint64_t seed = 1; seed <= 8; ++seed) {
    const double ax = aps[seed % 4][0], ay = aps[seed % 4][1];
    const double c = 9800.0 + 50.0 * static_cast<double>(seed);
    const Samples s = Draw(100 + seed, 15000, ax, ay, c, kTwoOverC_ns_per_m, 1.0, 0.3);
    const NlosApFit fit = FitApNlos(s.x, s.y, s.t, s.rssi, Options());
    ASSERT_EQ(fit.status, FitStatus::kConverged)
        << "seed " << seed << " termination " << static_cast<int>(fit.termination) << " after "
        << fit.iterations << " iterations";
    const double error_m = std::hypot(fit.x_m - ax, fit.y_m - ay);
    const double sd_m = std::sqrt(fit.covariance[0] + fit.covariance[7]);
    EXPECT_LT(error_m, 0.01) << "seed " << seed << " sd " << sd_m;
    EXPECT_LT(error_m, 4.5 * sd_m) << "seed " << seed;
    EXPECT_GE(fit.sigma_ns, Options().sigma_floor_ns);
    worst_iterations = std::max(worst_iterations, static_cast<int>(fit.iterations));
  }
  // Subset starts plus the polish, far from twice max_iterations (50 each),
  // which the crawl reached.
  EXPECT_LT(worst_iterations, 60);
}

// excess=none is the 4-parameter least-squares fit of (x, y, c, alpha): the
// same optimum as an independent Gauss-Newton on the same cost (Eigen, from
// the truth, unbounded), and its covariance sigma^2 (J^T J)^-1.
TEST(FitApNlos, ExcessNoneIsFourParameterLeastSquares) {
  const Samples s = Draw(13, 500, 17.0, 11.0, 10200.0, 1.15 * kTwoOverC_ns_per_m, 3.0, 6.0);
  NlosFitOptions o = Options();
  o.excess = ExcessModel::kNone;
  const NlosApFit fit = FitApNlos(s.x, s.y, s.t, s.rssi, o);
  ASSERT_EQ(fit.status, FitStatus::kConverged);
  EXPECT_EQ(fit.excess_mean_ns, 0.0);
  Eigen::Vector4d th(17.0, 11.0, 10200.0, 1.15 * kTwoOverC_ns_per_m);
  Eigen::Matrix4d jtj;
  double rss = 0.0;
  for (int it = 0; it < 30; ++it) {
    jtj.setZero();
    Eigen::Vector4d jtr = Eigen::Vector4d::Zero();
    rss = 0.0;
    for (size_t i = 0; i < s.x.size(); ++i) {
      const double dx = th[0] - s.x[i], dy = th[1] - s.y[i], d = std::hypot(dx, dy);
      const double r = s.t[i] - th[2] - th[3] * d;
      const Eigen::Vector4d j(th[3] * dx / d, th[3] * dy / d, 1.0, d);  // of the prediction
      jtj += j * j.transpose();
      jtr += j * r;
      rss += r * r;
    }
    th += jtj.ldlt().solve(jtr);
  }
  EXPECT_NEAR(fit.x_m, th[0], 1e-6);
  EXPECT_NEAR(fit.y_m, th[1], 1e-6);
  EXPECT_NEAR(fit.offset_ns, th[2], 1e-5);
  EXPECT_NEAR(fit.slope_ns_per_m, th[3], 1e-7);  // LM step tolerance 1e-10 (1 + |c|) via c
  const Eigen::Matrix4d cov = rss / static_cast<double>(s.x.size() - 4) * jtj.inverse();
  for (int a = 0; a < 4; ++a) {
    for (int b = 0; b < 4; ++b) {
      EXPECT_NEAR(fit.covariance[a * 6 + b], cov(a, b), 1e-6 * std::abs(cov(a, a))) << a << b;
    }
  }
  // Against the excess model on the same skewed data: the LS offset sits near
  // the mean (c + mu), the EMG's near the floor c.
  const NlosApFit emg = FitApNlos(s.x, s.y, s.t, s.rssi, Options());
  ASSERT_EQ(emg.status, FitStatus::kConverged);
  EXPECT_GT(fit.offset_ns - emg.offset_ns, 3.0);
}

// The starts on a strided subset (start_samples) change only the cost: the
// polish on all samples ends at the optimum the starts on all samples reach,
// to the solver's tolerance (step 1e-10 (1 + |theta|): the 1e-6 m and 1e-4 ns
// below are its usable tolerance), with the same likelihood and covariance.
// The polish takes its last Newton step (< 1e-2 standard errors) without a
// pass to verify it (lm_solver.h, DecrementFloor), so its covariance is the
// observed information one such step before the optimum: over 1e-2 sd the
// information of 4,000 readings changes by about 1e-2 / sqrt(4000) ~ 1.6e-4
// relative (observed: 3e-5 of the diagonal), hence the 2e-4 below; the
// point and the likelihood stay at the solver's tolerance.
TEST(FitApNlos, StartsOnASubsetReachTheFullDataOptimum) {
  const Samples s = Draw(31, 4000, 26.0, 8.0, 10300.0, 1.2 * kTwoOverC_ns_per_m, 3.0, 7.0);
  NlosFitOptions all = Options();
  all.start_samples = 0;
  NlosFitOptions sub = Options();
  sub.start_samples = 500;  // stride 8
  const NlosApFit a = FitApNlos(s.x, s.y, s.t, s.rssi, all);
  const NlosApFit b = FitApNlos(s.x, s.y, s.t, s.rssi, sub);
  ASSERT_EQ(a.status, FitStatus::kConverged);
  ASSERT_EQ(b.status, FitStatus::kConverged);
  EXPECT_NEAR(a.x_m, b.x_m, 1e-6);
  EXPECT_NEAR(a.y_m, b.y_m, 1e-6);
  EXPECT_NEAR(a.offset_ns, b.offset_ns, 1e-4);
  EXPECT_NEAR(a.slope_ns_per_m, b.slope_ns_per_m, 1e-7);  // as in ExcessNone: via c
  EXPECT_NEAR(a.sigma_ns, b.sigma_ns, 1e-6);
  EXPECT_NEAR(a.excess_mean_ns, b.excess_mean_ns, 1e-6);
  EXPECT_NEAR(a.neg_log_likelihood, b.neg_log_likelihood, 1e-8 * std::abs(a.neg_log_likelihood));
  for (int k = 0; k < 36; ++k) {
    EXPECT_NEAR(a.covariance[k], b.covariance[k], 2e-4 * std::abs(a.covariance[(k / 6) * 7])) << k;
  }
}

// The weighted likelihood sum_i w_i log f (FitApNlos's `weights`, the
// builder's walk weights): its gradient and Hessian against central
// differences, as in the unweighted test above.
TEST(FitApNlos, WeightedGradientAndHessianMatchCentralDifferences) {
  RandomStream r(41, EntityKind::kRun, 0, Purpose::kEstimator);
  for (int trial = 0; trial < 5; ++trial) {
    const double ax = r.Uniform(5, 35), ay = r.Uniform(5, 20), c = r.Uniform(9000, 11000);
    const Samples s = Draw(700 + trial, 40, ax, ay, c, 7.5, 1.5, 6.0);
    std::vector<double> w;
    for (size_t i = 0; i < s.x.size(); ++i) w.push_back(r.Uniform(0.2, 3.0));
    const std::array<double, 6> th = OffOptimum(r, ax, ay, c);
    const NlosApModel weighted = NlosApNegLogLikelihood(s.x, s.y, s.t, th, w);
    const NlosApModel plain = NlosApNegLogLikelihood(s.x, s.y, s.t, th);
    EXPECT_GT(std::abs(weighted.neg_log_likelihood - plain.neg_log_likelihood), 1.0);  // they act
    ExpectDerivativesMatch(s, th, w);
  }
}

// Integer weights fit as if each reading were repeated that many times: the
// same optimum, likelihood and covariance as the fit of the repeated rows
// (from different Eq. 6 starts, so to the solver's tolerance, as in
// StartsOnASubsetReachTheFullDataOptimum); and weights that differ from 1
// move the fit (by far more than that tolerance).
TEST(FitApNlos, IntegerWeightsEqualRepeatedReadings) {
  const Samples s = Draw(53, 500, 19.0, 12.0, 10100.0, 1.2 * kTwoOverC_ns_per_m, 3.0, 7.0);
  Samples rep;
  std::vector<double> w;
  for (size_t i = 0; i < s.x.size(); ++i) {
    const int copies = 1 + static_cast<int>(i % 3);  // 1, 2, 3
    w.push_back(copies);
    for (int c = 0; c < copies; ++c) {
      rep.x.push_back(s.x[i]);
      rep.y.push_back(s.y[i]);
      rep.t.push_back(s.t[i]);
      rep.rssi.push_back(s.rssi[i]);
    }
  }
  NlosFitOptions o = Options();
  o.start_samples = 0;  // both fits on all rows
  const NlosApFit weighted = FitApNlos(s.x, s.y, s.t, s.rssi, o, nullptr, w);
  const NlosApFit repeated = FitApNlos(rep.x, rep.y, rep.t, rep.rssi, o);
  const NlosApFit plain = FitApNlos(s.x, s.y, s.t, s.rssi, o);
  ASSERT_EQ(weighted.status, FitStatus::kConverged);
  ASSERT_EQ(repeated.status, FitStatus::kConverged);
  ASSERT_EQ(plain.status, FitStatus::kConverged);
  EXPECT_NEAR(weighted.x_m, repeated.x_m, 1e-6);
  EXPECT_NEAR(weighted.y_m, repeated.y_m, 1e-6);
  EXPECT_NEAR(weighted.offset_ns, repeated.offset_ns, 1e-4);
  EXPECT_NEAR(weighted.slope_ns_per_m, repeated.slope_ns_per_m, 1e-6);  // via c (1e-4 ns over ~20 m)
  EXPECT_NEAR(weighted.sigma_ns, repeated.sigma_ns, 1e-6);
  EXPECT_NEAR(weighted.excess_mean_ns, repeated.excess_mean_ns, 1e-6);
  EXPECT_NEAR(weighted.neg_log_likelihood, repeated.neg_log_likelihood,
              1e-8 * std::abs(repeated.neg_log_likelihood));
  for (int k = 0; k < 36; ++k) {
    EXPECT_NEAR(weighted.covariance[k], repeated.covariance[k],
                1e-5 * std::abs(repeated.covariance[(k / 6) * 7])) << k;
  }
  EXPECT_GT(std::hypot(weighted.x_m - plain.x_m, weighted.y_m - plain.y_m), 1e-3);
}

// The builder's walk weights (walk_weight_power p, ranging_estimators.cc):
// a reading weighs n^-p, n its AP's readings from its walk. With p = 1 every
// walk has the same say, so repeating one walk's rows three times leaves the
// map where it was; with p = 0 (the default) the repeated walk pulls it.
TEST(PeeplocNlosBuilder, WalkWeightsGiveEveryWalkTheSameSay) {
  testing::SyntheticSpec spec;
  spec.aps = 3;
  spec.samples_per_ap = 300;
  spec.test_points = 3;
  spec.crowd_devices = {0, 0, 0};  // three walks, rows round-robin
  spec.noise_ns = 3.0;
  const testing::Synthetic data = testing::MakeSynthetic(spec);
  Observations repeated = data.obs;
  CrowdTable& c = repeated.crowd;
  const size_t n = c.size();
  std::vector<size_t> walk0;  // walk 0's rows, twice more
  for (int copy = 0; copy < 2; ++copy) {
    for (size_t i = 0; i < n; ++i) {
      if (c.walk[i] == 0) walk0.push_back(i);
    }
  }
  auto append = [&](auto* column) {
    for (const size_t i : walk0) {
      const auto value = (*column)[i];
      column->push_back(value);
    }
  };
  for (std::vector<int64_t>* v : {&c.time_ns, &c.rtt_cycles}) append(v);
  for (std::vector<int32_t>* v : {&c.walk, &c.ap}) append(v);
  for (std::vector<double>* v : {&c.est_x_m, &c.est_y_m, &c.rtt_ns, &c.rssi_dbm}) append(v);
  Registry registry;
  RegisterBuiltinEstimators(registry);
  auto aps_of = [&](const std::string& power, const Observations& obs) {
    auto est = registry.Create("peeploc_nlos", {{"walk_weight_power", power}});
    EXPECT_TRUE(est.ok());
    auto out = est.value()->Run(obs, nullptr);
    EXPECT_TRUE(out.ok());
    return out.value().aps;
  };
  const auto once1 = aps_of("1", data.obs), thrice1 = aps_of("1", repeated);
  const auto once0 = aps_of("0", data.obs), thrice0 = aps_of("0", repeated);
  ASSERT_EQ(once1.size(), 3u);
  for (size_t j = 0; j < once1.size(); ++j) {
    SCOPED_TRACE(j);
    ASSERT_EQ(once1[j].status, FitStatus::kConverged);
    ASSERT_EQ(thrice1[j].status, FitStatus::kConverged);
    EXPECT_NEAR(once1[j].x_m, thrice1[j].x_m, 1e-5);  // the solver's tolerance (two starts)
    EXPECT_NEAR(once1[j].y_m, thrice1[j].y_m, 1e-5);
    EXPECT_GT(std::hypot(once0[j].x_m - thrice0[j].x_m, once0[j].y_m - thrice0[j].y_m), 1e-3);
    // Equal walks with the same count weigh 1 each: p = 1 is the plain fit here.
    EXPECT_NEAR(once1[j].x_m, once0[j].x_m, 1e-5);
  }
}

TEST(FitApNlos, TooFewSamplesAndDegenerateGeometry) {
  const Samples s = Draw(3, 9, 12.0, 7.0, 10000.0, kTwoOverC_ns_per_m, 1.0, 2.0);
  const NlosApFit a = FitApNlos(s.x, s.y, s.t, s.rssi, Options());
  EXPECT_EQ(a.status, FitStatus::kTooFewSamples);
  EXPECT_EQ(a.samples, 9);
  std::vector<double> x(50, 3.0), y(50, 4.0), t(50, 10000.0);
  const NlosApFit b = FitApNlos(x, y, t, {}, Options());
  EXPECT_EQ(b.status, FitStatus::kDegenerateGeometry);
  EXPECT_EQ(b.x_m, 0.0);
  for (double c : b.covariance) EXPECT_EQ(c, 0.0);
  // Enough rows for the Eq. 6 start on a subset (>= 2 start_samples): the
  // statuses are still those of all rows.
  std::vector<double> xl(3000, 3.0), yl(3000, 4.0), tl(3000, 10000.0);
  const NlosApFit c = FitApNlos(xl, yl, tl, {}, Options());
  EXPECT_EQ(c.status, FitStatus::kDegenerateGeometry);
  EXPECT_EQ(c.samples, 3000);
}

// The client fix on readings drawn from the model with known AP parameters:
// within 4.5 sd of its covariance (inverse observed information) over seeds,
// and the empirical error variance matches the covariance's trace within the
// sampling error of 200 fixes (chi-square: relative sd sqrt(2/200) = 10%, the
// bound 35% covers 3.5 sd plus the asymptotic approximation).
TEST(FitClientNlos, RecoversThePointAndItsCovarianceIsCalibrated) {
  const double ap[5][2] = {{2, 3}, {38, 2}, {37, 23}, {4, 22}, {20, 12}};
  ClientFitOptions o;
  o.bounds = kBox;
  double sum_sq = 0.0, sum_trace = 0.0;
  const int runs = 200;
  for (int run = 0; run < runs; ++run) {
    RandomStream r(1000 + run, EntityKind::kTestPoint, 0, Purpose::kRanging);
    const double qx = r.Uniform(8, 32), qy = r.Uniform(6, 19);
    std::vector<NlosReading> readings;
    for (int j = 0; j < 5; ++j) {
      const double sigma = 2.0, mu = 4.0 + j, alpha = (1.0 + 0.1 * j) * kTwoOverC_ns_per_m;
      for (int k = 0; k < 8; ++k) {
        const double d = PlanarDistanceM(qx, qy, ap[j][0], ap[j][1]);
        const double t = 9000.0 + alpha * d + r.Normal(0.0, sigma) - mu * std::log(1.0 - r.Uniform(0.0, 1.0));
        readings.push_back(NlosReading{j, ap[j][0], ap[j][1], 9000.0, alpha, sigma, mu, t});
      }
    }
    const NlosClientFit fix = FitClientNlos(readings, o);
    ASSERT_EQ(fix.status, FitStatus::kConverged) << run;
    const double ex = fix.x_m - qx, ey = fix.y_m - qy;
    EXPECT_LT(std::abs(ex), 4.5 * std::sqrt(fix.covariance[0])) << run;
    EXPECT_LT(std::abs(ey), 4.5 * std::sqrt(fix.covariance[3])) << run;
    sum_sq += ex * ex + ey * ey;
    sum_trace += fix.covariance[0] + fix.covariance[3];
  }
  EXPECT_NEAR(sum_sq / sum_trace, 1.0, 0.35);
}

TEST(FitClientNlos, NeedsThreeDistinctAps) {
  ClientFitOptions o;
  o.bounds = kBox;
  std::vector<NlosReading> readings;
  for (int k = 0; k < 10; ++k) {
    readings.push_back(NlosReading{k % 2, 5.0 + 20.0 * (k % 2), 5.0, 9000.0, kTwoOverC_ns_per_m,
                                   1.0, 2.0, 9100.0});
  }
  EXPECT_EQ(FitClientNlos(readings, o).status, FitStatus::kTooFewAps);
}

}  // namespace
}  // namespace peeploc::est
