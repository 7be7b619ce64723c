// Radio and ranging: RSSI, frame loss and the one-way RTT of a dummy frame.
//
//   rssi_dbm = tx_power_dbm - L0 - 10 n log10(d) - sum(wall attenuation)
//              + shadowing(AP, position) + fading            (log-distance model)
//   t_rtt_ns = PredictRttNs(d, t_proc + client_offset, 2/c)  (paper Eq. 1)
//              + nlos_excess_ns(path) + noise                (Section 1, Fig. 3)
//   rtt_cycles = floor((t_rtt_ns + phase) * 6 / 25)          (240 MHz counter)
//
// d is the 3-D slant range (AP height vs phone height) while the paper's fits
// are 2-D. The NLOS excess is a pluggable physical model (NlosModel), never a
// per-AP slope drawn at random: docs/nlos-model.md gives its equations.
#pragma once

#include <atomic>
#include <bit>
#include <cmath>
#include <cstdint>
#include <memory>
#include <vector>

#include "peeploc/core/geometry.h"
#include "peeploc/core/random.h"
#include "peeploc/core/units.h"
#include "peeploc/core/walls.h"
#include "peeploc/sim/aps.h"
#include "peeploc/sim/floors.h"
#include "peeploc/sim/scenario.h"

namespace peeploc::sim {

// The geometry of one AP-phone path, independent of per-frame randomness.
struct PathGeometry {
  double slant_range_m = 0.0;   // 3-D
  double planar_range_m = 0.0;  // 2-D
  Crossings crossings;          // walls on the direct path
  double mean_rssi_dbm = 0.0;   // path loss + walls + shadowing (no fading)
  // The same without the walls' attenuation: mean_rssi_dbm = free_rssi_dbm -
  // crossings.attenuation_db, so free_rssi_dbm >= mean_rssi_dbm whenever
  // attenuations are >= 0 (RadioModel::walls_only_attenuate()).
  double free_rssi_dbm = 0.0;
  // Multi-floor buildings (sim/floors.h): the slabs on the straight 3-D path;
  // their P.1238 loss is in free_rssi_dbm (and so in mean_rssi_dbm), their
  // NLOS excess joins the walls' (docs/nlos-model.md). Zero on one floor.
  Crossings slabs;
};

// NLOS excess delay of one path (ns, >= 0).
class NlosModel {
 public:
  virtual ~NlosModel() = default;
  double ExcessNs(const PathGeometry& path, double rssi_dbm) const {
    return DoExcessNs(path, rssi_dbm);
  }

 private:
  virtual double DoExcessNs(const PathGeometry& path, double rssi_dbm) const = 0;
};

// The model NlosConfig::model names; never null. `resolution_factor` is the
// exchange's 20 MHz / B (ResolutionFactor): it multiplies the multipath term
// (docs/nlos-model.md "Bandwidth"); 1, the 20 MHz channel, is the model as before.
std::unique_ptr<NlosModel> MakeNlosModel(const NlosConfig& config, double resolution_factor = 1.0);

// radio.exchange (scenario.h): its YAML name, whether it is two-sided FTM, its
// channel bandwidth, and the first-path resolution factor 20 MHz / B of a
// bandwidth (1 at 20 MHz, 0.25 at 80 MHz).
const char* ExchangeKindName(ExchangeKind kind);
inline bool IsFtmExchange(ExchangeKind kind) { return kind != ExchangeKind::kOneWay20Mhz; }
double ExchangeBandwidthMhz(ExchangeKind kind);
inline double ResolutionFactor(double bandwidth_mhz) { return 20.0 / bandwidth_mhz; }

// One ranging reading as the dataset stores it (CrowdTable, TestReadingTable).
struct RangingReading {
  int64_t rtt_cycles = 0;
  double rtt_ns = 0.0;
};

class RadioModel {
 public:
  RadioModel(const Scenario& scenario, const WallIndex& walls, const std::vector<SimAp>& aps,
             uint64_t seed);

  // Deterministic part of the link (shadowing is a fixed field per AP, seeded by
  // (seed, kAp, ap, kShadowing) and interpolated over shadowing_cell_m).
  PathGeometry Path(int32_t ap, Vec2 phone) const;
  // Path() in two steps, for callers that can often decide without the walls:
  // PathWithoutWalls() fills the ranges and free_rssi_dbm (crossings empty,
  // mean_rssi_dbm = free_rssi_dbm); AddWalls() then completes it into exactly
  // Path(ap, phone).
  PathGeometry PathWithoutWalls(int32_t ap, Vec2 phone) const;
  // The same written into *path (every field), e.g. a memo's slot without a
  // temporary and its copy.
  void PathWithoutWalls(int32_t ap, Vec2 phone, PathGeometry* path) const;
  // The same for a phone at height z_m above the ground floor (sim/floors.h;
  // the overloads without it put the phone at client.height_m, floor 0), with
  // the slabs between phone and AP. PhoneZ(NaN) = client.height_m.
  void PathWithoutWalls(int32_t ap, Vec2 phone, double z_m, PathGeometry* path) const;
  PathGeometry Path(int32_t ap, Vec2 phone, double z_m) const;
  double PhoneZ(double z_m) const { return z_m == z_m ? z_m : phone_height_m_; }
  const SlabModel& slabs() const { return slabs_; }
  void AddWalls(int32_t ap, Vec2 phone, PathGeometry* path) const;
  // building.floors.layouts (sim/building.h): floor f's walls are
  // *floor_walls[f]; set once after construction, before any path. Then the
  // walls of a path are counted per floor segment of the straight 3-D path
  // (FloorWalls) and SameWalls' reuse does not apply (per_floor_walls()).
  // Never set (every floor repeats floor 0): nothing changes.
  void SetFloorWalls(std::vector<const WallIndex*> floor_walls) { floor_walls_ = std::move(floor_walls); }
  bool per_floor_walls() const { return !floor_walls_.empty(); }
  // AddWalls for a phone at height z_m (PhoneZ): with per-floor walls,
  // SetWalls(FloorWalls(ap, phone, z_m)); otherwise AddWalls(ap, phone, path).
  void AddWalls(int32_t ap, Vec2 phone, double z_m, PathGeometry* path) const;
  // The walls on the straight 3-D path from AP `ap` to (phone, z_m): the part
  // of the path within floor f's height band [f h, (f + 1) h) crosses floor
  // f's walls (walls run a floor's full height); the sums over the floors. A
  // wall exactly at a slab's crossing point is counted on both floors that
  // have it (a set of measure zero). One floor segment: WallIndex::Cross.
  Crossings FloorWalls(int32_t ap, Vec2 phone, double z_m) const;
  // AddWalls() with crossings known to be this path's (e.g. reused under
  // SameWalls): path->crossings = crossings, mean_rssi_dbm = free_rssi_dbm -
  // attenuation, the same arithmetic, so the same bits.
  static void SetWalls(const Crossings& crossings, PathGeometry* path) {
    path->crossings = crossings;
    path->mean_rssi_dbm = path->free_rssi_dbm - crossings.attenuation_db;
  }
  // True only if the walls between AP `ap` and q1 are exactly those between it
  // and q0, given that the closed segment q0-q1 meets no wall (the caller's
  // part, e.g. both points in one wall_index().Clearance disk): see
  // WallFan::SameCrossings.
  bool SameWalls(int32_t ap, Vec2 q0, Vec2 q1) const {
    return fans_[static_cast<size_t>(ap)].SameCrossings(q0, q1);
  }
  // The same, with *angle carrying q0's pseudo-angle from AP `ap` in and q1's
  // out (NaN: unknown), for a chain of calls per AP (WallFan::SameCrossings).
  bool SameWalls(int32_t ap, Vec2 q0, Vec2 q1, double* angle) const {
    return fans_[static_cast<size_t>(ap)].SameCrossings(q0, q1, angle);
  }
  // The same answer, with the chain's free gap (WallFan::Chain): most steps of
  // a walk are decided by one pseudo-angle and two compares.
  bool SameWalls(int32_t ap, Vec2 q0, Vec2 q1, WallFan::Chain* chain) const {
    return fans_[static_cast<size_t>(ap)].SameCrossings(q0, q1, chain);
  }
  const WallIndex& wall_index() const { return *walls_; }
  // Whether every material attenuates (>= 0 dB), i.e. free_rssi_dbm bounds the
  // mean RSSI from above.
  bool walls_only_attenuate() const { return walls_only_attenuate_; }
  // A beacon's or ACK's RSSI: mean plus per-frame fading,
  // SampleRssi(path, rng) == path.mean_rssi_dbm + FadingDb(rng).
  // (Inline: called for every frame and beacon.)
  double SampleRssi(const PathGeometry& path, RandomStream& rng) const {
    return path.mean_rssi_dbm + FadingDb(rng);
  }
  double FadingDb(RandomStream& rng) const {
    const double sigma = fading_sigma_db_;
    return sigma > 0.0 ? sigma * rng.Normal() : 0.0;
  }
  // Whether a frame exchange at this RSSI succeeds (logistic in RSSI). Inline:
  // called for every frame and strong beacon.
  bool SampleDelivered(double rssi_dbm, RandomStream& rng) const {
    const double x = (rssi_dbm - loss_rssi50_dbm_) / loss_width_db_;
    const double u = rng.Uniform();  // the one draw, whatever the branch
    // A strong link (x well above 0) fails with p_fail = 1 / (1 + e^x) < e^-x
    // = 2^-(x log2 e) <= 2^-m, m = floor(x log2 e) taken conservatively low.
    // The computed p_fail (exp within an ulp, two roundings) stays below twice
    // that, so u >= 2^(1-m) decides u >= p_fail without the exp: the same
    // outcome, only cheaper (most frames and beacons are far above rssi50).
    if (x >= 2.0 && x <= 700.0) {  // m in [2, 1009]: 2^(1-m) is a normal double
      const auto m = static_cast<int64_t>(x * (1.4426950408889634 * (1.0 - 1e-9)));
      const double bound = std::bit_cast<double>(static_cast<uint64_t>(1024 - m) << 52);  // 2^(1-m)
      if (u >= bound) return true;
    }
    return DeliveredByFormula(x, u);
  }
  // The sniffer's cycle count for one dummy-frame/ACK exchange.
  int64_t SampleRttCycles(int32_t ap, const PathGeometry& path, double rssi_dbm,
                          double client_offset_ns, RandomStream& rng) const;
  // One reading of the scenario's radio.exchange: one-way, SampleRttCycles and
  // its cycles in ns (the same draws, the same bits); FTM, SampleFtmRttNs and
  // rtt_cycles = llround(rtt_ns * 6 / 25), as the interchange import stores a
  // range_m. Inline: called for every delivered frame.
  // `device` (the client model's index, -1: none) picks the FTM pair offset.
  RangingReading SampleReading(int32_t ap, const PathGeometry& path, double rssi_dbm,
                               double client_offset_ns, RandomStream& rng, int32_t device = -1) const {
    RangingReading r;
    if (!ftm_exchange_) [[likely]] {
      r.rtt_cycles = SampleRttCycles(ap, path, rssi_dbm, client_offset_ns, rng);
      r.rtt_ns = CyclesToNs(r.rtt_cycles);
    } else {
      r.rtt_ns = SampleFtmRttNs(ap, path, rssi_dbm, client_offset_ns + FtmPairOffsetNs(device, ap), rng);
      r.rtt_cycles = std::llround(r.rtt_ns * 6.0 / 25.0);
    }
    return r;
  }
  // A two-sided FTM exchange (paper Eq. 2) on the radio.exchange bandwidth B:
  //   rtt_ns = 2 (range_slope d + range_offset_m) / c + t_client + E_nlos(B)
  //            + (20/B) N(0, s^2) + Bern(p) Exp(m_out)
  // no turnaround (t_proc, proc_jitter_ns) and no 240 MHz counter: FTM
  // timestamps at the radios in units of 0.1 ns or finer. Draws: one normal
  // (s > 0), one uniform (p > 0), one exponential (an outlier).
  double SampleFtmRttNs(int32_t ap, const PathGeometry& path, double rssi_dbm,
                        double client_offset_ns, RandomStream& rng) const;
  // The fixed range offset of an FTM (client model, AP) pair (paper Fig. 2,
  // Section 1: FTM pairs keep an offset the protocol does not remove), in RTT
  // ns: o ~ N(ftm.pair_offset_mean_m, ftm.pair_offset_sigma_m^2) * 2 / c, drawn
  // from the stream of the FTM baseline's pair offset (sim/src/baseline_data.cc),
  // so a pair has one offset in both. 0 for the one-way exchange (its per-AP
  // offset is t_proc) and for device -1.
  double FtmPairOffsetNs(int32_t device, int32_t ap) const;
  // The noise-free mean reading (ns) of the scenario's exchange for this path,
  // with NLOS excess at the given RSSI: one-way, 2 d / c + t_proc + t_client +
  // E_nlos; FTM, the same without t_proc. Used by tests and the calibration.
  double MeanRttNs(int32_t ap, const PathGeometry& path, double rssi_dbm,
                   double client_offset_ns) const;
  // The same for the FTM baseline's exchange (ftm.bandwidth_mhz, sim/src/
  // baseline_data.cc): 2 d / c + t_proc + t_client + E_nlos at that bandwidth
  // (t_proc kept so the baseline's subtraction of it is exact arithmetic).
  double FtmBaselineMeanRttNs(int32_t ap, const PathGeometry& path, double rssi_dbm,
                              double client_offset_ns) const;
  // The FTM baseline's per-reading noise sigma (m): ftm.range_sigma_m at
  // ftm.bandwidth_mhz (its 20 MHz value times 20 / B).
  double FtmBaselineRangeSigmaM() const { return ftm_range_sigma_m_; }
  // The AP's shadowing field at a position (dB, marginal N(0, sigma^2)); part
  // of Path().mean_rssi_dbm, exposed for tests.
  double ShadowingDb(int32_t ap, Vec2 phone) const;

 private:
  // Per-AP constants cached at construction so the per-frame path does no map
  // look-ups.
  struct ApConstants {
    Vec2 position;
    double z_m = 0.0;             // AP height above the ground floor
    double processing_ns = 0.0;   // true t_proc
    double turnaround_ns = 0.0;   // t_proc in the crowd's readings: 0 for an FTM exchange
    double jitter_ns = 0.0;       // per-frame turnaround jitter of the AP model
    double range_slope = 1.0;     // the AP model's LOS ranging line (ApModelConfig)
    double range_offset_m = 0.0;
    double rssi_at_1m_dbm = 0.0;  // tx power - reference loss
    uint64_t shadow_key = 0;      // key of the AP's shadowing field
  };
  // MeanRttNs (ftm_baseline false) and FtmBaselineMeanRttNs (true).
  double ExchangeMeanRttNs(int32_t ap, const PathGeometry& path, double rssi_dbm,
                           double client_offset_ns, bool ftm_baseline) const;
  double ShadowingAt(int32_t ap, Vec2 phone) const;  // ShadowingDb's body (inline in radio.cc)
  // SampleDelivered's formula: u >= p_fail = 1 / (1 + exp(x)).
  static bool DeliveredByFormula(double x, double u);
  double ShadowNode(int32_t ap, int64_t ix, int64_t iy) const;
  double ComputeShadowNode(int32_t ap, int64_t ix, int64_t iy) const;
  // A cached node: its value, computed and stored on first use.
  double CachedShadowNode(std::atomic<double>& slot, int32_t ap, int64_t ix, int64_t iy) const {
    const double z = slot.load(std::memory_order_relaxed);
    return z == z ? z : FillShadowNode(slot, ap, ix, iy);
  }
  double FillShadowNode(std::atomic<double>& slot, int32_t ap, int64_t ix, int64_t iy) const;

  const Scenario* scenario_;
  const WallIndex* walls_;
  const std::vector<SimAp>* aps_;
  uint64_t seed_;
  double phone_height_m_;
  SlabModel slabs_;
  std::unique_ptr<NlosModel> nlos_;      // at radio.exchange's bandwidth
  std::unique_ptr<NlosModel> ftm_nlos_;  // at ftm.bandwidth_mhz (the FTM baseline)
  bool nlos_physical_ = false;           // nlos_ is the physical model (called directly per frame)
  bool ftm_exchange_ = false;            // radio.exchange is an ftm_* kind
  double ftm_noise_sigma_ns_ = 0.0;      // radio.noise.sigma_ns * 20 / B (FTM exchange)
  double ftm_range_sigma_m_ = 0.0;       // ftm.range_sigma_m * 20 / ftm.bandwidth_mhz
  double pair_offset_mean_m_ = 0.0;      // ftm.pair_offset_mean_m, _sigma_m
  double pair_offset_sigma_m_ = 0.0;
  std::vector<ApConstants> ap_constants_;
  // Per AP: the walls as seen from the AP (exactly WallIndex::Cross from it).
  std::vector<WallFan> fans_;
  std::vector<const WallIndex*> floor_walls_;  // SetFloorWalls; empty: floor 0's everywhere
  bool walls_only_attenuate_ = true;
  double path_loss_db_per_log2_d2_ = 0.0;  // 5 n log10(2): 10 n log10(d) = that * log2(d^2)
  double shadowing_sigma_db_ = 0.0;
  bool shadowing_enabled_ = false;     // sigma > 0 and cell > 0
  double shadowing_inv_cell_m_ = 0.0;  // 1 / cell when exact (power-of-two cell), else 0
  double fading_sigma_db_ = 0.0;
  double loss_rssi50_dbm_ = 0.0;
  double loss_width_db_ = 1e-9;  // loss.width_db, or 1e-9 when not positive
  double shadowing_cell_m_ = 0.0;
  // Shadowing node values cached over the building plus apron: node (ix, iy) of
  // AP a at shadow_nodes_[(a * shadow_ny_ + iy - shadow_iy0_) * shadow_nx_ +
  // ix - shadow_ix0_], NaN until first used (filled lazily, relaxed atomics:
  // the model is shared by the simulation's threads); nodes outside are
  // computed on the fly (same values).
  int64_t shadow_ix0_ = 0;
  int64_t shadow_iy0_ = 0;
  int64_t shadow_nx_ = 0;
  int64_t shadow_ny_ = 0;
  uint64_t shadow_x_limit_ = 0;  // nx - 1: cells whose four nodes are all cached
  uint64_t shadow_y_limit_ = 0;  // ny - 1
  size_t shadow_node_count_ = 0;
  std::unique_ptr<std::atomic<double>[]> shadow_nodes_;
};

}  // namespace peeploc::sim
