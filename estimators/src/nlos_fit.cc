// The NLOS-aware fits of `peeploc_nlos` (nlos_fit.h; docs/estimators.md).
//
// Residual of one reading: r = t - c - alpha d, with d = ||p - a||. Its
// derivatives with respect to (x, y, c, alpha) of the AP (or (x, y) of the
// client, the same up to sign of u for the position part):
//
//   g = dr/d(x, y, c, alpha) = (-alpha u_x, -alpha u_y, -1, -d),  u = (a - p_i) / d
//   d^2 r / d(x, y)^2 = -alpha (I - u u^T) / d,   d^2 r / d(x, y) d alpha = -u
//
// and the negative log-likelihood of a reading is -l(r; sigma, mu) with l the
// EMG log density (EmgLogDensity), so by the chain rule
//
//   grad   = -l_r g                       (position part), -l_s, -l_m
//   Hessian = -(l_rr g g^T + l_r d^2 r)   and  -l_rs g, -l_rm g, -l_ss, -l_sm, -l_mm.
#include "peeploc/estimators/nlos_fit.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <vector>

#include <Eigen/Dense>

#include "peeploc/core/ranging_model.h"
#include "lane_sums.h"
#include "lm_solver.h"

namespace peeploc::est {
namespace {

using lm::BestLocalMinima;
using lm::BoundedLm;
using lm::Grid;
using lm::kMaxStarts;
using lm::LmResult;
using lm::MakeGrid;
using lm::StepBelow;
using lm::Mat;
using lm::Vec;

constexpr double kHalfLog2Pi = 0.91893853320467274178;  // log(2 pi) / 2

// The relative distance below which FitApNlos's two subset optima count as one.
constexpr double kSameOptimum = 1e-6;

// The Newton decrement (2 NLL units) below which the polish on all samples stops.
constexpr double kPolishDecrementFloor = 1e-4;

// log Phi(z) and the Mills ratio h(z) = phi(z) / Phi(z), z + h(z) (which
// h'(z) = -h (z + h) needs; it cancels for z -> -inf), and, for z < 0,
// log_scaled = log Phi(z) + z^2 / 2, from which log f is formed without the
// cancellation of its large terms (EmgLogF).
//
// By the scaled complementary error function erfcx(w) = exp(w^2) erfc(w):
// for z < 0, w = -z / sqrt 2 > 0, Phi(z) = erfcx(w) exp(-z^2 / 2) / 2, so
//   log_scaled = log(erfcx(w) / 2),  h = sqrt(2 / pi) / erfcx(w)
// need one rational function and one log and no exp, and nothing underflows
// however negative z is (the Gaussian limit sigma / mu >> 1 puts every reading
// at z ~ -sigma / mu). erfcx by W. J. Cody's rational Chebyshev approximations
// (Math. Comp. 23, 1969, 631-637; < 1e-15 relative, tested against std::erfc):
// erf(w) = w P(w^2) / Q(w^2) below w = 0.5, erfcx(w) = P(w) / Q(w) on
// [0.5, 4], erfcx(w) = (1 / sqrt(pi) + y R(y)) / w with y = 1 / w^2 above 4.
// For z >= 0, Phi = 1 - erfc(z / sqrt 2) / 2 with the same erfcx and the one
// exp(-z^2 / 2) that both erfc and phi need.
struct LogPhi {
  double log_phi, h, z_plus_h, log_scaled;
};

constexpr double kInvSqrtPi = 0.56418958354775628695;     // 1 / sqrt(pi)
constexpr double kSqrtTwoOverPi = 0.79788456080286535588;  // sqrt(2 / pi)
constexpr double kInvSqrt2 = 0.70710678118654752440;
constexpr double kSqrt2 = 1.41421356237309504880;

// erf(w) for |w| <= 0.5 (Cody's first interval). Templates: a double, or an
// Eigen array of lanes (NlosLanes), in the same Horner order.
template <typename T>
T ErfSmall(const T& w) {
  const T y = w * w;
  const T num =
      (((1.857777061846031527e-1 * y + 3.161123743870565597) * y + 1.138641541510501556e2) * y +
       3.774852376853020208e2) * y + 3.209377589138469473e3;
  const T den =
      (((y + 2.360129095234412093e1) * y + 2.440246379344441733e2) * y + 1.282616526077372276e3) * y +
      2.844236833439170622e3;
  return w * num / den;
}

// erfcx(w) for 0.5 <= w <= 4 (Cody's second interval).
template <typename T>
T ErfcxMid(const T& w) {
  const T num =
      ((((((-1.368648573827167067e-7 * w + 5.641955174789739711e-1) * w + 7.211758250883093659) * w +
          4.316222722205673530e1) * w + 1.529892850469404039e2) * w + 3.393208167343436870e2) * w +
       4.519189537118729422e2) * w + 3.004592610201616005e2;
  const T den =
      ((((((w + 1.278272731962942351e1) * w + 7.700015293522947295e1) * w + 2.775854447439876434e2) * w +
         6.389802644656311665e2) * w + 9.313540948506096211e2) * w + 7.909509253278980272e2) * w +
      3.004592609569832933e2;
  return num / den;
}

// y R(y), y = 1 / w^2, w > 4 (Cody's third interval): erfcx(w) = (1 / sqrt(pi) + y R(y)) / w.
template <typename T>
T ErfcxTailTerm(const T& y) {
  const T num = ((((-2.23192459734184686e-2 * y - 2.78661308609647788e-1) * y -
                        2.26956593539686930e-1) * y - 4.94730910623250734e-2) * y -
                      2.99610707703542174e-3);
  const T den = (((y + 1.98733201817135256) * y + 1.05167510706793207) * y +
                      1.91308926107829841e-1) * y + 1.06209230528467918e-2;
  return y * num / den;
}

LogPhi LogNormalCdf(double z) {
  LogPhi out;
  const double half_z2 = 0.5 * z * z;
  if (z < 0.0) {
    const double w = -z * kInvSqrt2;
    if (w > 4.0) {
      // erfcx = (1 / sqrt(pi) + t) / w, t = y R(y): h = sqrt 2 w / (1 + sqrt(pi) t) and
      // z + h = -sqrt 2 w sqrt(pi) t / (1 + sqrt(pi) t), with no cancellation.
      const double t = ErfcxTailTerm(1.0 / (w * w));
      const double q = 1.0 + t / kInvSqrtPi;  // 1 + sqrt(pi) t
      out.log_scaled = std::log(0.5 * kInvSqrtPi * q / w);
      out.h = kSqrt2 * w / q;
      out.z_plus_h = -out.h * (t / kInvSqrtPi);
    } else {
      // Below w = 0.5 erfcx needs exp(w^2), which phi also needs: use erf directly.
      const double ex = w >= 0.5 ? ErfcxMid(w) : std::exp(half_z2) * (1.0 - ErfSmall(w));
      out.log_scaled = std::log(0.5 * ex);
      out.h = kSqrtTwoOverPi / ex;
      out.z_plus_h = z + out.h;
    }
    out.log_phi = out.log_scaled - half_z2;
    return out;
  }
  const double u = z * kInvSqrt2;
  const double e = std::exp(-half_z2);
  double phi_cdf;
  if (u < 0.5) {
    phi_cdf = 0.5 * (1.0 + ErfSmall(u));
    out.log_phi = std::log(phi_cdf);
  } else {
    const double erfc_u = u <= 4.0 ? e * ErfcxMid(u) : e * (kInvSqrtPi + ErfcxTailTerm(1.0 / (u * u))) / u;
    phi_cdf = 1.0 - 0.5 * erfc_u;
    out.log_phi = std::log(phi_cdf);  // log1p is slower; the absolute error (what log f needs) is eps either way
  }
  out.log_scaled = out.log_phi + half_z2;
  out.h = 0.5 * kSqrtTwoOverPi * e / phi_cdf;  // phi(z) = exp(-z^2 / 2) / sqrt(2 pi)
  out.z_plus_h = z + out.h;
  return out;
}

// log f of the EMG given z and log Phi(z). For z < 0 the terms
// sigma^2 / (2 mu^2) - r / mu and log Phi(z) ~ -z^2 / 2 can be large and
// cancel (1e5 each for sigma / mu = 400); since z^2 / 2 = r^2 / (2 sigma^2) -
// r / mu + sigma^2 / (2 mu^2), the sum is -r^2 / (2 sigma^2) + log_scaled
// exactly, with no cancellation.
inline double EmgLogF(double r, double sigma, double mu, double z, const LogPhi& lp) {
  if (z < 0.0) return -std::log(mu) - 0.5 * (r / sigma) * (r / sigma) + lp.log_scaled;
  return -std::log(mu) + 0.5 * sigma * sigma / (mu * mu) - r / mu + lp.log_phi;
}

// The per-reading terms the fits need: log f and the r-derivatives (always),
// the (sigma, mu) ones only for the AP fit.
struct ReadingTerms {
  double log_f, d_r, d_rr;
};

ReadingTerms Reading(double r, double sigma, double mu) {
  if (!(mu > 0.0)) {  // Gaussian
    const double inv_s2 = 1.0 / (sigma * sigma);
    return {-0.5 * r * r * inv_s2 - std::log(sigma) - kHalfLog2Pi, -r * inv_s2, -inv_s2};
  }
  const double z = r / sigma - sigma / mu;
  const LogPhi lp = LogNormalCdf(z);
  const double log_f = EmgLogF(r, sigma, mu, z, lp);
  const double hp = -lp.h * lp.z_plus_h;  // h'(z)
  return {log_f, -1.0 / mu + lp.h / sigma, hp / (sigma * sigma)};
}

// Geometry of one reading: residual, g = dr/d(x, y, c, alpha), and the pieces
// of d^2 r (u and alpha / d).
struct Geometry {
  double r, d, ux, uy, g[4];
};

inline Geometry ReadingGeometry(double px, double py, double t, double ax, double ay, double c,
                                double alpha) {
  Geometry q;
  const double dx = ax - px, dy = ay - py;
  q.d = std::sqrt(dx * dx + dy * dy);
  q.r = t - c - alpha * q.d;
  if (q.d > 1e-9) {
    q.ux = dx / q.d;
    q.uy = dy / q.d;
  } else {
    q.ux = q.uy = 0.0;  // the distance gradient is taken as 0 at d = 0 (ranging_fit.h)
  }
  q.g[0] = -alpha * q.ux;
  q.g[1] = -alpha * q.uy;
  q.g[2] = -1.0;
  q.g[3] = -q.d;
  return q;
}

constexpr int kP = kNlosApParams;

// The per-iterate constants of the EMG log density at (sigma, mu), hoisted out
// of the per-reading loops: the log, the reciprocals and sigma^2 / (2 mu^2)
// are the same for every reading of an AP.
struct EmgConstants {
  double sigma, is, is2, im, im2, im3, s_over_m, log_mu, half_s2_m2;
  EmgConstants(double s, double m)
      : sigma(s), is(1.0 / s), is2(is * is), im(1.0 / m), im2(im * im), im3(im2 * im),
        s_over_m(s * im), log_mu(std::log(m)), half_s2_m2(0.5 * s_over_m * s_over_m) {}
};

// log f alone (the solver's trial costs): for z < 0 only log(erfcx / 2)
// (one rational function and one log, no exp), above the standard form.
inline double EmgLogFOnly(double r, const EmgConstants& k) {
  const double z = r * k.is - k.s_over_m;
  const double w = -z * kInvSqrt2;
  if (w >= 0.5) {
    const double ex = w <= 4.0 ? ErfcxMid(w) : (kInvSqrtPi + ErfcxTailTerm(1.0 / (w * w))) / w;
    return -k.log_mu - 0.5 * (r * k.is) * (r * k.is) + std::log(0.5 * ex);
  }
  const LogPhi lp = LogNormalCdf(z);
  if (z < 0.0) return -k.log_mu - 0.5 * (r * k.is) * (r * k.is) + lp.log_scaled;
  return -k.log_mu + k.half_s2_m2 - r * k.im + lp.log_phi;
}

// The sums of one ApNlosProblem::Normal pass. With G = (u_x, u_y, 1, d) the
// residual's gradient is g = -D G, D = diag(alpha, alpha, 1, 1), so every
// (x, y, c, alpha) sum is a sum over G scaled by D once per pass (as the
// squared loss's 12 moments of ranging_fit.cc factor out the slope), and
// d^2 r / d(x, y)^2 = -alpha (I - u u^T) / d contributes alpha sum l_r (1 - u u^T) / d.
enum NlosSum {
  kLogF,                                  // sum l
  kGr0, kGr1, kGr2, kGr3, kGs, kGm,       // sum l_r G, l_s, l_m
  kF00, kF10, kF20, kF30, kF11, kF21, kF31, kF22, kF32, kF33,  // sum -l_rr G G^T (lower)
  kFss, kFsm, kFmm,                       // sum l_s^2, l_m l_s, l_m^2 (BHHH)
  kQ00, kQ10, kQ11,                       // sum l_r (1 - u_x^2, u_x u_y, 1 - u_y^2) / d, d > 1e-9
  kRs0, kRs1, kRs2, kRs3, kRm0, kRm1, kRm2, kRm3,  // sum l_rs G, l_rm G
  kHss, kHsm, kHmm,                       // sum l_ss, l_sm, l_mm
  kNlosSums
};

// One block of L readings of ApNlosProblem::Normal, side by side in Eigen
// arrays (SSE2 packets for L = 2), one lane-wise accumulator per NlosSum.
// LogNormalCdf's five branches (z < 0: w = -z / sqrt 2 above 4, in [0.5, 4],
// below 0.5; z >= 0: u = z / sqrt 2 below or above 0.5) become selects over
// the lanes: every lane evaluates the three rational functions (at arguments
// clamped into their intervals, so that no lane divides by zero), one exp and
// one log (Eigen's vectorized ones), and keeps its own branch. The formulas
// are EmgLogDensity's and LogNormalCdf's (with the per-iterate constants of
// EmgConstants), rearranged only where a branch shares
// a form: for z < 0 and w < 0.5 erfcx = (1 - erf(w)) / exp(-z^2 / 2), and the
// tail's h = sqrt 2 w / q as sqrt(2 / pi) / erfcx. So each reading's terms
// agree with EmgLogDensity's to rounding (NlosFit tests: 1e-12 relative) and
// the sums, accumulated per lane, differ from the scalar loop's in the last
// bits: the LM reaches the same optimum within its tolerances, not bit for bit.
template <int L>
struct NlosLanes {
  using A = Eigen::Array<double, L, 1>;
  Eigen::Array<double, L, kNlosSums> s = Eigen::Array<double, L, kNlosSums>::Zero();

  void Add(const double* x, const double* y, const double* t, const double* w, const Vec<kP>& th,
           const EmgConstants& k) {
    const A dx = th[0] - Eigen::Map<const A>(x);
    const A dy = th[1] - Eigen::Map<const A>(y);
    const A d = (dx * dx + dy * dy).sqrt();
    const A r = Eigen::Map<const A>(t) - th[2] - th[3] * d;
    const auto far = d > 1e-9;  // ReadingGeometry: u = 0 at d <= 1e-9
    const A inv_d = far.select(d.inverse(), A::Zero());
    const A ux = dx * inv_d, uy = dy * inv_d;
    // LogNormalCdf(z) over the lanes.
    const A z = r * k.is - k.s_over_m;
    const auto neg = z < 0.0;
    const A a = z.abs() * kInvSqrt2;  // w (z < 0) or u (z >= 0)
    const auto small = a < 0.5;
    const A es = ErfSmall<A>(a.min(0.5));
    const A a_tail = a.max(4.0);
    const A tail = ErfcxTailTerm<A>((a_tail * a_tail).inverse());
    const auto in_tail = a > 4.0;
    const A big = in_tail.select((kInvSqrtPi + tail) / a_tail, ErfcxMid<A>(a.max(0.5).min(4.0)));
    const A half_z2 = 0.5 * z * z;
    const A e = (-half_z2).exp();
    // z < 0: erfcx(w); z >= 0: Phi(z).
    const A ex_neg = small.select((1.0 - es) / e, big);
    const A phi_pos = small.select(0.5 * (1.0 + es), 1.0 - 0.5 * e * big);
    const A logged = neg.select(0.5 * ex_neg, phi_pos).log();  // log_scaled (z < 0), log Phi (z >= 0)
    const A h = neg.select(A::Constant(kSqrtTwoOverPi), 0.5 * kSqrtTwoOverPi * e) /
                neg.select(ex_neg, phi_pos);
    const A zph = (neg && in_tail).select(-h * (tail / kInvSqrtPi), z + h);  // z + h, no cancellation
    // EmgLogDensity's terms.
    const A ris = r * k.is;
    A log_f = neg.select(-0.5 * ris * ris + logged, k.half_s2_m2 - r * k.im + logged) - k.log_mu;
    const A hp = -h * zph;
    const double zm = k.sigma * k.im2;
    const A zs = -r * k.is2 - k.im;
    A d_r = -k.im + h * k.is;
    A d_s = zm + h * zs;
    A d_m = -k.im - k.sigma * zm * k.im + r * k.im2 + h * zm;
    A d_rr = hp * k.is2;
    A d_rs = hp * k.is * zs - h * k.is2;
    A d_rm = k.im2 + hp * k.is * zm;
    A d_ss = k.im2 + hp * zs * zs + h * 2.0 * r * k.is2 * k.is;
    A d_sm = -2.0 * k.sigma * k.im3 + hp * zs * zm + h * k.im2;
    A d_mm = k.im2 + 3.0 * zm * zm - 2.0 * r * k.im3 + hp * zm * zm - h * 2.0 * k.sigma * k.im3;
    if (w != nullptr) {  // a weighted reading: every term times w_i
      const A wi = Eigen::Map<const A>(w);
      for (A* p : {&log_f, &d_r, &d_s, &d_m, &d_rr, &d_rs, &d_rm, &d_ss, &d_sm, &d_mm}) *p *= wi;
    }
    const A w_rr = -d_rr;
    const A q = d_r * inv_d;  // 0 at d <= 1e-9
    const std::array<A, 4> g = {ux, uy, A::Ones(), d};  // G
    s.col(kLogF) += log_f;
    lanes::AddScaled<4>(s, kGr0, d_r, g);
    s.col(kGs) += d_s;
    s.col(kGm) += d_m;
    lanes::AddLowerTriangle<4>(s, kF00, w_rr, g);
    s.col(kFss) += d_s * d_s;
    s.col(kFsm) += d_m * d_s;
    s.col(kFmm) += d_m * d_m;
    s.col(kQ00) += far.select(q * (1.0 - ux * ux), A::Zero());
    s.col(kQ10) += q * ux * uy;
    s.col(kQ11) += far.select(q * (1.0 - uy * uy), A::Zero());
    lanes::AddScaled<4>(s, kRs0, d_rs, g);
    lanes::AddScaled<4>(s, kRm0, d_rm, g);
    s.col(kHss) += d_ss;
    s.col(kHsm) += d_sm;
    s.col(kHmm) += d_mm;
  }
};

// The AP likelihood over theta = (x, y, c, alpha, sigma, mu), in the solver's
// convention (lm_solver.h): cost = 2 NLL, jtr = -grad(NLL), hessian = Hess(NLL),
// and jtj the positive semi-definite model used where the Hessian is not
// positive definite: Gauss-Newton-like sum -l_rr g g^T on (x, y, c, alpha)
// (exact for a zero-residual fit, unlike the outer product of scores, which
// vanishes there) and the outer product of the (sigma, mu) scores (BHHH).
// With `lo`/`hi` set, the solver's matrices treat a parameter sitting on a
// bound as decoupled (its row and column replaced by a positive diagonal), so
// that the positive-definiteness test that picks the model judges the free
// parameters (noise-free data put sigma and mu on their bounds, where the
// likelihood's curvature in them is not positive).
// `fused_trial`: the solver
// evaluates trial points with Normal (lm_solver.h), which pays off where
// nearly every step is accepted (the polish on all samples).
// `flat_likelihood` (lm_solver.h): in the Gaussian limit (mu << sigma, e.g. a
// noise-free, quantised crowd) the likelihood is nearly flat along
// c + mu = const, so where h is not positive definite the solver steps on h
// shifted to positive definite (ShiftedHessian), not on f, whose blocks leave
// out the coupling of c and mu and zig-zag across that valley; and a cost
// decrease below the solver's tolerance does not end a still-moving iteration.
struct ApNlosProblem {
  const double* x;
  const double* y;
  const double* t;
  size_t n;
  const Vec<kP>* lo = nullptr;
  const Vec<kP>* hi = nullptr;
  bool fused_trial = false;
  bool flat_likelihood = true;
  double decrement_floor = 0.0;  // lm_solver.h, DecrementFloor
  // Per-reading weights of the log-likelihood (FitApNlos's `weights`), or nullptr: 1.
  const double* w = nullptr;

  double Cost(const Vec<kP>& th) const {
    const EmgConstants k(th[4], th[5]);
    double nll = 0.0;
    for (size_t i = 0; i < n; ++i) {
      const double d = PlanarDistanceM(x[i], y[i], th[0], th[1]);
      const double lf = EmgLogFOnly(t[i] - th[2] - th[3] * d, k);
      nll -= w != nullptr ? w[i] * lf : lf;
    }
    return 2.0 * nll;
  }

  double Normal(const Vec<kP>& th, Mat<kP>* jtj, Vec<kP>* jtr, Mat<kP>* hessian) const {
    const EmgConstants k(th[4], th[5]);
    // The sums, vectorized over readings (NlosLanes), then scaled by D.
    constexpr int kLanes = 2;
    NlosLanes<kLanes> lanes;
    size_t i = 0;
    for (; i + kLanes <= n; i += kLanes) {
      lanes.Add(x + i, y + i, t + i, w != nullptr ? w + i : nullptr, th, k);
    }
    NlosLanes<1> rest;
    for (; i < n; ++i) rest.Add(x + i, y + i, t + i, w != nullptr ? w + i : nullptr, th, k);
    const Eigen::Array<double, 1, kNlosSums> sum = lanes.s.colwise().sum() + rest.s;
    const double dg[4] = {th[3], th[3], 1.0, 1.0};  // g = -D G
    const double nll = -sum[kLogF];
    double grad[kP], gg[4][4] = {}, hs[4], hm[4];
    for (int a = 0; a < 4; ++a) {
      grad[a] = dg[a] * sum[kGr0 + a];
      hs[a] = dg[a] * sum[kRs0 + a];
      hm[a] = dg[a] * sum[kRm0 + a];
    }
    grad[4] = -sum[kGs];
    grad[5] = -sum[kGm];
    const int f_index[4][4] = {{kF00, 0, 0, 0}, {kF10, kF11, 0, 0}, {kF20, kF21, kF22, 0},
                               {kF30, kF31, kF32, kF33}};
    for (int a = 0; a < 4; ++a) {
      for (int b = 0; b <= a; ++b) gg[a][b] = dg[a] * dg[b] * sum[f_index[a][b]];
    }
    const double fss = sum[kFss], fsm = sum[kFsm], fmm = sum[kFmm];
    // -l_r d^2 r: alpha sum l_r (1 - u u^T) / d on (x, y), sum l_r u on (alpha, x / y).
    const double h00 = th[3] * sum[kQ00], h10 = -th[3] * sum[kQ10], h11 = th[3] * sum[kQ11];
    const double h30 = sum[kGr0], h31 = sum[kGr1];
    const double hss = -sum[kHss], hsm = -sum[kHsm], hmm = -sum[kHmm];
    Mat<kP> h, f = Mat<kP>::Zero();
    for (int a = 0; a < 4; ++a) {
      for (int b = 0; b <= a; ++b) f(a, b) = gg[a][b];
    }
    f(4, 4) = fss;
    f(5, 4) = fsm;
    f(5, 5) = fmm;
    h = f;
    h(0, 0) += h00;
    h(1, 0) += h10;
    h(1, 1) += h11;
    h(3, 0) += h30;
    h(3, 1) += h31;
    for (int a = 0; a < 4; ++a) {
      h(4, a) = hs[a];
      h(5, a) = hm[a];
    }
    h(4, 4) = hss;
    h(5, 4) = hsm;
    h(5, 5) = hmm;
    h = h.selfadjointView<Eigen::Lower>();
    f = f.selfadjointView<Eigen::Lower>();
    if (lo != nullptr && hi != nullptr) {
      for (int kk = 0; kk < kP; ++kk) {
        const double tol = 1e-12 * (1.0 + std::abs(th[kk]));
        if (th[kk] > (*lo)[kk] + tol && th[kk] < (*hi)[kk] - tol) continue;
        const double diag = std::max({std::abs(h(kk, kk)), f(kk, kk), 1e-12});
        for (Mat<kP>* m : {&h, &f}) {
          m->row(kk).setZero();
          m->col(kk).setZero();
          (*m)(kk, kk) = diag;
        }
      }
    }
    for (int a = 0; a < kP; ++a) (*jtr)[a] = -grad[a];
    *jtj = f;
    if (hessian != nullptr) *hessian = h;
    return 2.0 * nll;
  }
};

// ExcessModel::kNone: least squares over (x, y, c, alpha), cost = sum r^2.
struct ApLsProblem {
  const double* x;
  const double* y;
  const double* t;
  size_t n;

  double Cost(const Vec<4>& th) const {
    double cost = 0.0;
    for (size_t i = 0; i < n; ++i) {
      const double r = t[i] - th[2] - th[3] * PlanarDistanceM(x[i], y[i], th[0], th[1]);
      cost += r * r;
    }
    return cost;
  }

  // jtj = J^T J, jtr = J^T r with J = -g the Jacobian of the prediction,
  // hessian = J^T J - sum r d^2(prediction) = J^T J + sum r d^2 r.
  double Normal(const Vec<4>& th, Mat<4>* jtj, Vec<4>* jtr, Mat<4>* hessian) const {
    Mat<4> a = Mat<4>::Zero(), c2 = Mat<4>::Zero();
    Vec<4> b = Vec<4>::Zero();
    double cost = 0.0;
    for (size_t i = 0; i < n; ++i) {
      const Geometry q = ReadingGeometry(x[i], y[i], t[i], th[0], th[1], th[2], th[3]);
      const Eigen::Map<const Vec<4>> g(q.g);
      a.selfadjointView<Eigen::Lower>().rankUpdate(g);
      b -= g * q.r;
      cost += q.r * q.r;
      if (q.d > 1e-9) {
        const double k = th[3] / q.d;
        c2(0, 0) -= q.r * k * (1.0 - q.ux * q.ux);
        c2(1, 0) += q.r * k * q.ux * q.uy;
        c2(1, 1) -= q.r * k * (1.0 - q.uy * q.uy);
        c2(3, 0) -= q.r * q.ux;
        c2(3, 1) -= q.r * q.uy;
      }
    }
    a = a.selfadjointView<Eigen::Lower>();
    c2 = c2.selfadjointView<Eigen::Lower>();
    *jtj = a;
    *jtr = b;
    if (hessian != nullptr) *hessian = a + c2;
    return cost;
  }
};

// Inverse of the free block of `info` (parameters not at a bound), zero rows
// and columns for the others; false when that block is not positive definite.
template <int N>
bool FreeInverse(const Mat<N>& info, const Vec<N>& theta, const Vec<N>& lo, const Vec<N>& hi,
                 Mat<N>* cov) {
  std::array<int, N> free{};
  int m = 0;
  for (int k = 0; k < N; ++k) {
    const double tol = 1e-9 * (1.0 + std::abs(theta[k]));
    if (theta[k] > lo[k] + tol && theta[k] < hi[k] - tol) free[m++] = k;
  }
  cov->setZero();
  if (m == 0) return true;
  Eigen::MatrixXd block(m, m);
  for (int a = 0; a < m; ++a) {
    for (int b = 0; b < m; ++b) block(a, b) = info(free[a], free[b]);
  }
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(block);
  const Eigen::VectorXd ev = eig.eigenvalues();
  if (!(ev[0] > 1e-12 * ev[m - 1]) || !(ev[m - 1] > 0.0)) return false;
  const Eigen::MatrixXd inv =
      eig.eigenvectors() * ev.cwiseInverse().asDiagonal() * eig.eigenvectors().transpose();
  for (int a = 0; a < m; ++a) {
    for (int b = 0; b < m; ++b) (*cov)(free[a], free[b]) = inv(a, b);
  }
  return true;
}

template <int N>
void StoreCovariance(const Mat<N>& cov, std::array<double, kP * kP>* out) {
  out->fill(0.0);
  for (int a = 0; a < N; ++a) {
    for (int b = 0; b < N; ++b) (*out)[a * kP + b] = cov(a, b);
  }
}

// The client likelihood over p = (x, y), in the solver's convention; jtj is
// the Gauss-Newton-like sum -l_rr g g^T (positive semi-definite: the EMG and
// the Gaussian are log-concave).
struct ClientNlosProblem {
  std::span<const NlosReading> readings;

  static double LogF(const NlosReading& k, double d) {
    return Reading(k.rtt_ns - k.offset_ns - k.slope_ns_per_m * d, k.sigma_ns, k.excess_mean_ns).log_f;
  }

  double Cost(const Vec<2>& p) const {
    double log_likelihood = 0.0;
    for (const NlosReading& k : readings) log_likelihood += LogF(k, PlanarDistanceM(p[0], p[1], k.x_m, k.y_m));
    return -2.0 * log_likelihood;
  }

  double Normal(const Vec<2>& p, Mat<2>* jtj, Vec<2>* jtr, Mat<2>* hessian) const {
    double a00 = 0, a01 = 0, a11 = 0, h00 = 0, h01 = 0, h11 = 0, b0 = 0, b1 = 0, nll = 0;
    for (const NlosReading& k : readings) {
      // The reading's "sample" is the AP, its "AP" the client: u = (p - a) / d.
      const Geometry q =
          ReadingGeometry(k.x_m, k.y_m, k.rtt_ns, p[0], p[1], k.offset_ns, k.slope_ns_per_m);
      const ReadingTerms e = Reading(q.r, k.sigma_ns, k.excess_mean_ns);
      nll -= e.log_f;
      const double g0 = q.g[0], g1 = q.g[1];
      b0 += e.d_r * g0;
      b1 += e.d_r * g1;
      a00 -= e.d_rr * g0 * g0;
      a01 -= e.d_rr * g0 * g1;
      a11 -= e.d_rr * g1 * g1;
      if (q.d > 1e-9) {
        const double kk = k.slope_ns_per_m / q.d;
        h00 += e.d_r * kk * (1.0 - q.ux * q.ux);
        h01 -= e.d_r * kk * q.ux * q.uy;
        h11 += e.d_r * kk * (1.0 - q.uy * q.uy);
      }
    }
    *jtj << a00, a01, a01, a11;
    *jtr << b0, b1;
    if (hessian != nullptr) *hessian << a00 + h00, a01 + h01, a01 + h01, a11 + h11;
    return 2.0 * nll;
  }
};

// Spread of the sample positions as FitApLocation tests it (ApFitOptions::
// min_spread_m): the square root of the smaller eigenvalue of their covariance
// (centred first, so that identical positions give exactly 0).
double SampleSpreadM(const std::vector<double>& x, const std::vector<double>& y) {
  const size_t n = x.size();
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (size_t i = 0; i < n; ++i) mean += Eigen::Vector2d(x[i], y[i]);
  mean /= static_cast<double>(n);
  Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d v(x[i] - mean[0], y[i] - mean[1]);
    cov.noalias() += v * v.transpose();
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig;
  eig.computeDirect(cov / static_cast<double>(n), Eigen::EigenvaluesOnly);
  return std::sqrt(std::max(eig.eigenvalues()[0], 0.0));
}

// The Eq. 6 start of FitApNlos, with the samples filtered into ws (x, y, t)
// as FitApLocation filters them. With at least twice `start_samples` rows the
// Eq. 6 fit runs on a strided subset of about start_samples of them: it only
// has to find the basin that the likelihood's starts refine (and its own LM
// passes over all rows cost about a third of FitApNlos at 10k samples,
// docs/benchmarks.md). The sample count and the spread test stay on all
// usable rows, and a subset that fails either test falls back to the fit on
// all rows, so the statuses are those of FitApLocation on all samples.
ApFit Eq6Start(std::span<const double> x_m, std::span<const double> y_m,
               std::span<const double> rtt_ns, std::span<const double> rssi_dbm,
               const ApFitOptions& eq6, int start_samples, FitWorkspace* ws) {
  const size_t n_in = std::min({x_m.size(), y_m.size(), rtt_ns.size()});
  const size_t m = start_samples > 0 ? static_cast<size_t>(start_samples) : n_in;
  if (n_in < 2 * m) return FitApLocation(x_m, y_m, rtt_ns, rssi_dbm, eq6, ws);
  const size_t stride = (n_in + m - 1) / m;
  const bool have_rssi = rssi_dbm.size() >= n_in;
  std::vector<double> xs, ys, ts, rs;
  for (size_t i = 0; i < n_in; i += stride) {
    xs.push_back(x_m[i]);
    ys.push_back(y_m[i]);
    ts.push_back(rtt_ns[i]);
    if (have_rssi) rs.push_back(rssi_dbm[i]);
  }
  ApFit start = FitApLocation(xs, ys, ts, rs, eq6, ws);
  if (start.status == FitStatus::kTooFewSamples || start.status == FitStatus::kDegenerateGeometry) {
    return FitApLocation(x_m, y_m, rtt_ns, rssi_dbm, eq6, ws);
  }
  ws->x.clear();
  ws->y.clear();
  ws->t.clear();
  for (size_t i = 0; i < n_in; ++i) {
    if (!std::isfinite(x_m[i]) || !std::isfinite(y_m[i]) || !std::isfinite(rtt_ns[i])) continue;
    ws->x.push_back(x_m[i]);
    ws->y.push_back(y_m[i]);
    ws->t.push_back(rtt_ns[i]);
  }
  // All usable rows are at least the subset's, so the count test passes.
  start.samples = static_cast<int32_t>(ws->x.size());
  const double spread = SampleSpreadM(ws->x, ws->y);
  if (!(spread >= eq6.min_spread_m) || !(spread > 0.0)) {
    start = ApFit{};
    start.samples = static_cast<int32_t>(ws->x.size());
    start.status = FitStatus::kDegenerateGeometry;
  }
  return start;
}

}  // namespace

EmgTerms EmgLogDensity(double r, double sigma, double mu) {
  // l = -log mu + sigma^2 / (2 mu^2) - r / mu + log Phi(z),  z = r / sigma - sigma / mu;
  // l_a = E_a + h z_a,  l_ab = E_ab + h' z_a z_b + h z_ab,  h' = -h (z + h).
  const double z = r / sigma - sigma / mu;
  const LogPhi lp = LogNormalCdf(z);
  const double h = lp.h, hp = -lp.h * lp.z_plus_h;
  const double im = 1.0 / mu, im2 = im * im, im3 = im2 * im;
  const double is = 1.0 / sigma, is2 = is * is;
  const double zr = is, zs = -r * is2 - im, zm = sigma * im2;
  EmgTerms e;
  e.log_f = EmgLogF(r, sigma, mu, z, lp);
  e.d_r = -im + h * zr;
  e.d_s = sigma * im2 + h * zs;
  e.d_m = -im - sigma * sigma * im3 + r * im2 + h * zm;
  e.d_rr = hp * zr * zr;
  e.d_rs = hp * zr * zs - h * is2;
  e.d_rm = im2 + hp * zr * zm;
  e.d_ss = im2 + hp * zs * zs + h * 2.0 * r * is2 * is;
  e.d_sm = -2.0 * sigma * im3 + hp * zs * zm + h * im2;
  e.d_mm = im2 + 3.0 * sigma * sigma * im2 * im2 - 2.0 * r * im3 + hp * zm * zm -
           h * 2.0 * sigma * im3;
  return e;
}

NlosApModel NlosApNegLogLikelihood(std::span<const double> x_m, std::span<const double> y_m,
                                   std::span<const double> rtt_ns,
                                   const std::array<double, kNlosApParams>& theta,
                                   std::span<const double> weights) {
  ApNlosProblem problem{x_m.data(), y_m.data(), rtt_ns.data(),
                        std::min({x_m.size(), y_m.size(), rtt_ns.size()})};
  if (weights.size() >= problem.n) problem.w = weights.data();
  Vec<kP> th;
  for (int k = 0; k < kP; ++k) th[k] = theta[k];
  Mat<kP> f, h;
  Vec<kP> jtr;
  NlosApModel out;
  out.neg_log_likelihood = 0.5 * problem.Normal(th, &f, &jtr, &h);
  for (int a = 0; a < kP; ++a) {
    out.gradient[a] = -jtr[a];
    for (int b = 0; b < kP; ++b) out.hessian[a * kP + b] = h(a, b);
  }
  return out;
}

NlosApFit FitApNlos(std::span<const double> x_m, std::span<const double> y_m,
                    std::span<const double> rtt_ns, std::span<const double> rssi_dbm,
                    const NlosFitOptions& options, FitWorkspace* workspace,
                    std::span<const double> weights) {
  NlosApFit fit;
  FitWorkspace local;
  FitWorkspace& ws = workspace != nullptr ? *workspace : local;
  ApFitOptions eq6 = options.ap;
  eq6.loss = Loss::kSquared;
  const ApFit start = Eq6Start(x_m, y_m, rtt_ns, rssi_dbm, eq6, options.start_samples, &ws);
  fit.samples = start.samples;
  // Too few samples or a degenerate geometry (spread, or a singular Eq. 6
  // normal matrix: then the richer model is not identifiable either).
  if (start.status == FitStatus::kTooFewSamples ||
      start.status == FitStatus::kDegenerateGeometry) {
    fit.status = start.status;
    return fit;
  }
  const size_t n = ws.x.size();
  // Per-reading weights, filtered as ws is (finite position and RTT: Eq6Start,
  // FitApLocation); the Eq. 6 start and excess = none ignore them.
  std::vector<double> wts;
  const size_t n_in = std::min({x_m.size(), y_m.size(), rtt_ns.size()});
  if (options.excess == ExcessModel::kExponential && weights.size() >= n_in) {
    wts.reserve(n);
    for (size_t i = 0; i < n_in; ++i) {
      if (!std::isfinite(x_m[i]) || !std::isfinite(y_m[i]) || !std::isfinite(rtt_ns[i])) continue;
      wts.push_back(std::isfinite(weights[i]) && weights[i] > 0.0 ? weights[i] : 0.0);
    }
  }
  const double k0 = kTwoOverC_ns_per_m;
  const double a_lo = options.slope_min_ns_per_m, a_hi = options.slope_max_ns_per_m;
  const double alpha0 = std::clamp(k0, a_lo, a_hi);
  const Rect& box = options.ap.bounds;

  // Moments of the Eq. 6 residuals: spread (noise plus excess) and skewness
  // (the excess alone: the EMG's third central moment is 2 mu^3).
  double s1 = 0.0, s2 = 0.0, s3 = 0.0;
  for (size_t i = 0; i < n; ++i) {
    const double r = ws.t[i] - start.offset_ns - k0 * PlanarDistanceM(ws.x[i], ws.y[i], start.x_m, start.y_m);
    s1 += r;
    s2 += r * r;
    s3 += r * r * r;
  }
  const double inv_n = 1.0 / static_cast<double>(n);
  const double mean = s1 * inv_n;
  const double var = std::max(s2 * inv_n - mean * mean, 0.0);
  const double spread = std::sqrt(var);
  const double third = s3 * inv_n - 3.0 * mean * s2 * inv_n + 2.0 * mean * mean * mean;

  if (options.excess == ExcessModel::kNone) {
    const ApLsProblem problem{ws.x.data(), ws.y.data(), ws.t.data(), n};
    const Vec<4> lo(box.min.x, box.min.y, options.ap.offset_min_ns, a_lo);
    const Vec<4> hi(box.max.x, box.max.y, options.ap.offset_max_ns, a_hi);
    const double alpha7 = FitApSlope(ws.x, ws.y, ws.t, start.x_m, start.y_m, start.offset_ns, a_lo, a_hi);
    LmResult<4> best;
    best.cost = std::numeric_limits<double>::infinity();
    for (const double a0 : {alpha0, alpha7}) {
      const LmResult<4> r = BoundedLm<4>(problem, Vec<4>(start.x_m, start.y_m, start.offset_ns, a0),
                                         lo, hi, options.ap.max_iterations);
      if (r.cost < best.cost) best = r;
    }
    if (!std::isfinite(best.cost)) {
      fit.status = FitStatus::kNoConvergence;
      return fit;
    }
    Mat<4> jtj, unused;
    Vec<4> jtr;
    const double rss = problem.Normal(best.theta, &jtj, &jtr, &unused);
    const double s2_fit = rss / static_cast<double>(n - 4);
    Mat<4> cov;
    if (n <= 4 || !FreeInverse<4>(jtj, best.theta, lo, hi, &cov)) {
      fit.status = FitStatus::kDegenerateGeometry;
      return fit;
    }
    StoreCovariance<4>(s2_fit * cov, &fit.covariance);
    fit.x_m = best.theta[0];
    fit.y_m = best.theta[1];
    fit.offset_ns = best.theta[2];
    fit.slope_ns_per_m = best.theta[3];
    fit.sigma_ns = std::max(std::sqrt(s2_fit), options.sigma_floor_ns);
    fit.excess_mean_ns = 0.0;
    const double s2_ml = std::max(rss / static_cast<double>(n), 1e-300);
    fit.neg_log_likelihood = 0.5 * static_cast<double>(n) * (2.0 * kHalfLog2Pi + std::log(s2_ml) + 1.0);
    fit.iterations = best.iterations;
    fit.termination = best.termination;
    fit.status = best.converged ? FitStatus::kConverged : FitStatus::kNoConvergence;
    return fit;
  }

  const double s_lo = options.sigma_floor_ns, s_hi = std::max(options.sigma_max_ns, s_lo);
  const double m_lo = options.excess_mean_min_ns, m_hi = std::max(options.excess_mean_max_ns, m_lo);
  Vec<kP> lo, hi;
  lo << box.min.x, box.min.y, options.ap.offset_min_ns, a_lo, s_lo, m_lo;
  hi << box.max.x, box.max.y, options.ap.offset_max_ns, a_hi, s_hi, m_hi;
  // The starts run on a strided subset of about options.start_samples readings and
  // only their optima are polished on all samples: the likelihood is the
  // expensive part (an erfc, a log and an exp per reading); the subset optimum
  // lies within a few of its standard errors of the full one, from where the
  // Newton steps need about 4 full passes (10k samples from a 250 subset: the
  // Newton decrement 243, 11, 0.075, 4.3e-6, then the unverified last step,
  // below). Distinct subset optima are all polished, so the best of the
  // starts is still judged on all samples.
  const size_t m = options.start_samples > 0 ? static_cast<size_t>(options.start_samples) : n;
  const size_t stride = n >= 2 * m ? (n + m - 1) / m : 1;
  // fused_trial on the subset too: its steps are nearly all accepted (BM_ApNlosExcessData/10000/1
  // 5.2 ms fused against 5.5 ms with separate trial costs, interleaved runs).
  ApNlosProblem full{ws.x.data(), ws.y.data(), ws.t.data(), n, &lo, &hi, true};
  if (!wts.empty()) full.w = wts.data();
  // The subset (rows 0, stride, 2 stride, ...) gathered contiguously for the
  // vectorized pass (NlosLanes); ws.gx, gy, gt are free once Eq6Start is done.
  ApNlosProblem problem = full;
  std::vector<double> sub_w;
  if (stride > 1) {
    // Rows i = 0, stride, ..., (m_sub - 1) stride <= n - 1, by a strided map.
    const auto m_sub = static_cast<Eigen::Index>((n + stride - 1) / stride);
    const Eigen::InnerStride<> step(static_cast<Eigen::Index>(stride));
    auto gather = [&](const std::vector<double>& from, std::vector<double>* to) {
      to->resize(static_cast<size_t>(m_sub));
      Eigen::Map<Eigen::ArrayXd>(to->data(), m_sub) =
          Eigen::Map<const Eigen::ArrayXd, 0, Eigen::InnerStride<>>(from.data(), m_sub, step);
    };
    gather(ws.x, &ws.gx);
    gather(ws.y, &ws.gy);
    gather(ws.t, &ws.gt);
    if (!wts.empty()) gather(wts, &sub_w);
    problem.x = ws.gx.data();
    problem.y = ws.gy.data();
    problem.t = ws.gt.data();
    problem.n = ws.gx.size();
    problem.w = wts.empty() ? nullptr : sub_w.data();
  }
  // Start by the method of moments of the EMG on the Eq. 6 residuals: mu from
  // the third central moment 2 mu^3 (at most 0.9 of the spread), sigma from
  // var = sigma^2 + mu^2, and c moved down by the excess mean so that the
  // start keeps the Eq. 6 fit's mean prediction (mean = c + mu). mu starts at
  // no less than the even split (spread / sqrt 2): from a start with mu near
  // its bound on unskewed (LOS, Gaussian) readings the LM ended in
  // no_convergence (the estimator contract's synthetic world, noise 3 ns).
  const double mu_mom =
      std::clamp(std::cbrt(std::max(third, 0.0) / 2.0), spread / std::sqrt(2.0), 0.9 * spread);
  const double mu0 = std::clamp(mu_mom, m_lo, m_hi);
  const double sigma0 = std::clamp(std::sqrt(std::max(var - mu_mom * mu_mom, 0.0)), s_lo, s_hi);
  const double c0 = start.offset_ns + mean - mu0;
  const double alpha7 = FitApSlope(ws.x, ws.y, ws.t, start.x_m, start.y_m, c0, a_lo, a_hi);
  std::array<LmResult<kP>, 2> subset;
  int n_subset = 0;
  for (const double a0 : {alpha0, alpha7}) {
    Vec<kP> th0;
    th0 << start.x_m, start.y_m, c0, a0, sigma0, mu0;
    subset[n_subset++] = BoundedLm<kP>(problem, th0, lo, hi, options.ap.max_iterations);
  }
  LmResult<kP> best;
  best.cost = std::numeric_limits<double>::infinity();
  if (stride == 1) {
    for (const LmResult<kP>& r : subset) {
      if (r.cost < best.cost) best = r;
    }
  } else {
    // Both starts usually reach one subset optimum (to the solver's
    // tolerance): polish it once.
    if (StepBelow<kP>(subset[1].theta - subset[0].theta, subset[0].theta, kSameOptimum)) n_subset = 1;
    // The polish takes its last Newton step unverified once that step is
    // below 1e-2 of the fit's standard errors (decrement 1e-4 in 2 NLL:
    // lm_solver.h, DecrementFloor) instead of evaluating it and stopping at the
    // relative 1e-14 (A-like data: 10k samples, decrements 243, 11, 0.075,
    // 4.3e-6, then 9.5e-14; 1k: 9.2, 0.058, 1.4e-5, 4.6e-12): one pass over
    // every reading less, and the fit moves by ~1e-6 standard errors.
    full.decrement_floor = kPolishDecrementFloor;
    for (int s = 0; s < n_subset; ++s) {
      if (!std::isfinite(subset[s].cost)) continue;
      LmResult<kP> r = BoundedLm<kP>(full, subset[s].theta, lo, hi, options.ap.max_iterations);
      r.iterations += subset[s].iterations;
      if (r.cost < best.cost) best = r;
    }
  }
  if (!std::isfinite(best.cost)) {
    fit.status = FitStatus::kNoConvergence;
    return fit;
  }
  // The solver's matrices at the optimum: they differ from the plain
  // likelihood's only in the rows of parameters on a bound (decoupled, see
  // ApNlosProblem), which FreeInverse leaves out.
  const Mat<kP>& bhhh = best.jtj;
  const Mat<kP>& hess = best.hessian;
  const double cost = best.cost;
  Mat<kP> cov;
  if (!FreeInverse<kP>(hess, best.theta, lo, hi, &cov) &&
      !FreeInverse<kP>(bhhh, best.theta, lo, hi, &cov)) {
    fit.status = FitStatus::kDegenerateGeometry;
    return fit;
  }
  StoreCovariance<kP>(cov, &fit.covariance);
  fit.x_m = best.theta[0];
  fit.y_m = best.theta[1];
  fit.offset_ns = best.theta[2];
  fit.slope_ns_per_m = best.theta[3];
  fit.sigma_ns = best.theta[4];
  fit.excess_mean_ns = best.theta[5];
  fit.neg_log_likelihood = 0.5 * cost;
  fit.iterations = best.iterations;
  fit.termination = best.termination;
  fit.status = best.converged ? FitStatus::kConverged : FitStatus::kNoConvergence;
  return fit;
}

NlosClientFit FitClientNlos(std::span<const NlosReading> readings,
                            const ClientFitOptions& options) {
  NlosClientFit out;
  // Distinct APs (readings of one AP need not be adjacent).
  std::vector<int32_t> aps;
  aps.reserve(readings.size());
  for (const NlosReading& k : readings) aps.push_back(k.ap);
  std::sort(aps.begin(), aps.end());
  aps.erase(std::unique(aps.begin(), aps.end()), aps.end());
  if (aps.size() < 3) {
    out.status = FitStatus::kTooFewAps;
    return out;
  }
  const Rect& box = options.bounds;
  const ClientNlosProblem problem{readings};
  const Vec<2> lo(box.min.x, box.min.y), hi(box.max.x, box.max.y);
  LmResult<2> best = lm::ClientMultiStart(problem, readings, options);
  // The cone at an AP position a_j: along a unit v the directional derivative
  // of the NLL is alpha_j sum_{k of j} l_r(r_k) + G . v (G the gradient of the
  // other APs' terms), >= 0 for every v iff alpha_j sum l_r >= |G|.
  for (const int32_t ap : aps) {
    const NlosReading* first = nullptr;
    double sum_lr = 0.0, g0 = 0.0, g1 = 0.0;
    for (const NlosReading& k : readings) {
      if (k.ap == ap && first == nullptr) first = &k;
    }
    const double ax = first->x_m, ay = first->y_m;
    if (!(ax >= box.min.x && ax <= box.max.x && ay >= box.min.y && ay <= box.max.y)) continue;
    for (const NlosReading& k : readings) {
      const Geometry q = ReadingGeometry(k.x_m, k.y_m, k.rtt_ns, ax, ay, k.offset_ns, k.slope_ns_per_m);
      const ReadingTerms e = Reading(q.r, k.sigma_ns, k.excess_mean_ns);
      if (k.ap == ap) {
        sum_lr += e.d_r * k.slope_ns_per_m;
      } else {
        g0 -= e.d_r * q.g[0];
        g1 -= e.d_r * q.g[1];
      }
    }
    if (!(sum_lr > 0.0) || std::hypot(g0, g1) > sum_lr) continue;
    lm::AcceptKink(problem, Vec<2>(ax, ay), &best);
  }
  if (!std::isfinite(best.cost)) return NlosClientFit{.status = FitStatus::kNoConvergence};
  out = NlosClientFit{.x_m = best.theta[0], .y_m = best.theta[1], .covariance = {},
                      .status = out.status, .iterations = best.iterations,
                      .termination = best.termination};
  if (best.termination == LmTermination::kKink) {
    out.status = FitStatus::kConverged;
    return out;
  }
  Mat<2> gn, hess;
  Vec<2> jtr;
  problem.Normal(best.theta, &gn, &jtr, &hess);
  Eigen::SelfAdjointEigenSolver<Mat<2>> eig;
  eig.computeDirect(gn);
  if (!(eig.eigenvalues()[1] > 0.0) || !(eig.eigenvalues()[0] > 1e-10 * eig.eigenvalues()[1])) {
    out = NlosClientFit{};
    out.status = FitStatus::kDegenerateGeometry;
    return out;
  }
  Mat<2> cov;
  if (!FreeInverse<2>(hess, best.theta, lo, hi, &cov)) FreeInverse<2>(gn, best.theta, lo, hi, &cov);
  out.covariance = {cov(0, 0), cov(0, 1), cov(1, 0), cov(1, 1)};
  out.status = best.converged ? FitStatus::kConverged : FitStatus::kNoConvergence;
  return out;
}

}  // namespace peeploc::est
