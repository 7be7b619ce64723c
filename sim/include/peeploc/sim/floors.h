// Multi-floor buildings (building.floors, docs/scenarios.md "Floors"): the
// vertical geometry, the slabs a straight 3-D path crosses, the barometer and
// its floor-change detector.
//
// Heights are absolute, metres above the ground floor's floor: floor f spans
// [f h, (f + 1) h) with h = building.floors.height_m, and a slab lies in the
// plane z = k h (k = 1 .. count - 1) over the building outline. A phone on
// floor f is at z = f h + client.height_m, an AP at f h + its z_m.
//
// Slab loss (ITU-R P.1238-11, Eq. 1 and Table 3, office, 1.8-2 GHz; the
// 2.4 GHz rows are not tabulated there):
//   L_f(n) = 0 for n = 0,  slab_loss_db + slab_loss_extra_db (n - 1) for n >= 1
// NLOS excess per slab crossed: slab_material's excess_delay_ns and
// multipath_excess, the wall terms of docs/nlos-model.md.
//
// Barometer (per phone; docs/parameters.md "Barometer"):
//   p_k = p_ground - rho g z_k + b + d_k + n_k
//   b ~ N(0, bias_sigma_pa^2) once per device, d_k a random walk with increments
//   N(0, drift^2 dt), n_k ~ N(0, noise_pa^2); rho g = kPaPerM (ISA air at sea
//   level: 1.225 kg/m^3 x 9.80665 m/s^2), so a height is (p_ref - p) / kPaPerM.
//
// Floor-change detector: the height track cut into blocks of W readings; an
// alarm where two adjacent blocks' means differ by more than a threshold T.
// With white noise s (m) and random-walk drift q = (drift / kPaPerM)^2 dt per
// reading, the difference D of two adjacent block means on a flat track is
// normal with
//   Var D = 2 s^2 / W + q (2 W^2 + 1) / (3 W)
// (each of the 2W - 1 increments between the blocks' readings enters D with
// weight min(m, 2W - m) / W), so the false-alarm probability per comparison is
//   P_fa = erfc(T / sqrt(2 Var D)).
#pragma once

#include <cstdint>
#include <vector>

#include "peeploc/core/dataset.h"
#include "peeploc/core/geometry.h"
#include "peeploc/core/random.h"
#include "peeploc/core/walls.h"
#include "peeploc/sim/mobility.h"
#include "peeploc/sim/scenario.h"

namespace peeploc::sim {

inline constexpr double kPaPerM = 1.225 * 9.80665;  // rho g of ISA sea-level air
inline constexpr double kGroundPressurePa = 101325.0;

// The slabs of one building, resolved from the scenario (material looked up).
struct SlabModel {
  int count = 1;            // floors
  double height_m = 3.5;
  Rect outline;             // slabs cover the outline
  // ... except these openings (building.floors.links[].opening_m, the
  // stairwells): squares through every slab.
  std::vector<Rect> openings;
  double loss_db = 15.0;
  double loss_extra_db = 4.0;
  double excess_delay_ns = 0.0;
  double multipath_excess = 0.0;

  bool multi_floor() const { return count > 1; }
  double FloorBaseZ(int floor) const { return static_cast<double>(floor) * height_m; }
  // The floor whose span holds z, clamped to [0, count - 1].
  int FloorOfZ(double z_m) const;
  // A phone's floor: the nearest floor level to its feet (z - client height),
  // so a stair leg changes floor half way (FloorTruth, core/dataset.h).
  int PhoneFloor(double z_m, double client_height_m) const {
    return FloorOfZ(z_m - client_height_m + 0.5 * height_m);
  }
  // Slabs the straight segment (a, za) - (b, zb) crosses: planes z = k h,
  // 1 <= k < count, strictly between za and zb, whose intersection point lies
  // inside the outline (outdoors there is no slab) and in no opening (a
  // stairwell's, where there is none either).
  int SlabsCrossed(Vec2 a, double za_m, Vec2 b, double zb_m) const;
  bool InOpening(Vec2 p) const;  // p in one of `openings`
  // Attenuation (P.1238 L_f(n)) and NLOS sums of n slabs, as a Crossings
  // (count = n).
  Crossings Slabs(int n) const;
};

SlabModel MakeSlabModel(const Scenario& scenario);

// Pressure readings (Pa) at the given times and true heights; draws the bias,
// then per reading the drift increment and the noise, from `rng`.
std::vector<double> SimulateBarometerPa(const BarometerConfig& config,
                                        const std::vector<int64_t>& time_ns,
                                        const std::vector<double>& z_m, RandomStream& rng);
// Height implied by a pressure relative to a reference reading (m).
inline double BaroHeightM(double pressure_pa, double reference_pa) {
  return (reference_pa - pressure_pa) / kPaPerM;
}

// Indices b (>= 1) of the blocks whose mean height differs from block b - 1's
// by more than threshold_m; block b holds readings [b W, (b + 1) W). A
// trailing partial block is ignored.
std::vector<int64_t> DetectFloorChanges(const std::vector<double>& height_m, int window,
                                        double threshold_m);
// P_fa per comparison on a flat track (header comment): noise_m and
// drift_m_per_sqrt_s in metres, readings dt_s apart.
double FloorChangeFalseAlarmProbability(double noise_m, double drift_m_per_sqrt_s, double dt_s,
                                        int window, double threshold_m);

// ---- what Simulate() adds on multi-floor buildings (sim/simulate.cc) -------

// /floors: each floor's height.
std::vector<double> FloorBaseHeights(const SlabModel& slabs);
// A test candidate's floor, uniform over the floors, from (seed, kTestPoint,
// candidate, kFloor); 0 on one floor (no draw).
int DrawTestFloor(const SlabModel& slabs, uint64_t seed, uint64_t candidate);
// One walk's barometer heights (above its first reading) and its true heights
// and floors, appended aligned with the walk's trajectory rows; the barometer
// draws from (seed, kWalk, walk, kBarometer).
void AppendWalkFloors(const Scenario& scenario, const SlabModel& slabs, uint64_t seed,
                      int32_t walk, const WalkSamples& samples, FloorObservations* obs,
                      FloorTruth* truth);
// A static test point's barometer height above a ground-level reference of its
// device: the feet's height plus N(0, noise^2 (1 + 1 / n) + drift^2 age), n =
// one reading a second over test_points.duration_s, from (seed, kTestPoint,
// candidate, kBarometer).
double TestBaroHeightM(const Scenario& scenario, const SlabModel& slabs, uint64_t seed,
                       uint64_t candidate, int floor);

}  // namespace peeploc::sim
