// The Cramér-Rao lower bound (CRLB) of the positions a run estimates, from the
// truth: one yardstick per scenario, the same for every estimator
// (docs/crlb.md has the model, what is known and unknown, and the formulas).
//
// A reading of AP j at phone position p (rtt_ns, the simulator's model of
// docs/nlos-model.md) is
//
//   t = mu_j(p) + n,   mu_j(p) = PredictRttNs(s_j(p), t_proc_j + t_client)
//                               + E_nlos(path_j(p), rssi)             (Eq. 1 + excess)
//   n = N(0, sigma^2 + jitter_j^2) + B Exp(m_out) + dithered quantisation (q = 25/6 ns)
//
// with s_j the 3-D slant range. The deterministic excess (walls, multipath,
// low RSSI at the reading's observed RSSI) is known; the walls crossed are held
// fixed around p (they are piecewise constant in p), so the multipath term's
// proportionality to s_j enters the gradient. The random parts enter through
// the Fisher information I(mu) of one reading about its mean (ReadingFisherInfo,
// numeric: no closed form with outliers and quantisation). Then
//
//   client:  J = sum_readings I(mu_r) g_r g_r^T,  g_r = d mu / d p     (Patwari et al. 2005, Eq. 10)
//   AP j:    theta = (x_j, y_j, c_j, alpha_j), h_i = (-g_i, 1, s_i),
//            J = sum_crowd_rows h_i h_i^T / (1 / I(mu_i) + |g_i|^2 sigma_p,i^2)
//            (the crowd position's error, a prior N(0, sigma_p^2 I) per row,
//             marginalised in closed form)
//   crlb_m = sqrt(trace of the 2x2 position block of J^-1).
#pragma once

#include <Eigen/Core>

#include "peeploc/analysis/efficiency.h"
#include "peeploc/analysis/report.h"
#include "peeploc/core/dataset.h"
#include "peeploc/core/status.h"
#include "peeploc/sim/scenario.h"

namespace peeploc::eval {

// The random part of one reading (ns).
struct ReadingNoise {
  double sigma_ns = 0.0;          // Gaussian timing noise (noise and jitter in quadrature)
  double outlier_fraction = 0.0;  // Bernoulli share of one-sided exponential outliers
  double outlier_scale_ns = 0.0;  // their mean
  double quantum_ns = 0.0;        // counter quantum with a uniform random phase; 0: none
};

// Gaussian noise is floored at this (a noiseless continuous reading would
// have infinite information; docs/crlb.md).
inline constexpr double kMinTimingSigmaNs = 1e-3;

// Fisher information (1/ns^2) of one reading about its mean mean_ns:
//   I = sum_k (d P_k / d mu)^2 / P_k        (quantised: P_k = P(t = k q))
//   I = integral f'(y)^2 / f(y) dy          (quantum_ns = 0)
// computed numerically (Gauss-Legendre on the noise CDF); with quantisation it
// depends on the phase of mean_ns modulo q.
double ReadingFisherInfo(const ReadingNoise& noise, double mean_ns);
// The same averaged over the phase (the information of a reading whose mean
// is not known modulo q), from the tables of ReadingFisherInfoTabulated.
double MeanReadingFisherInfo(const ReadingNoise& noise);
// ReadingFisherInfo from a per-noise table over 64 phases, linearly
// interpolated (cached, thread-safe): what ComputeCrlb uses per reading.
double ReadingFisherInfoTabulated(const ReadingNoise& noise, double mean_ns);

// sqrt(trace(J^-1)) of a 2x2 information matrix; NaN when J is singular.
double PositionBoundM(const Eigen::Matrix2d& information);
// sqrt(trace of the (0..1, 0..1) block of J^-1) of a 4x4 information matrix
// over (x, y, offset, slope); NaN when J is singular.
double PositionBoundM(const Eigen::Matrix4d& information);

struct CrlbOptions {
  bool grid = true;           // also the grid of CrlbBounds::grid
  double grid_step_m = 1.0;   // widened so that the grid has at most 100 x 100 cells
};

// The bounds of one simulated run: per test point and per AP, and the grid.
// Empty (basis "") when the dataset has no complete truth (every AP's
// position, height and t_proc, the test points' and crowd rows' positions).
// Errors only for tables that are not aligned.
Result<analysis::CrlbBounds> ComputeCrlb(const sim::Scenario& scenario, const Dataset& dataset,
                                         const CrlbOptions& options = {});

}  // namespace peeploc::eval

namespace peeploc::eval {

// Recorded data (docs/crlb.md, "Recorded data"): the same client and AP
// bounds with the noise fitted on the test readings at their known positions
// (per AP, sigma = 1.4826 x the median absolute deviation of each reading from
// its (point, AP) group's median; Gaussian, no quantisation, no NLOS model:
// slope 2/c), basis "fitted". Needs every AP's position and the test points'
// positions (points without one get NaN); the AP bound also the crowd rows'
// true positions. Empty when they are missing or there are < 10 deviations.
Result<analysis::CrlbBounds> ComputeFittedCrlb(const Dataset& dataset);

// The bounds of a run: from the truth with `scenario` when the caller
// simulated the dataset, else with the scenario a simulated dataset carries
// in /meta (scenario_text), else (recorded data) ComputeFittedCrlb. Sets
// errors->crlb (empty where no bound applies).
Status AttachCrlb(const sim::Scenario* scenario, const Dataset& dataset, analysis::RunErrors* errors);

}  // namespace peeploc::eval
