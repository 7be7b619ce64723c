// The fits of PeepLoc's ranging pipeline (paper Sections 4.2-4.3), exposed so
// that tests can check them piece by piece and benchmarks can time them.
//
// All three fit the one model of core/ranging_model.h:
//
//   t_i = alpha * || p_i - a || + c                         (ns; m; ns/m)
//
//   AP discovery, Eq. 6:  min over a = (x, y), c of  sum_i rho(t_i - (2/c_light ||p_i - a|| + c))
//                         with a in the building box and c in [c_min, c_max]
//   Per-AP slope, Eq. 7:  alpha_j = sum_i d_i (t_i - c_j) / sum_i d_i^2   (a_j, c_j fixed)
//   Client fix,   Eq. 8:  min over p of  sum_j (t_j - (alpha_j ||p - a_j|| + c_j))^2,  p in the box
//
// The AP and client fits are bounded Levenberg-Marquardt iterations on 3x3 and
// 2x2 normal equations (Eigen), with the box enforced by projection and an
// active set (a parameter at a bound whose gradient points outward is frozen
// for that step). Starts come from a coarse grid (local minima of the cost,
// with c in closed form for the AP fit) plus a weighted centroid. Robust losses
// enter through IRLS weights.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "peeploc/core/geometry.h"
#include "peeploc/core/units.h"
#include "peeploc/estimators/estimator.h"

namespace peeploc::est {

enum class Loss : uint8_t { kSquared, kHuber, kCauchy };

// Why a bounded Levenberg-Marquardt refinement stopped (docs/estimators.md,
// "Termination"). kGradient, kStep and kCost are convergence; kIterationLimit
// and kNoDescent are convergence only if the first-order test at the usable
// tolerance holds at the last iterate (the fit's status says which). kKink: the
// client fit's minimum is a non-smooth minimum at an AP position (see
// FitClientPosition).
enum class LmTermination : uint8_t {
  kGradient = 0,        // projected gradient is zero (stationary, or a KKT point on the box)
  kStep = 1,            // the undamped (or accepted) step is below the step tolerance
  kCost = 2,            // Newton decrement / accepted decrease below the cost tolerance
  kIterationLimit = 3,  // max_iterations reached
  kNoDescent = 4,       // no damping gives a decrease
  kKink = 5,            // client fit: optimum at an AP position (subgradient test)
};

struct ApFitOptions {
  Rect bounds;                   // search box for (x, y): the building outline (+ margin)
  double offset_min_ns = 8000.0; // c in [8, 12] us (paper Section 4.2, 802.11 SIFS-based turn-around)
  double offset_max_ns = 12000.0;
  double slope_ns_per_m = kTwoOverC_ns_per_m;  // Eq. 6 uses 2 / c_light
  double grid_cell_m = 2.0;      // start grid cell size ...
  int max_grid_cells = 1024;     // ... enlarged so that at most this many cells are evaluated
  int grid_samples = 256;        // samples (strided subset) used for the grid cost
  int starts = 3;                // grid local minima refined (plus the RSSI-weighted centroid)
  int max_iterations = 50;
  Loss loss = Loss::kSquared;
  double loss_scale_ns = 10.0;   // Huber/Cauchy scale
  int min_samples = 10;          // fewer -> kTooFewSamples
  double min_spread_m = 1.0;     // sqrt of the smaller eigenvalue of the sample covariance
};

struct ApFit {
  double x_m = 0.0, y_m = 0.0, offset_ns = 0.0;
  std::array<double, 9> covariance{};  // (x, y, c), row-major
  double rms_ns = 0.0;                 // sqrt(RSS / n) at the optimum
  int32_t samples = 0;
  int32_t iterations = 0;              // LM iterations of the winning start
  FitStatus status = FitStatus::kTooFewSamples;
  LmTermination termination = LmTermination::kIterationLimit;  // of the winning start
};

// Reusable scratch space, so repeated fits do not allocate.
struct FitWorkspace {
  std::vector<double> grid_cost;
  std::vector<double> x, y, t, w;  // filtered samples
  std::vector<double> gx, gy, gt;  // the start grid's strided subset, contiguous (t - t[0])
};

// AP discovery (Eq. 6) on one AP's samples. Samples with a non-finite position
// or RTT are ignored; a non-finite RSSI gets zero weight in the start centroid.
// `rssi_dbm` may be empty. Failed fits have zero coordinates and covariance.
ApFit FitApLocation(std::span<const double> x_m, std::span<const double> y_m,
                    std::span<const double> rtt_ns, std::span<const double> rssi_dbm,
                    const ApFitOptions& options, FitWorkspace* workspace = nullptr);

// Eq. 7: least-squares slope through the origin of (t_i - c) against d_i with the
// AP fixed at (ap_x_m, ap_y_m, offset_ns), clamped to [slope_min, slope_max].
// Returns 2/c_light (clamped) when no sample has d_i > 0. Non-finite samples are ignored.
double FitApSlope(std::span<const double> x_m, std::span<const double> y_m,
                  std::span<const double> rtt_ns, double ap_x_m, double ap_y_m,
                  double offset_ns, double slope_min_ns_per_m, double slope_max_ns_per_m);

// One AP as the client fit sees it, with the client's aggregated RTT to it
// (already corrected for the client's device offset).
struct ClientAp {
  double x_m = 0.0, y_m = 0.0;
  double offset_ns = 0.0;
  double slope_ns_per_m = kTwoOverC_ns_per_m;
  double rtt_ns = 0.0;
};

struct ClientFitOptions {
  Rect bounds;
  int grid_cells = 100;  // start grid (about sqrt x sqrt cells over the box)
  int starts = 2;        // grid local minima refined (plus the range-weighted centroid)
  int max_iterations = 50;
};

struct ClientPosition {
  double x_m = 0.0, y_m = 0.0;
  FitStatus status = FitStatus::kTooFewAps;
  int32_t iterations = 0;
  LmTermination termination = LmTermination::kIterationLimit;  // of the winning candidate
};

// Eq. 8. Needs >= 3 APs (else kTooFewAps); kDegenerateGeometry when the 2x2
// normal matrix at the optimum is singular. Failed fixes have zero coordinates.
// The cost has a kink (a cone) at every AP position: when a reading is shorter
// than the AP's offset allows near it (t_j < c_j + alpha_j d), the least-squares
// minimum can sit exactly on the AP, where no smooth method converges. Every AP
// position inside the box is therefore also a candidate, accepted when the
// subgradient condition holds there (the other APs' pull, |sum_k J_k r_k|, is at
// most alpha_j |t_j - c_j| with t_j < c_j), with termination kKink.
ClientPosition FitClientPosition(std::span<const ClientAp> aps, const ClientFitOptions& options);

// Residual r = t - PredictRttNs(||p - a||, c, alpha) of one AP-discovery sample
// and the Jacobian of the *prediction* with respect to (a_x, a_y, c). At d = 0
// the distance gradient is taken as 0.
void ApResidualAndJacobian(double sample_x_m, double sample_y_m, double rtt_ns,
                           double ap_x_m, double ap_y_m, double offset_ns,
                           double slope_ns_per_m, double* residual, double jacobian[3]);

// Residual of one client reading and the Jacobian of the prediction with
// respect to the client position (x, y).
void ClientResidualAndJacobian(const ClientAp& ap, double x_m, double y_m,
                               double* residual, double jacobian[2]);

// The model the Levenberg-Marquardt solver builds at one iterate, computed by
// the solver's own problem code (ranging_fit.cc), exposed so that the
// derivative tests check what the solver runs: the cost, J^T W J and J^T W r
// (J the Jacobian of the prediction, r = observation - prediction, so
// J^T W r = -gradient(cost) / 2) and the exact Hessian of cost / 2 (for the
// robust losses with rho''/2, not the IRLS weight, in its J^T J term; Huber's
// rho'' jumps at |r| = scale). Row-major.
template <int N>
struct NormalEquations {
  double cost = 0.0;
  std::array<double, N * N> jtj{};
  std::array<double, N> jtr{};
  std::array<double, N * N> hessian{};
};
// Eq. 6 over one AP's samples at theta = (ap_x_m, ap_y_m, offset_ns).
NormalEquations<3> ApFitNormalEquations(std::span<const double> x_m, std::span<const double> y_m,
                                        std::span<const double> rtt_ns, double ap_x_m,
                                        double ap_y_m, double offset_ns, double slope_ns_per_m,
                                        Loss loss = Loss::kSquared, double loss_scale = 1.0);
// Eq. 8 over the APs heard at one test point, at the client position (x, y).
NormalEquations<2> ClientFitNormalEquations(std::span<const ClientAp> aps, double x_m,
                                            double y_m);

}  // namespace peeploc::est
