// Dataset <-> HDF5 (layout in docs/hdf5-schema.md).
//
// Each table is described once, by a Visit*Tables function that names its
// group and its columns (name, vector, units). The same description drives the
// writer, the reader and the length check, so the three cannot drift apart.
#include "peeploc/io/dataset_io.h"

#include <cmath>
#include <cstdint>
#include <span>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "peeploc/core/text.h"

namespace peeploc::io {
namespace {

// The world's walls, materials and entrances as columns (in memory they are
// vectors of structs).
struct WorldColumns {
  std::vector<double> x0_m, y0_m, x1_m, y1_m;
  std::vector<int32_t> material;
  std::vector<uint8_t> exterior;
  std::vector<std::string> material_name;
  std::vector<double> attenuation_db, excess_delay_ns, multipath_excess;
  std::vector<double> entrance_x_m, entrance_y_m;
};

WorldColumns ToColumns(const World& world) {
  WorldColumns c;
  for (const Wall& wall : world.walls) {
    c.x0_m.push_back(wall.segment.a.x);
    c.y0_m.push_back(wall.segment.a.y);
    c.x1_m.push_back(wall.segment.b.x);
    c.y1_m.push_back(wall.segment.b.y);
    c.material.push_back(wall.material);
    c.exterior.push_back(wall.exterior ? 1 : 0);
  }
  for (const Material& material : world.materials) {
    c.material_name.push_back(material.name);
    c.attenuation_db.push_back(material.attenuation_db);
    c.excess_delay_ns.push_back(material.excess_delay_ns);
    c.multipath_excess.push_back(material.multipath_excess);
  }
  for (const Vec2& entrance : world.entrances) {
    c.entrance_x_m.push_back(entrance.x);
    c.entrance_y_m.push_back(entrance.y);
  }
  return c;
}

// Precondition: the columns of each table have equal lengths (checked by the reader).
void FromColumns(const WorldColumns& c, World* world) {
  world->walls.clear();
  for (size_t i = 0; i < c.x0_m.size(); ++i) {
    Wall wall;
    wall.segment = {{c.x0_m[i], c.y0_m[i]}, {c.x1_m[i], c.y1_m[i]}};
    wall.material = c.material[i];
    wall.exterior = c.exterior[i] != 0;
    world->walls.push_back(wall);
  }
  world->materials.clear();
  for (size_t i = 0; i < c.material_name.size(); ++i) {
    world->materials.push_back({c.material_name[i], c.attenuation_db[i], c.excess_delay_ns[i],
                                c.multipath_excess[i]});
  }
  world->entrances.clear();
  for (size_t i = 0; i < c.entrance_x_m.size(); ++i) {
    world->entrances.push_back({c.entrance_x_m[i], c.entrance_y_m[i]});
  }
}

// Units: "1" for dimensionless quantities and counts, "" for indices, flags and
// names, "cycles" for the sniffer's 240 MHz cycle counts.
template <typename WorldT, typename ObsT, typename Visitor>
void VisitObservationTables(WorldT& w, ObsT& o, bool crowd_rows, bool test_rows, Visitor& v) {
  v.Begin("/world/walls", false);
  v.Col("x0_m", w.x0_m, "m");
  v.Col("y0_m", w.y0_m, "m");
  v.Col("x1_m", w.x1_m, "m");
  v.Col("y1_m", w.y1_m, "m");
  v.Col("material", w.material, "");
  v.Col("exterior", w.exterior, "");
  v.End();
  v.Begin("/world/materials", false);
  v.Col("name", w.material_name, "");
  v.Col("attenuation_db", w.attenuation_db, "dB");
  v.Col("excess_delay_ns", w.excess_delay_ns, "ns");
  v.Col("multipath_excess", w.multipath_excess, "1");
  v.End();
  v.Begin("/world/entrances", false);
  v.Col("x_m", w.entrance_x_m, "m");
  v.Col("y_m", w.entrance_y_m, "m");
  v.End();
  v.Begin("/aps", false);
  v.Col("bssid", o.aps.bssid, "");
  v.End();
  v.Begin("/devices", false);
  v.Col("name", o.device_names, "");
  v.End();
  if (crowd_rows) {
    v.Begin("/crowd", true);
    v.Col("time_ns", o.crowd.time_ns, "ns");
    v.Col("walk", o.crowd.walk, "");
    v.Col("est_x_m", o.crowd.est_x_m, "m");
    v.Col("est_y_m", o.crowd.est_y_m, "m");
    v.Col("ap", o.crowd.ap, "");
    v.Col("rtt_cycles", o.crowd.rtt_cycles, "cycles");
    v.Col("rtt_ns", o.crowd.rtt_ns, "ns");
    v.Col("rssi_dbm", o.crowd.rssi_dbm, "dBm");
    v.End();
  }
  v.Begin("/walks", false);
  v.Col("device", o.walks.device, "");
  v.Col("start_ns", o.walks.start_ns, "ns");
  v.Col("switch_ns", o.walks.switch_ns, "ns");
  v.Col("end_ns", o.walks.end_ns, "ns");
  v.End();
  v.Begin("/trajectory", false);
  v.Col("walk", o.trajectory.walk, "");
  v.Col("time_ns", o.trajectory.time_ns, "ns");
  v.Col("est_x_m", o.trajectory.est_x_m, "m");
  v.Col("est_y_m", o.trajectory.est_y_m, "m");
  v.Col("source", o.trajectory.source, "");
  v.End();
  v.Begin("/test_points", false);
  v.Col("device", o.test_points.device, "");
  v.End();
  if (test_rows) {
    v.Begin("/test", true);
    v.Col("point", o.test.point, "");
    v.Col("time_ns", o.test.time_ns, "ns");
    v.Col("ap", o.test.ap, "");
    v.Col("rtt_cycles", o.test.rtt_cycles, "cycles");
    v.Col("rtt_ns", o.test.rtt_ns, "ns");
    v.Col("rssi_dbm", o.test.rssi_dbm, "dBm");
    v.End();
  }
}

template <typename TruthT, typename Visitor>
void VisitTruthTables(TruthT& t, bool crowd_rows, bool test_rows, Visitor& v) {
  v.Begin("/truth/aps", false);
  v.Col("x_m", t.aps.x_m, "m");
  v.Col("y_m", t.aps.y_m, "m");
  v.Col("z_m", t.aps.z_m, "m");
  v.Col("processing_ns", t.aps.processing_ns, "ns");
  v.Col("model", t.aps.model, "");
  v.Col("tx_power_dbm", t.aps.tx_power_dbm, "dBm");
  v.End();
  v.Begin("/truth/ap_models", false);
  v.Col("name", t.ap_model_names, "");
  v.End();
  v.Begin("/truth/devices", false);
  v.Col("offset_ns", t.device_offset_ns, "ns");
  v.End();
  if (crowd_rows) {
    v.Begin("/truth/crowd", true);
    v.Col("x_m", t.crowd_x_m, "m");
    v.Col("y_m", t.crowd_y_m, "m");
    v.Col("walls", t.crowd_walls, "1");
    v.Col("los", t.crowd_los, "");
    v.End();
  }
  v.Begin("/truth/trajectory", false);
  v.Col("x_m", t.trajectory_x_m, "m");
  v.Col("y_m", t.trajectory_y_m, "m");
  v.End();
  v.Begin("/truth/test_points", false);
  v.Col("x_m", t.test_x_m, "m");
  v.Col("y_m", t.test_y_m, "m");
  v.End();
  if (test_rows) {
    v.Begin("/truth/test", true);
    v.Col("walls", t.test_walls, "1");
    v.Col("los", t.test_los, "");
    v.End();
  }
}

// /truth/ap_changes (docs/hdf5-schema.md): optional like the baseline tables,
// so datasets without AP changes are unchanged.
template <typename TruthT, typename Visitor, typename Include>
void VisitOptionalTruthTables(TruthT& t, Visitor& v, Include include) {
  if (include("/truth/ap_changes", t.ap_changes.size())) {
    v.Begin("/truth/ap_changes", false);
    v.Col("ap", t.ap_changes.ap, "");
    v.Col("after_walk", t.ap_changes.after_walk, "");
    v.Col("kind", t.ap_changes.kind, "");
    v.Col("dx_m", t.ap_changes.dx_m, "m");
    v.Col("dy_m", t.ap_changes.dy_m, "m");
    v.Col("model", t.ap_changes.model, "");
    v.Col("processing_ns", t.ap_changes.processing_ns, "ns");
    v.End();
  }
  if (include("/truth/tracking/pdr", t.track_pdr_x_m.size())) {
    v.Begin("/truth/tracking/pdr", false);
    v.Col("x_m", t.track_pdr_x_m, "m");
    v.Col("y_m", t.track_pdr_y_m, "m");
    v.End();
  }
  // Apart from /truth/tracking/pdr, so that recorded walks without PDR (which
  // have no /tracking/pdr rows) keep their readings' truth; simulated data has
  // both or neither, as before.
  if (include("/truth/tracking/readings", t.track_walls.size())) {
    v.Begin("/truth/tracking/readings", false);
    v.Col("walls", t.track_walls, "1");
    v.Col("los", t.track_los, "");
    v.End();
  }
  // Recorded data only (interchange `track` rows): the true position at each reading.
  if (include("/truth/tracking/reading_positions", t.track_x_m.size())) {
    v.Begin("/truth/tracking/reading_positions", false);
    v.Col("x_m", t.track_x_m, "m");
    v.Col("y_m", t.track_y_m, "m");
    v.End();
  }
}

// A FingerprintTable (the training fingerprints and the test scans share it).
template <typename TableT, typename Visitor>
void VisitFingerprintTable(const char* group, TableT& f, Visitor& v) {
  v.Begin(group, false);
  v.Col("scan", f.scan, "");
  v.Col("x_m", f.x_m, "m");
  v.Col("y_m", f.y_m, "m");
  v.Col("floor", f.floor, "");
  v.Col("ap", f.ap, "");
  v.Col("rssi_dbm", f.rssi_dbm, "dBm");
  v.End();
}

// Client walks to be tracked (docs/tracking.md): optional, all three groups
// present exactly when there are such walks.
template <typename ObsT, typename Visitor, typename Include>
void VisitTrackingTables(ObsT& o, Visitor& v, Include include) {
  if (!include("/tracking/walks", o.track_walks.size())) return;
  v.Begin("/tracking/walks", false);
  v.Col("device", o.track_walks.device, "");
  v.Col("start_ns", o.track_walks.start_ns, "ns");
  v.Col("end_ns", o.track_walks.end_ns, "ns");
  v.Col("start_known", o.track_walks.start_known, "");
  v.End();
  v.Begin("/tracking/pdr", false);
  v.Col("walk", o.track_pdr.walk, "");
  v.Col("time_ns", o.track_pdr.time_ns, "ns");
  v.Col("est_x_m", o.track_pdr.est_x_m, "m");
  v.Col("est_y_m", o.track_pdr.est_y_m, "m");
  v.Col("source", o.track_pdr.source, "");
  v.End();
  v.Begin("/tracking/readings", false);
  v.Col("walk", o.track.point, "");
  v.Col("time_ns", o.track.time_ns, "ns");
  v.Col("ap", o.track.ap, "");
  v.Col("rtt_cycles", o.track.rtt_cycles, "cycles");
  v.Col("rtt_ns", o.track.rtt_ns, "ns");
  v.Col("rssi_dbm", o.track.rssi_dbm, "dBm");
  v.End();
}

// Optional tables (docs/hdf5-schema.md, "Optional tables"): a group is written
// only when its table has rows and read only when the group exists, so files
// without them (and readers that predate them) are unaffected.
template <typename ObsT, typename Visitor, typename Include>
void VisitOptionalTables(ObsT& o, Visitor& v, Include include) {
  if (include("/fingerprints", o.fingerprints.size())) VisitFingerprintTable("/fingerprints", o.fingerprints, v);
  if (include("/test_scans", o.test_scans.size())) VisitFingerprintTable("/test_scans", o.test_scans, v);
  if (include("/ftm", o.ftm.size())) {
    v.Begin("/ftm", false);
    v.Col("point", o.ftm.point, "");
    v.Col("ap", o.ftm.ap, "");
    v.Col("range_m", o.ftm.range_m, "m");
    v.Col("rssi_dbm", o.ftm.rssi_dbm, "dBm");
    v.End();
  }
  if (include("/ap_reported", o.ap_reported.size())) {
    v.Begin("/ap_reported", false);
    v.Col("x_m", o.ap_reported.x_m, "m");
    v.Col("y_m", o.ap_reported.y_m, "m");
    v.End();
  }
  if (include("/test_point_floors", o.test_point_floor.size())) {
    v.Begin("/test_point_floors", false);
    v.Col("floor", o.test_point_floor, "");
    v.End();
  }
  VisitTrackingTables(o, v, include);
}

// Multi-floor groups (docs/hdf5-schema.md "Floors"): optional like the
// baseline tables, so single-floor datasets are byte for byte as before and old
// files read as one floor. `crowd_rows` / `test_rows` false leaves out the
// groups aligned with the omitted rows.
template <typename ObsT, typename Visitor, typename Include>
void VisitFloorTables(ObsT& o, Visitor& v, Include include) {
  if (include("/floors", o.floors.floor_base_z_m.size())) {
    v.Begin("/floors", false);
    v.Col("base_z_m", o.floors.floor_base_z_m, "m");
    v.End();
  }
  if (include("/trajectory_baro", o.floors.trajectory_baro_height_m.size())) {
    v.Begin("/trajectory_baro", false);
    v.Col("height_m", o.floors.trajectory_baro_height_m, "m");
    v.End();
  }
  if (include("/test_point_baro", o.floors.test_baro_height_m.size())) {
    v.Begin("/test_point_baro", false);
    v.Col("height_m", o.floors.test_baro_height_m, "m");
    v.End();
  }
}

template <typename TruthT, typename Visitor, typename Include>
void VisitFloorTruthTables(TruthT& t, bool crowd_rows, bool test_rows, Visitor& v, Include include) {
  auto& f = t.floors;
  if (include("/truth/ap_floors", f.ap_floor.size())) {
    v.Begin("/truth/ap_floors", false);
    v.Col("floor", f.ap_floor, "");
    v.End();
  }
  if (crowd_rows && include("/truth/crowd_floors", f.crowd_z_m.size())) {
    v.Begin("/truth/crowd_floors", false);
    v.Col("z_m", f.crowd_z_m, "m");
    v.Col("floor", f.crowd_floor, "");
    v.Col("slabs", f.crowd_slabs, "");
    v.End();
  }
  if (include("/truth/trajectory_floors", f.trajectory_z_m.size())) {
    v.Begin("/truth/trajectory_floors", false);
    v.Col("z_m", f.trajectory_z_m, "m");
    v.Col("floor", f.trajectory_floor, "");
    v.End();
  }
  if (include("/truth/test_point_floors", f.test_z_m.size())) {
    v.Begin("/truth/test_point_floors", false);
    v.Col("z_m", f.test_z_m, "m");
    v.Col("floor", f.test_floor, "");
    v.End();
  }
  if (test_rows && include("/truth/test_slabs", f.test_slabs.size())) {
    v.Begin("/truth/test_slabs", false);
    v.Col("slabs", f.test_slabs, "");
    v.End();
  }
}

std::string ColumnPath(const std::string& group, const std::string& name) {
  return group + "/" + name;
}

Error MakeError(const std::string& file, const std::string& key, const std::string& message) {
  Error error;
  error.file = file;
  error.key = key;
  error.message = message;
  return error;
}

// Checks that the columns of each visited table have one length; the message
// names the first column of the table as the reference.
class LengthVisitor {
 public:
  explicit LengthVisitor(std::string file) : file_(std::move(file)) {}
  void Begin(const std::string& group, bool /*omittable*/) {
    group_ = group;
    first_.clear();
  }
  template <typename T>
  void Col(const std::string& name, const std::vector<T>& column, const char* /*units*/) {
    Check(name, column.size());
  }
  void Check(const std::string& name, size_t rows) {
    if (!status_) return;
    if (first_.empty()) {
      first_ = ColumnPath(group_, name);
      first_rows_ = rows;
    } else if (rows != first_rows_) {
      status_ = MakeError(file_, ColumnPath(group_, name),
                          "has " + std::to_string(rows) + " rows but " + first_ + " has " +
                              std::to_string(first_rows_));
    }
  }
  void End() {}
  const Status& status() const { return status_; }

 private:
  std::string file_;
  std::string group_;
  std::string first_;
  size_t first_rows_ = 0;
  Status status_;
};

class WriteVisitor {
 public:
  explicit WriteVisitor(H5Writer& writer) : writer_(writer) {}
  void Begin(const std::string& group, bool /*omittable*/) {
    group_ = group;
    if (status_) status_ = writer_.CreateGroup(group);
  }
  template <typename T>
  void Col(const std::string& name, const std::vector<T>& column, const char* units) {
    if (!status_) return;
    if constexpr (std::is_same_v<T, std::string>) {
      status_ = writer_.WriteColumn(group_, name, column, units);
    } else {
      status_ = writer_.WriteColumn(group_, name, std::span<const T>(column), units);
    }
  }
  void End() {}
  Status& status() { return status_; }

 private:
  H5Writer& writer_;
  std::string group_;
  Status status_;
};

class ReadVisitor {
 public:
  ReadVisitor(const H5Reader& reader, bool allow_omitted)
      : reader_(reader), allow_omitted_(allow_omitted), lengths_(reader.path()) {}
  void Begin(const std::string& group, bool omittable) {
    group_ = group;
    skip_ = false;
    lengths_.Begin(group, omittable);
    if (!status_) return;
    if (!reader_.HasGroup(group)) {
      if (omittable && allow_omitted_) {
        skip_ = true;
      } else {
        status_ = reader_.MakeError(group, "missing group");
      }
    }
  }
  template <typename T>
  void Col(const std::string& name, std::vector<T>& column, const char* /*units*/) {
    if (!status_ || skip_) return;
    Result<std::vector<T>> values = reader_.template ReadColumn<T>(ColumnPath(group_, name));
    if (!values) {
      status_ = values.error();
      return;
    }
    column = std::move(values).value();
    lengths_.Check(name, column.size());
    if (!lengths_.status()) status_ = lengths_.status();
  }
  void End() {}
  const Status& status() const { return status_; }

 private:
  const H5Reader& reader_;
  bool allow_omitted_;
  LengthVisitor lengths_;
  std::string group_;
  bool skip_ = false;
  Status status_;
};

// Every value of an index column lies in [0, rows of the indexed table).
template <typename T>
Status CheckIndex(const std::string& file, const std::string& path, const std::vector<T>& column,
                  size_t table_rows, const std::string& table) {
  for (size_t i = 0; i < column.size(); ++i) {
    if (column[i] < 0 || static_cast<size_t>(column[i]) >= table_rows) {
      return MakeError(file, path,
                       "row " + std::to_string(i) + ": index " + std::to_string(column[i]) +
                           " is out of range (" + table + " has " + std::to_string(table_rows) +
                           " rows)");
    }
  }
  return Status::Ok();
}

Status CheckFlag(const std::string& file, const std::string& path,
                 const std::vector<uint8_t>& column, uint8_t max_value, const char* meaning) {
  for (size_t i = 0; i < column.size(); ++i) {
    if (column[i] > max_value) {
      return MakeError(file, path,
                       "row " + std::to_string(i) + ": " + std::to_string(column[i]) +
                           " is not " + meaning);
    }
  }
  return Status::Ok();
}

Status CheckAligned(const std::string& file, const std::string& path, size_t rows,
                    const std::string& reference, size_t reference_rows) {
  if (rows == reference_rows) return Status::Ok();
  return MakeError(file, path,
                   "has " + std::to_string(rows) + " rows but " + reference + " has " +
                       std::to_string(reference_rows));
}

Status CheckWorldIndices(const std::string& file, const WorldColumns& w) {
  if (Status s = CheckIndex(file, "/world/walls/material", w.material, w.material_name.size(),
                            "/world/materials");
      !s) {
    return s;
  }
  return CheckFlag(file, "/world/walls/exterior", w.exterior, 1, "0 or 1");
}

#define PEEPLOC_RETURN_IF_ERROR(expr) \
  do {                                \
    Status peeploc_status = (expr);   \
    if (!peeploc_status) return peeploc_status; \
  } while (0)

// The tracking groups' indices and the alignment of their truth.
Status CheckTrackingReferences(const std::string& file, const Dataset& dataset) {
  const Observations& o = dataset.obs;
  const size_t walks = o.track_walks.size();
  PEEPLOC_RETURN_IF_ERROR(CheckIndex(file, "/tracking/walks/device", o.track_walks.device,
                                     o.device_names.size(), "/devices"));
  PEEPLOC_RETURN_IF_ERROR(
      CheckFlag(file, "/tracking/walks/start_known", o.track_walks.start_known, 1, "0 or 1"));
  PEEPLOC_RETURN_IF_ERROR(
      CheckIndex(file, "/tracking/pdr/walk", o.track_pdr.walk, walks, "/tracking/walks"));
  PEEPLOC_RETURN_IF_ERROR(CheckFlag(file, "/tracking/pdr/source", o.track_pdr.source, 1,
                                    "a position source (0 = GPS, 1 = PDR)"));
  PEEPLOC_RETURN_IF_ERROR(
      CheckIndex(file, "/tracking/readings/walk", o.track.point, walks, "/tracking/walks"));
  PEEPLOC_RETURN_IF_ERROR(
      CheckIndex(file, "/tracking/readings/ap", o.track.ap, o.aps.size(), "/aps"));
  if (!dataset.truth.has_value()) return Status::Ok();
  const Truth& t = *dataset.truth;
  if (t.track_pdr_x_m.empty() && t.track_walls.empty()) return Status::Ok();  // not known
  PEEPLOC_RETURN_IF_ERROR(CheckAligned(file, "/truth/tracking/pdr/x_m", t.track_pdr_x_m.size(),
                                       "/tracking/pdr/walk", o.track_pdr.size()));
  PEEPLOC_RETURN_IF_ERROR(CheckAligned(file, "/truth/tracking/readings/walls",
                                       t.track_walls.size(), "/tracking/readings/walk",
                                       o.track.size()));
  if (!t.track_x_m.empty()) {
    PEEPLOC_RETURN_IF_ERROR(CheckAligned(file, "/truth/tracking/reading_positions/x_m",
                                         t.track_x_m.size(), "/tracking/readings/walk",
                                         o.track.size()));
  }
  return CheckFlag(file, "/truth/tracking/readings/los", t.track_los, 1, "0 or 1");
}

// Cross-table checks (index ranges, alignment of truth), after the per-table
// length checks.
Status CheckReferences(const std::string& file, const Dataset& dataset) {
  const Observations& o = dataset.obs;
  const size_t aps = o.aps.size();
  const size_t devices = o.device_names.size();
  const size_t walks = o.walks.size();
  PEEPLOC_RETURN_IF_ERROR(CheckIndex(file, "/crowd/walk", o.crowd.walk, walks, "/walks"));
  PEEPLOC_RETURN_IF_ERROR(CheckIndex(file, "/crowd/ap", o.crowd.ap, aps, "/aps"));
  PEEPLOC_RETURN_IF_ERROR(CheckIndex(file, "/walks/device", o.walks.device, devices, "/devices"));
  PEEPLOC_RETURN_IF_ERROR(
      CheckIndex(file, "/trajectory/walk", o.trajectory.walk, walks, "/walks"));
  PEEPLOC_RETURN_IF_ERROR(CheckFlag(file, "/trajectory/source", o.trajectory.source, 2,
                                    "a position source (0 = GPS, 1 = PDR, 2 = surveyed)"));
  PEEPLOC_RETURN_IF_ERROR(
      CheckIndex(file, "/test_points/device", o.test_points.device, devices, "/devices"));
  if (o.test_points.discarded < 0) {
    return MakeError(file, "/test_points",
                     "attribute discarded: must be >= 0, got " +
                         std::to_string(o.test_points.discarded));
  }
  PEEPLOC_RETURN_IF_ERROR(
      CheckIndex(file, "/test/point", o.test.point, o.test_points.size(), "/test_points"));
  PEEPLOC_RETURN_IF_ERROR(CheckIndex(file, "/test/ap", o.test.ap, aps, "/aps"));
  PEEPLOC_RETURN_IF_ERROR(CheckIndex(file, "/fingerprints/ap", o.fingerprints.ap, aps, "/aps"));
  PEEPLOC_RETURN_IF_ERROR(CheckIndex(file, "/test_scans/ap", o.test_scans.ap, aps, "/aps"));
  PEEPLOC_RETURN_IF_ERROR(CheckIndex(file, "/test_scans/scan", o.test_scans.scan,
                                     o.test_points.size(), "/test_points"));
  PEEPLOC_RETURN_IF_ERROR(
      CheckIndex(file, "/ftm/point", o.ftm.point, o.test_points.size(), "/test_points"));
  PEEPLOC_RETURN_IF_ERROR(CheckIndex(file, "/ftm/ap", o.ftm.ap, aps, "/aps"));
  if (o.ap_reported.size() != 0) {
    PEEPLOC_RETURN_IF_ERROR(
        CheckAligned(file, "/ap_reported/x_m", o.ap_reported.size(), "/aps/bssid", aps));
  }
  if (!o.test_point_floor.empty()) {
    PEEPLOC_RETURN_IF_ERROR(CheckAligned(file, "/test_point_floors/floor",
                                         o.test_point_floor.size(), "/test_points/device",
                                         o.test_points.size()));
  }
  if (!dataset.truth.has_value()) return Status::Ok();

  const Truth& t = *dataset.truth;
  PEEPLOC_RETURN_IF_ERROR(CheckAligned(file, "/truth/aps/x_m", t.aps.size(), "/aps/bssid", aps));
  PEEPLOC_RETURN_IF_ERROR(CheckIndex(file, "/truth/aps/model", t.aps.model,
                                     t.ap_model_names.size(), "/truth/ap_models"));
  PEEPLOC_RETURN_IF_ERROR(CheckAligned(file, "/truth/devices/offset_ns",
                                       t.device_offset_ns.size(), "/devices/name", devices));
  PEEPLOC_RETURN_IF_ERROR(CheckAligned(file, "/truth/crowd/x_m", t.crowd_x_m.size(),
                                       "/crowd/time_ns", o.crowd.size()));
  PEEPLOC_RETURN_IF_ERROR(CheckFlag(file, "/truth/crowd/los", t.crowd_los, 1, "0 or 1"));
  PEEPLOC_RETURN_IF_ERROR(CheckAligned(file, "/truth/trajectory/x_m", t.trajectory_x_m.size(),
                                       "/trajectory/walk", o.trajectory.size()));
  PEEPLOC_RETURN_IF_ERROR(CheckAligned(file, "/truth/test_points/x_m", t.test_x_m.size(),
                                       "/test_points/device", o.test_points.size()));
  PEEPLOC_RETURN_IF_ERROR(CheckAligned(file, "/truth/test/walls", t.test_walls.size(),
                                       "/test/point", o.test.size()));
  PEEPLOC_RETURN_IF_ERROR(CheckFlag(file, "/truth/test/los", t.test_los, 1, "0 or 1"));
  PEEPLOC_RETURN_IF_ERROR(CheckIndex(file, "/truth/ap_changes/ap", t.ap_changes.ap, aps, "/aps"));
  PEEPLOC_RETURN_IF_ERROR(CheckFlag(file, "/truth/ap_changes/kind", t.ap_changes.kind, 2,
                                    "a change kind (0 = moved, 1 = replaced, 2 = removed)"));
  return CheckTrackingReferences(file, dataset);
}

// The multi-floor groups' alignment with the tables they annotate (each only
// when present) and their floors in range.
Status CheckFloorReferences(const std::string& file, const Dataset& dataset) {
  const Observations& o = dataset.obs;
  const FloorObservations& f = o.floors;
  if (!f.trajectory_baro_height_m.empty()) {
    PEEPLOC_RETURN_IF_ERROR(CheckAligned(file, "/trajectory_baro/height_m",
                                         f.trajectory_baro_height_m.size(), "/trajectory/walk",
                                         o.trajectory.size()));
  }
  if (!f.test_baro_height_m.empty()) {
    PEEPLOC_RETURN_IF_ERROR(CheckAligned(file, "/test_point_baro/height_m",
                                         f.test_baro_height_m.size(), "/test_points/device",
                                         o.test_points.size()));
  }
  if (!dataset.truth.has_value()) return Status::Ok();
  const FloorTruth& t = dataset.truth->floors;
  const auto floors = static_cast<size_t>(f.count());
  // Each truth group (when present): its first column aligned with the table
  // it annotates, its floor column (if any) inside /floors.
  struct Group {
    const char* column;
    size_t rows;
    const char* reference;
    size_t reference_rows;
    const std::vector<int32_t>* floor;  // nullptr: no floor column
    const char* floor_column;
  };
  const Group groups[] = {
      {"/truth/ap_floors/floor", t.ap_floor.size(), "/aps/bssid", o.aps.size(), &t.ap_floor,
       "/truth/ap_floors/floor"},
      {"/truth/crowd_floors/z_m", t.crowd_z_m.size(), "/crowd/time_ns", o.crowd.size(),
       &t.crowd_floor, "/truth/crowd_floors/floor"},
      {"/truth/trajectory_floors/z_m", t.trajectory_z_m.size(), "/trajectory/walk",
       o.trajectory.size(), &t.trajectory_floor, "/truth/trajectory_floors/floor"},
      {"/truth/test_point_floors/z_m", t.test_z_m.size(), "/test_points/device",
       o.test_points.size(), &t.test_floor, "/truth/test_point_floors/floor"},
      {"/truth/test_slabs/slabs", t.test_slabs.size(), "/test/point", o.test.size(), nullptr, ""},
  };
  for (const Group& g : groups) {
    if (g.rows == 0) continue;
    PEEPLOC_RETURN_IF_ERROR(CheckAligned(file, g.column, g.rows, g.reference, g.reference_rows));
    if (g.floor != nullptr) {
      PEEPLOC_RETURN_IF_ERROR(CheckIndex(file, g.floor_column, *g.floor, floors, "/floors"));
    }
  }
  return Status::Ok();
}

}  // namespace

Status ValidateDataset(const Dataset& dataset, const std::string& file) {
  const WorldColumns world = ToColumns(dataset.obs.world);
  LengthVisitor lengths(file);
  VisitObservationTables(world, dataset.obs, true, true, lengths);
  VisitOptionalTables(dataset.obs, lengths, [](const std::string&, size_t) { return true; });
  VisitFloorTables(dataset.obs, lengths, [](const std::string&, size_t) { return true; });
  if (dataset.truth.has_value()) {
    VisitTruthTables(*dataset.truth, true, true, lengths);
    VisitOptionalTruthTables(*dataset.truth, lengths, [](const std::string&, size_t) { return true; });
    VisitFloorTruthTables(*dataset.truth, true, true, lengths,
                          [](const std::string&, size_t) { return true; });
  }
  PEEPLOC_RETURN_IF_ERROR(lengths.status());
  PEEPLOC_RETURN_IF_ERROR(CheckWorldIndices(file, world));
  PEEPLOC_RETURN_IF_ERROR(CheckReferences(file, dataset));
  return CheckFloorReferences(file, dataset);
}

Status WriteObservationsTo(H5Writer& writer, const Observations& observations,
                           const DatasetWriteOptions& options) {
  const Meta& meta = observations.meta;
  PEEPLOC_RETURN_IF_ERROR(writer.CreateGroup("/meta"));
  PEEPLOC_RETURN_IF_ERROR(writer.SetStringAttribute("/meta", "schema", kDatasetSchemaName));
  PEEPLOC_RETURN_IF_ERROR(
      writer.SetInt64Attribute("/meta", "schema_version", kDatasetSchemaVersion));
  PEEPLOC_RETURN_IF_ERROR(writer.SetStringAttribute("/meta", "scenario_name", meta.scenario_name));
  PEEPLOC_RETURN_IF_ERROR(writer.SetStringAttribute("/meta", "scenario_text", meta.scenario_text));
  PEEPLOC_RETURN_IF_ERROR(writer.SetUint64Attribute("/meta", "seed", meta.seed));
  PEEPLOC_RETURN_IF_ERROR(
      writer.SetStringAttribute("/meta", "software_version", meta.software_version));
  PEEPLOC_RETURN_IF_ERROR(writer.SetStringAttribute("/meta", "source", meta.source));
  PEEPLOC_RETURN_IF_ERROR(writer.SetStringAttribute("/meta", "git_commit", meta.git_commit));
  PEEPLOC_RETURN_IF_ERROR(writer.SetStringAttribute("/meta", "command_line", meta.command_line));
  if (!meta.exchange.empty()) {  // written only when known and not the default (Meta::exchange)
    PEEPLOC_RETURN_IF_ERROR(writer.SetStringAttribute("/meta", "exchange", meta.exchange));
  }

  const Rect& bounds = observations.world.bounds;
  PEEPLOC_RETURN_IF_ERROR(writer.CreateGroup("/world"));
  PEEPLOC_RETURN_IF_ERROR(writer.SetDoubleAttribute("/world", "bounds_min_x_m", bounds.min.x));
  PEEPLOC_RETURN_IF_ERROR(writer.SetDoubleAttribute("/world", "bounds_min_y_m", bounds.min.y));
  PEEPLOC_RETURN_IF_ERROR(writer.SetDoubleAttribute("/world", "bounds_max_x_m", bounds.max.x));
  PEEPLOC_RETURN_IF_ERROR(writer.SetDoubleAttribute("/world", "bounds_max_y_m", bounds.max.y));

  const WorldColumns world = ToColumns(observations.world);
  WriteVisitor visitor(writer);
  VisitObservationTables(world, observations, options.include_crowd_rows,
                         options.include_test_rows, visitor);
  VisitOptionalTables(observations, visitor,
                      [](const std::string&, size_t rows) { return rows > 0; });
  VisitFloorTables(observations, visitor, [](const std::string&, size_t rows) { return rows > 0; });
  PEEPLOC_RETURN_IF_ERROR(visitor.status());
  if (!observations.floors.floor_base_z_m.empty()) {  // the mounting heights (docs/hdf5-schema.md "Floors")
    PEEPLOC_RETURN_IF_ERROR(writer.SetDoubleAttribute("/floors", "ap_height_m", observations.floors.ap_height_m));
    PEEPLOC_RETURN_IF_ERROR(
        writer.SetDoubleAttribute("/floors", "phone_height_m", observations.floors.phone_height_m));
  }
  return writer.SetInt64Attribute("/test_points", "discarded", observations.test_points.discarded);
}

Status WriteTruthTo(H5Writer& writer, const Truth& truth, const DatasetWriteOptions& options) {
  WriteVisitor visitor(writer);
  VisitTruthTables(truth, options.include_crowd_rows, options.include_test_rows, visitor);
  VisitOptionalTruthTables(truth, visitor, [](const std::string&, size_t rows) { return rows > 0; });
  VisitFloorTruthTables(truth, options.include_crowd_rows, options.include_test_rows, visitor,
                        [](const std::string&, size_t rows) { return rows > 0; });
  return visitor.status();
}

Status WriteDatasetTo(H5Writer& writer, const Dataset& dataset,
                      const DatasetWriteOptions& options) {
  PEEPLOC_RETURN_IF_ERROR(WriteObservationsTo(writer, dataset.obs, options));
  if (!dataset.truth.has_value()) return Status::Ok();
  return WriteTruthTo(writer, *dataset.truth, options);
}

Status WriteDataset(const Dataset& dataset, const std::string& path) {
  PEEPLOC_RETURN_IF_ERROR(ValidateDataset(dataset, path));
  Result<H5Writer> writer = H5Writer::Create(path);
  if (!writer) return writer.error();
  // On error the writer's destructor removes the temporary file.
  PEEPLOC_RETURN_IF_ERROR(WriteDatasetTo(writer.value(), dataset));
  return writer->Commit();
}

Result<Dataset> ReadDatasetFrom(const H5Reader& reader, const DatasetReadOptions& options) {
  const std::string& file = reader.path();
  if (!reader.HasGroup("/meta")) {
    return reader.MakeError("/meta", "missing group (not a PeepLoc dataset file)");
  }
  Result<std::string> schema = reader.ReadStringAttribute("/meta", "schema");
  if (!schema) return schema.error();
  if (schema.value() != kDatasetSchemaName) {
    return reader.MakeError("/meta", "schema is \"" + schema.value() + "\", expected \"" +
                                         kDatasetSchemaName + "\"");
  }
  Result<int64_t> version = reader.ReadInt64Attribute("/meta", "schema_version");
  if (!version) return version.error();
  if (version.value() != kDatasetSchemaVersion) {
    return reader.MakeError("/meta", "schema_version " + std::to_string(version.value()) +
                                         " is not supported (this build reads " +
                                         std::to_string(kDatasetSchemaVersion) + ")");
  }

  Dataset dataset;
  Meta& meta = dataset.obs.meta;
  for (auto [name, field] : {std::pair<const char*, std::string*>{"scenario_name", &meta.scenario_name},
                             {"scenario_text", &meta.scenario_text},
                             {"software_version", &meta.software_version},
                             {"source", &meta.source}}) {
    Result<std::string> value = reader.ReadStringAttribute("/meta", name);
    if (!value) return value.error();
    *field = std::move(value).value();
  }
  // Provenance attributes came after version 1's first files: optional.
  for (auto [name, field] : {std::pair<const char*, std::string*>{"git_commit", &meta.git_commit},
                             {"command_line", &meta.command_line},
                             {"exchange", &meta.exchange}}) {
    if (!reader.HasAttribute("/meta", name)) continue;
    Result<std::string> value = reader.ReadStringAttribute("/meta", name);
    if (!value) return value.error();
    *field = std::move(value).value();
  }
  Result<uint64_t> seed = reader.ReadUint64Attribute("/meta", "seed");
  if (!seed) return seed.error();
  meta.seed = seed.value();

  if (!reader.HasGroup("/world")) return reader.MakeError("/world", "missing group");
  Rect& bounds = dataset.obs.world.bounds;
  for (auto [name, field] : {std::pair<const char*, double*>{"bounds_min_x_m", &bounds.min.x},
                             {"bounds_min_y_m", &bounds.min.y},
                             {"bounds_max_x_m", &bounds.max.x},
                             {"bounds_max_y_m", &bounds.max.y}}) {
    Result<double> value = reader.ReadDoubleAttribute("/world", name);
    if (!value) return value.error();
    *field = value.value();
  }

  WorldColumns world;
  ReadVisitor visitor(reader, options.allow_omitted_rows);
  VisitObservationTables(world, dataset.obs, true, true, visitor);
  VisitOptionalTables(dataset.obs, visitor, [&reader](const std::string& group, size_t) {
    return reader.HasGroup(group);
  });
  VisitFloorTables(dataset.obs, visitor, [&reader](const std::string& group, size_t) {
    return reader.HasGroup(group);
  });
  if (!visitor.status()) return visitor.status().error();
  // The mounting heights: optional (files before them take the defaults).
  for (auto [name, field] : {std::pair<const char*, double*>{"ap_height_m", &dataset.obs.floors.ap_height_m},
                             {"phone_height_m", &dataset.obs.floors.phone_height_m}}) {
    if (!reader.HasGroup("/floors") || !reader.HasAttribute("/floors", name)) continue;
    Result<double> value = reader.ReadDoubleAttribute("/floors", name);
    if (!value) return value.error();
    if (!(std::isfinite(value.value()) && value.value() >= 0.0)) {
      return reader.MakeError(std::string("/floors/") + name,
                              "must be a finite height >= 0 m, got " + FormatNumber(value.value()));
    }
    *field = value.value();
  }
  if (Status s = CheckWorldIndices(file, world); !s) return s.error();
  FromColumns(world, &dataset.obs.world);

  Result<int64_t> discarded = reader.ReadInt64Attribute("/test_points", "discarded");
  if (!discarded) return discarded.error();
  dataset.obs.test_points.discarded = discarded.value();

  if (reader.HasGroup("/truth")) {
    Truth truth;
    ReadVisitor truth_visitor(reader, options.allow_omitted_rows);
    VisitTruthTables(truth, true, true, truth_visitor);
    VisitOptionalTruthTables(truth, truth_visitor, [&reader](const std::string& group, size_t) {
      return reader.HasGroup(group);
    });
    VisitFloorTruthTables(truth, true, true, truth_visitor,
                          [&reader](const std::string& group, size_t) { return reader.HasGroup(group); });
    if (!truth_visitor.status()) return truth_visitor.status().error();
    dataset.truth = std::move(truth);
  }
  if (Status s = CheckReferences(file, dataset); !s) return s.error();
  if (Status s = CheckFloorReferences(file, dataset); !s) return s.error();
  return dataset;
}

Result<Dataset> ReadDataset(const std::string& path) {
  Result<H5Reader> reader = H5Reader::Open(path);
  if (!reader) return reader.error();
  return ReadDatasetFrom(reader.value());
}

}  // namespace peeploc::io
