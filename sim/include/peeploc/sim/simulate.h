// simulate(scenario, seed) -> Dataset: the whole simulated world.
//
// Builds the building, places the APs, simulates every walk (crowd) and every
// test point as a run of the non-cooperative ranging protocol (paper Section 5,
// Firmware) on its own event queue, and gathers the rows in walk / point order.
// Each walk and point draws from its own streams, so the result does not depend
// on thread count: the same scenario and seed give identical datasets.
//
// The walks run in chunks of SimulateOptions::chunk_walks. Crowd row budget
// (scenario crowd.max_samples_per_ap = K > 0): every delivered crowd row is offered,
// in walk / row order, to a per-AP reservoir of K rows (Algorithm R on the stream
// (seed, kAp, ap, crowd sample)); the crowd table then holds, per AP, a uniform
// sample of min(K, N_ap) of its N_ap rows, in their original order. Walks, the
// trajectory table and the test points are complete either way.
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include "peeploc/core/dataset.h"
#include "peeploc/core/status.h"
#include "peeploc/sim/scenario.h"

namespace peeploc::sim {

struct SimulateOptions {
  std::optional<uint64_t> seed;  // overrides scenario.seed
  int threads = 1;               // walks and test points run in parallel (OpenMP)
  bool keep_crowd_rows = true;   // false: count crowd measurements but keep no rows (benchmarks, scale runs)
  // The walks are simulated this many at a time, so that only one chunk's
  // trajectories and rows (beyond the kept crowd rows) are in memory. The
  // dataset does not depend on it (nor on threads).
  int chunk_walks = 64;
};

// Counters of what the protocol did (for summaries and tests).
struct SimulateStats {
  int64_t crowd_measurements = 0;
  int64_t test_measurements = 0;
  int64_t frames_sent = 0;
  int64_t frames_lost = 0;
  int64_t beacons = 0;
  int64_t beacons_below_cutoff = 0;
  int64_t events = 0;
  // Delivered crowd rows per AP (index into the AP directory), counted before
  // any crowd row budget: with crowd.max_samples_per_ap = K the dataset holds
  // min(K, crowd_rows_per_ap[j]) rows of AP j. Empty when keep_crowd_rows is
  // false (the totals above are still counted).
  std::vector<int64_t> crowd_rows_per_ap;
  int64_t crowd_rows_kept = 0;  // rows in the dataset's crowd table
};

Result<Dataset> Simulate(const Scenario& scenario, const SimulateOptions& options = {},
                         SimulateStats* stats = nullptr);

}  // namespace peeploc::sim
