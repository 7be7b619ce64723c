// The sweep specification (docs/sweeps.md): a base scenario, parameters
// addressed by their scenario key path, their values (a full grid and/or
// explicit cases), replicates and estimators.
//
//   name: crowd_walks
//   base: ../paper/A.yaml          # relative to this file
//   seed: 7                        # optional; default the base scenario's seed
//   replicates: 5                  # runs per point, each with its own seed
//   estimators:                    # optional; default the scenario's / all
//     - peeploc                    # an entry as with -e: [LABEL=]NAME[(K=V,...)]
//     - {name: peeploc, label: peeploc_huber, params: {loss: huber}}
//   grid:                          # every combination, first key slowest
//     crowd.walks: [2, 5, 10, 20]
//     estimators.peeploc.loss: [squared, huber]   # estimators.<label>.<param>
//   cases:                         # optional extra points, after the grid
//     - {crowd.walks: 3, gps.sigma_m: 1}
//
// A point is the base scenario's YAML tree with the point's values set at their
// key paths, emitted as text and loaded with sim::LoadScenarioText, so it gets
// every check a scenario file gets; `estimators.<label>.<param>` keys are not
// written into the scenario but set the parameter of the estimator with that
// label at that point (eval::EstimatorSelection::label_params). A key path must
// name a scenario key or an estimator label and parameter
// (sim::ScenarioKeys(), `<name>` placeholders matching any one segment, list
// items not addressable); an unknown one is an error naming it, e.g.
//   s.yaml:7:3: grid.crowd.walkz: unknown scenario key path; valid under crowd: walks, ...
// Nothing here throws.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "peeploc/core/status.h"
#include "peeploc/estimators/registry.h"
#include "peeploc/eval/configure.h"
#include "peeploc/sim/scenario.h"

namespace peeploc::sweep {

inline constexpr const char* kSweepSchema = "peeploc-sweep/1";
// sweep.h5's schema_version attribute (docs/sweeps.md, version policy of
// docs/hdf5-schema.md): bumped with any change an old reader would misread.
inline constexpr int64_t kSweepSchemaVersion = 1;

// One estimator of a point as it runs: the label its rows carry, the
// registry name (or MAP:LOCATOR) and every declared parameter with the
// defaults filled in (est::Estimator::params(): numbers as FormatNumber
// writes them), so sweep.h5 says exactly what ran (/point_estimators,
// /point_params; docs/sweeps.md).
struct ResolvedEstimator {
  std::string label;
  std::string estimator;
  std::map<std::string, std::string> params;
};

struct SweepPoint {
  // One text per parameter (SweepPlan::params order): the value as written
  // (scalars verbatim, mappings / lists as flow YAML). A case that does not set
  // a parameter gets the base scenario's value when the base file writes it,
  // else "" (the scenario default).
  std::vector<std::string> values;
  std::string scenario_text;  // the resolved scenario YAML of this point
  // The point's estimators in run order, resolved when the plan was loaded
  // with a registry (else empty; also empty when read from a file written
  // before sweep.h5 recorded them).
  std::vector<ResolvedEstimator> estimators;
};

struct SweepPlan {
  std::string name;
  std::string spec_text;  // the sweep YAML as read
  uint64_t base_seed = 1;
  int64_t replicates = 1;
  // The entries as requested, each as EntryText (-e syntax); empty: the
  // scenario's / all.
  std::vector<std::string> estimators;
  std::vector<std::string> params;      // key paths, in order of first appearance
  std::vector<SweepPoint> points;
  // FNV-1a 64 (hex) of everything that determines the results (not comments or
  // the description), so part files and shards of another sweep are refused.
  std::string fingerprint;
  // The loaded scenario of every point (not stored in files: re-made by loading
  // points[i].scenario_text).
  std::vector<sim::Scenario> scenarios;

  int64_t num_runs() const { return static_cast<int64_t>(points.size()) * replicates; }
  int64_t PointOf(int64_t run) const { return run / replicates; }
  int64_t ReplicateOf(int64_t run) const { return run % replicates; }
};

// Reads, validates and expands a sweep file; the base path is relative to the
// directory of `path`. With `registry`, `estimators.<label>.<param>` keys are
// checked against the labels the points run and their parameters (else when
// the runner configures them).
Result<SweepPlan> LoadSweepFile(const std::string& path, const est::Registry* registry = nullptr);
// Same from text; `base_dir` resolves a relative `base:`.
Result<SweepPlan> LoadSweepText(const std::string& text, const std::string& file_name,
                                const std::string& base_dir,
                                const est::Registry* registry = nullptr);

// The plan's estimator entries (parsed from SweepPlan::estimators).
std::vector<eval::EstimatorEntry> EstimatorEntries(const SweepPlan& plan);
// The estimator selection of point `point`: the plan's entries and the point's
// `estimators.<label>.<param>` values.
eval::EstimatorSelection PointSelection(const SweepPlan& plan, size_t point);

// The seed of run (point, replicate): a SplitMix64 chain over (base seed, point,
// replicate), 63 bits so it is a non-negative int64 in every table. It depends
// on nothing else, so results do not depend on threads, ranks, shards or order.
uint64_t RunSeed(uint64_t base_seed, int64_t point, int64_t replicate);

// The fingerprint of a plan's content (see SweepPlan::fingerprint).
std::string Fingerprint(const SweepPlan& plan);

// Whether `path` names a sweepable scenario key; the error lists valid keys.
Status CheckKeyPath(const std::string& path);

}  // namespace peeploc::sweep
