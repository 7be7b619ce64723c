// The AP map store (paper Sections 3.2 and 4.1): "the parameters of the APs are
// then recorded in a database", private to the phone (SQLite, one file) or
// shared (PostgreSQL), and updated online as crowd batches arrive.
//
// Online update (docs/store.md): the AP fit of Eq. 6,
//
//   min over a = (x, y), c of  sum_i (t_i - (2/c_light ||p_i - a|| + c))^2,  a in the box,
//
// is a bounded non-linear least-squares problem (and IRLS with a robust loss),
// so it has no finite sufficient statistics. The store therefore keeps, per AP,
// a bounded *sample reservoir* of its crowd samples (x_i, y_i, t_i, r_i, device)
// filled by Algorithm R (Vitter 1985) with a seeded RandomStream, and refits the
// whole building map with the registered `peeploc` estimator (Eq. 6, Eq. 7 and
// the mixed-device offsets) on the reservoirs after each batch. Earlier batches
// are never re-read.
//
//   - While an AP has at most `reservoir_capacity` samples the reservoir holds
//     all of them and the stored map is *exactly* the batch fit on all data.
//   - Beyond, the reservoir is a uniform random subset of K of the N samples,
//     and an estimate differs from the all-data estimate by a zero-mean error of
//     variance Cov_N * (N / K - 1) (the subset estimator's variance Cov_N N/K
//     minus the shared part Cov_N), which is the stated tolerance.
//
// Reservoir samples are ordered by (batch content hash, row), so with an
// unsaturated reservoir the map does not depend on the order batches arrive in.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "peeploc/core/ap_map.h"
#include "peeploc/core/dataset.h"
#include "peeploc/core/geometry.h"
#include "peeploc/core/status.h"
#include "peeploc/estimators/estimator.h"

namespace peeploc::store {

// Schema version written by this build; Open() migrates older stores up to it
// (2: each AP's ranging model and the map's builder and parameters; 3: change
// detection, the aps' change state and the ap_changes provenance table; 4: the
// aps columns named as core/ap_map_fields.h names every ApMap field, and the
// ranging-model parameters ref_rssi_dbm, path_loss_exponent, noise_sigma_ns and
// excess_mean_ns; 5: each AP's floor and height, multi-floor maps,
// docs/store.md "Floors"; 6: each reservoir sample's floor and the building's
// floor heights, so that `map update` builds 3-D maps).
inline constexpr int kStoreSchemaVersion = 6;

enum class Backend : uint8_t { kSqlite, kPostgres };

// "sqlite:///abs/path.db", "sqlite:relative.db", a plain path (SQLite), or
// "postgresql://user@host:port/db" / "postgres://..." (libpq URI, passed as is).
struct StoreUri {
  Backend backend = Backend::kSqlite;
  std::string target;  // file path (SQLite) or the libpq connection URI
};
Result<StoreUri> ParseStoreUri(const std::string& uri);

struct GeodeticOrigin {
  double lat_deg = 0.0, lon_deg = 0.0, alt_m = 0.0;
};

struct BuildingInfo {
  std::string id;
  Rect bounds;                          // union of the batches' outlines
  std::optional<GeodeticOrigin> origin; // of the local (x, y) frame, when known
  int64_t batches = 0;                  // crowd batches applied
  int64_t map_version = 0;              // bumps with every update
  int64_t updated_unix_s = 0;
  // Provenance of the stored map (ApMap's MapProvenance): the builder and its
  // resolved parameters as "name=value;..." (core/ap_map.h FormatMapParams).
  std::string map_builder = "peeploc";
  std::string map_params;
  // Multi-floor buildings (schema 6, docs/store.md "Floors"): the base height
  // of each floor above the ground floor's (/floors), floor 0 first; empty for
  // a single-floor (2-D) building. Set by the building's first batch, with
  // the building's mounting heights above the own floor (FloorObservations).
  std::vector<double> floor_base_z_m;
  double ap_height_m = kDefaultApHeightM;
  double phone_height_m = kDefaultPhoneHeightM;
};

struct StoredAp {
  std::string bssid;
  double x_m = 0.0, y_m = 0.0;
  double offset_ns = 0.0;        // c_j (Eq. 6), relative to the reference device
  double slope_ns_per_m = 0.0;   // alpha_j (Eq. 7)
  RangingModelKind model = RangingModelKind::kRttPerApSlope;
  // The rest of the AP's RangingModel (core/ap_map.h; schema 4): log-distance
  // A_j, n_j and peeploc_nlos' sigma_j, mu_j (0: not fitted).
  double ref_rssi_dbm = 0.0, path_loss_exponent = 0.0;
  double noise_sigma_ns = 0.0, excess_mean_ns = 0.0;
  std::array<double, 9> covariance{};  // of (x, y, c), row-major
  est::FitStatus status = est::FitStatus::kTooFewSamples;
  // Multi-floor maps (schema 5; estimators/floor_fit.h): the AP's floor (0 =
  // ground) and height above the ground floor; -1 and 0 on a 2-D map.
  int32_t floor = -1;
  double z_m = 0.0;
  int64_t fit_samples = 0;       // samples the fit used (reservoir size)
  int64_t seen_samples = 0;      // crowd samples ever offered to the reservoir
  int64_t first_batch = 0;       // building batch numbers (1-based)
  int64_t last_heard_batch = 0;
  int64_t version = 0;           // bumps when a refit changes the AP
  int64_t updated_unix_s = 0;
  // Change detection (docs/store.md "Change detection", schema 3).
  std::string change_kind;       // "", "moved", "replaced" or "removed": the last change
  int64_t changed_batch = 0;     // batch of the last change (0: none)
  int64_t moves = 0;             // moves detected
  bool held = false;             // moved >= hold_after_moves times: not served to locate
  int64_t heard_batches = 0;     // batches that had samples of the AP
  // Per-batch median residual of the AP's samples under the map before the
  // batch (ns): count, mean and sum of squared deviations (Welford) since the
  // last change; the spread between batches the test is calibrated on.
  int64_t resid_batches = 0;
  double resid_mean_ns = 0.0;
  double resid_m2_ns2 = 0.0;
};

// One detected change (the ap_changes table, UpdateReport::changes).
struct ChangeEvent {
  std::string bssid;
  std::string kind;      // "moved", "replaced", "removed"
  int64_t batch = 0;
  double evidence = 0.0; // |z| of the batch's median residual (moved/replaced); batches silent (removed)
  double shift_m = 0.0;  // moved/replaced: distance between the old and the re-mapped position
};

// Offset of one client device model against the APs (device heterogeneity,
// paper Section 1 and 3.2), relative to the reference device (ordinal 0, the
// first crowd device the building saw). `ap_model` is "*": crowd data carries
// no AP model, so one offset holds for all AP models.
struct DeviceOffset {
  std::string device_model;
  int64_t ordinal = 0;
  std::string ap_model = "*";
  double offset_ns = 0.0;
  bool known = false;
  int64_t updated_batch = 0;
};

// Provenance of one applied crowd batch.
struct BatchRecord {
  int64_t batch = 0;          // 1-based within the building
  std::string content_hash;   // 16 hex digits (FNV-1a of the crowd rows)
  std::string source;         // e.g. the file it came from
  std::string scenario_name;
  std::string dataset_seed;   // decimal uint64
  int64_t crowd_rows = 0;
  int64_t walks = 0;
  std::string devices;        // comma-separated device models of the crowd
  int64_t applied_unix_s = 0;
};

struct BuildingMap {
  BuildingInfo building;
  std::vector<StoredAp> aps;              // sorted by BSSID
  std::vector<DeviceOffset> devices;      // sorted by ordinal
  std::vector<BatchRecord> batches;       // sorted by batch
  std::vector<ChangeEvent> changes;       // sorted by (batch, bssid)
};

struct UpdateOptions {
  std::string building_id;   // empty: the batch's scenario name, else "default"
  std::string source;        // provenance label
  int64_t reservoir_capacity = 4096;  // samples kept per AP
  int64_t age_out_batches = 7;        // drop APs not heard for this many batches
  bool learn_device_offsets = true;   // false: all crowd devices pooled as one
  std::optional<GeodeticOrigin> origin;
  // The registered estimator pair whose map builder refits the building
  // ("peeploc", or "peeploc_nlos": docs/store.md "Map builder"), and its
  // parameters (registry names).
  std::string estimator = "peeploc";
  std::map<std::string, std::string> estimator_params;
  // Change detection (docs/store.md): per AP and batch, the batch's median
  // residual under the stored map against the AP's own batch-to-batch spread
  // (pooled over the building's APs), two-sided at change_false_alarm.
  bool detect_changes = true;
  double change_false_alarm = 0.005;  // per AP-batch, in (0, 1)
  int64_t hold_after_moves = 3;       // moves after which an AP is held (not served)
  // Called at "loaded", "fitted", "written" (inside the transaction, before the
  // commit) and "committed"; for progress output and crash tests.
  std::function<void(std::string_view stage)> on_stage;
};

// One AP's change test in one batch (docs/store.md "Change detection"): m_jb,
// the batch's median |residual| under the stored AP, and its z_jb (0 when the
// AP or the building had too little history to test).
struct ChangeTestRow {
  std::string bssid;
  double median_abs_ns = 0.0;
  double z = 0.0;
  bool tested = false;
};

struct UpdateReport {
  std::string building_id;
  int64_t batch = 0;
  int64_t aps_total = 0, aps_new = 0, aps_aged_out = 0, aps_converged = 0;
  int64_t samples_added = 0;
  int64_t devices = 0;
  std::vector<ChangeEvent> changes;   // detected in this batch
  double change_threshold = 0.0;      // z threshold used (0: no test possible yet)
  int64_t aps_tested = 0;             // APs the change test ran on in this batch
  std::vector<ChangeTestRow> tests;   // every converged AP heard in this batch
  std::vector<StoredAp> aps;          // the APs after the update (status per AP)
};

class MapStore {
 public:
  virtual ~MapStore();
  // Opens (creating if needed) and migrates the store to kStoreSchemaVersion.
  static Result<std::unique_ptr<MapStore>> Open(const std::string& uri);

  virtual Backend backend() const = 0;
  virtual Result<int> SchemaVersion() = 0;
  virtual Result<std::vector<std::string>> Buildings() = 0;
  virtual Result<BuildingMap> Load(const std::string& building_id) = 0;
  // Folds one crowd batch into the building's map in one transaction. A batch
  // whose crowd rows were already applied to the building is an error.
  virtual Result<UpdateReport> Update(const Observations& batch, const UpdateOptions& options) = 0;
  // Writes a whole map (no reservoirs: later updates start those afresh),
  // replacing the building's. For importing a map from another store and for
  // benchmarks.
  virtual Status Import(const BuildingMap& map) = 0;
};

// The building a batch goes to: options.building_id, else the scenario name,
// else "default".
std::string BuildingIdFor(const Observations& obs, const std::string& requested);

struct LocateOptions {
  bool apply_device_offsets = true;
  // Client-fit parameters of the serving estimator (ServingEstimator: margin_m,
  // aggregate, client_grid_cells, client_starts, max_iterations); defaults from the registry.
  std::map<std::string, std::string> estimator_params;
};

// The registered pair whose locator serves a building: the one named by the
// map's builder (`buildings.map_builder`, e.g. "peeploc_nlos"), else "peeploc".
std::string ServingEstimator(const BuildingMap& map);

// The ApMap fields of a stored AP (core/ap_map_fields.h) and back: the one
// place the store's fields meet the ApMap's (the aps table, the map JSON and
// CSV, ToApMap and the refit all go through these). ToMappedAp's index is -1.
MappedAp ToMappedAp(const StoredAp& a);
void SetMapped(StoredAp* a, const MappedAp& m);

// A stored building as the ApMap the builders make and the locators take
// (model rtt_per_ap_slope, APs by BSSID with index -1, devices by ordinal).
ApMap ToApMap(const BuildingMap& map);

// The client path (paper Section 4.3, Eq. 8) against a stored map only, as a
// phone does after downloading it: the registered `peeploc` locator
// (estimators/stages.h) on ToApMap(map), the stage the `peeploc` estimator runs. The result's
// `aps` are the map's APs aligned with test.aps (unknown BSSIDs: too_few_samples).
Result<est::EstimatorOutput> Locate(const BuildingMap& map, const Observations& test,
                                    const LocateOptions& options);

// Export: CSV (one row per AP, header first) and JSON ("peeploc-map/3",
// docs/store.md), both with the ApMap fields of core/ap_map_fields.h by their
// names, and their readers; ParseMapJson also reads "peeploc-map/2" and
// "peeploc-map/1" (covariance as 9 numbers, fit_samples; /1 maps were all
// `peeploc` per-AP-slope maps). A missing or mistyped field is an error naming
// it (key "aps[3].x_m"); a newer schema is an error naming it.
inline constexpr const char* kMapJsonSchema = "peeploc-map/3";
std::string MapCsv(const BuildingMap& map);
std::string MapJson(const BuildingMap& map);
Result<BuildingMap> ParseMapJson(const std::string& text);

}  // namespace peeploc::store
