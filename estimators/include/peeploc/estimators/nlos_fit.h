// The fits of the NLOS-aware estimator `peeploc_nlos` (docs/estimators.md,
// "peeploc_nlos"), exposed so that tests can check them piece by piece and
// benchmarks can time them.
//
// Model of one reading of AP j at planar distance d (issue 15, docs/nlos-model.md):
//
//   t = c_j + alpha_j d + e + x,   e ~ N(0, sigma_j^2),   x ~ Exp(mean mu_j) >= 0
//
// so the residual r = t - c_j - alpha_j d has the exponentially modified
// Gaussian (EMG) density
//
//   f(r) = (1 / mu) exp(sigma^2 / (2 mu^2) - r / mu) Phi(r / sigma - sigma / mu)
//
// (Grushka 1972). c_j is the line-of-sight floor of the readings (the mode of
// the Gaussian part), mu_j the mean NLOS excess above it. The density is
// log-concave in r, so each reading's negative log-likelihood is a convex,
// one-sided loss: quadratic for early readings (r << 0, which no excess can
// explain), linear with slope 1 / mu for late ones (r >> sigma).
//
//   AP fit:     max over (x_j, y_j, c_j, alpha_j, sigma_j, mu_j) of sum_i log f(r_i),
//               (x, y) in the box, c in the offset bounds, alpha in the slope
//               clamps, sigma >= sigma floor, mu in [mu_min, mu_max]
//   Client fix: max over p of sum over every reading k at the point of
//               log f_j(k)(t_k - c_j - alpha_j ||p - a_j||), p in the box
//
// ExcessModel::kNone drops x (mu = 0): the AP fit is then the 4-parameter
// least-squares fit of (x, y, c, alpha) and the fix is Gaussian least squares
// over the readings (the ablation switch).
//
// Both are bounded Levenberg-Marquardt / Newton iterations (lm_solver.h) on the
// exact Hessian of the negative log-likelihood where it is positive definite.
// Elsewhere the client fix steps on the Gauss-Newton-like matrix, the AP fit on
// the Hessian shifted to positive definite (lm_solver.h, ShiftedHessian): its
// Gauss-Newton / BHHH fallback leaves out the coupling of c and mu and crawled
// in the Gaussian limit mu << sigma (noise-free, quantised crowds).
#pragma once

#include <array>
#include <cstdint>
#include <span>

#include "peeploc/core/units.h"
#include "peeploc/estimators/estimator.h"
#include "peeploc/estimators/ranging_fit.h"

namespace peeploc::est {

enum class ExcessModel : uint8_t { kExponential, kNone };

// log f(r) of the EMG above and its first and second derivatives with respect
// to (r, sigma, mu). Stable for any z = r / sigma - sigma / mu: log Phi(z) and
// the Mills ratio phi / Phi from Cody's rational approximations of the scaled
// erfcx (< 1e-14 relative against erfc), whose asymptotic form gives
// z + phi / Phi without cancellation for z < -4 sqrt 2, so that no underflow
// or cancellation reaches the derivatives.
struct EmgTerms {
  double log_f = 0.0;
  double d_r = 0.0, d_s = 0.0, d_m = 0.0;
  double d_rr = 0.0, d_rs = 0.0, d_rm = 0.0, d_ss = 0.0, d_sm = 0.0, d_mm = 0.0;
};
EmgTerms EmgLogDensity(double r_ns, double sigma_ns, double mean_ns);

struct NlosFitOptions {
  // Box, offset bounds, Eq. 6 start grid and starts, min samples and spread,
  // iteration limit. `loss` is ignored (the likelihood is the loss).
  ApFitOptions ap;
  double slope_min_ns_per_m = 0.5 * kTwoOverC_ns_per_m;  // the clamps of Eq. 7
  double slope_max_ns_per_m = 5.0 * kTwoOverC_ns_per_m;
  double sigma_floor_ns = 1.0;     // the likelihood is unbounded as sigma -> 0
  double sigma_max_ns = 1000.0;
  // mu -> 0 is the Gaussian limit, where the likelihood is flat in mu and its
  // terms cancel (sigma / mu large): below ~0.1 ns a fit creeping to the bound
  // on Gaussian data ends no_convergence (measured at 0.01 ns).
  double excess_mean_min_ns = 0.1;
  double excess_mean_max_ns = 500.0;
  ExcessModel excess = ExcessModel::kExponential;
  // The starts run on a strided subset of about this many readings (when the
  // AP has at least twice as many), then their optima are polished on all
  // samples; <= 0: the starts run on all samples. Only the cost changes: the
  // polish converges to the full likelihood's optimum (benchmarks.md; 1000
  // until session 10: 250 also puts a 1k-sample AP's starts on a subset).
  int start_samples = 250;
};

inline constexpr int kNlosApParams = 6;  // (x, y, c, alpha, sigma, mu)

struct NlosApFit {
  double x_m = 0.0, y_m = 0.0, offset_ns = 0.0, slope_ns_per_m = kTwoOverC_ns_per_m;
  double sigma_ns = 0.0, excess_mean_ns = 0.0;  // mu = 0 with ExcessModel::kNone
  // Covariance of (x, y, c, alpha, sigma, mu), row-major: the inverse observed
  // information (Hessian of the negative log-likelihood) at the optimum, over
  // the parameters not held at a bound (the others' rows and columns are 0).
  // kNone: sigma^2 (J^T J)^-1 of the least-squares fit over (x, y, c, alpha).
  std::array<double, kNlosApParams * kNlosApParams> covariance{};
  double neg_log_likelihood = 0.0;  // kNone: n/2 log(2 pi sigma^2) + n/2 with sigma^2 = RSS/n
  int32_t samples = 0;
  int32_t iterations = 0;
  FitStatus status = FitStatus::kTooFewSamples;
  LmTermination termination = LmTermination::kIterationLimit;
};

// One AP's samples (non-finite ones ignored, as in FitApLocation). Starts: the
// Eq. 6 fit (FitApLocation, itself multi-start) with alpha = 2/c and with the
// Eq. 7 slope there, (sigma, mu, c) by the EMG's method of moments on its
// residuals; the best likelihood wins. Failed fits have zero values.
//
// `weights` (optional, one per sample, >= 0): the likelihood maximized is
// sum_i w_i log f(r_i) (a weighted likelihood; the builder's walk weights,
// docs/estimators.md). Integer weights fit as if each reading were repeated
// w_i times, and the covariance is the inverse Hessian of that weighted NLL,
// so weights should sum to the sample count. Empty, or excess = none: all 1.
NlosApFit FitApNlos(std::span<const double> x_m, std::span<const double> y_m,
                    std::span<const double> rtt_ns, std::span<const double> rssi_dbm,
                    const NlosFitOptions& options, FitWorkspace* workspace = nullptr,
                    std::span<const double> weights = {});

// Negative log-likelihood and its gradient / Hessian over (x, y, c, alpha,
// sigma, mu), as the solver builds them (for the derivative tests), with
// FitApNlos's optional per-sample weights. Row-major.
struct NlosApModel {
  double neg_log_likelihood = 0.0;
  std::array<double, kNlosApParams> gradient{};
  std::array<double, kNlosApParams * kNlosApParams> hessian{};
};
NlosApModel NlosApNegLogLikelihood(std::span<const double> x_m, std::span<const double> y_m,
                                   std::span<const double> rtt_ns,
                                   const std::array<double, kNlosApParams>& theta,
                                   std::span<const double> weights = {});

// One reading at a test point against its AP's fitted parameters (RTT already
// corrected for the client's device offset). excess_mean_ns <= 0: Gaussian.
struct NlosReading {
  int32_t ap = 0;  // for counting distinct APs
  double x_m = 0.0, y_m = 0.0;
  double offset_ns = 0.0, slope_ns_per_m = kTwoOverC_ns_per_m;
  double sigma_ns = 1.0, excess_mean_ns = 0.0;
  double rtt_ns = 0.0;
};

struct NlosClientFit {
  double x_m = 0.0, y_m = 0.0;
  std::array<double, 4> covariance{};  // inverse observed information; 0 at a kink
  FitStatus status = FitStatus::kTooFewAps;
  int32_t iterations = 0;
  LmTermination termination = LmTermination::kIterationLimit;
};

// Needs readings of >= 3 distinct APs (else kTooFewAps). Starts as in
// FitClientPosition (grid minima of the cost, a range-weighted AP centroid);
// every AP position in the box is also a candidate (the cost has a cone there),
// accepted by the subgradient test, with termination kKink.
NlosClientFit FitClientNlos(std::span<const NlosReading> readings,
                            const ClientFitOptions& options);

}  // namespace peeploc::est
