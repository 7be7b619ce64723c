// Radio and ranging model (equations in sim/radio.h, NLOS excess in
// docs/nlos-model.md).
//
//   rssi_dbm   = P_tx - L0 - 10 n log10(max(d, 1 m)) - sum_walls A_w + S_ap(x) + F
//                S_ap: spatially correlated log-normal shadowing, F ~ N(0, sf^2)
//   P(lost)    = 1 / (1 + exp((rssi_dbm - rssi50_dbm) / width_db))
//   t_rtt_ns   = 2 d / c + t_proc + t_client + E_nlos(path, rssi)     (Eq. 1)
//                + N(0, s^2) + B * Exp(mean m) + N(0, j^2)
//   rtt_cycles = floor(t_rtt_ns / q + u),  q = 25/6 ns, u ~ U[0, 1)
//
// d is the 3-D slant range. Shadowing: node values z(i, k) ~ N(0, 1) on a square
// grid of pitch shadowing_cell_m, one independent field per AP, each a hash of
// (seed, AP, node) so it does not depend on query order or threads; a position
// interpolates bilinearly with weights w and is rescaled by 1 / sqrt(sum w^2),
// so the marginal std is exactly shadowing_sigma_db everywhere (plain bilinear
// interpolation would shrink it to half in the middle of a cell).
//
// The outlier delay B * Exp is one-sided: a detector that misses the first
// arrival (late multipath component, a retried exchange) reports late, never
// early. The counter's random phase u makes the quantisation unbiased in the
// mean: E[floor(x + u)] = x.
#include "peeploc/sim/radio.h"

#include <algorithm>
#include <atomic>
#include <bit>
#include <cmath>
#include <limits>
#include <string>

#include "peeploc/core/ranging_model.h"
#include "peeploc/core/units.h"

namespace peeploc::sim {
namespace {

constexpr double kCyclesPerNs = static_cast<double>(kCycleNsDenominator) /
                                static_cast<double>(kCycleNsNumerator);

class NoNlos final : public NlosModel {
 private:
  double DoExcessNs(const PathGeometry& /*path*/, double /*rssi_dbm*/) const override {
    return 0.0;
  }
};

// docs/nlos-model.md:
//   E = s [sum_w tau_w + (2 d / c) min(sum_w m_w, cap) + k max(0, R_ref - rssi)]
// with s = radio.nlos.scale. Scaling every term and the cap alike is scaling
// the sum (min(s m, s cap) = s min(m, cap) for s >= 0); s = 1 multiplies by
// 1.0, which is exact, so the calibrated model stays bit-identical.
// The multipath term is further multiplied by the exchange's resolution factor
// rho = 20 MHz / B ("Bandwidth" there): a detour shorter than the pulse
// (c / B) is not resolved from the direct path and pulls the first-path
// estimate late by a share of it that shrinks with the pulse width; rho = 1
// (20 MHz) multiplies by 1.0, exact again.
class PhysicalNlos final : public NlosModel {
 public:
  PhysicalNlos(const NlosConfig& config, double resolution_factor)
      : cap_(std::max(0.0, config.multipath_cap)),
        low_rssi_ns_per_db_(std::max(0.0, config.low_rssi_ns_per_db)),
        low_rssi_ref_dbm_(config.low_rssi_ref_dbm),
        scale_(std::max(0.0, config.scale)),
        resolution_factor_(resolution_factor) {}

  // DoExcessNs without the virtual call, for the per-frame path
  // (SampleRttCycles): the same expression, so the same bits.
  double Excess(const PathGeometry& path, double rssi_dbm) const {
    double wall_delay_ns = path.crossings.excess_delay_ns;
    double multipath = path.crossings.multipath_excess;
    if (path.slabs.count > 0) {  // slabs add like walls (sim/floors.h)
      wall_delay_ns += path.slabs.excess_delay_ns;
      multipath += path.slabs.multipath_excess;
    }
    const double multipath_ns =
        kTwoOverC_ns_per_m * path.slant_range_m * std::min(multipath, cap_) * resolution_factor_;
    const double low_rssi_ns = low_rssi_ns_per_db_ * std::max(0.0, low_rssi_ref_dbm_ - rssi_dbm);
    return scale_ * (wall_delay_ns + multipath_ns + low_rssi_ns);
  }

 private:
  double DoExcessNs(const PathGeometry& path, double rssi_dbm) const override {
    return Excess(path, rssi_dbm);
  }

  double cap_;
  double low_rssi_ns_per_db_;
  double low_rssi_ref_dbm_;
  double scale_;
  double resolution_factor_;
};

// Key of one shadowing node: a SplitMix64 chain over the AP's field key and the
// node's signed indices.
// floor(g) and its integer, exactly std::floor's value: truncation toward
// zero, one down for a negative non-integer. Inline and branch-light (without
// SSE4.1, std::floor is a sequence of ~20 instructions); |g| >= 2^62 and NaN
// take std::floor.
inline double FloorExact(double g, int64_t* i) {
  if (!(std::fabs(g) < 0x1p62)) {
    const double f = std::floor(g);
    *i = static_cast<int64_t>(f);
    return f;
  }
  int64_t t = static_cast<int64_t>(g);
  t -= static_cast<double>(t) > g ? 1 : 0;
  *i = t;
  return static_cast<double>(t);
}

uint64_t NodeKey(uint64_t field_key, int64_t ix, int64_t iy) {
  uint64_t state = field_key ^ (static_cast<uint64_t>(ix) * 0x9E3779B97F4A7C15ull);
  const uint64_t h = SplitMix64(state);
  state = h ^ (static_cast<uint64_t>(iy) * 0xC2B2AE3D27D4EB4Full);
  return SplitMix64(state);
}

}  // namespace

std::unique_ptr<NlosModel> MakeNlosModel(const NlosConfig& config, double resolution_factor) {
  switch (config.model) {
    case NlosModelKind::kNone:
      return std::make_unique<NoNlos>();
    case NlosModelKind::kPhysical:
      break;
  }
  return std::make_unique<PhysicalNlos>(config, resolution_factor);
}

const char* ExchangeKindName(ExchangeKind kind) {
  switch (kind) {
    case ExchangeKind::kOneWay20Mhz:
      return "one_way_20mhz";
    case ExchangeKind::kFtm20Mhz:
      return "ftm_20mhz";
    case ExchangeKind::kFtm40Mhz:
      return "ftm_40mhz";
    case ExchangeKind::kFtm80Mhz:
      return "ftm_80mhz";
  }
  return "?";
}

double ExchangeBandwidthMhz(ExchangeKind kind) {
  switch (kind) {
    case ExchangeKind::kOneWay20Mhz:
    case ExchangeKind::kFtm20Mhz:
      return 20.0;
    case ExchangeKind::kFtm40Mhz:
      return 40.0;
    case ExchangeKind::kFtm80Mhz:
      return 80.0;
  }
  return 20.0;
}

RadioModel::RadioModel(const Scenario& scenario, const WallIndex& walls,
                       const std::vector<SimAp>& aps, uint64_t seed)
    : scenario_(&scenario),
      walls_(&walls),
      aps_(&aps),
      seed_(seed),
      phone_height_m_(scenario.client.height_m),
      slabs_(MakeSlabModel(scenario)),
      nlos_(MakeNlosModel(scenario.radio.nlos,
                          ResolutionFactor(ExchangeBandwidthMhz(scenario.radio.exchange)))),
      ftm_nlos_(MakeNlosModel(scenario.radio.nlos, ResolutionFactor(scenario.ftm.bandwidth_mhz))),
      ftm_exchange_(IsFtmExchange(scenario.radio.exchange)),
      ftm_noise_sigma_ns_(scenario.radio.noise.sigma_ns *
                          ResolutionFactor(ExchangeBandwidthMhz(scenario.radio.exchange))),
      ftm_range_sigma_m_(scenario.ftm.range_sigma_m * ResolutionFactor(scenario.ftm.bandwidth_mhz)),
      pair_offset_mean_m_(scenario.ftm.pair_offset_mean_m),
      pair_offset_sigma_m_(scenario.ftm.pair_offset_sigma_m) {
  const PathLossConfig& pl = scenario.radio.path_loss;
  ap_constants_.reserve(aps.size());
  for (size_t j = 0; j < aps.size(); ++j) {
    const SimAp& ap = aps[j];
    ApConstants k;
    k.position = ap.position;
    // Multi-floor: the mounting height is above the AP's own floor.
    k.z_m = slabs_.multi_floor() ? slabs_.FloorBaseZ(ap.floor) + ap.z_m : ap.z_m;
    k.processing_ns = ap.processing_ns;
    k.turnaround_ns = ftm_exchange_ ? 0.0 : ap.processing_ns;  // FTM removes it (Eq. 2)
    const auto model = scenario.ap_models.find(ap.model_name);
    k.jitter_ns = model != scenario.ap_models.end() ? std::max(0.0, model->second.proc_jitter_ns) : 0.0;
    if (model != scenario.ap_models.end()) {
      k.range_slope = model->second.range_slope;
      k.range_offset_m = model->second.range_offset_m;
    }
    k.rssi_at_1m_dbm = ap.tx_power_dbm - pl.reference_loss_db;
    RandomStream stream(seed, EntityKind::kAp, j, Purpose::kShadowing);
    k.shadow_key = stream.NextU64();
    ap_constants_.push_back(k);
    fans_.emplace_back(walls, ap.position);
  }
  nlos_physical_ = dynamic_cast<const PhysicalNlos*>(nlos_.get()) != nullptr;
  for (const Material& m : walls.materials()) {
    if (!(m.attenuation_db >= 0.0)) walls_only_attenuate_ = false;
  }
  path_loss_db_per_log2_d2_ = 5.0 * pl.exponent * std::log10(2.0);
  fading_sigma_db_ = pl.fading_sigma_db;
  loss_rssi50_dbm_ = scenario.radio.loss.rssi50_dbm;
  loss_width_db_ = scenario.radio.loss.width_db > 0.0 ? scenario.radio.loss.width_db : 1e-9;
  shadowing_sigma_db_ = pl.shadowing_sigma_db;
  shadowing_cell_m_ = pl.shadowing_cell_m;
  shadowing_enabled_ = shadowing_sigma_db_ > 0.0 && shadowing_cell_m_ > 0.0;
  if (shadowing_enabled_ && std::isfinite(shadowing_cell_m_)) {
    int exponent = 0;
    // A power of two (mantissa exactly 1/2) with a normal reciprocal: x * (1 /
    // cell) rounds exactly as x / cell (both are x scaled by a power of two).
    if (std::frexp(shadowing_cell_m_, &exponent) == 0.5 && exponent > -1000 && exponent < 1000) {
      shadowing_inv_cell_m_ = 1.0 / shadowing_cell_m_;
    }
  }

  // Cache the node values over the outline plus apron (where phones are).
  if (pl.shadowing_sigma_db > 0.0 && pl.shadowing_cell_m > 0.0) {
    const double margin_m = scenario.building.apron_m + pl.shadowing_cell_m;
    const double x0 = -margin_m;
    const double y0 = -margin_m;
    const double x1 = scenario.building.length_m + margin_m;
    const double y1 = scenario.building.width_m + margin_m;
    constexpr int64_t kMaxCachedNodesPerAp = 1 << 20;
    const auto ix0 = static_cast<int64_t>(std::floor(x0 / pl.shadowing_cell_m));
    const auto iy0 = static_cast<int64_t>(std::floor(y0 / pl.shadowing_cell_m));
    const int64_t nx = static_cast<int64_t>(std::floor(x1 / pl.shadowing_cell_m)) + 2 - ix0;
    const int64_t ny = static_cast<int64_t>(std::floor(y1 / pl.shadowing_cell_m)) + 2 - iy0;
    if (nx > 0 && ny > 0 && nx * ny <= kMaxCachedNodesPerAp) {
      // Filled lazily (NaN = not yet computed): phones and survey points visit
      // a fraction of the apron's nodes, and each node costs a hash and a
      // normal draw. Relaxed atomics make concurrent fills by the threads
      // sharing this model well defined; a node's value is a pure function of
      // (seed, AP, node), so whichever thread stores it stores the same bits.
      static_assert(std::atomic<double>::is_always_lock_free);
      shadow_node_count_ = static_cast<size_t>(nx * ny) * aps.size();
      shadow_nodes_ = std::make_unique<std::atomic<double>[]>(shadow_node_count_);
      for (size_t i = 0; i < shadow_node_count_; ++i) {
        shadow_nodes_[i].store(std::numeric_limits<double>::quiet_NaN(), std::memory_order_relaxed);
      }
      shadow_ix0_ = ix0;
      shadow_iy0_ = iy0;
      shadow_nx_ = nx;
      shadow_ny_ = ny;
      shadow_x_limit_ = static_cast<uint64_t>(nx - 1);
      shadow_y_limit_ = static_cast<uint64_t>(ny - 1);
    }
  }
}

double RadioModel::ComputeShadowNode(int32_t ap, int64_t ix, int64_t iy) const {
  RandomStream node(NodeKey(ap_constants_[static_cast<size_t>(ap)].shadow_key, ix, iy));
  return node.Normal();
}

double RadioModel::FillShadowNode(std::atomic<double>& slot, int32_t ap, int64_t ix,
                                  int64_t iy) const {
  const double z = ComputeShadowNode(ap, ix, iy);
  slot.store(z, std::memory_order_relaxed);
  return z;
}

double RadioModel::ShadowNode(int32_t ap, int64_t ix, int64_t iy) const {
  const int64_t cx = ix - shadow_ix0_;
  const int64_t cy = iy - shadow_iy0_;
  if (cx >= 0 && cx < shadow_nx_ && cy >= 0 && cy < shadow_ny_) {
    const auto i = static_cast<size_t>((static_cast<int64_t>(ap) * shadow_ny_ + cy) * shadow_nx_ + cx);
    return CachedShadowNode(shadow_nodes_[i], ap, ix, iy);
  }
  return ComputeShadowNode(ap, ix, iy);
}

double RadioModel::ShadowingDb(int32_t ap, Vec2 phone) const { return ShadowingAt(ap, phone); }

// Inlined into PathWithoutWalls (the per-frame path): the same operations in
// the same order, only without the call. The value crossing the old call
// boundary is a quotient, so no contraction can fuse across it either.
[[gnu::always_inline]] inline double RadioModel::ShadowingAt(int32_t ap, Vec2 phone) const {
  if (!shadowing_enabled_) return 0.0;
  // x / cell, or x * (1 / cell) when 1 / cell is exact (a power-of-two cell
  // such as the default 2 m): the same bits without the division's latency.
  const bool exact_inverse = shadowing_inv_cell_m_ > 0.0;
  const double gx = exact_inverse ? phone.x * shadowing_inv_cell_m_ : phone.x / shadowing_cell_m_;
  const double gy = exact_inverse ? phone.y * shadowing_inv_cell_m_ : phone.y / shadowing_cell_m_;
  int64_t ix = 0;
  int64_t iy = 0;
  const double fx = FloorExact(gx, &ix);
  const double fy = FloorExact(gy, &iy);
  const double u = gx - fx;
  const double v = gy - fy;
  const double w00 = (1.0 - u) * (1.0 - v);
  const double w10 = u * (1.0 - v);
  const double w01 = (1.0 - u) * v;
  const double w11 = u * v;
  double z00, z10, z01, z11;
  double sum;
  const int64_t cx = ix - shadow_ix0_;
  const int64_t cy = iy - shadow_iy0_;
  // 0 <= cx < nx - 1 and 0 <= cy < ny - 1 in one unsigned comparison each (a
  // negative index wraps to a huge value; the limits are 0 without a cache).
  if (static_cast<uint64_t>(cx) < shadow_x_limit_ && static_cast<uint64_t>(cy) < shadow_y_limit_) {
    // All four nodes in the cache (the usual case): direct loads. A node not
    // yet filled is NaN and makes the sum NaN (the weights are finite), so one
    // test covers all four; then the missing ones are filled and the same sum
    // is formed again.
    std::atomic<double>* row = &shadow_nodes_[static_cast<size_t>(
        (static_cast<int64_t>(ap) * shadow_ny_ + cy) * shadow_nx_ + cx)];
    z00 = row[0].load(std::memory_order_relaxed);
    z10 = row[1].load(std::memory_order_relaxed);
    z01 = row[shadow_nx_].load(std::memory_order_relaxed);
    z11 = row[shadow_nx_ + 1].load(std::memory_order_relaxed);
    sum = w00 * z00 + w10 * z10 + w01 * z01 + w11 * z11;
    if (!(sum == sum)) [[unlikely]] {
      z00 = CachedShadowNode(row[0], ap, ix, iy);
      z10 = CachedShadowNode(row[1], ap, ix + 1, iy);
      z01 = CachedShadowNode(row[shadow_nx_], ap, ix, iy + 1);
      z11 = CachedShadowNode(row[shadow_nx_ + 1], ap, ix + 1, iy + 1);
      sum = w00 * z00 + w10 * z10 + w01 * z01 + w11 * z11;
    }
  } else {
    z00 = ShadowNode(ap, ix, iy);
    z10 = ShadowNode(ap, ix + 1, iy);
    z01 = ShadowNode(ap, ix, iy + 1);
    z11 = ShadowNode(ap, ix + 1, iy + 1);
    sum = w00 * z00 + w10 * z10 + w01 * z01 + w11 * z11;
  }
  // sum w^2 = ((1-u)^2 + u^2) ((1-v)^2 + v^2) >= 1/4.
  const double norm2 = ((1.0 - u) * (1.0 - u) + u * u) * ((1.0 - v) * (1.0 - v) + v * v);
  return shadowing_sigma_db_ * sum / std::sqrt(norm2);
}

PathGeometry RadioModel::PathWithoutWalls(int32_t ap, Vec2 phone) const {
  PathGeometry path;
  PathWithoutWalls(ap, phone, &path);
  return path;
}

void RadioModel::PathWithoutWalls(int32_t ap, Vec2 phone, PathGeometry* path) const {
  PathWithoutWalls(ap, phone, phone_height_m_, path);
}

PathGeometry RadioModel::Path(int32_t ap, Vec2 phone, double z_m) const {
  PathGeometry path;
  PathWithoutWalls(ap, phone, z_m, &path);
  AddWalls(ap, phone, z_m, &path);
  return path;
}

Crossings RadioModel::FloorWalls(int32_t ap, Vec2 phone, double z_m) const {
  const ApConstants& k = ap_constants_[static_cast<size_t>(ap)];
  const auto walls_of = [&](int floor) -> const WallIndex& {
    const auto f = static_cast<size_t>(floor);
    return f < floor_walls_.size() && floor_walls_[f] != nullptr ? *floor_walls_[f] : *walls_;
  };
  const int fa = slabs_.FloorOfZ(k.z_m);
  const int fp = slabs_.FloorOfZ(z_m);
  if (fa == fp) return walls_of(fa).Cross(k.position, phone);
  // z(t) = za + t (zp - za), t in [0, 1]: floor f holds t between the band's
  // planes z = f h and (f + 1) h (the end floors clamp at the endpoints).
  const Vec2 d = phone - k.position;
  const double dz = z_m - k.z_m;
  Crossings sum;
  for (int f = std::min(fa, fp); f <= std::max(fa, fp); ++f) {
    const double t_lo = (slabs_.FloorBaseZ(f) - k.z_m) / dz;
    const double t_hi = (slabs_.FloorBaseZ(f + 1) - k.z_m) / dz;
    const double t0 = std::clamp(std::min(t_lo, t_hi), 0.0, 1.0);
    const double t1 = std::clamp(std::max(t_lo, t_hi), 0.0, 1.0);
    if (!(t1 > t0)) continue;
    const Crossings c = walls_of(f).Cross(k.position + t0 * d, k.position + t1 * d);
    sum.count += c.count;
    sum.attenuation_db += c.attenuation_db;
    sum.excess_delay_ns += c.excess_delay_ns;
    sum.multipath_excess += c.multipath_excess;
  }
  return sum;
}

void RadioModel::PathWithoutWalls(int32_t ap, Vec2 phone, double z_m, PathGeometry* path) const {
  const ApConstants& k = ap_constants_[static_cast<size_t>(ap)];
  const Vec2 delta = phone - k.position;
  const double planar2 = delta.x * delta.x + delta.y * delta.y;
  const double dz_m = k.z_m - z_m;  // on one floor: AP height minus client.height_m, as before
  const double slant2 = planar2 + dz_m * dz_m;
  path->planar_range_m = std::sqrt(planar2);
  path->slant_range_m = std::sqrt(slant2);
  path->crossings = Crossings{};
  // The shadowing first, so fewer values live across the log2 call (every
  // SSE register is caller-saved); the sum below keeps its operand order, so
  // the result is bit-identical.
  const double shadowing_db = ShadowingAt(ap, phone);
  // 10 n log10(max(d, 1)) = 5 n log10(2) log2(max(d^2, 1)): from d^2 (no sqrt
  // dependency) and through log2, which glibc evaluates several times faster
  // than log10 (the two agree to within a few ulps).
  const double path_loss_db = path_loss_db_per_log2_d2_ * std::log2(std::max(slant2, 1.0));
  double free_rssi_dbm = k.rssi_at_1m_dbm - path_loss_db + shadowing_db;
  path->slabs = Crossings{};
  if (slabs_.multi_floor()) {
    path->slabs = slabs_.Slabs(slabs_.SlabsCrossed(k.position, k.z_m, phone, z_m));
    if (path->slabs.count > 0) free_rssi_dbm -= path->slabs.attenuation_db;
  }
  path->free_rssi_dbm = free_rssi_dbm;
  path->mean_rssi_dbm = free_rssi_dbm;
}

void RadioModel::AddWalls(int32_t ap, Vec2 phone, PathGeometry* path) const {
  SetWalls(fans_[static_cast<size_t>(ap)].Cross(phone), path);
}

void RadioModel::AddWalls(int32_t ap, Vec2 phone, double z_m, PathGeometry* path) const {
  if (floor_walls_.empty()) [[likely]] {
    SetWalls(fans_[static_cast<size_t>(ap)].Cross(phone), path);  // AddWalls(ap, phone, path)
  } else {
    SetWalls(FloorWalls(ap, phone, z_m), path);
  }
}

PathGeometry RadioModel::Path(int32_t ap, Vec2 phone) const {
  PathGeometry path = PathWithoutWalls(ap, phone);
  AddWalls(ap, phone, &path);
  return path;
}

bool RadioModel::DeliveredByFormula(double x, double u) {
  const double p_fail = 1.0 / (1.0 + std::exp(x));
  return u >= p_fail;
}

double RadioModel::MeanRttNs(int32_t ap, const PathGeometry& path, double rssi_dbm,
                             double client_offset_ns) const {
  return ExchangeMeanRttNs(ap, path, rssi_dbm, client_offset_ns, false);
}

double RadioModel::FtmBaselineMeanRttNs(int32_t ap, const PathGeometry& path, double rssi_dbm,
                                        double client_offset_ns) const {
  return ExchangeMeanRttNs(ap, path, rssi_dbm, client_offset_ns, true);
}

double RadioModel::ExchangeMeanRttNs(int32_t ap, const PathGeometry& path, double rssi_dbm,
                                     double client_offset_ns, bool ftm_baseline) const {
  const ApConstants& k = ap_constants_[static_cast<size_t>(ap)];
  // The crowd's exchange: its turnaround (0 for FTM) and NLOS at radio.exchange's
  // bandwidth; the FTM baseline's: t_proc kept (the caller subtracts it) and
  // NLOS at ftm.bandwidth_mhz.
  const double turnaround_ns = ftm_baseline ? k.processing_ns : k.turnaround_ns;
  const NlosModel& nlos = ftm_baseline ? *ftm_nlos_ : *nlos_;
  // range_slope 1 and range_offset_m 0 (every default) leave d's bits as they are.
  const double los_ns = PredictRttNs(k.range_slope * path.slant_range_m + k.range_offset_m,
                                     turnaround_ns + client_offset_ns);
  return los_ns + nlos.ExcessNs(path, rssi_dbm);
}

double RadioModel::FtmPairOffsetNs(int32_t device, int32_t ap) const {
  if (!ftm_exchange_ || device < 0) return 0.0;
  RandomStream pair(seed_, EntityKind::kDevice, static_cast<uint64_t>(device) * 65536u + static_cast<uint64_t>(ap),
                    Purpose::kFtmRanges);
  return pair.Normal(pair_offset_mean_m_, pair_offset_sigma_m_) * kTwoOverC_ns_per_m;
}

double RadioModel::SampleFtmRttNs(int32_t ap, const PathGeometry& path, double rssi_dbm,
                                  double client_offset_ns, RandomStream& rng) const {
  const NoiseConfig& noise = scenario_->radio.noise;
  double rtt_ns = MeanRttNs(ap, path, rssi_dbm, client_offset_ns);
  // Timing noise: the Cramer-Rao bound of a time-of-arrival estimate falls as
  // 1 / (RMS bandwidth), so sigma_ns (its 20 MHz value) times 20 / B.
  if (ftm_noise_sigma_ns_ > 0.0) rtt_ns += ftm_noise_sigma_ns_ * rng.Normal();
  if (noise.outlier_fraction > 0.0 && rng.Uniform() < noise.outlier_fraction) {
    rtt_ns += rng.Exponential(noise.outlier_scale_ns);
  }
  return rtt_ns;
}

int64_t RadioModel::SampleRttCycles(int32_t ap, const PathGeometry& path, double rssi_dbm,
                                    double client_offset_ns, RandomStream& rng) const {
  const NoiseConfig& noise = scenario_->radio.noise;
  // MeanRttNs(ap, path, rssi_dbm, client_offset_ns) written out (called for
  // every delivered frame): Eq. 1's line with the crowd exchange's turnaround,
  // plus the NLOS excess, the physical model called through its final class
  // (no virtual call). The same operations in the same order: the same bits.
  const ApConstants& k = ap_constants_[static_cast<size_t>(ap)];
  const double los_ns = PredictRttNs(k.range_slope * path.slant_range_m + k.range_offset_m,
                                     k.turnaround_ns + client_offset_ns);
  const double excess_ns = nlos_physical_
                               ? static_cast<const PhysicalNlos&>(*nlos_).Excess(path, rssi_dbm)
                               : nlos_->ExcessNs(path, rssi_dbm);
  double rtt_ns = los_ns + excess_ns;
  if (noise.sigma_ns > 0.0) rtt_ns += noise.sigma_ns * rng.Normal();
  if (noise.outlier_fraction > 0.0 && rng.Uniform() < noise.outlier_fraction) {
    rtt_ns += rng.Exponential(noise.outlier_scale_ns);
  }
  const double jitter_ns = ap_constants_[static_cast<size_t>(ap)].jitter_ns;
  if (jitter_ns > 0.0) rtt_ns += jitter_ns * rng.Normal();
  const double phase = rng.Uniform();
  return static_cast<int64_t>(std::floor(rtt_ns * kCyclesPerNs + phase));
}

}  // namespace peeploc::sim
