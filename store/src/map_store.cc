// The map store over an SqlConnection: schema and migrations, the online update
// (Algorithm R reservoirs + refit with the `peeploc` map builder, see
// map_store.h), loading and import. Both backends run exactly this code and
// these statements, so they hold identical maps for the same batches.
#include "peeploc/store/map_store.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <set>
#include <tuple>
#include <unordered_map>
#include <utility>

#include "peeploc/core/ap_map_fields.h"
#include "peeploc/core/random.h"
#include "peeploc/core/ranging_model.h"
#include "peeploc/core/text.h"
#include "peeploc/estimators/floor_fit.h"
#include "peeploc/estimators/registry.h"
#include "change_detection.h"
#include "sql.h"

namespace peeploc::store {

using internal::AsBytes;
using internal::AsDouble;
using internal::AsInt;
using internal::AsText;
using internal::Blob;
using internal::IsNull;
using internal::SqlConnection;
using internal::SqlRow;
using internal::SqlValue;

static_assert(std::endian::native == std::endian::little,
              "reservoir blobs are little-endian; add byte swapping for this host");

MapStore::~MapStore() = default;

namespace internal {

int64_t AsInt(const SqlValue& v) {
  if (const auto* n = std::get_if<int64_t>(&v)) return *n;
  if (const auto* d = std::get_if<double>(&v)) return static_cast<int64_t>(*d);
  if (const auto* s = std::get_if<std::string>(&v)) return std::strtoll(s->c_str(), nullptr, 10);
  return 0;
}
double AsDouble(const SqlValue& v) {
  if (const auto* d = std::get_if<double>(&v)) return *d;
  if (const auto* n = std::get_if<int64_t>(&v)) return static_cast<double>(*n);
  if (const auto* s = std::get_if<std::string>(&v)) return std::strtod(s->c_str(), nullptr);
  return 0.0;
}
std::string AsText(const SqlValue& v) {
  if (const auto* s = std::get_if<std::string>(&v)) return *s;
  if (const auto* n = std::get_if<int64_t>(&v)) return std::to_string(*n);
  return "";
}
const std::vector<uint8_t>& AsBytes(const SqlValue& v) {
  static const std::vector<uint8_t> kEmpty;  // constant, not state
  if (const auto* b = std::get_if<Blob>(&v)) return b->bytes;
  return kEmpty;
}
bool IsNull(const SqlValue& v) { return std::holds_alternative<std::monostate>(v); }

Error SqlError(const std::string& backend, const std::string& where, const std::string& message) {
  Error e;
  e.file = where;
  e.key = backend;
  e.message = message;
  return e;
}

}  // namespace internal

namespace {

int64_t NowUnixS() { return static_cast<int64_t>(std::time(nullptr)); }

// ---- Schema -------------------------------------------------------------------

// Migration i (1-based) brings the schema from version i-1 to i. `{BLOB}` is the
// backend's binary column type. Append new migrations; never edit old ones.
std::vector<std::vector<std::string>> Migrations() {
  return {{
      // Version 1.
      "CREATE TABLE buildings (id TEXT PRIMARY KEY, min_x_m DOUBLE PRECISION NOT NULL,"
      " min_y_m DOUBLE PRECISION NOT NULL, max_x_m DOUBLE PRECISION NOT NULL,"
      " max_y_m DOUBLE PRECISION NOT NULL, origin_lat_deg DOUBLE PRECISION,"
      " origin_lon_deg DOUBLE PRECISION, origin_alt_m DOUBLE PRECISION,"
      " batches BIGINT NOT NULL, map_version BIGINT NOT NULL, updated_unix_s BIGINT NOT NULL)",
      "CREATE TABLE aps (building_id TEXT NOT NULL, bssid TEXT NOT NULL,"
      " x_m DOUBLE PRECISION NOT NULL, y_m DOUBLE PRECISION NOT NULL,"
      " offset_ns DOUBLE PRECISION NOT NULL, slope_ns_per_m DOUBLE PRECISION NOT NULL,"
      " cov_xx DOUBLE PRECISION NOT NULL, cov_xy DOUBLE PRECISION NOT NULL,"
      " cov_xc DOUBLE PRECISION NOT NULL, cov_yy DOUBLE PRECISION NOT NULL,"
      " cov_yc DOUBLE PRECISION NOT NULL, cov_cc DOUBLE PRECISION NOT NULL,"
      " status TEXT NOT NULL, fit_samples BIGINT NOT NULL, seen_samples BIGINT NOT NULL,"
      " first_batch BIGINT NOT NULL, last_heard_batch BIGINT NOT NULL, version BIGINT NOT NULL,"
      " updated_unix_s BIGINT NOT NULL, PRIMARY KEY (building_id, bssid))",
      "CREATE TABLE ap_reservoirs (building_id TEXT NOT NULL, bssid TEXT NOT NULL,"
      " samples BIGINT NOT NULL, data {BLOB} NOT NULL, PRIMARY KEY (building_id, bssid))",
      "CREATE TABLE device_offsets (building_id TEXT NOT NULL, device_model TEXT NOT NULL,"
      " ap_model TEXT NOT NULL, ordinal BIGINT NOT NULL, offset_ns DOUBLE PRECISION NOT NULL,"
      " known BIGINT NOT NULL, updated_batch BIGINT NOT NULL,"
      " PRIMARY KEY (building_id, device_model, ap_model))",
      "CREATE TABLE batches (building_id TEXT NOT NULL, batch BIGINT NOT NULL,"
      " content_hash TEXT NOT NULL, source TEXT NOT NULL, scenario_name TEXT NOT NULL,"
      " dataset_seed TEXT NOT NULL, crowd_rows BIGINT NOT NULL, walks BIGINT NOT NULL,"
      " devices TEXT NOT NULL, applied_unix_s BIGINT NOT NULL,"
      " PRIMARY KEY (building_id, batch), UNIQUE (building_id, content_hash))",
      "CREATE TABLE ap_batches (building_id TEXT NOT NULL, bssid TEXT NOT NULL,"
      " batch BIGINT NOT NULL, samples BIGINT NOT NULL, PRIMARY KEY (building_id, bssid, batch))",
  }, {
      // Version 2 (issue 14, the ApMap): each AP's ranging model kind, and the
      // map's provenance (builder and its resolved parameters). Version 1 maps
      // were all made by `peeploc` with per-AP slopes.
      "ALTER TABLE aps ADD COLUMN model TEXT NOT NULL DEFAULT 'rtt_per_ap_slope'",
      "ALTER TABLE buildings ADD COLUMN map_builder TEXT NOT NULL DEFAULT 'peeploc'",
      "ALTER TABLE buildings ADD COLUMN map_params TEXT NOT NULL DEFAULT ''",
  }, {
      // Version 3 (issue 21, change detection): each AP's change state and
      // residual history, and the change events. Version 2 maps have no
      // history: their APs start testing after two more batches.
      "ALTER TABLE aps ADD COLUMN change_kind TEXT NOT NULL DEFAULT ''",
      "ALTER TABLE aps ADD COLUMN changed_batch BIGINT NOT NULL DEFAULT 0",
      "ALTER TABLE aps ADD COLUMN moves BIGINT NOT NULL DEFAULT 0",
      "ALTER TABLE aps ADD COLUMN held BIGINT NOT NULL DEFAULT 0",
      "ALTER TABLE aps ADD COLUMN heard_batches BIGINT NOT NULL DEFAULT 0",
      "ALTER TABLE aps ADD COLUMN resid_batches BIGINT NOT NULL DEFAULT 0",
      "ALTER TABLE aps ADD COLUMN resid_mean_ns DOUBLE PRECISION NOT NULL DEFAULT 0",
      "ALTER TABLE aps ADD COLUMN resid_m2_ns2 DOUBLE PRECISION NOT NULL DEFAULT 0",
      "CREATE TABLE ap_changes (building_id TEXT NOT NULL, bssid TEXT NOT NULL,"
      " batch BIGINT NOT NULL, kind TEXT NOT NULL, evidence DOUBLE PRECISION NOT NULL,"
      " shift_m DOUBLE PRECISION NOT NULL, PRIMARY KEY (building_id, bssid, batch))",
  }, {
      // Version 4 (issue 14, one serialization): the aps columns take the
      // names of core/ap_map_fields.h (the results HDF5's and peeploc-map/3's),
      // and the rest of each AP's ranging model is kept (0: not fitted, which
      // is what every version 3 map's was: the store refits with `peeploc`).
      "ALTER TABLE aps RENAME COLUMN cov_xx TO cov_xx_m2",
      "ALTER TABLE aps RENAME COLUMN cov_xy TO cov_xy_m2",
      "ALTER TABLE aps RENAME COLUMN cov_xc TO cov_xc_m_ns",
      "ALTER TABLE aps RENAME COLUMN cov_yy TO cov_yy_m2",
      "ALTER TABLE aps RENAME COLUMN cov_yc TO cov_yc_m_ns",
      "ALTER TABLE aps RENAME COLUMN cov_cc TO cov_cc_ns2",
      "ALTER TABLE aps RENAME COLUMN fit_samples TO samples",
      "ALTER TABLE aps ADD COLUMN ref_rssi_dbm DOUBLE PRECISION NOT NULL DEFAULT 0",
      "ALTER TABLE aps ADD COLUMN path_loss_exponent DOUBLE PRECISION NOT NULL DEFAULT 0",
      "ALTER TABLE aps ADD COLUMN noise_sigma_ns DOUBLE PRECISION NOT NULL DEFAULT 0",
      "ALTER TABLE aps ADD COLUMN excess_mean_ns DOUBLE PRECISION NOT NULL DEFAULT 0",
  }, {
      // Version 5 (issue 19, multi-floor maps): each AP's floor and height
      // above the ground floor (core/ap_map_fields.h `floor`, `z_m`). Version 4
      // maps were all 2-D: floor -1, height 0.
      "ALTER TABLE aps ADD COLUMN floor BIGINT NOT NULL DEFAULT -1",
      "ALTER TABLE aps ADD COLUMN z_m DOUBLE PRECISION NOT NULL DEFAULT 0",
  }, {
      // Version 6 (issue 19, 3-D maps from `map update`): each reservoir
      // sample's floor (one byte per sample, beside `data`; NULL for a 2-D
      // building, so version 5 blobs read unchanged) and the building's floor
      // heights (no rows: a 2-D building, what every version 5 building's
      // reservoirs were).
      "ALTER TABLE ap_reservoirs ADD COLUMN floors {BLOB}",
      "CREATE TABLE building_floors (building_id TEXT NOT NULL, floor BIGINT NOT NULL,"
      " base_z_m DOUBLE PRECISION NOT NULL, ap_height_m DOUBLE PRECISION NOT NULL,"
      " phone_height_m DOUBLE PRECISION NOT NULL, PRIMARY KEY (building_id, floor))",
  }};
}

std::string Substitute(std::string sql, const char* blob_type) {
  const std::string token = "{BLOB}";
  for (size_t p; (p = sql.find(token)) != std::string::npos;) sql.replace(p, token.size(), blob_type);
  return sql;
}

// ---- Reservoir samples ----------------------------------------------------------

struct Sample {
  uint64_t key = 0;  // (batch hash >> 32) << 32 | row: orders samples independently of arrival
  double x_m = 0.0, y_m = 0.0, rtt_ns = 0.0, rssi_dbm = 0.0;
  int32_t device = 0;  // store ordinal
  int32_t floor = -1;  // phone floor (multi-floor buildings; ap_reservoirs.floors, not in `data`)
};
constexpr size_t kSampleBytes = 8 + 4 * 8 + 4;

std::vector<uint8_t> Pack(const std::vector<Sample>& samples) {
  std::vector<uint8_t> out(samples.size() * kSampleBytes);
  uint8_t* p = out.data();
  for (const Sample& s : samples) {
    std::memcpy(p, &s.key, 8);
    std::memcpy(p + 8, &s.x_m, 8);
    std::memcpy(p + 16, &s.y_m, 8);
    std::memcpy(p + 24, &s.rtt_ns, 8);
    std::memcpy(p + 32, &s.rssi_dbm, 8);
    std::memcpy(p + 40, &s.device, 4);
    p += kSampleBytes;
  }
  return out;
}

Result<std::vector<Sample>> Unpack(const std::vector<uint8_t>& bytes, const std::string& bssid) {
  if (bytes.size() % kSampleBytes != 0) {
    return MakeError("reservoir of " + bssid + " has " + std::to_string(bytes.size()) +
                         " bytes, not a multiple of " + std::to_string(kSampleBytes),
                     "ap_reservoirs.data");
  }
  std::vector<Sample> out(bytes.size() / kSampleBytes);
  const uint8_t* p = bytes.data();
  for (Sample& s : out) {
    std::memcpy(&s.key, p, 8);
    std::memcpy(&s.x_m, p + 8, 8);
    std::memcpy(&s.y_m, p + 16, 8);
    std::memcpy(&s.rtt_ns, p + 24, 8);
    std::memcpy(&s.rssi_dbm, p + 32, 8);
    std::memcpy(&s.device, p + 40, 4);
    p += kSampleBytes;
  }
  return out;
}

// A multi-floor building's reservoir floors (schema 6): one byte per sample,
// in the order of `data`. A 2-D building's are NULL (no floors).
constexpr size_t kMaxFloors = 255;
SqlValue PackFloors(const std::vector<Sample>& samples, bool floors) {
  if (!floors) return SqlValue();
  Blob b;
  b.bytes.reserve(samples.size());
  for (const Sample& s : samples) b.bytes.push_back(static_cast<uint8_t>(s.floor));
  return b;
}

Status UnpackFloors(const std::vector<uint8_t>& bytes, size_t floors, const std::string& bssid,
                    std::vector<Sample>* samples) {
  if (floors < 2) {
    if (!bytes.empty()) {
      return MakeError("reservoir of " + bssid + " has sample floors but the building has one floor",
                       "ap_reservoirs.floors");
    }
    return Status::Ok();
  }
  if (bytes.size() != samples->size()) {
    return MakeError("reservoir of " + bssid + " has " + std::to_string(bytes.size()) +
                         " sample floors for " + std::to_string(samples->size()) + " samples",
                     "ap_reservoirs.floors");
  }
  for (size_t i = 0; i < bytes.size(); ++i) {
    if (bytes[i] >= floors) {
      return MakeError("reservoir of " + bssid + " has a sample on floor " + std::to_string(bytes[i]) +
                           " of a building of " + std::to_string(floors) + " floors",
                       "ap_reservoirs.floors");
    }
    (*samples)[i].floor = bytes[i];
  }
  return Status::Ok();
}

// "a single floor" or "3 floors at 0, 3.5, 7 m" (error messages).
std::string DescribeFloors(const std::vector<double>& base) {
  if (base.size() < 2) return "a single floor";
  std::string out = std::to_string(base.size()) + " floors at ";
  for (size_t f = 0; f < base.size(); ++f) out += (f ? ", " : "") + FormatNumber(base[f]);
  return out + " m";
}

uint64_t Fnv1a(uint64_t h, const void* data, size_t n) {
  const auto* p = static_cast<const uint8_t*>(data);
  for (size_t i = 0; i < n; ++i) {
    h ^= p[i];
    h *= 0x100000001b3ULL;
  }
  return h;
}
constexpr uint64_t kFnvBasis = 0xcbf29ce484222325ULL;

std::string Hex16(uint64_t v) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(v));
  return buf;
}

std::string DeviceName(const Observations& obs, int32_t d) {
  if (d >= 0 && static_cast<size_t>(d) < obs.device_names.size()) return obs.device_names[d];
  return "device" + std::to_string(d);
}

// Change detection (docs/store.md): a removal needs an AP this close heard in
// the batch.
constexpr double kRemovalNeighbourM = 30.0;
constexpr int64_t kRemovalSilentBatches = 2;
constexpr int64_t kRemovalMinHeard = 3;

// ---- Row <-> struct -----------------------------------------------------------------

// The aps table: building_id, the ApMap fields (core/ap_map_fields.h, by
// their names, schema 4; floor and z_m, schema 5) and the store's own columns.
constexpr const char* kStoreApColumns[] = {
    "seen_samples",  "first_batch", "last_heard_batch", "version",       "updated_unix_s",
    "change_kind",   "changed_batch", "moves",          "held",          "heard_batches",
    "resid_batches", "resid_mean_ns", "resid_m2_ns2"};
const std::string kApColumns = [] {
  std::string out;
  for (const ApMapField& f : ApMapFields()) out += (out.empty() ? "" : ", ") + std::string(f.name);
  for (const char* c : kStoreApColumns) out += ", " + std::string(c);
  return out;
}();
const size_t kApRowWidth = 1 + ApMapFields().size() + std::size(kStoreApColumns);

StoredAp ApFromRow(const SqlRow& r) {
  MappedAp m = EmptyMappedAp(RangingModelKind::kRttPerApSlope, "", -1);
  size_t k = 0;
  for (const ApMapField& f : ApMapFields()) {
    const SqlValue& v = r[k++];
    const MapFieldValue value = f.type == MapFieldType::kReal      ? MapFieldValue(AsDouble(v))
                                : f.type == MapFieldType::kInteger ? MapFieldValue(AsInt(v))
                                                                   : MapFieldValue(AsText(v));
    if (f.set(&m, value).ok()) continue;
    // A store written by hand: an unknown status reads as no_convergence (the
    // AP is then not used, as for any fit that did not converge), an unknown
    // model as rtt_per_ap_slope (what schema 1 maps all were).
    if (f.type == MapFieldType::kStatus) m.status = est::FitStatus::kNoConvergence;
  }
  StoredAp a;
  SetMapped(&a, m);
  a.seen_samples = AsInt(r[k++]);
  a.first_batch = AsInt(r[k++]);
  a.last_heard_batch = AsInt(r[k++]);
  a.version = AsInt(r[k++]);
  a.updated_unix_s = AsInt(r[k++]);
  a.change_kind = AsText(r[k++]);
  a.changed_batch = AsInt(r[k++]);
  a.moves = AsInt(r[k++]);
  a.held = AsInt(r[k++]) != 0;
  a.heard_batches = AsInt(r[k++]);
  a.resid_batches = AsInt(r[k++]);
  a.resid_mean_ns = AsDouble(r[k++]);
  a.resid_m2_ns2 = AsDouble(r[k++]);
  return a;
}

std::vector<SqlValue> ApRow(const std::string& building, const StoredAp& a) {
  std::vector<SqlValue> row = {building};
  const MappedAp m = ToMappedAp(a);
  for (const ApMapField& f : ApMapFields()) {
    std::visit([&](const auto& v) { row.emplace_back(v); }, f.get(m));
  }
  for (const SqlValue& v : std::initializer_list<SqlValue>{
           a.seen_samples, a.first_batch, a.last_heard_batch, a.version, a.updated_unix_s,
           a.change_kind, a.changed_batch, a.moves, static_cast<int64_t>(a.held), a.heard_batches,
           a.resid_batches, a.resid_mean_ns, a.resid_m2_ns2}) {
    row.push_back(v);
  }
  return row;
}

// ---- The store ------------------------------------------------------------------------

class SqlMapStore final : public MapStore {
 public:
  SqlMapStore(Backend backend, std::unique_ptr<SqlConnection> conn)
      : backend_(backend), conn_(std::move(conn)) {}

  Status Migrate();
  Backend backend() const override { return backend_; }
  Result<int> SchemaVersion() override;
  Result<std::vector<std::string>> Buildings() override;
  Result<BuildingMap> Load(const std::string& building_id) override;
  Result<UpdateReport> Update(const Observations& batch, const UpdateOptions& options) override;
  Status Import(const BuildingMap& map) override;

 private:
  Result<BuildingMap> LoadInTransaction(const std::string& building_id);
  Result<UpdateReport> UpdateLocked(const Observations& obs, const UpdateOptions& options,
                                    const est::MapBuilder& builder);
  Status WriteBuilding(const BuildingInfo& b, bool exists);
  Status InsertRows(const std::string& table, const std::string& columns, size_t width,
                    const std::vector<std::vector<SqlValue>>& rows);
  Status ExecP(std::string_view sql, std::vector<SqlValue> params) {
    return conn_->Exec(sql, params);
  }
  Result<std::vector<SqlRow>> QueryP(std::string_view sql, std::vector<SqlValue> params) {
    return conn_->Query(sql, params);
  }

  Backend backend_;
  std::unique_ptr<SqlConnection> conn_;
};

// Runs `body` inside a write transaction, rolling back on error.
template <typename T, typename F>
Result<T> InWrite(SqlConnection& conn, F&& body) {
  if (Status s = conn.BeginWrite(); !s.ok()) return s.error();
  Result<T> r = body();
  if (!r.ok()) {
    conn.Rollback();
    return r;
  }
  if (Status s = conn.Commit(); !s.ok()) {
    conn.Rollback();
    return s.error();
  }
  return r;
}

Status SqlMapStore::Migrate() {
  auto r = InWrite<int>(*conn_, [&]() -> Result<int> {
    if (Status s = conn_->Exec("CREATE TABLE IF NOT EXISTS store_meta (key TEXT PRIMARY KEY,"
                               " value TEXT NOT NULL)");
        !s.ok()) {
      return s.error();
    }
    auto rows = conn_->Query("SELECT value FROM store_meta WHERE key = 'schema_version'");
    if (!rows.ok()) return rows.error();
    const int have = rows->empty() ? 0 : static_cast<int>(AsInt(SqlValue(AsText(rows->front()[0]))));
    if (have > kStoreSchemaVersion) {
      return MakeError("store schema version " + std::to_string(have) +
                           " is newer than this build (reads up to " +
                           std::to_string(kStoreSchemaVersion) + ")",
                       "store_meta.schema_version");
    }
    const auto migrations = Migrations();
    for (int v = have + 1; v <= kStoreSchemaVersion; ++v) {
      for (const std::string& sql : migrations[static_cast<size_t>(v - 1)]) {
        if (Status s = conn_->Exec(Substitute(sql, conn_->BlobType())); !s.ok()) return s.error();
      }
    }
    if (have != kStoreSchemaVersion) {
      if (Status s = ExecP("DELETE FROM store_meta WHERE key = 'schema_version'", {}); !s.ok())
        return s.error();
      if (Status s = ExecP("INSERT INTO store_meta (key, value) VALUES ('schema_version', ?)",
                           {std::to_string(kStoreSchemaVersion)});
          !s.ok())
        return s.error();
    }
    return kStoreSchemaVersion;
  });
  if (!r.ok()) return r.error();
  return Status::Ok();
}

Result<int> SqlMapStore::SchemaVersion() {
  auto rows = conn_->Query("SELECT value FROM store_meta WHERE key = 'schema_version'");
  if (!rows.ok()) return rows.error();
  if (rows->empty()) return 0;
  return static_cast<int>(std::strtol(AsText(rows->front()[0]).c_str(), nullptr, 10));
}

Result<std::vector<std::string>> SqlMapStore::Buildings() {
  auto rows = conn_->Query("SELECT id FROM buildings");
  if (!rows.ok()) return rows.error();
  std::vector<std::string> out;
  for (const auto& r : rows.value()) out.push_back(AsText(r[0]));
  std::sort(out.begin(), out.end());
  return out;
}

Result<BuildingMap> SqlMapStore::LoadInTransaction(const std::string& id) {
  BuildingMap map;
  auto b = QueryP("SELECT min_x_m, min_y_m, max_x_m, max_y_m, origin_lat_deg, origin_lon_deg,"
                  " origin_alt_m, batches, map_version, updated_unix_s, map_builder, map_params"
                  " FROM buildings WHERE id = ?",
                  {id});
  if (!b.ok()) return b.error();
  if (b->empty()) return MakeError("no building \"" + id + "\" in the store", "building");
  const SqlRow& r = b->front();
  map.building.id = id;
  map.building.bounds = Rect{{AsDouble(r[0]), AsDouble(r[1])}, {AsDouble(r[2]), AsDouble(r[3])}};
  if (!IsNull(r[4])) {
    map.building.origin = GeodeticOrigin{AsDouble(r[4]), AsDouble(r[5]), AsDouble(r[6])};
  }
  map.building.batches = AsInt(r[7]);
  map.building.map_version = AsInt(r[8]);
  map.building.updated_unix_s = AsInt(r[9]);
  map.building.map_builder = AsText(r[10]);
  map.building.map_params = AsText(r[11]);
  auto floors = QueryP("SELECT floor, base_z_m, ap_height_m, phone_height_m FROM building_floors"
                       " WHERE building_id = ?",
                       {id});
  if (!floors.ok()) return floors.error();
  std::vector<std::tuple<int64_t, double, double, double>> levels;
  for (const auto& row : floors.value()) {
    levels.emplace_back(AsInt(row[0]), AsDouble(row[1]), AsDouble(row[2]), AsDouble(row[3]));
  }
  std::sort(levels.begin(), levels.end());
  for (size_t f = 0; f < levels.size(); ++f) {
    if (std::get<0>(levels[f]) != static_cast<int64_t>(f)) {
      return MakeError("building \"" + id + "\" has floor " + std::to_string(std::get<0>(levels[f])) +
                           " where floor " + std::to_string(f) + " was expected",
                       "building_floors.floor");
    }
    map.building.floor_base_z_m.push_back(std::get<1>(levels[f]));
    map.building.ap_height_m = std::get<2>(levels[f]);  // the same on every floor's row
    map.building.phone_height_m = std::get<3>(levels[f]);
  }

  auto aps = QueryP(std::string("SELECT ") + kApColumns + " FROM aps WHERE building_id = ?", {id});
  if (!aps.ok()) return aps.error();
  for (const auto& row : aps.value()) map.aps.push_back(ApFromRow(row));
  std::sort(map.aps.begin(), map.aps.end(),
            [](const StoredAp& a, const StoredAp& c) { return a.bssid < c.bssid; });

  auto dev = QueryP("SELECT device_model, ordinal, ap_model, offset_ns, known, updated_batch"
                    " FROM device_offsets WHERE building_id = ?",
                    {id});
  if (!dev.ok()) return dev.error();
  for (const auto& row : dev.value()) {
    map.devices.push_back(DeviceOffset{AsText(row[0]), AsInt(row[1]), AsText(row[2]),
                                       AsDouble(row[3]), AsInt(row[4]) != 0, AsInt(row[5])});
  }
  std::sort(map.devices.begin(), map.devices.end(),
            [](const DeviceOffset& a, const DeviceOffset& c) { return a.ordinal < c.ordinal; });

  auto bat = QueryP("SELECT batch, content_hash, source, scenario_name, dataset_seed, crowd_rows,"
                    " walks, devices, applied_unix_s FROM batches WHERE building_id = ?",
                    {id});
  if (!bat.ok()) return bat.error();
  for (const auto& row : bat.value()) {
    map.batches.push_back(BatchRecord{AsInt(row[0]), AsText(row[1]), AsText(row[2]),
                                      AsText(row[3]), AsText(row[4]), AsInt(row[5]),
                                      AsInt(row[6]), AsText(row[7]), AsInt(row[8])});
  }
  std::sort(map.batches.begin(), map.batches.end(),
            [](const BatchRecord& a, const BatchRecord& c) { return a.batch < c.batch; });
  auto chg = QueryP("SELECT bssid, kind, batch, evidence, shift_m FROM ap_changes"
                    " WHERE building_id = ?",
                    {id});
  if (!chg.ok()) return chg.error();
  for (const auto& row : chg.value()) {
    map.changes.push_back(ChangeEvent{AsText(row[0]), AsText(row[1]), AsInt(row[2]),
                                      AsDouble(row[3]), AsDouble(row[4])});
  }
  std::sort(map.changes.begin(), map.changes.end(), [](const ChangeEvent& a, const ChangeEvent& c) {
    return std::tie(a.batch, a.bssid) < std::tie(c.batch, c.bssid);
  });
  return map;
}

Result<BuildingMap> SqlMapStore::Load(const std::string& id) {
  // One read transaction: a consistent snapshot even while a writer commits.
  if (Status s = conn_->BeginRead(); !s.ok()) return s.error();
  auto map = LoadInTransaction(id);
  if (Status s = conn_->Commit(); !s.ok()) {
    conn_->Rollback();
    return s.error();
  }
  return map;
}

Status SqlMapStore::InsertRows(const std::string& table, const std::string& columns, size_t width,
                               const std::vector<std::vector<SqlValue>>& rows) {
  // Multi-row VALUES in chunks (well under SQLite's 32766 bound parameters).
  const size_t chunk = std::max<size_t>(1, 900 / width);
  std::string one = "(";
  for (size_t c = 0; c < width; ++c) one += c ? ", ?" : "?";
  one += ")";
  for (size_t b = 0; b < rows.size(); b += chunk) {
    const size_t e = std::min(rows.size(), b + chunk);
    std::string sql = "INSERT INTO " + table + " (" + columns + ") VALUES ";
    std::vector<SqlValue> params;
    params.reserve((e - b) * width);
    for (size_t i = b; i < e; ++i) {
      sql += i == b ? one : ", " + one;
      params.insert(params.end(), rows[i].begin(), rows[i].end());
    }
    if (Status s = conn_->Exec(sql, params); !s.ok()) return s;
  }
  return Status::Ok();
}

Status SqlMapStore::WriteBuilding(const BuildingInfo& b, bool exists) {
  if (Status s = ExecP("DELETE FROM building_floors WHERE building_id = ?", {b.id}); !s.ok()) return s;
  if (b.floor_base_z_m.size() > 1) {
    std::vector<std::vector<SqlValue>> rows;
    for (size_t f = 0; f < b.floor_base_z_m.size(); ++f) {
      rows.push_back({b.id, static_cast<int64_t>(f), b.floor_base_z_m[f], b.ap_height_m, b.phone_height_m});
    }
    if (Status s = InsertRows("building_floors", "building_id, floor, base_z_m, ap_height_m, phone_height_m",
                              5, rows);
        !s.ok())
      return s;
  }
  const SqlValue lat = b.origin ? SqlValue(b.origin->lat_deg) : SqlValue();
  const SqlValue lon = b.origin ? SqlValue(b.origin->lon_deg) : SqlValue();
  const SqlValue alt = b.origin ? SqlValue(b.origin->alt_m) : SqlValue();
  if (exists) {
    return ExecP("UPDATE buildings SET min_x_m = ?, min_y_m = ?, max_x_m = ?, max_y_m = ?,"
                 " origin_lat_deg = ?, origin_lon_deg = ?, origin_alt_m = ?, batches = ?,"
                 " map_version = ?, updated_unix_s = ?, map_builder = ?, map_params = ?"
                 " WHERE id = ?",
                 {b.bounds.min.x, b.bounds.min.y, b.bounds.max.x, b.bounds.max.y, lat, lon, alt,
                  b.batches, b.map_version, b.updated_unix_s, b.map_builder, b.map_params, b.id});
  }
  return ExecP("INSERT INTO buildings (id, min_x_m, min_y_m, max_x_m, max_y_m, origin_lat_deg,"
               " origin_lon_deg, origin_alt_m, batches, map_version, updated_unix_s, map_builder,"
               " map_params) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)",
               {b.id, b.bounds.min.x, b.bounds.min.y, b.bounds.max.x, b.bounds.max.y, lat, lon, alt,
                b.batches, b.map_version, b.updated_unix_s, b.map_builder, b.map_params});
}

Result<UpdateReport> SqlMapStore::Update(const Observations& obs, const UpdateOptions& options) {
  if (Status s = est::ValidateCrowd(obs); !s.ok()) return s.error();
  if (options.reservoir_capacity < 1) {
    return MakeError("must be >= 1, got " + std::to_string(options.reservoir_capacity),
                     "reservoir_capacity");
  }
  if (!(options.change_false_alarm > 0.0 && options.change_false_alarm < 1.0)) {
    return MakeError("must be in (0, 1), got " + FormatNumber(options.change_false_alarm),
                     "change_false_alarm");
  }
  if (options.hold_after_moves < 1) {
    return MakeError("must be >= 1, got " + std::to_string(options.hold_after_moves),
                     "hold_after_moves");
  }
  if (options.age_out_batches < 1) {
    return MakeError("must be >= 1, got " + std::to_string(options.age_out_batches),
                     "age_out_batches");
  }
  est::Registry registry;
  est::RegisterBuiltinEstimators(registry);
  // All of `peeploc`'s parameters are accepted (the locator's too, as before);
  // the builder gets those it declares.
  auto stages = registry.CreateStages(options.estimator, options.estimator_params);
  if (!stages.ok()) return stages.error();
  auto r = InWrite<UpdateReport>(
      *conn_, [&]() { return UpdateLocked(obs, options, *stages->builder); });
  if (r.ok() && options.on_stage) options.on_stage("committed");
  return r;
}

Result<UpdateReport> SqlMapStore::UpdateLocked(const Observations& obs,
                                               const UpdateOptions& options,
                                               const est::MapBuilder& builder) {
  const std::string id = BuildingIdFor(obs, options.building_id);
  const CrowdTable& crowd = obs.crowd;
  const size_t n = crowd.ap.size();

  // Content hash: identifies the batch (a re-upload is refused) and orders its samples.
  uint64_t hash = kFnvBasis;
  for (size_t i = 0; i < n; ++i) {
    const std::string& b = obs.aps.bssid[crowd.ap[i]];
    hash = Fnv1a(hash, b.data(), b.size());
    const std::string dev = DeviceName(obs, obs.walks.device[crowd.walk[i]]);
    hash = Fnv1a(hash, dev.data(), dev.size());
    const double v[4] = {crowd.est_x_m[i], crowd.est_y_m[i], crowd.rtt_ns[i],
                         crowd.rssi_dbm.empty() ? 0.0 : crowd.rssi_dbm[i]};
    hash = Fnv1a(hash, v, sizeof v);
    hash = Fnv1a(hash, &crowd.walk[i], sizeof crowd.walk[i]);
  }
  const std::string hash_hex = Hex16(hash);
  {
    auto dup = QueryP("SELECT batch FROM batches WHERE building_id = ? AND content_hash = ?",
                      {id, hash_hex});
    if (!dup.ok()) return dup.error();
    if (!dup->empty()) {
      return MakeError("this crowd batch (hash " + hash_hex + ") was already applied to building \"" +
                           id + "\" as batch " + AsText(dup->front()[0]),
                       "batch");
    }
  }

  // Current state.
  BuildingMap old;
  bool exists = true;
  {
    auto m = LoadInTransaction(id);
    if (m.ok()) {
      old = std::move(m).value();
    } else {
      auto probe = QueryP("SELECT id FROM buildings WHERE id = ?", {id});
      if (!probe.ok()) return probe.error();
      if (!probe->empty()) return m.error();
      exists = false;
      old.building.id = id;
      old.building.bounds = obs.world.bounds;
    }
  }
  struct ApState {
    StoredAp ap;
    std::vector<Sample> reservoir;
    bool heard = false;
    int64_t batch_samples = 0;
  };
  std::map<std::string, ApState> aps;
  for (const StoredAp& a : old.aps) aps[a.bssid].ap = a;
  {
    auto res = QueryP("SELECT bssid, data, floors FROM ap_reservoirs WHERE building_id = ?", {id});
    if (!res.ok()) return res.error();
    for (const auto& row : res.value()) {
      const std::string bssid = AsText(row[0]);
      auto it = aps.find(bssid);
      if (it == aps.end()) continue;
      auto samples = Unpack(AsBytes(row[1]), bssid);
      if (!samples.ok()) return samples.error();
      if (Status s = UnpackFloors(AsBytes(row[2]), old.building.floor_base_z_m.size(), bssid, &samples.value());
          !s.ok())
        return s.error();
      it->second.reservoir = std::move(samples).value();
    }
  }
  if (options.on_stage) options.on_stage("loaded");

  const int64_t batch_no = old.building.batches + 1;
  BuildingInfo info = old.building;
  info.batches = batch_no;
  info.map_version += 1;
  info.updated_unix_s = NowUnixS();
  const Rect& nb = obs.world.bounds;
  info.bounds = Rect{{std::min(info.bounds.min.x, nb.min.x), std::min(info.bounds.min.y, nb.min.y)},
                     {std::max(info.bounds.max.x, nb.max.x), std::max(info.bounds.max.y, nb.max.y)}};
  if (options.origin) info.origin = options.origin;

  // Floors (docs/store.md "Floors"): the building's first batch (or the first
  // after an import, with empty reservoirs) sets them; later batches must have
  // the same, since every reservoir sample's floor indexes them. Each crowd
  // row's floor is decided now, from its walk's barometer (floor_fit.h step 1),
  // which the reservoir does not keep.
  const std::vector<double> batch_floors =
      obs.floors.count() > 1 ? obs.floors.floor_base_z_m : std::vector<double>{};
  {
    bool has_samples = false;
    for (const auto& [bssid, st] : aps) has_samples = has_samples || !st.reservoir.empty();
    if (info.floor_base_z_m.empty() && !has_samples) {
      info.floor_base_z_m = batch_floors;
      info.ap_height_m = obs.floors.ap_height_m;
      info.phone_height_m = obs.floors.phone_height_m;
    }
    const auto same = [](const std::vector<double>& a, const std::vector<double>& b) {
      if (a.size() != b.size()) return false;
      for (size_t f = 0; f < a.size(); ++f) {
        if (!(std::abs(a[f] - b[f]) <= 1e-6)) return false;
      }
      return true;
    };
    if (!same(info.floor_base_z_m, batch_floors)) {
      return MakeError("the batch's building has " + DescribeFloors(batch_floors) + " but building \"" + id +
                           "\" has " + DescribeFloors(info.floor_base_z_m) +
                           "; a building's floors cannot change between batches",
                       "floors");
    }
    if (batch_floors.size() > 1 &&
        !same({info.ap_height_m, info.phone_height_m}, {obs.floors.ap_height_m, obs.floors.phone_height_m})) {
      return MakeError("the batch's mounting heights (AP " + FormatNumber(obs.floors.ap_height_m) + " m, phone " +
                           FormatNumber(obs.floors.phone_height_m) + " m above the floor) differ from building \"" +
                           id + "\"'s (AP " + FormatNumber(info.ap_height_m) + " m, phone " +
                           FormatNumber(info.phone_height_m) + " m)",
                       "floors");
    }
    if (batch_floors.size() > kMaxFloors) {
      return MakeError("the batch's building has " + std::to_string(batch_floors.size()) +
                           " floors; the store keeps at most " + std::to_string(kMaxFloors),
                       "floors");
    }
  }
  const bool multi_floor = batch_floors.size() > 1;
  const std::vector<int32_t> crowd_floor = multi_floor ? est::CrowdFloors(obs) : std::vector<int32_t>{};

  // Device models by ordinal; new ones are appended in the batch's index order,
  // so the first crowd device a building sees is ordinal 0, the reference.
  std::vector<DeviceOffset> devices = old.devices;
  std::unordered_map<std::string, int32_t> ordinal;
  for (const DeviceOffset& d : devices) ordinal[d.device_model] = static_cast<int32_t>(d.ordinal);
  std::vector<int32_t> walk_ordinal(obs.walks.size(), 0);
  {
    std::set<int32_t> used;
    for (size_t i = 0; i < n; ++i) used.insert(obs.walks.device[crowd.walk[i]]);
    std::string names;
    for (const int32_t d : used) {
      const std::string name = DeviceName(obs, d);
      if (!ordinal.count(name)) {
        const auto k = static_cast<int32_t>(devices.size());
        ordinal[name] = k;
        DeviceOffset nd;
        nd.device_model = name;
        nd.ordinal = k;
        devices.push_back(nd);
      }
    }
    for (size_t w = 0; w < obs.walks.size(); ++w) {
      walk_ordinal[w] = ordinal[DeviceName(obs, obs.walks.device[w])];
    }
  }

  // Change detection (change_detection.h), before the batch enters the
  // reservoirs: a detected AP's reservoir restarts with this batch only.
  struct Detected {
    std::string bssid;
    double z = 0.0;
    double old_x_m = 0.0, old_y_m = 0.0;
    std::vector<double> x, y, t, o;  // the batch's samples
  };
  std::vector<Detected> detected;
  std::map<std::string, StoredAp> stored_before;  // detected APs as stored before the batch
  double change_threshold = 0.0;
  int64_t aps_tested = 0;
  std::vector<ChangeTestRow> tests;
  if (options.detect_changes) {
    std::map<std::string, std::vector<size_t>> rows_of;
    for (size_t i = 0; i < n; ++i) rows_of[obs.aps.bssid[crowd.ap[i]]].push_back(i);
    std::vector<const StoredAp*> history;
    for (const auto& [bssid, st] : aps) history.push_back(&st.ap);
    const internal::ChangeTest test =
        internal::CalibrateChangeTest(history, options.change_false_alarm);
    change_threshold = test.threshold;
    for (const auto& [bssid, rows] : rows_of) {
      auto it = aps.find(bssid);
      if (it == aps.end() || it->second.ap.status != est::FitStatus::kConverged) continue;
      StoredAp& ap = it->second.ap;
      std::vector<double> x, y, t, o;
      for (size_t i : rows) {
        x.push_back(crowd.est_x_m[i]);
        y.push_back(crowd.est_y_m[i]);
        t.push_back(crowd.rtt_ns[i]);
        const auto k = static_cast<size_t>(walk_ordinal[crowd.walk[i]]);
        const bool known = options.learn_device_offsets && k < old.devices.size() && old.devices[k].known;
        o.push_back(known ? old.devices[k].offset_ns : 0.0);
      }
      const std::vector<double> residuals = internal::ResidualsNs(ap, x, y, t, o);
      const double median = internal::MedianAbsNs(residuals);
      const bool testable = test.threshold > 0.0 && ap.resid_batches >= internal::kMinApHistory;
      aps_tested += testable;
      const double z = testable ? internal::ChangeZ(ap, median, test) : 0.0;
      tests.push_back({bssid, median, z, testable});
      if (z > test.threshold && test.threshold > 0.0) {
        detected.push_back({bssid, z, ap.x_m, ap.y_m, x, y, t, o});
        stored_before.emplace(bssid, ap);
        it->second.reservoir.clear();
        ap.seen_samples = 0;
        internal::ResetResiduals(&ap);
      } else {
        internal::AddResidual(&ap, median);
      }
    }
  }

  // Algorithm R per AP with a stream per (batch, AP): deterministic for a given
  // arrival order whatever the process or thread.
  const uint64_t key_hi = (hash >> 32) << 32;
  std::unordered_map<std::string, RandomStream> streams;
  int64_t aps_new = 0;
  for (size_t i = 0; i < n; ++i) {
    const std::string& bssid = obs.aps.bssid[crowd.ap[i]];
    auto [it, inserted] = aps.try_emplace(bssid);
    ApState& st = it->second;
    if (inserted) {
      st.ap.bssid = bssid;
      st.ap.first_batch = batch_no;
      ++aps_new;
    }
    st.heard = true;
    ++st.batch_samples;
    Sample s;
    s.key = key_hi | static_cast<uint64_t>(i);
    s.x_m = crowd.est_x_m[i];
    s.y_m = crowd.est_y_m[i];
    s.rtt_ns = crowd.rtt_ns[i];
    s.rssi_dbm = crowd.rssi_dbm.empty() ? 0.0 : crowd.rssi_dbm[i];
    s.device = walk_ordinal[crowd.walk[i]];
    if (multi_floor) s.floor = crowd_floor[i];
    const int64_t seen = st.ap.seen_samples++;
    if (static_cast<int64_t>(st.reservoir.size()) < options.reservoir_capacity) {
      st.reservoir.push_back(s);
    } else {
      auto sit = streams.find(bssid);
      if (sit == streams.end()) {
        const uint64_t ap_id = Fnv1a(kFnvBasis, bssid.data(), bssid.size());
        sit = streams.emplace(bssid, RandomStream(hash, EntityKind::kAp, ap_id, Purpose::kEstimator))
                  .first;
      }
      const uint64_t slot = sit->second.UniformInt(static_cast<uint64_t>(seen) + 1);
      if (slot < static_cast<uint64_t>(options.reservoir_capacity)) st.reservoir[slot] = s;
    }
  }

  // Age out APs not heard for age_out_batches batches.
  std::vector<std::string> aged;
  std::vector<ChangeEvent> events;
  for (auto it = aps.begin(); it != aps.end();) {
    ApState& st = it->second;
    // Removed: heard in every batch (at least kRemovalMinHeard) from its first
    // to the last kRemovalSilentBatches, silent since, while an AP within
    // kRemovalNeighbourM is heard (reported before the age-out drops it).
    if (options.detect_changes && !st.heard && st.ap.last_heard_batch == batch_no - kRemovalSilentBatches &&
        st.ap.heard_batches >= kRemovalMinHeard &&
        st.ap.heard_batches == st.ap.last_heard_batch - st.ap.first_batch + 1 &&
        st.ap.change_kind != "removed") {
      bool neighbour_heard = false;
      for (const auto& [other_bssid, other] : aps) {
        neighbour_heard = neighbour_heard ||
                          (other.heard && std::hypot(other.ap.x_m - st.ap.x_m,
                                                     other.ap.y_m - st.ap.y_m) <= kRemovalNeighbourM);
      }
      if (neighbour_heard) {
        st.ap.change_kind = "removed";
        st.ap.changed_batch = batch_no;
        events.push_back(ChangeEvent{it->first, "removed", batch_no, 1.0, 0.0});
      }
    }
    if (st.heard) {
      st.ap.last_heard_batch = batch_no;
      ++st.ap.heard_batches;
    }
    if (!st.heard && batch_no - st.ap.last_heard_batch >= options.age_out_batches) {
      aged.push_back(it->first);
      it = aps.erase(it);
    } else {
      ++it;
    }
  }

  // Refit the building on the reservoirs with the `peeploc` map builder (Eq. 6,
  // Eq. 7 and the device offsets), fed the samples directly.
  est::CrowdSamples fit;
  fit.bounds = info.bounds;
  const int32_t fit_devices = options.learn_device_offsets ? static_cast<int32_t>(devices.size()) : 1;
  for (int32_t d = 0; d < fit_devices; ++d) {
    fit.device_names.push_back(options.learn_device_offsets ? devices[d].device_model : "pooled");
  }
  std::vector<ApState*> order;
  for (auto& [bssid, st] : aps) {
    order.push_back(&st);
    fit.bssid.push_back(bssid);
  }
  fit.start.push_back(0);
  for (size_t j = 0; j < order.size(); ++j) {
    std::vector<Sample>& res = order[j]->reservoir;
    std::stable_sort(res.begin(), res.end(),
                     [](const Sample& a, const Sample& b) { return a.key < b.key; });
    for (const Sample& s : res) {
      fit.device.push_back(options.learn_device_offsets ? s.device : 0);
      fit.x_m.push_back(s.x_m);
      fit.y_m.push_back(s.y_m);
      fit.rtt_ns.push_back(s.rtt_ns);
      fit.rssi_dbm.push_back(s.rssi_dbm);
      if (multi_floor) fit.floor.push_back(s.floor);
    }
    fit.start.push_back(fit.x_m.size());
  }
  if (multi_floor) {  // the 3-D refinement, floor_fit.h step 2
    fit.floor_base_z_m = info.floor_base_z_m;
    fit.ap_height_m = info.ap_height_m;
    fit.phone_height_m = info.phone_height_m;
  }
  auto out = builder.BuildFromCrowd(fit);
  if (!out.ok()) return out.error();
  info.map_builder = out->provenance.builder;
  info.map_params = FormatMapParams(out->provenance.params);
  if (options.on_stage) options.on_stage("fitted");

  const int64_t now = info.updated_unix_s;
  int64_t converged = 0;
  for (size_t j = 0; j < order.size(); ++j) {
    const MappedAp& e = out->aps[j];
    StoredAp& a = order[j]->ap;
    // A new version when the fit moved: every ApMap field but the sample count
    // (and the BSSID, the key).
    const MappedAp before = ToMappedAp(a);
    bool changed = a.version == 0;
    for (const ApMapField& f : ApMapFields()) {
      const std::string_view name = f.name;
      if (name != "samples" && name != "bssid") changed = changed || f.get(before) != f.get(e);
    }
    const std::string bssid = a.bssid;
    SetMapped(&a, e);
    a.bssid = bssid;
    if (changed) {
      ++a.version;
      a.updated_unix_s = now;
    }
    converged += e.status == est::FitStatus::kConverged;
  }
  // The kind of each detected change (internal::ClassifyMoved on the batch's
  // samples against the AP as stored before it); the AP itself is re-mapped
  // from post-change samples only.
  for (const Detected& d : detected) {
    StoredAp& a = aps.at(d.bssid).ap;
    const double shift_m = std::hypot(a.x_m - d.old_x_m, a.y_m - d.old_y_m);
    const bool moved = internal::ClassifyMoved(stored_before.at(d.bssid), d.x, d.y, d.t, d.o);
    a.change_kind = moved ? "moved" : "replaced";
    a.changed_batch = batch_no;
    if (moved && ++a.moves >= options.hold_after_moves) a.held = true;
    events.push_back(ChangeEvent{d.bssid, a.change_kind, batch_no, d.z, shift_m});
  }
  std::sort(events.begin(), events.end(),
            [](const ChangeEvent& a, const ChangeEvent& c) { return a.bssid < c.bssid; });
  for (DeviceOffset& d : devices) {
    if (options.learn_device_offsets) {
      const size_t k = static_cast<size_t>(d.ordinal);
      d.known = k < out->devices.size() && out->devices[k].known;
      d.offset_ns = d.known ? out->devices[k].offset_ns : 0.0;
    } else {
      d.known = true;  // pooled: every device is treated as the reference
      d.offset_ns = 0.0;
    }
    d.updated_batch = batch_no;
  }

  // Write the new state.
  if (Status s = WriteBuilding(info, exists); !s.ok()) return s.error();
  if (Status s = ExecP("DELETE FROM aps WHERE building_id = ?", {id}); !s.ok()) return s.error();
  {
    std::vector<std::vector<SqlValue>> rows;
    for (const ApState* st : order) rows.push_back(ApRow(id, st->ap));
    if (Status s = InsertRows("aps", std::string("building_id, ") + kApColumns, kApRowWidth, rows); !s.ok())
      return s.error();
  }
  for (const std::string& bssid : aged) {
    if (Status s = ExecP("DELETE FROM ap_reservoirs WHERE building_id = ? AND bssid = ?", {id, bssid});
        !s.ok())
      return s.error();
  }
  for (const ApState* st : order) {
    if (!st->heard) continue;
    if (Status s = ExecP("DELETE FROM ap_reservoirs WHERE building_id = ? AND bssid = ?",
                         {id, st->ap.bssid});
        !s.ok())
      return s.error();
    if (Status s = ExecP("INSERT INTO ap_reservoirs (building_id, bssid, samples, data, floors)"
                         " VALUES (?, ?, ?, ?, ?)",
                         {id, st->ap.bssid, static_cast<int64_t>(st->reservoir.size()),
                          Blob{Pack(st->reservoir)}, PackFloors(st->reservoir, multi_floor)});
        !s.ok())
      return s.error();
  }
  if (Status s = ExecP("DELETE FROM device_offsets WHERE building_id = ?", {id}); !s.ok())
    return s.error();
  for (const DeviceOffset& d : devices) {
    if (Status s = ExecP("INSERT INTO device_offsets (building_id, device_model, ap_model, ordinal,"
                         " offset_ns, known, updated_batch) VALUES (?, ?, ?, ?, ?, ?, ?)",
                         {id, d.device_model, d.ap_model, d.ordinal, d.offset_ns,
                          static_cast<int64_t>(d.known), d.updated_batch});
        !s.ok())
      return s.error();
  }
  std::string device_list;
  {
    std::set<std::string> names;
    for (size_t w = 0; w < obs.walks.size(); ++w) names.insert(DeviceName(obs, obs.walks.device[w]));
    for (const auto& s : names) device_list += (device_list.empty() ? "" : ",") + s;
  }
  if (Status s = ExecP("INSERT INTO batches (building_id, batch, content_hash, source, scenario_name,"
                       " dataset_seed, crowd_rows, walks, devices, applied_unix_s)"
                       " VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?)",
                       {id, batch_no, hash_hex, options.source, obs.meta.scenario_name,
                        std::to_string(obs.meta.seed), static_cast<int64_t>(n),
                        static_cast<int64_t>(obs.walks.size()), device_list, now});
      !s.ok())
    return s.error();
  {
    std::vector<std::vector<SqlValue>> rows;
    for (const ApState* st : order) {
      if (st->heard) rows.push_back({id, st->ap.bssid, batch_no, st->batch_samples});
    }
    if (Status s = InsertRows("ap_batches", "building_id, bssid, batch, samples", 4, rows); !s.ok())
      return s.error();
  }
  for (const ChangeEvent& e : events) {
    if (Status s = ExecP("INSERT INTO ap_changes (building_id, bssid, batch, kind, evidence, shift_m)"
                         " VALUES (?, ?, ?, ?, ?, ?)",
                         {id, e.bssid, e.batch, e.kind, e.evidence, e.shift_m});
        !s.ok())
      return s.error();
  }
  if (options.on_stage) options.on_stage("written");

  UpdateReport report;
  report.building_id = id;
  report.batch = batch_no;
  report.aps_total = static_cast<int64_t>(order.size());
  report.aps_new = aps_new;
  report.aps_aged_out = static_cast<int64_t>(aged.size());
  report.aps_converged = converged;
  report.samples_added = static_cast<int64_t>(n);
  report.devices = static_cast<int64_t>(devices.size());
  report.changes = std::move(events);
  report.change_threshold = change_threshold;
  report.aps_tested = aps_tested;
  report.tests = std::move(tests);
  for (const ApState* st : order) report.aps.push_back(st->ap);
  return report;
}

Status SqlMapStore::Import(const BuildingMap& map) {
  auto r = InWrite<int>(*conn_, [&]() -> Result<int> {
    const std::string& id = map.building.id;
    auto probe = QueryP("SELECT id FROM buildings WHERE id = ?", {id});
    if (!probe.ok()) return probe.error();
    if (Status s = WriteBuilding(map.building, !probe->empty()); !s.ok()) return s.error();
    for (const char* table :
         {"aps", "ap_reservoirs", "device_offsets", "batches", "ap_batches", "ap_changes"}) {
      if (Status s = ExecP(std::string("DELETE FROM ") + table + " WHERE building_id = ?", {id});
          !s.ok())
        return s.error();
    }
    std::vector<std::vector<SqlValue>> rows;
    for (const StoredAp& a : map.aps) rows.push_back(ApRow(id, a));
    if (Status s = InsertRows("aps", std::string("building_id, ") + kApColumns, kApRowWidth, rows); !s.ok())
      return s.error();
    rows.clear();
    for (const DeviceOffset& d : map.devices) {
      rows.push_back({id, d.device_model, d.ap_model, d.ordinal, d.offset_ns,
                      static_cast<int64_t>(d.known), d.updated_batch});
    }
    if (Status s = InsertRows("device_offsets",
                              "building_id, device_model, ap_model, ordinal, offset_ns, known,"
                              " updated_batch",
                              7, rows);
        !s.ok())
      return s.error();
    rows.clear();
    for (const BatchRecord& b : map.batches) {
      rows.push_back({id, b.batch, b.content_hash, b.source, b.scenario_name, b.dataset_seed,
                      b.crowd_rows, b.walks, b.devices, b.applied_unix_s});
    }
    if (Status s = InsertRows("batches",
                              "building_id, batch, content_hash, source, scenario_name,"
                              " dataset_seed, crowd_rows, walks, devices, applied_unix_s",
                              10, rows);
        !s.ok())
      return s.error();
    return 0;
  });
  if (!r.ok()) return r.error();
  return Status::Ok();
}

}  // namespace

// ---- Public functions ---------------------------------------------------------------------

Result<StoreUri> ParseStoreUri(const std::string& uri) {
  StoreUri out;
  if (uri.empty()) return MakeError("empty store URI", "store");
  if (uri.rfind("postgresql://", 0) == 0 || uri.rfind("postgres://", 0) == 0) {
    out.backend = Backend::kPostgres;
    out.target = uri;
    return out;
  }
  if (uri.rfind("sqlite://", 0) == 0) {
    out.target = uri.substr(9);  // sqlite:///abs/path -> /abs/path; sqlite://rel -> rel
  } else if (uri.rfind("sqlite:", 0) == 0) {
    out.target = uri.substr(7);
  } else if (uri.find("://") != std::string::npos) {
    return MakeError("unknown store URI scheme in \"" + uri +
                         "\"; use sqlite:///path/to/map.db, a plain path or "
                         "postgresql://user@host:port/db",
                     "store");
  } else {
    out.target = uri;
  }
  if (out.target.empty()) return MakeError("store URI \"" + uri + "\" names no file", "store");
  return out;
}

Result<std::unique_ptr<MapStore>> MapStore::Open(const std::string& uri) {
  auto parsed = ParseStoreUri(uri);
  if (!parsed.ok()) return parsed.error();
  auto conn = parsed->backend == Backend::kSqlite ? internal::OpenSqlite(parsed->target)
                                                  : internal::OpenPostgres(parsed->target);
  if (!conn.ok()) return conn.error();
  auto store = std::make_unique<SqlMapStore>(parsed->backend, std::move(conn).value());
  if (Status s = store->Migrate(); !s.ok()) return s.error();
  return std::unique_ptr<MapStore>(std::move(store));
}

std::string BuildingIdFor(const Observations& obs, const std::string& requested) {
  if (!requested.empty()) return requested;
  if (!obs.meta.scenario_name.empty()) return obs.meta.scenario_name;
  return "default";
}

}  // namespace peeploc::store
