// The scenario: a validated, typed description of one simulated world.
//
// A scenario is loaded from YAML (scenario_loader.h), validated as a whole before
// any work is done, and then handed to Simulate() (simulate.h). Every field has a
// default, a unit in its name and a documented source (docs/scenarios.md lists the
// keys, docs/parameters.md the sources of the defaults). The YAML key of each
// field is its name here, nested as in the structs (e.g. radio.noise.sigma_ns).
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "peeploc/core/dataset.h"
#include "peeploc/core/geometry.h"

namespace peeploc::sim {

// ---- building ---------------------------------------------------------------

struct MaterialConfig {
  double attenuation_db = 0.0;    // extra path loss per wall crossed
  double excess_delay_ns = 0.0;   // extra group delay per wall crossed
  double multipath_excess = 0.0;  // fractional excess path length per wall (NLOS model)
};

struct WallConfig {  // explicit wall list entry
  Vec2 from;
  Vec2 to;
  std::string material;
};

enum class LayoutKind { kCorridorRooms, kExplicit };  // YAML: corridor_rooms | explicit

// building.floors (docs/scenarios.md "Floors"): floors numbered 0 = ground up,
// each `height_m` floor-to-floor, the layout repeated on every floor unless
// `layouts` gives a floor its own (walls run a floor's full height, so a
// straight path crosses, within each floor's height band, that floor's walls
// its 2-D projection crosses there), one slab at z = k * height_m between floors k - 1 and k.
// A slab crossed adds attenuation like a wall (ITU-R P.1238 floor penetration
// loss: slab_loss_db for the first slab, slab_loss_extra_db for each further
// one) and the NLOS excess of `slab_material` (docs/nlos-model.md). Links
// (stairs, elevators) join the same 2-D point on every pair of adjacent floors
// in the navigation graph; count 1 (the default) is today's single floor.
enum class FloorLinkKind { kStairs, kElevator };  // YAML: stairs | elevator

struct FloorLinkConfig {
  Vec2 position;                 // in free space on every floor
  FloorLinkKind kind = FloorLinkKind::kStairs;
  // Walking-equivalent length of one floor's leg (the walk's clock advances by
  // length_m / speed): a stair flight's 3-D length, an elevator's ride plus wait.
  double length_m = 8.0;
  // The side of a square opening in every slab, centred on `position` (a
  // stairwell): a straight radio path through it crosses no slab there
  // (SlabModel::SlabsCrossed). 0 (the default): no opening.
  double opening_m = 0.0;
};

// building.floors.layouts[]: floor `floor`'s own layout (docs/scenarios.md
// "Floors"); a floor not listed repeats the ground floor's (the building's own
// keys). The outline, the exterior material and the links are the building's;
// an own layout's exterior wall is closed (entrances are on the ground floor).
// Its walls' material defaults to its interior_material.
struct FloorLayoutConfig {
  int floor = 1;
  LayoutKind layout = LayoutKind::kCorridorRooms;
  double corridor_width_m = 3.0;
  double room_width_m = 6.0;
  double door_width_m = 1.0;
  std::string interior_material = "drywall";
  std::vector<WallConfig> walls;  // explicit layout
};

struct FloorsConfig {
  int count = 1;
  double height_m = 3.5;
  std::string slab_material = "concrete";
  double slab_loss_db = 15.0;
  double slab_loss_extra_db = 4.0;
  std::vector<FloorLinkConfig> links;
  std::vector<FloorLayoutConfig> layouts;  // empty: every floor repeats the ground floor
};

struct BuildingConfig {
  double length_m = 0.0;   // required: extent along x
  double width_m = 0.0;    // required: extent along y
  double apron_m = 25.0;   // outdoor margin around the outline where walks start
  LayoutKind layout = LayoutKind::kCorridorRooms;
  // corridor_rooms generator: one corridor along the long axis, rooms both sides.
  double corridor_width_m = 3.0;
  double room_width_m = 6.0;     // along the corridor
  double door_width_m = 1.0;
  int entrances = 2;             // entrances through the outline into the corridor
  double entrance_width_m = 2.0;
  std::string interior_material = "drywall";
  std::string exterior_material = "concrete";
  // explicit layout: interior walls and entrances (points on the outline).
  std::vector<WallConfig> walls;
  // building.file (sim/geojson_building.h): a GeoJSON floorplan, relative to
  // the scenario file; the loader fills the explicit layout from it (layout,
  // length_m, width_m, walls, entrance_points, exterior_material if given).
  std::string file;
  std::vector<Vec2> entrance_points;
  FloorsConfig floors;
};

// ---- devices ----------------------------------------------------------------

struct ApModelConfig {
  // Processing delay t_proc (paper Eq. 1), drawn once per AP from a normal
  // truncated to [proc_min_ns, proc_max_ns] (802.11 SIFS-based turnaround; the
  // paper bounds c in [8, 12] us).
  double proc_mean_ns = 10000.0;
  double proc_sigma_ns = 500.0;
  double proc_min_ns = 8000.0;
  double proc_max_ns = 12000.0;
  double tx_power_dbm = 20.0;
  double proc_jitter_ns = 0.0;   // per-frame turnaround jitter (added to noise)
  // The AP's line-of-sight ranging line, in range terms: the exchange sees
  // range_slope * d + range_offset_m instead of d (Eq. 1's 2 d / c becomes
  // 2 (range_slope d + range_offset_m) / c). 1 and 0: the physical distance.
  // Per-AP values `peeploc calibrate --per-ap` fits on a recording
  // (docs/calibration.md); nothing in the defaults sets them.
  double range_slope = 1.0;
  double range_offset_m = 0.0;
};

struct ClientModelConfig {
  double offset_ns = 0.0;  // client-side offset (device heterogeneity, Section 1)
};

// The YAML names of every enum below are the scenario_schema.cc tables'
// (docs/scenarios.md); an enumerator's value is its name's index there.
enum class ApPlacementKind { kExplicit, kGenerated };

struct ApPlacementConfig {
  ApPlacementKind placement = ApPlacementKind::kGenerated;
  std::map<std::string, int> counts;     // model name -> number (generated)
  double min_spacing_m = 8.0;
  double height_m = kDefaultApHeightM;   // mounting height
  double wall_clearance_m = 0.5;         // generated APs keep this far from walls
  struct Explicit {
    Vec2 position;
    double z_m = kDefaultApHeightM;  // above its own floor
    std::string model;
    int floor = 0;             // building.floors: 0 = ground
  };
  std::vector<Explicit> list;            // explicit placement
  // aps.changes (docs/scenarios.md "AP changes"): AP `ap` (index into the
  // placed APs) changes after walk `after_walk`: walks with index >= after_walk
  // and every test point see the changed AP. Exactly one of move_m (moved by
  // [dx, dy]), replace_with (a new device of that model: new t_proc of Eq. 1
  // and transmit power) or remove (no longer heard).
  struct Change {
    int ap = 0;
    int after_walk = 0;
    ApChangeKind kind = ApChangeKind::kMoved;
    Vec2 move_m;
    std::string replace_with;
    bool remove = false;
  };
  std::vector<Change> changes;
};

struct ClientConfig {
  double height_m = kDefaultPhoneHeightM;  // phone held at this height
  std::vector<std::string> crowd_devices;  // default {"esp32s3_pair"}; >1 = mixed
  std::vector<std::string> test_devices;   // default {"esp32s3_pair"}
};

// ---- radio ------------------------------------------------------------------

struct PathLossConfig {
  double reference_loss_db = 40.05;  // free-space loss at 1 m, 2.40 GHz: 20 log10(4 pi f / c)
  double exponent = 2.0;             // log-distance exponent (walls are explicit)
  double shadowing_sigma_db = 3.0;   // per (AP, position-cell) log-normal shadowing
  double shadowing_cell_m = 2.0;     // decorrelation distance of shadowing
  double fading_sigma_db = 2.0;      // per frame
};

struct BeaconConfig {
  double interval_ms = 102.4;        // 100 TU
  double cutoff_dbm = -60.0;         // injector ignores weaker beacons (Section 5)
};

struct RangingConfig {
  double interval_ms = 1000.0;       // injector's reporting interval
  double max_rate_hz = 30.0;         // measurements per second per AP (Section 5)
  double frame_spacing_us = 500.0;   // gap between consecutive dummy frames
  double ack_timeout_us = 100.0;     // sniffer waits this long for the ACK
  int max_retries = 0;               // re-sends of a lost dummy frame
};

struct LossConfig {
  double rssi50_dbm = -88.0;  // RSSI at which half the frame/ACK exchanges fail
  double width_db = 3.0;      // logistic width of that transition
};

struct NoiseConfig {
  double sigma_ns = 20.0;           // Gaussian timing noise of one RTT
  double outlier_fraction = 0.02;   // share of heavy-tailed outliers
  double outlier_scale_ns = 150.0;  // mean of the exponential outlier delay
};

// The pluggable NLOS excess (docs/nlos-model.md). "physical" adds, per path:
//   wall delay      sum over walls crossed of material.excess_delay_ns
//   multipath       (2 d / c) * min(sum of material.multipath_excess, cap)
//   low-RSSI delay  low_rssi_ns_per_db * max(0, low_rssi_ref_dbm - rssi_dbm)
// each multiplied by `scale` (the multipath cap with it), so one key sweeps the
// NLOS strength; 1 is the model as calibrated (docs/parameters.md).
// "none" adds nothing (pure Eq. 1 data, for tests and contract checks).
enum class NlosModelKind { kNone, kPhysical };

struct NlosConfig {
  NlosModelKind model = NlosModelKind::kPhysical;
  double multipath_cap = 0.6;
  double low_rssi_ns_per_db = 1.0;
  double low_rssi_ref_dbm = -55.0;
  double scale = 1.0;  // multiplies every term above and the cap (>= 0)
};

// radio.exchange (docs/nlos-model.md "Bandwidth"): the ranging exchange that
// produces the crowd and test readings. one_way_20mhz is the paper's (Section
// 5: a dummy frame and its ACK timed by a 240 MHz sniffer on a 20 MHz
// channel, the responder's turnaround t_proc inside the reading); the ftm_*
// kinds are two-sided 802.11mc FTM (paper Eq. 2: the turnaround is removed, the
// reading is a range, stored as rtt_ns = 2 r / c like the interchange's
// range_m) on a 20, 40 or 80 MHz channel. The bandwidth B scales the
// first-path resolution terms by 20 MHz / B: the multipath part of the NLOS
// excess and the timing noise (radio.noise.sigma_ns and the materials'
// multipath_excess are their 20 MHz values).
enum class ExchangeKind { kOneWay20Mhz, kFtm20Mhz, kFtm40Mhz, kFtm80Mhz };

struct RadioConfig {
  ExchangeKind exchange = ExchangeKind::kOneWay20Mhz;
  PathLossConfig path_loss;
  BeaconConfig beacon;
  RangingConfig ranging;
  LossConfig loss;
  NoiseConfig noise;
  NlosConfig nlos;
};

// ---- pedestrians ------------------------------------------------------------

struct CrowdConfig {
  int walks = 10;
  double speed_mean_mps = 1.35;
  double speed_sigma_mps = 0.1;
  double step_rate_hz = 1.8;
  double pdr_limit_m = 70.0;       // walk ends after this much PDR distance (6.2)
  double start_distance_m = 15.0;  // walks start this far outside an entrance
  double room_visit_probability = 0.4;  // at each door passed, enter the room
  // Crowd row budget (scale runs, docs/scenarios.md "Crowd row budget"): 0 keeps
  // every delivered crowd row; K > 0 keeps a uniform random sample of at most K
  // rows per AP, drawn while the walks are simulated in chunks, so memory is
  // bounded by K x APs instead of growing with the number of walks.
  int max_samples_per_ap = 0;
};

struct GpsConfig {
  double sigma_m = 2.0;            // fused GPS+IMU horizontal error (per axis, 1-sigma)
  double correlation_s = 10.0;     // Gauss-Markov time constant
  double accuracy_outdoor_m = 3.0; // reported accuracy in the open
  double accuracy_growth_per_m = 4.0;  // reported accuracy growth per metre indoors
  double switch_accuracy_m = 10.0; // switch to PDR when reported accuracy exceeds it
  double outage_bias_m = 1.5;      // extra error close to the facade (multipath)
};

struct PdrConfig {
  double step_scale_sigma = 0.03;          // step-length scale error (1-sigma)
  double heading_bias_sigma_deg = 3.0;     // heading bias at hand-off (1-sigma)
  double heading_walk_deg_per_sqrt_s = 0.1;  // heading random walk
  double step_length_noise = 0.05;         // per-step relative noise
};

struct TestPointConfig {
  int count = 10;              // evaluated points (Table 2 "# Test Points")
  double duration_s = 5.0;     // static recording per point ("a few hundred readings")
  int min_aps = 3;             // points hearing fewer are redrawn and counted
  int max_candidates = 100000; // give up (validation error at run time) beyond this
};

// ---- baselines (docs/baselines.md) ------------------------------------------

// Training fingerprints for the fingerprint baselines (/fingerprints) and the
// test points' own scans (/test_scans). "survey": a grid over the building at
// survey_spacing_m, labelled with the true positions (the classic, expensive
// way); "crowd": one scan every crowd_scan_interval_s along each walk, labelled
// with the phone's own estimate (GPS, then PDR; zero effort, as Zee does);
// "none": no fingerprints (the fingerprint baselines then use the crowd's ACK RSSI).
enum class FingerprintTraining { kCrowd, kNone, kSurvey };

struct FingerprintConfig {
  FingerprintTraining training = FingerprintTraining::kSurvey;
  double survey_spacing_m = 2.0;      // grid spacing of the site survey
  int scans_per_point = 3;            // survey scans per grid point
  double crowd_scan_interval_s = 2.0; // one scan per this much walking time
  double sensitivity_dbm = -90.0;     // a scan lists APs heard at or above this RSSI
};

// Two-sided FTM ranges at the test points (802.11mc, paper Eq. 2), for the
// Fused Location Provider + OpenLocate baseline: the responder's turnaround is
// removed, but each client-AP pair keeps a fixed range offset (device
// heterogeneity, Fig. 2) and the NLOS excess of the same geometry stays.
struct FtmConfig {
  bool enabled = true;                 // false: no /ftm table
  int readings_per_ap = 10;            // ranges per AP per test point
  double range_sigma_m = 1.0;          // per-reading noise, 1-sigma
  double pair_offset_mean_m = 0.0;     // per client-AP pair offset: mean ...
  double pair_offset_sigma_m = 1.5;    // ... and 1-sigma
  double min_rssi_dbm = -80.0;         // APs weaker than this give no FTM range
  // Channel bandwidth of these FTM exchanges (20, 40, 80 or 160 MHz): scales
  // the multipath part of their NLOS excess and range_sigma_m (its 20 MHz
  // value) by 20 / bandwidth_mhz, as radio.exchange does for the crowd's
  // (docs/nlos-model.md "Bandwidth"). 20: the ranges as before the key.
  double bandwidth_mhz = 20.0;
};

// OpenLocate: each AP reports the average of its own GPS fixes indoors, biased
// by multipath (a fixed per-AP offset, per axis N(0, gps_bias_sigma_m^2)).
struct OpenLocateConfig {
  double gps_bias_sigma_m = 5.0;
};

// The phones' barometer (docs/scenarios.md "Barometer", sources in
// docs/parameters.md): pressure = p_ground - rho g (z - z_ground) + device bias
// + drift + noise, one reading per trajectory sample; the dataset holds the
// height it implies (sim/floors.h). Only written for multi-floor buildings.
struct BarometerConfig {
  double noise_pa = 1.3;               // white noise per reading, 1-sigma
  double drift_pa_per_sqrt_s = 0.2;    // random-walk drift
  double bias_sigma_pa = 100.0;        // per-device absolute offset, 1-sigma
  double reference_age_s = 60.0;       // test points: age of the ground-level reference
};

// Client walks to be tracked (docs/tracking.md, issue 17): walks planned,
// walked and ranged exactly as the crowd's (mobility.h, protocol.h) on their
// own random streams (EntityKind::kTrackWalk), tracked from the PDR hand-off
// to the end of the walk. `start`: entrance = the phone enters with a GPS fix
// (its PDR continues from it, so the tracker has a prior); inside = the start
// is unknown (PDR positions relative to the first sample, no prior).
// 0 for the cadence keys = the radio.ranging value; pdr_error_scale multiplies
// every sigma of the pdr section (1 = the crowd's error model).
enum class TrackStart { kEntrance, kInside };

struct TrackingConfig {
  int walks = 0;                    // 0: no tracking data (the dataset is unchanged)
  double length_m = 70.0;           // PDR distance walked indoors (crowd.pdr_limit_m's source)
  TrackStart start = TrackStart::kEntrance;
  double pdr_error_scale = 1.0;
  double ranging_interval_ms = 0.0;  // 0: radio.ranging.interval_ms
  double max_rate_hz = 0.0;          // 0: radio.ranging.max_rate_hz
  // `tracking.trackers`: tracker parameters (docs/tracking.md), each item
  // `NAME(K=V,...)` (the run --trackers syntax, kept whole in `text` and parsed
  // by eval/tracking.h) or {name, params}; checked against the registry.
  struct TrackerSpec {
    std::string text;  // the string form, as written; empty for the mapping form
    std::string name;
    std::map<std::string, std::string> params;
    int line = 0;
    int column = 0;
  };
  std::vector<TrackerSpec> trackers;
};

struct EstimatorSpec {  // handed on to the estimator registry (estimators/)
  std::string name;
  std::string label;  // as written; empty: the name (checked by eval/configure.h)
  std::map<std::string, std::string> params;  // raw scalar values as written
  int line = 0;
  int column = 0;
};

struct Scenario {
  std::string name;
  std::string source_file;   // where it was loaded from (for messages)
  std::string text;          // YAML text as loaded (building.file: written in, geojson_building.h)
  uint64_t seed = 1;
  BuildingConfig building;
  std::map<std::string, MaterialConfig> materials;     // defaults: drywall, concrete, glass
  std::map<std::string, ApModelConfig> ap_models;      // defaults: netgear_r6300v2, asus_rt_ac86u
  std::map<std::string, ClientModelConfig> client_models;  // default: esp32s3_pair
  ApPlacementConfig aps;
  ClientConfig client;
  RadioConfig radio;
  CrowdConfig crowd;
  GpsConfig gps;
  PdrConfig pdr;
  TestPointConfig test_points;
  FingerprintConfig fingerprints;
  FtmConfig ftm;
  OpenLocateConfig openlocate;
  BarometerConfig barometer;
  std::vector<EstimatorSpec> estimators;
  TrackingConfig tracking;
};

// A scenario with every default filled in (materials, device models, devices),
// and the given outline; used by tests and as the loader's starting point.
Scenario DefaultScenario();

}  // namespace peeploc::sim
