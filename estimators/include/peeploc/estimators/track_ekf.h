// The extended Kalman filter of the `ekf` tracker (docs/tracking.md), exposed
// for its tests and its benchmark.
//
// State s = (x, y, vx, vy) without PDR; (x, y, b, k) with PDR: metres, metres
// per second, and the PDR's heading bias b (rad) and step-scale error k.
// Motion, with PDR (the phone's own step estimates, as the crowd's, mobility.h,
// whose errors are a per-walk heading bias and step scale):
//   (x, y) += (1 + k) R(b) u,  u the PDR displacement since the last prediction,
//   Q = (pdr_sigma_frac |u| + pdr_sigma_floor_m)^2 I on (x, y), a slow random
//   walk on b and k (per metre walked).
// Motion without PDR (constant velocity, white acceleration of sigma_a):
//   F = [I dt I; 0 I],  Q = sigma_a^2 [dt^3/3 I, dt^2/2 I; dt^2/2 I, dt I].
// Measurement: one aggregated RTT z_j of AP j, device offset removed, with the
// map's Eq. 7 model  h_j(s) = c_j + alpha_j d_j(x, y)  (planar d, as Eq. 8),
// variance R; the residual and its Jacobian are the locator's
// (ClientResidualAndJacobian, ranging_fit.h).
// NLOS (one-sided positive excess, docs/nlos-model.md) is handled by a
// heavy-tailed likelihood or a gate on the normalized innovation
// nu / sqrt(S):  huber  R inflated by |nu / sqrt(S)| / k beyond k (the Huber
// M-estimate as an iteratively reweighted update);  gate  the reading is
// dropped beyond sqrt(gate_chi2);  one_sided  Huber on z > 0 only (NLOS only
// lengthens a path);  none  the plain EKF.
#pragma once

#include <Eigen/Core>

#include "peeploc/estimators/ranging_fit.h"

namespace peeploc::est {

enum class NlosHandling : uint8_t { kNone, kHuber, kOneSided, kGate };

struct EkfOptions {
  double pdr_sigma_frac = 0.02;
  double pdr_sigma_floor_m = 0.02;
  double accel_sigma_mps2 = 0.5;
  NlosHandling nlos = NlosHandling::kHuber;
  double huber_k = 1.0;
  double gate_chi2 = 9.0;
  double bias_walk_rad2_per_m = 1e-6;  // heading-bias drift (PDR mode)
  double scale_walk_per_m = 1e-6;      // step-scale drift (PDR mode)
};

class RangingEkf {
 public:
  explicit RangingEkf(const EkfOptions& options = {}) : options_(options) {}

  // Starts at `position` with sigma_m per axis; velocity 0 with sigma_v per
  // axis (0 on PDR).
  void Init(double x_m, double y_m, double sigma_m, double sigma_v_mps);
  bool initialized() const { return initialized_; }
  // PDR mode: (vx, vy) become the PDR's heading bias b (rad) and step-scale
  // error s, estimated with these priors (0: not estimated, the default).
  void SetPdrBiasPrior(double heading_sigma_rad, double scale_sigma);
  // (x, y) += (1 + s) R(b) (dx, dy) with the PDR process noise.
  void PredictPdr(double dx_m, double dy_m);
  // Constant velocity over dt_s.
  void PredictCv(double dt_s);
  // One measurement z_ns (ap.rtt_ns, offsets as in ClientAp) with variance
  // r_ns2. Returns false when the gate dropped it.
  bool Update(const ClientAp& ap, double r_ns2);

  const Eigen::Vector4d& state() const { return s_; }
  const Eigen::Matrix4d& covariance() const { return p_; }

 private:
  EkfOptions options_;
  bool initialized_ = false;
  Eigen::Vector4d s_ = Eigen::Vector4d::Zero();
  Eigen::Matrix4d p_ = Eigen::Matrix4d::Zero();
};

}  // namespace peeploc::est
