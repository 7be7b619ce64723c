// Pedestrians (paper Sections 4.2 and 6.2): a walk starts outdoors on the apron,
// goes to an entrance and on inside along corridors and through doors. Outdoors
// the phone's position comes from GPS+IMU fusion with a time-correlated
// (Gauss-Markov) error; the reported accuracy degrades past the entrance, and
// when it exceeds gps.switch_accuracy_m the phone switches to PDR from its last
// fused estimate. PDR integrates steps with a step-length scale error, a heading
// bias and a heading random walk. The walk ends after crowd.pdr_limit_m of PDR
// distance. The estimators only ever see the estimated positions.
#pragma once

#include <cstdint>
#include <vector>

#include "peeploc/core/geometry.h"
#include "peeploc/core/random.h"
#include "peeploc/sim/building.h"
#include "peeploc/sim/scenario.h"

namespace peeploc::sim {

// One sample per step (and one at the start, and one at each route corner, so
// that the linear interpolation between samples follows the route exactly and
// never cuts a corner through a wall). Between samples the true position moves
// linearly; the estimate is held piecewise linear as well.
struct WalkSamples {
  std::vector<int64_t> time_ns;   // relative to the walk's start (0 first)
  std::vector<Vec2> true_position;
  std::vector<Vec2> est_position;
  std::vector<uint8_t> source;    // PositionSource
  int64_t switch_ns = -1;         // first time on PDR (-1: never switched)
  int64_t end_ns = 0;
  int64_t entry_ns = -1;          // time the true path crosses the outline
  // Multi-floor buildings only (building.floors.count > 1; empty otherwise):
  // the phone's true height above the ground floor (sim/floors.h), aligned
  // with time_ns, linear along a stair or elevator leg.
  std::vector<double> true_z_m;

  // Linear interpolation at time t (clamped to [0, end_ns]); O(log n), or O(1)
  // amortised with the hint (index of the last segment used).
  Vec2 TrueAt(int64_t t_ns, size_t* hint = nullptr) const;
  Vec2 EstimateAt(int64_t t_ns, size_t* hint = nullptr) const;
  // true_z_m interpolated the same way (NaN when true_z_m is empty).
  double TrueZAt(int64_t t_ns, size_t* hint = nullptr) const;
};

// A route of waypoints from the apron through an entrance into the building,
// long enough that the walk can cover pdr_limit_m indoors. Segments follow the
// navigation graph, so no segment crosses a wall.
// With `floors`, also the floor of every waypoint (0 up to the entrance's
// inside point; the navigation node's floor after, building.h).
std::vector<Vec2> PlanRoute(const Building& building, const CrowdConfig& crowd,
                            RandomStream& rng, std::vector<int32_t>* floors = nullptr);

// Streams (seed, kind, walk, kRoute / kGait / kGps / kPdr); `kind` is kWalk
// for the crowd and kTrackWalk for the client walks to be tracked.
WalkSamples SimulateWalk(const Scenario& scenario, const Building& building, uint64_t seed,
                         int32_t walk, EntityKind kind = EntityKind::kWalk);

}  // namespace peeploc::sim
