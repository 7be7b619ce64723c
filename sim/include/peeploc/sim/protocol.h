// One phone running the non-cooperative ranging protocol (paper Section 5,
// Firmware; Fig. 4b) over a time window, as a discrete-event simulation.
//
//   every AP j beacons at  t = beacon_phase_ns_j + k * beacon_interval
//     -> the injector's ApTable keeps AP j if the beacon arrives and
//        round(rssi) >= beacon.cutoff_dbm
//   at every ranging-interval boundary  t = m * ranging_interval
//     -> ApTable::BeginInterval() drops APs not heard in the last interval
//     -> RangingScheduler plans rounds of dummy frames to the survivors
//   each dummy frame at its planned tx time (phone's true position then):
//     ACK rssi = RadioModel::SampleRssi(path), delivered = SampleDelivered(rssi),
//     up to ranging.max_retries re-sends ack_timeout_us apart; if delivered the
//     sniffer records (time, AP, rtt_cycles, rtt_ns = CyclesToNs(rtt_cycles), rssi)
//
// The table and scheduler are the firmware's own (firmware/core), so the
// simulated protocol is the injector's. The interval boundaries are absolute
// (multiples of the ranging interval on the simulated clock), like the beacon
// schedules, so a phone's plan does not depend on when its window starts.
//
// One ProtocolSimulator per thread: it owns its event calendar and reuses it,
// and appends rows to caller-provided columns, so a run allocates nothing per
// event once the columns are reserved (MeasurementRows::Reserve). The calendar
// (des.h) is the one firmware in the loop uses too.
#pragma once

#include <cstdint>
#include <limits>
#include <vector>

#include "peeploc/core/geometry.h"
#include "peeploc/core/random.h"
#include "peeploc/sim/aps.h"
#include "peeploc/sim/des.h"
#include "peeploc/sim/radio.h"
#include "peeploc/sim/scenario.h"

namespace peeploc::sim {

// Where the phone truly is at a time (a walk, or a fixed test point). Called
// with non-decreasing times during a run, so an implementation may keep a hint.
class PhoneTrajectory {
 public:
  virtual ~PhoneTrajectory() = default;
  Vec2 TrueAt(int64_t t_ns) { return DoTrueAt(t_ns); }
  // Height above the ground floor (sim/floors.h); NaN (the default): on the
  // ground floor at client.height_m (RadioModel::PhoneZ). Called after TrueAt
  // with the same time.
  double TrueZAt(int64_t t_ns) { return DoTrueZAt(t_ns); }
  // Whether TrueZAt is NaN at every time (one floor, no heights), so the
  // protocol need not ask per event; false (ask) unless a subclass knows.
  bool flat() const { return flat_; }

 protected:
  bool flat_ = false;

 private:
  virtual Vec2 DoTrueAt(int64_t t_ns) = 0;
  virtual double DoTrueZAt(int64_t /*t_ns*/) { return std::numeric_limits<double>::quiet_NaN(); }
};

class FixedPosition final : public PhoneTrajectory {
 public:
  explicit FixedPosition(Vec2 position, double z_m = std::numeric_limits<double>::quiet_NaN())
      : position_(position), z_m_(z_m) {
    flat_ = !(z_m == z_m);
  }

 private:
  Vec2 DoTrueAt(int64_t) override { return position_; }
  double DoTrueZAt(int64_t) override { return z_m_; }
  Vec2 position_;
  double z_m_;
};

// The protocol's timing, derived from the scenario's radio section.
struct ProtocolConfig {
  int64_t beacon_interval_ns = 102'400'000;
  int16_t beacon_cutoff_dbm = -60;
  int64_t ranging_interval_ns = 1'000'000'000;
  int64_t frame_spacing_ns = 500'000;
  int64_t ack_timeout_ns = 100'000;
  uint16_t max_per_interval = 30;  // floor(max_rate_hz * interval_s)
  int max_retries = 0;

  static ProtocolConfig FromScenario(const Scenario& scenario);
};

// Delivered measurements as columns (one row per delivered dummy frame), with
// the truth of each row alongside. Reserve once and reuse: Clear() keeps capacity.
struct MeasurementRows {
  std::vector<int64_t> time_ns;
  std::vector<int32_t> ap;
  std::vector<int64_t> rtt_cycles;
  std::vector<double> rtt_ns;
  std::vector<double> rssi_dbm;
  std::vector<double> true_x_m;
  std::vector<double> true_y_m;
  std::vector<int32_t> walls;
  std::vector<uint8_t> los;
  // Multi-floor buildings only (empty on one floor): the phone's height and the
  // slabs on the path (sim/floors.h).
  std::vector<double> true_z_m;
  std::vector<int32_t> slabs;

  size_t size() const { return time_ns.size(); }
  void Clear();
  // Capacity for `rows` more rows.
  void Reserve(size_t rows);
};

// What the protocol did in a run (added to, never reset by Run).
struct ProtocolCounters {
  int64_t measurements = 0;          // delivered dummy frames (rows)
  int64_t frames_sent = 0;           // dummy frames including retries
  int64_t frames_lost = 0;           // sent frames without an ACK
  int64_t beacons = 0;               // beacons transmitted in the window
  int64_t beacons_below_cutoff = 0;  // RSSI under the cutoff (ignored, decoded or not)
  int64_t beacons_lost = 0;          // at or above the cutoff but not decoded
  int64_t events = 0;                // events processed
};

class ProtocolSimulator {
 public:
  // `radio` and `aps` must outlive the simulator.
  ProtocolSimulator(const ProtocolConfig& config, const RadioModel& radio,
                    const std::vector<SimAp>& aps);

  // Upper bound on the rows a window of this length can produce (for reserving).
  size_t MaxRows(int64_t duration_ns) const;

  // Runs the protocol over [start_ns, end_ns). Beacons draw from `beacon_rng`,
  // dummy frames from `ranging_rng` (two streams, so the frame draws do not
  // shift when the beacon process changes). Rows are appended to `rows` unless
  // it is null (counting only).
  // `device` (the client model's index) picks an FTM exchange's pair offsets
  // (RadioModel::FtmPairOffsetNs); -1: none.
  void Run(PhoneTrajectory& phone, int64_t start_ns, int64_t end_ns, double client_offset_ns,
           RandomStream& beacon_rng, RandomStream& ranging_rng, MeasurementRows* rows,
           ProtocolCounters* counters, int32_t device = -1);

  const ProtocolConfig& config() const { return config_; }

 private:
  ProtocolConfig config_;
  const RadioModel* radio_;
  const std::vector<SimAp>* aps_;
  struct PathMemo {
    Vec2 position;           // where `path` was computed
    double z_m = 0.0;        // ... and at what height
    PathGeometry path;
    bool has_walls = false;  // path.crossings filled (else PathWithoutWalls only)
    Vec2 walls_position;     // where `walls` are exact (NaN: none yet)
    Crossings walls;         // the walls between the AP and walls_position
  };
  std::vector<uint8_t> bssid_octets_;  // 6 per AP, parsed once
  std::vector<PathMemo> memo_;         // last path per AP (reset per run)
  PhoneCalendar calendar_;             // boundaries and beacons (des.h)
  std::vector<CalendarEvent> frames_;  // pending dummy frames (one, two across a re-plan)
};

}  // namespace peeploc::sim
