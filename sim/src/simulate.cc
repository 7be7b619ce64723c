// Simulate(scenario) -> Dataset: building, APs, radio, then every walk and every
// test point as one phone running the ranging protocol (protocol.h; paper
// Section 5, Firmware), gathered in walk / point order.
//
// Timeline (the DES clock, int64 ns):
//   crowd   walk w runs over [start_w, start_w + end_w) with
//           start_0 = 0, start_{w+1} = start_w + end_w + kWalkGapNs:
//           the walks follow one another on one clock, so crowd times increase
//           with the row index and beacon schedules are absolute.
//   test    each test point is its own static recording on a clock that starts
//           at 0 and runs test_points.duration_s (the paper's test clients were
//           recorded separately from the crowd). The first ranging interval of a
//           recording (and of a walk) has an empty AP table: the injector must
//           hear beacons for one interval before it ranges.
//
// Determinism: walk w draws only from (seed, kWalk, w, *) and test candidate c
// only from (seed, kTestPoint, c, *); each task writes into its own buffer and
// the buffers are concatenated in index order, so the dataset does not depend on
// options.threads.
//
// Crowd (SimulateCrowd): the walks are simulated chunk by chunk and their rows
// fed in walk / row order to the crowd table. With a row budget
// (crowd.max_samples_per_ap = K > 0) they go through per-AP reservoirs of K
// rows, whose draws come from (seed, kAp, j, kCrowdSample). Memory: one chunk of
// walks plus the kept rows plus the walk and trajectory tables (a few hundred
// bytes per walk).
#include "peeploc/sim/simulate.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "peeploc/core/provenance.h"
#include "peeploc/core/random.h"
#include "peeploc/core/units.h"
#include "peeploc/sim/aps.h"
#include "peeploc/sim/baseline_data.h"
#include "peeploc/sim/building.h"
#include "peeploc/sim/floors.h"
#include "peeploc/sim/mobility.h"
#include "peeploc/sim/protocol.h"
#include "peeploc/sim/radio.h"
#include "peeploc/sim/scenario_loader.h"
#include "ap_changes.h"
#include "simulate_common.h"
#include "tracking.h"
#include "walk_cursor.h"

namespace peeploc::sim {
namespace {

using internal::BuildWorld;
using internal::ResolveClientDevices;
using internal::World;
using internal::DrawTestPoint;
using internal::kWalkGapNs;
using internal::PickDevice;

// The phone on a walk: WalkSamples are relative to the walk's start.
class WalkTrajectory final : public PhoneTrajectory {
 public:
  WalkTrajectory(const WalkSamples& samples, int64_t start_ns)
      : samples_(&samples), start_ns_(start_ns), cursor_(samples.time_ns, samples.true_position) {
    flat_ = samples.true_z_m.empty();  // TrueZAt is NaN throughout
  }

 private:
  // samples_->TrueAt(t_ns - start_ns_, &hint) through the cursor (walk_cursor.h).
  Vec2 DoTrueAt(int64_t t_ns) override {
    return cursor_.At(t_ns - start_ns_,
                      [this](int64_t t, size_t* hint) { return samples_->TrueAt(t, hint); });
  }
  double DoTrueZAt(int64_t t_ns) override { return samples_->TrueZAt(t_ns - start_ns_, &z_hint_); }
  const WalkSamples* samples_;
  int64_t start_ns_;
  internal::WalkCursor cursor_;
  size_t z_hint_ = 0;
};

struct WalkResult {
  int32_t device = 0;
  int64_t start_ns = 0;
  MeasurementRows rows;
  std::vector<double> est_x_m, est_y_m;
  ProtocolCounters counters;
};

struct CandidateResult {
  Vec2 position;
  int floor = 0;           // building.floors
  uint64_t candidate = 0;  // its index (the streams it draws from)
  int32_t device = 0;
  bool kept = false;
  MeasurementRows rows;
  ProtocolCounters counters;
};

// ProtocolCounters into SimulateStats (beacons_lost is not reported).
void AddCounters(const ProtocolCounters& c, SimulateStats* stats) {
  stats->frames_sent += c.frames_sent;
  stats->frames_lost += c.frames_lost;
  stats->beacons += c.beacons;
  stats->beacons_below_cutoff += c.beacons_below_cutoff;
  stats->events += c.events;
}

template <typename T>
void Append(std::vector<T>& to, const std::vector<T>& from) {
  to.insert(to.end(), from.begin(), from.end());
}

// Multi-floor rows (MeasurementRows::true_z_m, empty on one floor): heights and
// slabs into FloorTruth columns (the floors follow from the heights, Simulate).
void AppendRowFloors(const MeasurementRows& rows, std::vector<double>* z_m,
                     std::vector<int32_t>* slabs) {
  if (rows.true_z_m.empty()) return;
  Append(*z_m, rows.true_z_m);
  Append(*slabs, rows.slabs);
}

// ---- crowd ------------------------------------------------------------------

// What SimulateCrowd needs of Simulate's world.
struct CrowdContext {
  const Scenario& scenario;
  const Building& building;
  uint64_t seed;
  const ProtocolConfig& protocol;
  const RadioModel& radio;
  const std::vector<SimAp>& aps;
  const std::vector<int32_t>& crowd_devices;
  const std::vector<double>& device_offsets_ns;
  int threads;
  const internal::ApTimeline& timeline;  // the AP state each walk hears (aps.changes)
};

// The crowd table, fed walk by walk in walk / row order. Without a budget
// (capacity <= 0) every row is kept: the rows are appended as they come, which
// is the order a reservoir of unlimited size would emit them in. With a budget
// of K rows per AP, each AP keeps a reservoir (Algorithm R, Vitter 1985): the
// n-th row offered to AP j (0-based) is kept outright while n < K, else it
// replaces slot UniformInt(n + 1) when that is < K. After N_j offers every
// K-subset of AP j's rows is equally likely, whatever the rows are. The draws
// come from AP j's own stream and the rows are offered in walk / row order, so
// the sample depends only on (seed, scenario), not on threads or chunking.
class CrowdSample {
 public:
  CrowdSample(size_t n_aps, int64_t capacity, uint64_t seed)
      : capacity_(capacity), seen_(n_aps, 0) {
    if (!limited()) return;
    slots_.resize(n_aps);
    rngs_.reserve(n_aps);
    for (size_t j = 0; j < n_aps; ++j) {
      rngs_.emplace_back(seed, EntityKind::kAp, static_cast<uint64_t>(j), Purpose::kCrowdSample);
    }
  }

  // One walk's rows, whose phone estimates are (est_x_m, est_y_m).
  void Add(int32_t walk, const MeasurementRows& rows, const std::vector<double>& est_x_m,
           const std::vector<double>& est_y_m, Observations* obs, Truth* truth) {
    if (limited()) {
      for (size_t i = 0; i < rows.size(); ++i) {
        Offer(next_index_++, walk, rows, i, est_x_m[i], est_y_m[i]);
      }
      return;
    }
    for (int32_t ap : rows.ap) ++seen_[static_cast<size_t>(ap)];
    CrowdTable& c = obs->crowd;
    Append(c.time_ns, rows.time_ns);
    c.walk.insert(c.walk.end(), rows.size(), walk);
    Append(c.est_x_m, est_x_m);
    Append(c.est_y_m, est_y_m);
    Append(c.ap, rows.ap);
    Append(c.rtt_cycles, rows.rtt_cycles);
    Append(c.rtt_ns, rows.rtt_ns);
    Append(c.rssi_dbm, rows.rssi_dbm);
    Append(truth->crowd_x_m, rows.true_x_m);
    Append(truth->crowd_y_m, rows.true_y_m);
    Append(truth->crowd_walls, rows.walls);
    Append(truth->crowd_los, rows.los);
    AppendRowFloors(rows, &truth->floors.crowd_z_m, &truth->floors.crowd_slabs);
  }

  // Without a budget, room for `more` rows before a chunk is added: exactly
  // what the first chunk needs (a crowd of one chunk, the paper scenarios,
  // allocates its columns once), geometric growth after that.
  void Reserve(size_t more, Observations* obs, Truth* truth) {
    if (limited()) return;
    CrowdTable& c = obs->crowd;
    const size_t need = c.size() + more;
    if (need <= c.time_ns.capacity()) return;
    const size_t capacity = std::max(need, 2 * c.time_ns.capacity());
    const auto grow = [capacity](auto&... columns) { (columns.reserve(capacity), ...); };
    grow(c.time_ns, c.walk, c.est_x_m, c.est_y_m, c.ap, c.rtt_cycles, c.rtt_ns, c.rssi_dbm,
         truth->crowd_x_m, truth->crowd_y_m, truth->crowd_walls, truth->crowd_los);
  }

  // Rows offered per AP, before any budget.
  const std::vector<int64_t>& seen() const { return seen_; }

  // With a budget, the kept rows in their original (unbudgeted) order into the
  // crowd columns; without one they are there already.
  void Emit(Observations* obs, Truth* truth) {
    if (!limited()) return;
    std::vector<Row> kept;
    size_t total = 0;
    for (const auto& slots : slots_) total += slots.size();
    kept.reserve(total);
    for (auto& slots : slots_) {
      kept.insert(kept.end(), slots.begin(), slots.end());
      slots = {};
    }
    std::sort(kept.begin(), kept.end(),
              [](const Row& a, const Row& b) { return a.index < b.index; });
    CrowdTable& c = obs->crowd;
    c = CrowdTable{};
    truth->crowd_x_m.clear();
    truth->crowd_y_m.clear();
    truth->crowd_walls.clear();
    truth->crowd_los.clear();
    for (const Row& r : kept) {
      c.time_ns.push_back(r.time_ns);
      c.walk.push_back(r.walk);
      c.est_x_m.push_back(r.est_x_m);
      c.est_y_m.push_back(r.est_y_m);
      c.ap.push_back(r.ap);
      c.rtt_cycles.push_back(r.rtt_cycles);
      c.rtt_ns.push_back(r.rtt_ns);
      c.rssi_dbm.push_back(r.rssi_dbm);
      truth->crowd_x_m.push_back(r.true_x_m);
      truth->crowd_y_m.push_back(r.true_y_m);
      truth->crowd_walls.push_back(r.walls);
      truth->crowd_los.push_back(r.los);
    }
  }

 private:
  struct Row {
    int64_t index;
    int64_t time_ns;
    int64_t rtt_cycles;
    double rtt_ns;
    double rssi_dbm;
    double est_x_m, est_y_m;
    double true_x_m, true_y_m;
    int32_t walk;
    int32_t ap;
    int32_t walls;
    uint8_t los;
  };

  bool limited() const { return capacity_ > 0; }

  // Row i of `rows`; `index` is its row index in the unbudgeted crowd table.
  void Offer(int64_t index, int32_t walk, const MeasurementRows& rows, size_t i, double est_x_m,
             double est_y_m) {
    const auto ap = static_cast<size_t>(rows.ap[i]);
    const int64_t n = seen_[ap]++;
    std::vector<Row>& slots = slots_[ap];
    Row* slot = nullptr;
    if (n < capacity_) {
      slot = &slots.emplace_back();
    } else {
      const auto j = static_cast<int64_t>(rngs_[ap].UniformInt(static_cast<uint64_t>(n) + 1));
      if (j >= capacity_) return;
      slot = &slots[static_cast<size_t>(j)];
    }
    *slot = Row{index,         rows.time_ns[i],  rows.rtt_cycles[i], rows.rtt_ns[i],
                rows.rssi_dbm[i], est_x_m,        est_y_m,            rows.true_x_m[i],
                rows.true_y_m[i], walk,           rows.ap[i],         rows.walls[i],
                rows.los[i]};
  }

  int64_t capacity_;
  int64_t next_index_ = 0;
  std::vector<int64_t> seen_;
  std::vector<std::vector<Row>> slots_;
  std::vector<RandomStream> rngs_;
};

// The crowd: walks [w0, w0 + chunk) are simulated (mobility, then protocol) in
// parallel, then merged in walk order into the walk and trajectory tables and
// the crowd sample; only one chunk's WalkSamples and rows are alive at a time.
// Walk w starts when walk w - 1 has ended plus kWalkGapNs and draws only from
// its own streams, so the rows do not depend on threads or chunking.
// `budget` <= 0: every row is kept.
void SimulateCrowd(const CrowdContext& ctx, int n_walks, int64_t budget, int chunk, bool keep,
                   Dataset* dataset, SimulateStats* stats) {
  Observations& obs = dataset->obs;
  Truth& truth = *dataset->truth;
  const size_t chunk_size = static_cast<size_t>(std::min(chunk, std::max(1, n_walks)));
  std::vector<WalkSamples> walks(chunk_size);
  std::vector<WalkResult> results(chunk_size);
  CrowdSample sample(ctx.aps.size(), budget, ctx.seed);
  int64_t next_start_ns = 0;
  for (int w0 = 0; w0 < n_walks; w0 += chunk) {
    const int n = std::min(chunk, n_walks - w0);
#pragma omp parallel for num_threads(ctx.threads) schedule(dynamic, 1)
    for (int k = 0; k < n; ++k) {
      walks[static_cast<size_t>(k)] = SimulateWalk(ctx.scenario, ctx.building, ctx.seed, w0 + k);
    }
    for (int k = 0; k < n; ++k) {
      WalkResult& result = results[static_cast<size_t>(k)];
      const int w = w0 + k;
      result.start_ns = next_start_ns;
      result.device = PickDevice(ctx.crowd_devices, ctx.seed, EntityKind::kWalk,
                                 static_cast<uint64_t>(w));
      result.counters = ProtocolCounters{};
      // Clear() keeps the capacity: the buffers are reused chunk after chunk.
      result.rows.Clear();
      result.est_x_m.clear();
      result.est_y_m.clear();
      next_start_ns += walks[static_cast<size_t>(k)].end_ns + kWalkGapNs;
    }
#pragma omp parallel num_threads(ctx.threads)
    {
      // One simulator per AP state (aps.changes), rebuilt when a walk hears
      // another; without changes there is one state, ctx.radio over ctx.aps.
      const internal::ApState* state = &ctx.timeline.ForWalk(w0);
      std::optional<ProtocolSimulator> simulator(std::in_place, ctx.protocol, *state->radio,
                                                 *state->radio_aps);
#pragma omp for schedule(dynamic, 1)
      for (int k = 0; k < n; ++k) {
        const int w = w0 + k;
        if (const internal::ApState* heard = &ctx.timeline.ForWalk(w); heard != state) {
          state = heard;
          simulator.emplace(ctx.protocol, *state->radio, *state->radio_aps);
        }
        const WalkSamples& samples = walks[static_cast<size_t>(k)];
        WalkResult& result = results[static_cast<size_t>(k)];
        WalkTrajectory phone(samples, result.start_ns);
        RandomStream beacon_rng(ctx.seed, EntityKind::kWalk, static_cast<uint64_t>(w),
                                Purpose::kBeacon);
        RandomStream ranging_rng(ctx.seed, EntityKind::kWalk, static_cast<uint64_t>(w),
                                 Purpose::kRanging);
        if (keep) result.rows.Reserve(simulator->MaxRows(samples.end_ns));
        simulator->Run(phone, result.start_ns, result.start_ns + samples.end_ns,
                      ctx.device_offsets_ns[static_cast<size_t>(result.device)], beacon_rng,
                      ranging_rng, keep ? &result.rows : nullptr, &result.counters, result.device);
        if (!keep) continue;
        // The phone tags each reading with where it believes it is (GPS fusion
        // or PDR), never the truth (Section 4.2).
        internal::WalkCursor estimate(samples.time_ns, samples.est_position);  // EstimateAt
        const auto estimate_at = [&samples](int64_t t, size_t* hint) {
          return samples.EstimateAt(t, hint);
        };
        result.est_x_m.reserve(result.rows.size());
        result.est_y_m.reserve(result.rows.size());
        for (size_t i = 0; i < result.rows.size(); ++i) {
          const Vec2 est = estimate.At(result.rows.time_ns[i] - result.start_ns, estimate_at);
          result.est_x_m.push_back(est.x);
          result.est_y_m.push_back(est.y);
        }
      }
    }
    // Merge in walk order: the crowd sample sees the rows in walk / row order.
    size_t chunk_rows = 0;
    for (int k = 0; k < n; ++k) chunk_rows += results[static_cast<size_t>(k)].rows.size();
    sample.Reserve(chunk_rows, &obs, &truth);
    for (int k = 0; k < n; ++k) {
      const int w = w0 + k;
      const WalkSamples& samples = walks[static_cast<size_t>(k)];
      const WalkResult& result = results[static_cast<size_t>(k)];
      sample.Add(w, result.rows, result.est_x_m, result.est_y_m, &obs, &truth);
      obs.walks.device.push_back(result.device);
      obs.walks.start_ns.push_back(result.start_ns);
      obs.walks.switch_ns.push_back(samples.switch_ns < 0 ? -1
                                                          : result.start_ns + samples.switch_ns);
      obs.walks.end_ns.push_back(result.start_ns + samples.end_ns);
      for (size_t i = 0; i < samples.time_ns.size(); ++i) {
        obs.trajectory.walk.push_back(w);
        obs.trajectory.time_ns.push_back(result.start_ns + samples.time_ns[i]);
        obs.trajectory.est_x_m.push_back(samples.est_position[i].x);
        obs.trajectory.est_y_m.push_back(samples.est_position[i].y);
        obs.trajectory.source.push_back(i < samples.source.size() ? samples.source[i] : 0);
        truth.trajectory_x_m.push_back(samples.true_position[i].x);
        truth.trajectory_y_m.push_back(samples.true_position[i].y);
      }
      if (ctx.radio.slabs().multi_floor()) {
        AppendWalkFloors(ctx.scenario, ctx.radio.slabs(), ctx.seed, w, samples, &obs.floors,
                         &truth.floors);
      }
      stats->crowd_measurements += result.counters.measurements;
      AddCounters(result.counters, stats);
    }
  }
  if (keep) {
    sample.Emit(&obs, &truth);
    stats->crowd_rows_per_ap = sample.seen();
  }
  stats->crowd_rows_kept = static_cast<int64_t>(obs.crowd.size());
}

}  // namespace

Result<Dataset> Simulate(const Scenario& scenario, const SimulateOptions& options,
                         SimulateStats* stats) {
  const uint64_t seed = options.seed.value_or(scenario.seed);
  const int threads = std::max(1, options.threads);
  World world;
  if (Status built = BuildWorld(scenario, seed, &world); !built.ok()) return built.error();
  const Building& building = world.building;
  ApChangeTable ap_changes;
  Result<internal::ApTimeline> timeline =
      internal::ApTimeline::Build(scenario, world, seed, &ap_changes);
  if (!timeline.ok()) {
    Error error = timeline.error();
    error.file = scenario.source_file;
    return error;
  }
  // Test points and the baseline data are simulated in the final AP state.
  const internal::ApState& final_state = timeline->Final();
  const std::vector<SimAp>& aps = *final_state.radio_aps;
  if (aps.size() > 65535) {
    return Error{scenario.source_file, 0, 0, "aps", "more than 65535 APs"};
  }
  const RadioModel& radio = *final_state.radio;
  const ProtocolConfig& protocol = world.protocol;

  auto devices = ResolveClientDevices(scenario);
  if (!devices.ok()) return devices.error();
  const std::vector<std::string>& device_names = devices->names;
  const std::vector<double>& device_offsets_ns = devices->offsets_ns;

  Dataset dataset;
  Observations& obs = dataset.obs;
  Truth& truth = dataset.truth.emplace();
  obs.meta.scenario_name = scenario.name;
  obs.meta.scenario_text = scenario.text;
  obs.meta.seed = seed;
  StampProvenance(obs.meta);
  obs.meta.source = "simulated";
  // The one-way default stays unrecorded, so every existing scenario's file
  // keeps its bytes (Meta::exchange).
  if (IsFtmExchange(scenario.radio.exchange)) obs.meta.exchange = ExchangeKindName(scenario.radio.exchange);
  obs.world.bounds = building.outline;
  obs.world.walls = building.walls.walls();
  obs.world.materials = building.walls.materials();
  for (const Entrance& e : building.entrances) obs.world.entrances.push_back(e.gap);
  obs.device_names = device_names;
  for (const auto& [name, model] : scenario.ap_models) truth.ap_model_names.push_back(name);
  for (const SimAp& ap : *final_state.aps) {
    obs.aps.bssid.push_back(ap.bssid);
    truth.aps.x_m.push_back(ap.position.x);
    truth.aps.y_m.push_back(ap.position.y);
    truth.aps.z_m.push_back(ap.z_m);
    // An FTM exchange's readings carry no turnaround (Eq. 2): their t_proc is 0.
    truth.aps.processing_ns.push_back(IsFtmExchange(scenario.radio.exchange) ? 0.0 : ap.processing_ns);
    truth.aps.model.push_back(ap.model);
    truth.aps.tx_power_dbm.push_back(ap.tx_power_dbm);
  }
  truth.device_offset_ns = device_offsets_ns;
  truth.ap_changes = std::move(ap_changes);
  const SlabModel& slabs = radio.slabs();
  if (slabs.multi_floor()) {  // sim/floors.h
    obs.floors.floor_base_z_m = FloorBaseHeights(slabs);
    obs.floors.ap_height_m = scenario.aps.height_m;  // the mounting conventions the 3-D fits use
    obs.floors.phone_height_m = scenario.client.height_m;
    for (const SimAp& ap : *final_state.aps) truth.floors.ap_floor.push_back(ap.floor);
  }

  SimulateStats local_stats;

  // ---- crowd ----------------------------------------------------------------
  const int n_walks = std::max(0, scenario.crowd.walks);
  const CrowdContext context{scenario, building, seed, protocol, radio, aps,
                             devices->crowd, device_offsets_ns, threads, timeline.value()};
  SimulateCrowd(context, n_walks, scenario.crowd.max_samples_per_ap,
                std::max(1, options.chunk_walks), options.keep_crowd_rows, &dataset, &local_stats);
  for (double z : truth.floors.crowd_z_m) {
    truth.floors.crowd_floor.push_back(slabs.PhoneFloor(z, scenario.client.height_m));
  }

  // ---- test points ------------------------------------------------------------
  const int wanted = std::max(0, scenario.test_points.count);
  const int max_candidates = std::max(0, scenario.test_points.max_candidates);
  const int64_t duration_ns = SToNs(scenario.test_points.duration_s);
  const int min_aps = std::max(0, scenario.test_points.min_aps);
  std::vector<CandidateResult> kept;
  int64_t discarded = 0;
  int next_candidate = 0;
  // Candidates are evaluated in batches (in parallel) and then scanned in
  // candidate order; a candidate's result depends only on its index, so the
  // points kept are the first `wanted` acceptable ones whatever the batching.
  while (static_cast<int>(kept.size()) < wanted) {
    if (next_candidate >= max_candidates) {
      if (stats != nullptr) *stats = local_stats;  // what was done before giving up
      return Error{scenario.source_file, 0, 0, "test_points.max_candidates",
                   "only " + std::to_string(kept.size()) + " of " + std::to_string(wanted) +
                       " test points hear >= " + std::to_string(min_aps) + " APs after " +
                       std::to_string(max_candidates) + " candidates"};
    }
    const int remaining = wanted - static_cast<int>(kept.size());
    // A batch of `remaining` (at least one per thread) wastes no candidate when
    // they are all acceptable, the usual case; a rejected one only costs
    // another (smaller) batch.
    const int batch = std::min(max_candidates - next_candidate, std::max(remaining, threads));
    std::vector<CandidateResult> results(static_cast<size_t>(batch));
#pragma omp parallel num_threads(threads)
    {
      ProtocolSimulator simulator(protocol, radio, aps);
#pragma omp for schedule(dynamic, 1)
      for (int b = 0; b < batch; ++b) {
        const auto c = static_cast<uint64_t>(next_candidate + b);
        CandidateResult& result = results[static_cast<size_t>(b)];
        result.candidate = c;
        RandomStream point_rng(seed, EntityKind::kTestPoint, c, Purpose::kTestPoint);
        // The floor first (its own stream), so the position is drawn in that
        // floor's regions (building.floors.layouts; the same draws otherwise).
        result.floor = DrawTestFloor(slabs, seed, c);
        result.position = DrawTestPoint(building, point_rng, result.floor);
        result.device = PickDevice(devices->test, seed, EntityKind::kTestPoint, c);
        FixedPosition phone(result.position, slabs.multi_floor()
                                                 ? slabs.FloorBaseZ(result.floor) + scenario.client.height_m
                                                 : std::numeric_limits<double>::quiet_NaN());
        RandomStream beacon_rng(seed, EntityKind::kTestPoint, c, Purpose::kBeacon);
        RandomStream ranging_rng(seed, EntityKind::kTestPoint, c, Purpose::kTestReadings);
        result.rows.Reserve(simulator.MaxRows(duration_ns));
        simulator.Run(phone, 0, duration_ns,
                      device_offsets_ns[static_cast<size_t>(result.device)], beacon_rng,
                      ranging_rng, &result.rows, &result.counters, result.device);
        // Distinct APs with at least one delivered reading (Section 6.1).
        std::vector<uint8_t> heard(aps.size(), 0);
        int distinct = 0;
        for (int32_t ap : result.rows.ap) {
          if (heard[static_cast<size_t>(ap)] == 0) {
            heard[static_cast<size_t>(ap)] = 1;
            ++distinct;
          }
        }
        result.kept = distinct >= min_aps;
      }
    }
    for (int b = 0; b < batch && static_cast<int>(kept.size()) < wanted; ++b) {
      CandidateResult& result = results[static_cast<size_t>(b)];
      AddCounters(result.counters, &local_stats);
      if (result.kept) {
        kept.push_back(std::move(result));
      } else {
        ++discarded;
      }
    }
    next_candidate += batch;
  }

  obs.test_points.discarded = discarded;
  for (size_t k = 0; k < kept.size(); ++k) {
    const CandidateResult& point = kept[k];
    const MeasurementRows& rows = point.rows;
    obs.test_points.device.push_back(point.device);
    truth.test_x_m.push_back(point.position.x);
    truth.test_y_m.push_back(point.position.y);
    obs.test.point.insert(obs.test.point.end(), rows.size(), static_cast<int32_t>(k));
    Append(obs.test.time_ns, rows.time_ns);
    Append(obs.test.ap, rows.ap);
    Append(obs.test.rtt_cycles, rows.rtt_cycles);
    Append(obs.test.rtt_ns, rows.rtt_ns);
    Append(obs.test.rssi_dbm, rows.rssi_dbm);
    Append(truth.test_walls, rows.walls);
    Append(truth.test_los, rows.los);
    if (slabs.multi_floor()) {
      truth.floors.test_z_m.push_back(slabs.FloorBaseZ(point.floor) + scenario.client.height_m);
      truth.floors.test_floor.push_back(point.floor);
      Append(truth.floors.test_slabs, rows.slabs);
      obs.floors.test_baro_height_m.push_back(
          TestBaroHeightM(scenario, slabs, seed, point.candidate, point.floor));
    }
    local_stats.test_measurements += static_cast<int64_t>(rows.size());
  }

  // Client walks to be tracked (tracking:, docs/tracking.md); none by default.
  internal::SimulateTracking({scenario, building, seed, protocol, radio, aps, devices->test,
                              device_offsets_ns, threads},
                             &dataset);

  // Fingerprints, FTM ranges and OpenLocate AP positions for the baselines.
  GenerateBaselineData(scenario, building, aps, radio, seed, &dataset);
  if (stats != nullptr) *stats = local_stats;
  return dataset;
}

}  // namespace peeploc::sim
