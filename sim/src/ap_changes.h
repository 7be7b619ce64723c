// Internal to peeploc_sim: the scenario's AP changes between walks
// (aps.changes, docs/scenarios.md "AP changes") as a timeline of AP states.
//
// State 0 is the placed APs (World's own vector and radio, not copied); every
// distinct after_walk W starts one more state, heard by walks with index >= W.
// The last state is the one test points and the baseline data are simulated in,
// and the one /truth/aps records. Without changes there is one state, World's,
// so the simulation is exactly the one without this file.
#pragma once

#include <memory>
#include <optional>
#include <vector>

#include "peeploc/core/dataset.h"
#include "peeploc/core/status.h"
#include "peeploc/sim/aps.h"
#include "peeploc/sim/radio.h"
#include "simulate_common.h"

namespace peeploc::sim::internal {

struct ApState {
  int first_walk = 0;
  // What the radio and the protocol simulate: a removed AP transmits at -inf
  // dBm, so no beacon of it reaches the cutoff and it is never ranged.
  const std::vector<SimAp>* radio_aps = nullptr;
  const RadioModel* radio = nullptr;
  // The physical APs (a removed AP keeps its last parameters), for /truth/aps.
  const std::vector<SimAp>* aps = nullptr;
};

class ApTimeline {
 public:
  // Applies scenario.aps.changes in (after_walk, list) order over world's APs
  // and appends one row per change to *table. Errors name the change's key
  // (aps.changes[i].move_m when a move leaves the outline).
  static Result<ApTimeline> Build(const Scenario& scenario, const World& world, uint64_t seed,
                                  ApChangeTable* table);

  const ApState& ForWalk(int walk) const;
  const ApState& Final() const { return states_.back(); }

 private:
  struct Owned {
    std::vector<SimAp> aps;
    std::vector<SimAp> radio_aps;
    std::optional<RadioModel> radio;
  };
  std::vector<ApState> states_;
  std::vector<std::unique_ptr<Owned>> owned_;  // states 1.. (stable addresses)
};

}  // namespace peeploc::sim::internal
