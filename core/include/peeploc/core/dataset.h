// The Dataset: everything an estimator may see, and, apart, the ground truth.
//
// DESIGN.md, Data flow: one Dataset type is produced by the simulator, by the
// firmware ingest and by the interchange import. `Observations` holds what the
// phones saw and believed (crowd measurements tagged with the phone's *estimated*
// position, the walks' estimated trajectories, test-point readings without
// positions). `Truth` holds what only the analysis may see (true AP parameters,
// true positions aligned row by row). Estimators receive `const Observations&`
// only, so they cannot read the truth by accident.
//
// Tables are structs of equal-length column vectors (one row per index), which is
// also how they are stored in HDF5 (docs/hdf5-schema.md).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "peeploc/core/geometry.h"
#include "peeploc/core/walls.h"

namespace peeploc {

inline constexpr int kDatasetSchemaVersion = 1;

// Provenance, stored as attributes of /meta.
struct Meta {
  std::string scenario_name;
  std::string scenario_text;  // the YAML as loaded (empty for recorded data)
  uint64_t seed = 0;
  std::string software_version;
  std::string source = "simulated";  // "simulated", "imported", "ingested"
  // Provenance of the process that produced the data (core/provenance.h);
  // empty when unknown (a file written before they were recorded).
  std::string git_commit;
  std::string command_line;
  // The ranging exchange of the readings (a radio.exchange name, e.g.
  // "ftm_80mhz"); empty: not recorded (one_way_20mhz for simulated and ingested
  // data, whose files before this attribute and with the default exchange do
  // not carry it; unknown for imported data). /meta attribute "exchange".
  std::string exchange;
};

// What is known of the building without a survey: the outline (the paper's
// "satellite imagery" bounds for Eq. 6) and, for simulated data, the walls (for
// plots and for estimators that declare they use a map).
struct World {
  Rect bounds;                    // building outline
  std::vector<Wall> walls;        // may be empty for recorded data
  std::vector<Material> materials;
  std::vector<Vec2> entrances;
};

// Public AP directory: index i in every table refers to bssid[i].
struct ApDirectory {
  std::vector<std::string> bssid;  // "aa:bb:cc:dd:ee:ff"
  size_t size() const { return bssid.size(); }
};

// One row per delivered ranging measurement during the walks (paper Section 4.2:
// samples (x_i, y_i, t_i, r_i, b_i)).
struct CrowdTable {
  std::vector<int64_t> time_ns;     // simulated/recorded clock
  std::vector<int32_t> walk;        // index into WalkTable
  std::vector<double> est_x_m;      // phone's own estimate (GPS fusion or PDR)
  std::vector<double> est_y_m;
  std::vector<int32_t> ap;          // index into ApDirectory
  std::vector<int64_t> rtt_cycles;  // sniffer's 240 MHz cycle count
  std::vector<double> rtt_ns;       // rtt_cycles * 25/6
  std::vector<double> rssi_dbm;     // ACK RSSI
  size_t size() const { return time_ns.size(); }
};

// One row per walk.
struct WalkTable {
  std::vector<int32_t> device;       // client device model (index into device names)
  std::vector<int64_t> start_ns;
  std::vector<int64_t> switch_ns;    // GPS -> PDR hand-off (phone's own decision)
  std::vector<int64_t> end_ns;
  size_t size() const { return device.size(); }
};

// The phones' estimated trajectories, one row per sample (about one per step).
// kSurveyed: a surveyed or ground-truth position (a recording's reference path),
// not the phone's own estimate; peeploc_joint holds such walks fixed.
enum class PositionSource : uint8_t { kGps = 0, kPdr = 1, kSurveyed = 2 };
struct TrajectoryTable {
  std::vector<int32_t> walk;
  std::vector<int64_t> time_ns;
  std::vector<double> est_x_m;
  std::vector<double> est_y_m;
  std::vector<uint8_t> source;       // PositionSource
  size_t size() const { return walk.size(); }
};

// Static test clients (paper Section 6.1): one row per evaluated point.
struct TestPointTable {
  std::vector<int32_t> device;       // client device model
  int64_t discarded = 0;             // candidates dropped for hearing < 3 APs
  size_t size() const { return device.size(); }
};

// One row per ranging reading at a test point.
struct TestReadingTable {
  std::vector<int32_t> point;        // index into TestPointTable
  std::vector<int64_t> time_ns;
  std::vector<int32_t> ap;
  std::vector<int64_t> rtt_cycles;
  std::vector<double> rtt_ns;
  std::vector<double> rssi_dbm;
  size_t size() const { return point.size(); }
};

// ---- Optional tables for the baselines (empty when absent) --------------------
// Old readers ignore these groups, so adding them did not bump the schema version.

// Labelled RSS fingerprints (RSS-only scans) for the fingerprint baselines: a
// site survey (labels = surveyed positions) or crowd-labelled scans (labels =
// the phone's PDR/GPS estimate, as Zee does). One row per (scan, AP heard); the
// rows of one scan share `scan` and its label.
struct FingerprintTable {
  std::vector<int32_t> scan;      // scan id, non-decreasing
  std::vector<double> x_m, y_m;   // the scan's label
  std::vector<int32_t> floor;     // floor of the scan (0 when single-floor)
  std::vector<int32_t> ap;        // index into ApDirectory
  std::vector<double> rssi_dbm;
  size_t size() const { return scan.size(); }
};

// Two-sided FTM ranges (802.11mc, paper Eq. 2) at the test points: the
// responder's turnaround is removed, a per client-AP pair offset is not.
struct FtmReadingTable {
  std::vector<int32_t> point;     // index into TestPointTable
  std::vector<int32_t> ap;
  std::vector<double> range_m;
  std::vector<double> rssi_dbm;
  size_t size() const { return point.size(); }
};

// AP positions as the APs report them (OpenLocate: each AP's own GPS averaged
// indoors). Aligned with ApDirectory when present; NaN = the AP reports none.
struct ApReportedTable {
  std::vector<double> x_m, y_m;
  size_t size() const { return x_m.size(); }
};

// ---- Multi-floor buildings (empty on one floor; docs/hdf5-schema.md "Floors") --
// Floors are numbered 0 = ground up; recorded data map their own labels to that
// numbering on import (docs/hdf5-schema.md). Old files lack these groups and
// read as one floor.
// Mounting conventions above the own floor: an AP on the ceiling or a high
// shelf, a phone held in front of the chest (docs/parameters.md aps.height_m,
// client.height_m).
inline constexpr double kDefaultApHeightM = 2.5;
inline constexpr double kDefaultPhoneHeightM = 1.3;
struct FloorObservations {
  std::vector<double> floor_base_z_m;  // /floors: one row per floor, its floor's height
  // The phones' barometer heights (m above the walk's first reading, which is
  // outdoors at ground level), aligned with /trajectory.
  std::vector<double> trajectory_baro_height_m;
  // Each test point's barometer height above a ground-level reference reading
  // of its device, aligned with /test_points.
  std::vector<double> test_baro_height_m;
  // The building's mounting conventions, heights above the own floor (/floors
  // attributes ap_height_m, phone_height_m; the simulator writes its
  // aps.height_m and client.height_m): where the 3-D fits put an AP and a phone
  // on a floor (estimators/floor_fit.h). A file without them (older files,
  // recorded data) takes these defaults, docs/parameters.md.
  double ap_height_m = kDefaultApHeightM;
  double phone_height_m = kDefaultPhoneHeightM;
  int32_t count() const { return floor_base_z_m.empty() ? 1 : static_cast<int32_t>(floor_base_z_m.size()); }
};

// Client walks to be tracked (scenario `tracking:`, docs/tracking.md): one row
// per walk, tracked over [start_ns, end_ns] on the walk's own clock. With
// start_known the phone's first PDR position is absolute (it entered with a
// GPS fix); without, its PDR positions are relative to the first one.
// Their PDR samples are a TrajectoryTable (`walk` indexes this table) and their
// readings a TestReadingTable (`point` is the walk).
struct TrackWalkTable {
  std::vector<int32_t> device;       // client device model
  std::vector<int64_t> start_ns;
  std::vector<int64_t> end_ns;
  std::vector<uint8_t> start_known;  // 1: absolute PDR start, 0: relative
  size_t size() const { return device.size(); }
};

struct Observations {
  Meta meta;
  World world;
  ApDirectory aps;
  std::vector<std::string> device_names;  // client device models
  CrowdTable crowd;
  WalkTable walks;
  TrajectoryTable trajectory;
  TestPointTable test_points;
  TestReadingTable test;
  // Optional (see above).
  FingerprintTable fingerprints;
  // The test points' own RSS scans, unlabelled (x_m = y_m = NaN); `scan` is
  // the index into TestPointTable.
  FingerprintTable test_scans;
  FtmReadingTable ftm;
  ApReportedTable ap_reported;
  std::vector<int32_t> test_point_floor;  // aligned with test_points when present
  FloorObservations floors;  // multi-floor buildings only (above)
  // Client walks to be tracked (empty unless the scenario has `tracking:`).
  TrackWalkTable track_walks;
  TrajectoryTable track_pdr;   // walk = index into track_walks
  TestReadingTable track;      // point = index into track_walks
};

// ---- Ground truth (analysis only) -------------------------------------------

struct ApTruthTable {  // aligned with ApDirectory
  std::vector<double> x_m, y_m, z_m;
  std::vector<double> processing_ns;  // t_proc of Eq. 1
  std::vector<int32_t> model;         // index into ap_model_names
  std::vector<double> tx_power_dbm;
  size_t size() const { return x_m.size(); }
};

// Scenario AP changes between walks (aps.changes, docs/scenarios.md): one row
// per change, in the order they were applied. Walks with index >= after_walk
// (and every test point) see the AP in its changed state.
enum class ApChangeKind : uint8_t { kMoved = 0, kReplaced = 1, kRemoved = 2 };

struct ApChangeTable {  // /truth/ap_changes (written only when non-empty)
  std::vector<int32_t> ap;          // index into ApDirectory
  std::vector<int32_t> after_walk;
  std::vector<uint8_t> kind;        // ApChangeKind
  std::vector<double> dx_m, dy_m;   // kMoved: the displacement; else 0
  std::vector<int32_t> model;       // kReplaced: new model (ap_model_names); else -1
  std::vector<double> processing_ns;  // kReplaced: new t_proc of Eq. 1; else NaN
  size_t size() const { return ap.size(); }
};

// Multi-floor truth (empty on one floor): heights above the ground floor,
// floors (0 = ground; a phone's is the nearest floor level below its feet
// plus half a floor, so a stair changes floor at its middle) and the slabs on
// each measurement's direct path (sim/floors.h).
struct FloorTruth {
  std::vector<int32_t> ap_floor;                 // aligned with ApDirectory
  std::vector<double> crowd_z_m;                 // aligned with Observations::crowd
  std::vector<int32_t> crowd_floor;
  std::vector<int32_t> crowd_slabs;
  std::vector<double> trajectory_z_m;            // aligned with Observations::trajectory
  std::vector<int32_t> trajectory_floor;
  std::vector<double> test_z_m;                  // aligned with Observations::test_points
  std::vector<int32_t> test_floor;
  std::vector<int32_t> test_slabs;               // aligned with Observations::test
};

struct Truth {
  std::vector<std::string> ap_model_names;
  ApTruthTable aps;
  std::vector<double> device_offset_ns;  // per client device model (Section 1)
  // Aligned row by row with Observations::crowd.
  std::vector<double> crowd_x_m, crowd_y_m;
  std::vector<int32_t> crowd_walls;      // walls crossed by the direct path
  std::vector<uint8_t> crowd_los;        // 1 = no wall crossed
  // Aligned with Observations::trajectory.
  std::vector<double> trajectory_x_m, trajectory_y_m;
  // Aligned with Observations::test_points.
  std::vector<double> test_x_m, test_y_m;
  // Aligned with Observations::test.
  std::vector<int32_t> test_walls;
  std::vector<uint8_t> test_los;
  // Empty unless the scenario changes APs between walks; `aps` above then holds
  // the state after the last change.
  ApChangeTable ap_changes;
  FloorTruth floors;  // multi-floor buildings only (above)
  // Aligned with Observations::track_pdr (true positions) and ::track.
  std::vector<double> track_pdr_x_m, track_pdr_y_m;
  std::vector<int32_t> track_walls;
  std::vector<uint8_t> track_los;
  // Aligned with Observations::track when known: the client's true position at
  // each reading (recorded data, interchange `track` rows, whose walks may have
  // no PDR to carry it); empty for simulated data (track_pdr_x_m has it).
  std::vector<double> track_x_m, track_y_m;
};

struct Dataset {
  Observations obs;
  std::optional<Truth> truth;  // absent for recorded data without ground truth
};

}  // namespace peeploc
