// The multi-floor path of `peeploc` (issue 19; docs/estimators.md "Floors"):
// a small code path run after the 2-D fits, only on multi-floor data
// (FloorObservations::count() > 1). One floor never reaches it, so single-floor
// results are those of the 2-D pipeline bit for bit.
//
// Geometry (the simulator's, sim/floors.h): floor f's floor lies at the height
// b_f of /floors; a phone on floor f is at z = b_f + h_p, an AP at z = b_f + h_a,
// h_a and h_p the building's mounting heights (/floors attributes ap_height_m,
// phone_height_m: the scenario's aps.height_m and client.height_m; 2.5 m and
// 1.3 m, kApHeightM and kPhoneHeightM, when a file has none). Ranges are slant
// ranges in 3-D:
//
//   d_i = sqrt((x_i - x_a)^2 + (y_i - y_a)^2 + (z_i - z_a)^2)
//
// 1. The crowd's floor: each walk's barometer heights (/trajectory_baro,
//    relative to its first reading, outdoors at ground level) smoothed over
//    2 kBaroHalfWindow + 1 samples, interpolated at the crowd row's time and
//    snapped to the nearest floor level b_f (CrowdFloors).
// 2. AP discovery in 3-D, the AP's floor a discrete variable (RefineMapFloors):
//    Eq. 6 with slant ranges,
//      min over f, (x, y, c) of  sum_i (t_i - (2/c_light d_i(x, y, b_f + h_a) + c))^2,
//    (x, y) in the box, c in [c_min, c_max]; per floor a bounded LM from the
//    2-D fit's (x, y, c) and from the centroid of that floor's samples. The
//    floor: the one whose samples hear the AP loudest for their distance (per
//    floor the median of rssi + 20 log10 d, a slab costing 15 dB), else (no
//    RSSI) the floor with the least cost; then Eq. 7's slope on the slant
//    ranges. The 2-D fit supplies the start and the device offsets.
// 3. The floor-deciding client fix (LocateFloors), Eq. 8 extended: per floor f
//    Eq. 8 with slant ranges at z = b_f + h_p (bounded LM from the
//    planar fix), and the floor maximising
//      log L_f = -(n/2) log(RSS_f / n) - (h_baro - b_f)^2 / (2 sigma_b^2)
//    (the ranging likelihood with its noise variance profiled out, n APs, plus
//    the barometer's Gaussian prior; RSS_f floored at n (1 ns)^2 so a noise-free
//    fit stays finite).
#pragma once

#include <cstdint>
#include <vector>

#include "peeploc/core/ap_map.h"
#include "peeploc/core/dataset.h"
#include "peeploc/core/status.h"
#include "peeploc/estimators/estimator.h"
#include "peeploc/estimators/stages.h"

namespace peeploc::est {

// Default mounting heights above the own floor (core/dataset.h; the
// simulator's aps.height_m and client.height_m defaults, docs/parameters.md),
// taken when the data carries none.
inline constexpr double kApHeightM = kDefaultApHeightM;
inline constexpr double kPhoneHeightM = kDefaultPhoneHeightM;
// Barometer smoothing half-window, trajectory samples (about one per step).
inline constexpr int kBaroHalfWindow = 2;
// The locator's barometer prior sigma_b (m): about 3x the simulated test-point
// barometer error (sqrt(noise^2 (1 + 1/n) + drift^2 age) = 0.17 m with the
// defaults of docs/parameters.md "Barometer"), so that a consistent ranging
// fit can overrule a barometer that is off by about a floor.
inline constexpr double kBaroPriorSigmaM = 0.5;

// Index of the floor level nearest to a height (ties: the lower floor).
int32_t NearestFloor(const std::vector<double>& floor_base_z_m, double z_m);

// Step 1: the floor of every crowd row (aligned with obs.crowd). A walk
// without barometer samples (or data without /trajectory_baro) is on floor 0.
std::vector<int32_t> CrowdFloors(const Observations& obs);

struct FloorFitOptions {
  Rect bounds;  // search box for (x, y) (the outline plus margin)
  double offset_min_ns = 8000.0, offset_max_ns = 12000.0;
  double slope_min_ns_per_m = 0.5 * kTwoOverC_ns_per_m;
  double slope_max_ns_per_m = 5.0 * kTwoOverC_ns_per_m;
  int max_iterations = 50;
  // A floor with fewer than this many samples gets no centroid start.
  int min_samples = 10;
};

// Step 2 on a 2-D map built from `obs` (aligned with obs.aps, device offsets
// by device index): every converged AP is refitted in 3-D and gets its floor
// and height; its status becomes kNoConvergence when no floor's fit converges.
// `crowd_floor` is CrowdFloors(obs).
Status RefineMapFloors(const Observations& obs, const std::vector<int32_t>& crowd_floor,
                       const FloorFitOptions& options, ApMap* map);
// The same on crowd samples alone (the map store's reservoirs: each sample's
// floor in crowd.floor, the building's in crowd.floor_base_z_m; aligned with
// crowd.bssid). The Observations form gathers its crowd (GatherCrowdSamples)
// and calls this, so both give the same map on the same samples in the same
// order. A sample floor outside the building is an error; fewer than two
// floors leave the map as it is.
Status RefineMapFloors(const CrowdSamples& crowd, const FloorFitOptions& options, ApMap* map);

struct FloorLocateOptions {
  Rect bounds;
  int max_iterations = 50;
  bool aggregate_median = true;
  double baro_sigma_m = kBaroPriorSigmaM;
  // false: the barometer prior alone decides the floor (tests, ablation).
  bool use_ranging = true;
  // false: the ranging likelihood alone decides the floor (the locator's
  // floor_prior=none; issue 19's barometer-free measurement).
  bool use_baro_prior = true;
};

// Step 3: one ClientFix per test point, with its floor and height. An error
// when the map is 2-D (an AP without a floor).
Result<std::vector<ClientFix>> LocateFloors(const ApMap& map, const Observations& obs,
                                            const FloorLocateOptions& options);

}  // namespace peeploc::est
