// The non-cooperative ranging protocol of one phone (paper Section 5, Firmware;
// Fig. 4b) as a discrete-event simulation; see protocol.h for the timeline:
//
//   beacon  j, k : t = phase_j + k * T_beacon  -> ApTable::OnBeacon if received
//   interval m   : t = m * T_interval           -> BeginInterval + plan
//   frame        : t = planned tx               -> rssi, delivered?, rtt_cycles
//
// The ApTable and RangingScheduler are firmware/core's, unchanged.
#include "peeploc/sim/protocol.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>

#include "peeploc/core/units.h"
#include "peeploc/firmware/ap_table.h"
#include "peeploc/firmware/scheduler.h"
#include "simulate_common.h"

namespace peeploc::sim {
namespace {

enum EventKind : uint32_t { kBeacon = 0, kInterval = 1, kFrame = 2 };

int64_t MsToNs(double ms) { return std::llround(ms * 1e6); }
int64_t UsToNs(double us) { return std::llround(us * 1e3); }

using internal::RssiToFirmware;

}  // namespace

ProtocolConfig ProtocolConfig::FromScenario(const Scenario& scenario) {
  const RadioConfig& radio = scenario.radio;
  ProtocolConfig config;
  config.beacon_interval_ns = MsToNs(radio.beacon.interval_ms);
  config.beacon_cutoff_dbm = RssiToFirmware(radio.beacon.cutoff_dbm);
  config.ranging_interval_ns = MsToNs(radio.ranging.interval_ms);
  config.frame_spacing_ns = UsToNs(radio.ranging.frame_spacing_us);
  config.ack_timeout_ns = UsToNs(radio.ranging.ack_timeout_us);
  // "up to 30 one-way ranging measurements per second to every AP" (Section 5):
  // the per-interval cap is that rate times the interval, rounded down, so the
  // rate is never exceeded.
  const double per_interval = std::floor(radio.ranging.max_rate_hz * radio.ranging.interval_ms *
                                         1e-3 + 1e-9);
  config.max_per_interval =
      static_cast<uint16_t>(std::clamp(per_interval, 0.0, 65535.0));
  config.max_retries = std::max(0, radio.ranging.max_retries);
  return config;
}

void MeasurementRows::Clear() {
  time_ns.clear();
  ap.clear();
  rtt_cycles.clear();
  rtt_ns.clear();
  rssi_dbm.clear();
  true_x_m.clear();
  true_y_m.clear();
  walls.clear();
  los.clear();
  true_z_m.clear();
  slabs.clear();
}

void MeasurementRows::Reserve(size_t rows) {
  const size_t n = size() + rows;
  time_ns.reserve(n);
  ap.reserve(n);
  rtt_cycles.reserve(n);
  rtt_ns.reserve(n);
  rssi_dbm.reserve(n);
  true_x_m.reserve(n);
  true_y_m.reserve(n);
  walls.reserve(n);
  los.reserve(n);
}

ProtocolSimulator::ProtocolSimulator(const ProtocolConfig& config, const RadioModel& radio,
                                     const std::vector<SimAp>& aps)
    : config_(config), radio_(&radio), aps_(&aps), memo_(aps.size()) {
  frames_.reserve(4);
  bssid_octets_.resize(aps.size() * 6, 0);
  for (size_t j = 0; j < aps.size(); ++j) {
    uint8_t* octets = &bssid_octets_[j * 6];
    if (!ParseBssid(aps[j].bssid, octets)) {
      // A locally administered address from the index keeps entries distinct.
      octets[0] = 0x02;
      octets[4] = static_cast<uint8_t>(j >> 8);
      octets[5] = static_cast<uint8_t>(j & 0xff);
    }
  }
}

size_t ProtocolSimulator::MaxRows(int64_t duration_ns) const {
  if (duration_ns <= 0 || config_.ranging_interval_ns <= 0) return 0;
  const int64_t intervals = duration_ns / config_.ranging_interval_ns + 2;
  const size_t heard = std::min(aps_->size(), fw::kInjectorApTableCapacity);
  int64_t per_interval = static_cast<int64_t>(heard) * config_.max_per_interval;
  if (config_.frame_spacing_ns > 0) {
    per_interval = std::min(per_interval, config_.ranging_interval_ns / config_.frame_spacing_ns);
  }
  return static_cast<size_t>(intervals * per_interval);
}

void ProtocolSimulator::Run(PhoneTrajectory& phone, int64_t start_ns, int64_t end_ns,
                            double client_offset_ns, RandomStream& beacon_rng,
                            RandomStream& ranging_rng, MeasurementRows* rows,
                            ProtocolCounters* counters, int32_t device) {
  const std::vector<SimAp>& aps = *aps_;
  const RadioModel& radio = *radio_;
  const size_t n_aps = aps.size();
  ProtocolCounters local;
  if (end_ns <= start_ns || config_.beacon_interval_ns <= 0 ||
      config_.ranging_interval_ns <= 0) {
    return;
  }

  fw::ApTable<fw::kInjectorApTableCapacity> table(config_.beacon_cutoff_dbm);
  fw::SchedulerConfig scheduler_config;
  scheduler_config.interval_ns = config_.ranging_interval_ns;
  scheduler_config.frame_spacing_ns = config_.frame_spacing_ns;
  scheduler_config.max_per_interval = config_.max_per_interval;
  fw::RangingScheduler scheduler(scheduler_config);
  std::array<uint16_t, fw::kInjectorApTableCapacity> plan_ap{};  // slot -> AP index
  int64_t plan_generation = 0;

  // Link memo. RadioModel::Path() is deterministic in (AP, position): a static
  // phone (test point) asks for the same position again and again and gets the
  // stored path back; a walking phone gets a fresh, exact path for every frame
  // (the per-AP WallFan makes that cheap). A beacon first gets the path without
  // walls: when even that upper bound of its RSSI (walls only attenuate) is
  // under the cutoff, the walls cannot change the outcome and are not computed.
  // The fading draw is made before either way, so the beacon stream is unchanged.
  //
  // Exact wall reuse along a walk: frames to one AP follow each other a round
  // (n_APs x frame spacing, 4.5 ms for 9 APs) apart, the phone a few mm on, so
  // the walls between AP and phone rarely change. They are reused, bit for bit,
  // only under a certificate that they cannot have changed (the crossed set is
  // the same, so are the sums): the phone's way from the position where they
  // were computed meets no wall (both points in one wall-free disk around the
  // phone, WallIndex::Clearance, recomputed when the phone leaves it), and no
  // wall endpoint lies in the wedge the ray sweeps (RadioModel::SameWalls).
  // Otherwise they are computed afresh.
  const Vec2 nowhere{std::numeric_limits<double>::quiet_NaN(), 0.0};
  for (PathMemo& m : memo_) {
    m.position = nowhere;
    m.has_walls = false;
    m.walls_position = nowhere;
  }
  // Up to about half a wall-index cell, so a clearance looks at a few cells.
  constexpr double kMaxClearanceM = 2.0;
  Vec2 clear_center = nowhere;
  double clear_r2 = -1.0;
  const auto in_clear_disk = [&](Vec2 p) {
    const double dx = p.x - clear_center.x;
    const double dy = p.y - clear_center.y;
    return dx * dx + dy * dy <= clear_r2;
  };
  // Per AP, the pseudo-angle of walls_position seen from the AP (NaN:
  // unknown). walls_unchanged is called with from = walls_position only, and
  // its `to` becomes the next walls_position; SameWalls takes from's angle and
  // leaves to's (or NaN), the early refusals leave NaN: the chain stays exact.
  // The chain also keeps the free gap around that angle (WallFan::Chain), so
  // most look-ups are one pseudo-angle and two compares, with the same answers.
  std::vector<WallFan::Chain> walls_chain(n_aps);
  // Per-floor layouts (RadioModel::per_floor_walls): the walls depend on the
  // phone's height too, the reuse certificate does not hold; always afresh
  // (no step is short enough: the test below then refuses every reuse).
  const double max_step2_m2 = radio.per_floor_walls() ? -1.0 : kMaxClearanceM * kMaxClearanceM;
  const auto walls_unchanged = [&](size_t ap, Vec2 from, Vec2 to) {
    WallFan::Chain& chain = walls_chain[ap];
    if (!(from.x == from.x)) return false;  // none computed yet (angle still NaN)
    const double dx = to.x - from.x;
    const double dy = to.y - from.y;
    if (!(dx * dx + dy * dy <= max_step2_m2)) {
      chain.angle = std::numeric_limits<double>::quiet_NaN();
      return false;
    }
    if (!in_clear_disk(to)) {
      const double r = radio.wall_index().Clearance(to, kMaxClearanceM);
      clear_center = to;
      clear_r2 = r * r;
    }
    if (!in_clear_disk(from)) {
      chain.angle = std::numeric_limits<double>::quiet_NaN();
      return false;
    }
    return radio.SameWalls(static_cast<int32_t>(ap), from, to, &chain);
  };
  // A flat trajectory's TrueZAt is NaN at every time: its height is
  // PhoneZ(NaN) = client.height_m, without the per-event call.
  const bool flat = phone.flat();
  const double flat_z_m = radio.PhoneZ(std::numeric_limits<double>::quiet_NaN());
  const auto phone_z = [&](int64_t t_ns) {
    return flat ? flat_z_m : radio.PhoneZ(phone.TrueZAt(t_ns));
  };
  const bool bound_beacons = radio.walls_only_attenuate();
  const bool multi_floor = radio.slabs().multi_floor();
  // The phone's height (sim/floors.h): client.height_m on one floor.
  auto path_without_walls = [&](PathMemo& m, size_t ap, Vec2 position, double z_m) {
    if (!(m.position == position) || !(m.z_m == z_m)) {
      radio.PathWithoutWalls(static_cast<int32_t>(ap), position, z_m, &m.path);
      m.position = position;
      m.z_m = z_m;
      m.has_walls = false;
    }
  };
  auto full_path = [&](size_t ap, Vec2 position, double z_m) -> const PathGeometry& {
    PathMemo& m = memo_[ap];
    path_without_walls(m, ap, position, z_m);
    if (!m.has_walls) {
      if (walls_unchanged(ap, m.walls_position, position)) {
        RadioModel::SetWalls(m.walls, &m.path);  // == AddWalls(ap, position, &m.path)
      } else {
        radio.AddWalls(static_cast<int32_t>(ap), position, z_m, &m.path);
        m.walls = m.path.crossings;
      }
      m.walls_position = position;  // walls_chain[ap].angle is its angle now
      m.has_walls = true;
    }
    return m.path;
  };

  // The event calendar (des.h) holds the boundary and the beacons; the
  // protocol's own events are its dummy frames (at most two pending, the
  // current plan's and a superseded one), sequenced from the same counter and
  // scheduled in the order a queue-based loop would: a boundary schedules its
  // first frame before the next boundary, a frame the next one.
  PhoneCalendar& calendar = calendar_;
  calendar.Start(start_ns, config_.ranging_interval_ns, config_.beacon_interval_ns, aps);
  frames_.clear();
  auto push_frame = [&](int64_t tx_ns, size_t slot) {
    frames_.push_back({tx_ns, calendar.TakeSequence(), static_cast<uint32_t>(slot), plan_generation});
  };

  for (;;) {
    // The earliest of: the next beacon, the boundary, the pending frames.
    enum { kIsBeacon, kIsInterval, kIsFrame } which = kIsInterval;
    const CalendarEvent* next = &calendar.boundary();
    size_t frame_index = 0;
    if (calendar.BeaconFirst()) {
      next = &calendar.beacon();
      which = kIsBeacon;
    }
    for (size_t f = 0; f < frames_.size(); ++f) {
      if (Before(frames_[f], *next)) {
        next = &frames_[f];
        which = kIsFrame;
        frame_index = f;
      }
    }
    const int64_t now = next->time_ns;
    if (now >= end_ns) break;
    ++local.events;
    switch (which) {
      case kIsBeacon: {
        const size_t j = next->target;
        ++local.beacons;
        const Vec2 position = phone.TrueAt(now);
        const double z_m = phone_z(now);
        PathMemo& m = memo_[j];
        path_without_walls(m, j, position, z_m);
        const double fading_db = radio.FadingDb(beacon_rng);
        // A beacon under the cutoff is ignored whether or not it was decoded,
        // so the reception draw is only made for the ones that could count.
        bool below = bound_beacons && !m.has_walls &&
                     RssiToFirmware(m.path.free_rssi_dbm + fading_db) < table.cutoff_dbm();
        double rssi = 0.0;
        int16_t rssi_fw = 0;
        if (!below) {
          rssi = full_path(j, position, z_m).mean_rssi_dbm + fading_db;  // == SampleRssi
          rssi_fw = RssiToFirmware(rssi);
          below = rssi_fw < table.cutoff_dbm();
        }
        if (below) {
          ++local.beacons_below_cutoff;
        } else if (!radio.SampleDelivered(rssi, beacon_rng)) {
          ++local.beacons_lost;
        } else {
          fw::Bssid bssid;
          std::copy_n(&bssid_octets_[j * 6], 6, bssid.octets);
          table.OnBeacon(bssid, static_cast<uint16_t>(j), rssi_fw, now);
        }
        calendar.NextBeacon();
        break;
      }
      case kIsInterval: {
        table.BeginInterval();
        const size_t n = table.size();
        for (size_t s = 0; s < n; ++s) plan_ap[s] = table[s].id;
        scheduler.BeginInterval(now, n);
        ++plan_generation;
        size_t slot = 0;
        int64_t tx = 0;
        if (scheduler.Next(&slot, &tx)) push_frame(tx, slot);
        calendar.NextBoundary();
        break;
      }
      case kIsFrame: {
        const CalendarEvent frame = *next;
        // The pending frames are chosen by (time, sequence), a total order, so
        // their order in frames_ does not matter: the last one fills the gap.
        frames_[frame_index] = frames_.back();
        frames_.pop_back();
        if (frame.generation != plan_generation) break;  // a superseded plan
        const size_t j = plan_ap[frame.target];
        const Vec2 position = phone.TrueAt(now);
        const double z_m = phone_z(now);
        const PathGeometry& path = full_path(j, position, z_m);
        // Re-sends follow an ACK timeout (100 us: the phone moves ~0.1 mm), so
        // they share the first attempt's path and true position.
        for (int attempt = 0; attempt <= config_.max_retries; ++attempt) {
          ++local.frames_sent;
          const double rssi = radio.SampleRssi(path, ranging_rng);
          if (!radio.SampleDelivered(rssi, ranging_rng)) {
            ++local.frames_lost;
            continue;
          }
          // radio.exchange: one-way (the 240 MHz counter) or FTM (a range).
          const RangingReading reading = radio.SampleReading(static_cast<int32_t>(j), path, rssi,
                                                             client_offset_ns, ranging_rng, device);
          ++local.measurements;
          if (rows != nullptr) {
            rows->time_ns.push_back(now + attempt * config_.ack_timeout_ns);
            rows->ap.push_back(static_cast<int32_t>(j));
            rows->rtt_cycles.push_back(reading.rtt_cycles);
            rows->rtt_ns.push_back(reading.rtt_ns);
            rows->rssi_dbm.push_back(rssi);
            rows->true_x_m.push_back(position.x);
            rows->true_y_m.push_back(position.y);
            rows->walls.push_back(path.crossings.count);
            rows->los.push_back(path.crossings.count == 0 && path.slabs.count == 0 ? 1 : 0);
            if (multi_floor) {  // sim/floors.h: the row's height and slabs
              rows->true_z_m.push_back(z_m);
              rows->slabs.push_back(path.slabs.count);
            }
          }
          break;
        }
        size_t slot = 0;
        int64_t tx = 0;
        if (scheduler.Next(&slot, &tx)) push_frame(tx, slot);
        break;
      }
      default:
        break;
    }
  }

  if (counters != nullptr) {
    using C = ProtocolCounters;
    internal::AddMembers(local, counters, &C::measurements, &C::frames_sent, &C::frames_lost,
                         &C::beacons, &C::beacons_lost, &C::beacons_below_cutoff, &C::events);
  }
}

}  // namespace peeploc::sim
