// results.h5 writer (see results_h5.h and docs/results-schema.md).
#include "peeploc/analysis/results_h5.h"

#include <map>
#include <string>
#include <utility>
#include <vector>

#include "peeploc/analysis/report.h"
#include "peeploc/analysis/stats.h"
#include "peeploc/core/provenance.h"
#include "peeploc/estimators/stages.h"
#include "peeploc/io/ap_map_h5.h"
#include "peeploc/io/dataset_io.h"
#include "peeploc/io/h5.h"
#include "peeploc/io/provenance.h"
#include "refined_walks_h5.h"
#include "tracks_group_h5.h"

namespace peeploc::analysis {
namespace {

#define ANALYSIS_RETURN_IF_ERROR(expr) \
  do {                                 \
    Status _s = (expr);                \
    if (!_s.ok()) return _s;           \
  } while (0)

Status WriteStats(io::H5Writer& w, const std::string& group, const ErrorStats& s, bool ap_block) {
  ANALYSIS_RETURN_IF_ERROR(w.CreateGroup(group));
  for (const StatField& f : StatFields()) {
    const std::string name(StatName(f, ap_block));
    if (f.kind == StatKind::kCount) {
      ANALYSIS_RETURN_IF_ERROR(w.SetInt64Attribute(group, name, s.*f.count_member));
    } else {
      ANALYSIS_RETURN_IF_ERROR(w.SetDoubleAttribute(group, name, s.*f.metres_member));
    }
  }
  return Status::Ok();
}

Status WriteCdf(io::H5Writer& w, const std::string& group, const std::vector<double>& errors) {
  const Cdf cdf = ComputeCdf(errors);
  ANALYSIS_RETURN_IF_ERROR(
      w.WriteColumn(group, "error_m", std::span<const double>(cdf.error_m), "m"));
  return w.WriteColumn(group, "probability", std::span<const double>(cdf.probability), "1");
}

// Multi-floor runs (analysis/floor_errors.h; docs/results-schema.md "Floors"):
// stats/floors holds the counts and hit rates as attributes; given_floor,
// error_3d and evaal are statistics blocks like client (stats/<name> with the
// ten statistics, cdf/<name>), their missing counts the decided points without
// a value (error_3d without simulated heights).
Status WriteFloorStats(io::H5Writer& w, const std::string& base, const FloorErrors& e) {
  const std::string g = base + "/stats/floors";
  ANALYSIS_RETURN_IF_ERROR(w.CreateGroup(g));
  for (const auto& [name, value] : {std::pair<const char*, int64_t>{"decided", e.decided},
                                    {"hits", e.hits}, {"ap_decided", e.ap_decided},
                                    {"ap_hits", e.ap_hits}}) {
    ANALYSIS_RETURN_IF_ERROR(w.SetInt64Attribute(g, name, value));
  }
  ANALYSIS_RETURN_IF_ERROR(w.SetDoubleAttribute(g, "floor_hit_rate", e.hit_rate()));
  ANALYSIS_RETURN_IF_ERROR(w.SetDoubleAttribute(g, "ap_floor_hit_rate", e.ap_hit_rate()));
  for (const auto& [name, errors] :
       {std::pair<const char*, const std::vector<double>*>{"given_floor", &e.given_floor_m},
        {"error_3d", &e.error_3d_m}, {"evaal", &e.evaal_m}}) {
    const auto missing = e.decided - static_cast<int64_t>(errors->size());
    ANALYSIS_RETURN_IF_ERROR(
        WriteStats(w, base + "/stats/" + name, ComputeErrorStats(*errors, missing), false));
    ANALYSIS_RETURN_IF_ERROR(WriteCdf(w, base + "/cdf/" + name, *errors));
  }
  return Status::Ok();
}

// The estimator's map: its ApMap when it made one (builder + locator), else
// one assembled from its `aps` (model rtt_per_ap_slope: the fields it has).
ApMap MapOf(const NamedOutput& named, const Dataset& dataset) {
  if (named.output.map) return *named.output.map;
  ApMap map;
  map.model = RangingModelKind::kRttPerApSlope;
  map.bounds = dataset.obs.world.bounds;
  map.estimated = named.output.has_ap_map;
  map.provenance.builder = named.name;
  for (size_t d = 0; d < named.output.device_offset_ns.size(); ++d) {
    map.devices.push_back({DeviceModelName(dataset.obs.device_names, static_cast<int32_t>(d)),
                           named.output.device_offset_ns[d], false});
  }
  return map;
}

// The map's AP for each row of the output's `aps` (by directory index, else by
// BSSID); a row the map lacks (no map) is its ApEstimate as an rtt_per_ap_slope AP.
std::vector<MappedAp> MapRows(const est::EstimatorOutput& out, const ApMap& map, const Observations& obs) {
  std::vector<MappedAp> rows;
  for (const est::ApEstimate& a : out.aps) {
    const bool in_dir = a.ap >= 0 && static_cast<size_t>(a.ap) < obs.aps.size();
    const std::string bssid = in_dir ? obs.aps.bssid[a.ap] : std::string();
    const MappedAp* found = nullptr;
    for (const MappedAp& m : map.aps) {
      if (m.index >= 0 ? m.index == a.ap : (!bssid.empty() && m.bssid == bssid)) {
        found = &m;
        break;
      }
    }
    rows.push_back(found != nullptr ? *found : est::MappedApOf(a, bssid));
  }
  return rows;
}

// The bound of each row's index (NaN outside the bounds or without them).
template <typename Row, typename Index>
std::vector<double> RowBounds(const std::vector<Row>& rows, Index index,
                              const std::vector<double>& bounds) {
  std::vector<int32_t> indices;
  for (const Row& r : rows) indices.push_back(index(r));
  std::vector<double> out;
  AppendBounds(indices, bounds, &out);
  return out;
}

// /crlb: the run's bounds (docs/crlb.md).
Status WriteCrlb(io::H5Writer& w, const CrlbBounds& crlb) {
  ANALYSIS_RETURN_IF_ERROR(w.CreateGroup("/crlb"));
  ANALYSIS_RETURN_IF_ERROR(w.SetStringAttribute("/crlb", "basis", crlb.basis));
  std::vector<int32_t> point(crlb.client_m.size()), ap(crlb.ap_m.size());
  for (size_t i = 0; i < point.size(); ++i) point[i] = static_cast<int32_t>(i);
  for (size_t i = 0; i < ap.size(); ++i) ap[i] = static_cast<int32_t>(i);
  using D = std::span<const double>;
  ANALYSIS_RETURN_IF_ERROR(w.WriteColumn("/crlb/client", "point", std::span<const int32_t>(point), ""));
  ANALYSIS_RETURN_IF_ERROR(w.WriteColumn("/crlb/client", "crlb_m", D(crlb.client_m), "m"));
  ANALYSIS_RETURN_IF_ERROR(w.WriteColumn("/crlb/aps", "ap", std::span<const int32_t>(ap), ""));
  ANALYSIS_RETURN_IF_ERROR(w.WriteColumn("/crlb/aps", "crlb_m", D(crlb.ap_m), "m"));
  const CrlbGrid& g = crlb.grid;
  if (g.crlb_m.empty()) return Status::Ok();  // no grid (recorded data)
  ANALYSIS_RETURN_IF_ERROR(w.WriteColumn("/crlb/grid", "crlb_m", D(g.crlb_m), "m"));
  ANALYSIS_RETURN_IF_ERROR(w.SetDoubleAttribute("/crlb/grid", "x0_m", g.x0_m));
  ANALYSIS_RETURN_IF_ERROR(w.SetDoubleAttribute("/crlb/grid", "y0_m", g.y0_m));
  ANALYSIS_RETURN_IF_ERROR(w.SetDoubleAttribute("/crlb/grid", "step_m", g.step_m));
  ANALYSIS_RETURN_IF_ERROR(w.SetInt64Attribute("/crlb/grid", "nx", g.nx));
  ANALYSIS_RETURN_IF_ERROR(w.SetInt64Attribute("/crlb/grid", "ny", g.ny));
  ANALYSIS_RETURN_IF_ERROR(w.SetInt64Attribute("/crlb/grid", "readings_per_ap", g.readings_per_ap));
  return Status::Ok();
}

Status WriteEstimator(io::H5Writer& w, const NamedOutput& named, const RowErrors& rows,
                      const EstimatorErrors& errors, bool has_truth, const Dataset& dataset,
                      const CrlbBounds& crlb) {
  const est::EstimatorOutput& out = named.output;
  const ApMap map = MapOf(named, dataset);
  const std::string base = "/estimators/" + named.name;
  ANALYSIS_RETURN_IF_ERROR(w.CreateGroup(base));
  ANALYSIS_RETURN_IF_ERROR(w.SetInt64Attribute(base, "has_ap_map", out.has_ap_map ? 1 : 0));
  ANALYSIS_RETURN_IF_ERROR(w.SetStringAttribute(base, "note", out.note));
  ANALYSIS_RETURN_IF_ERROR(w.SetStringAttribute(base, "params", FormatMapParams(named.params)));
  const std::string status_names = io::FitStatusCodeNames();

  {  // aps: every ApMap field (core/ap_map_fields.h), then the run's columns
    const std::string g = base + "/aps";
    std::vector<int32_t> ap;
    for (const est::ApEstimate& a : out.aps) ap.push_back(a.ap);
    using D = std::span<const double>;
    ANALYSIS_RETURN_IF_ERROR(w.WriteColumn(g, "ap", std::span<const int32_t>(ap), ""));
    ANALYSIS_RETURN_IF_ERROR(io::WriteApMapColumns(w, g, MapRows(out, map, dataset.obs)));
    ANALYSIS_RETURN_IF_ERROR(w.WriteColumn(g, "error_m", D(rows.ap_error_m), "m"));
    ANALYSIS_RETURN_IF_ERROR(w.WriteColumn(
        g, "crlb_m", D(RowBounds(out.aps, [](const est::ApEstimate& a) { return a.ap; }, crlb.ap_m)), "m"));
    ANALYSIS_RETURN_IF_ERROR(w.SetStringAttribute(g, "model", ToString(map.model)));
    ANALYSIS_RETURN_IF_ERROR(w.SetInt64Attribute(g, "estimated", map.estimated ? 1 : 0));
    ANALYSIS_RETURN_IF_ERROR(w.SetStringAttribute(g, "builder", map.provenance.builder));
    ANALYSIS_RETURN_IF_ERROR(w.SetStringAttribute(g, "params", FormatMapParams(map.provenance.params)));
    ANALYSIS_RETURN_IF_ERROR(w.SetStringAttribute(g, "data", map.provenance.data));
    ANALYSIS_RETURN_IF_ERROR(w.SetDoubleArrayAttribute(
        g, "bounds_m",
        std::vector<double>{map.bounds.min.x, map.bounds.min.y, map.bounds.max.x, map.bounds.max.y}));
  }
  {  // fixes
    const std::string g = base + "/fixes";
    const size_t n = out.fixes.size();
    std::vector<int32_t> point(n), aps_used(n);
    std::vector<double> x(n), y(n);
    std::vector<uint8_t> status(n);
    std::vector<std::string> status_name(n);
    for (size_t i = 0; i < n; ++i) {
      const est::ClientFix& f = out.fixes[i];
      point[i] = f.point;
      x[i] = f.x_m;
      y[i] = f.y_m;
      aps_used[i] = f.aps_used;
      status[i] = static_cast<uint8_t>(f.status);
      status_name[i] = est::ToString(f.status);
    }
    using D = std::span<const double>;
    ANALYSIS_RETURN_IF_ERROR(w.WriteColumn(g, "point", std::span<const int32_t>(point), ""));
    ANALYSIS_RETURN_IF_ERROR(w.WriteColumn(g, "x_m", D(x), "m"));
    ANALYSIS_RETURN_IF_ERROR(w.WriteColumn(g, "y_m", D(y), "m"));
    ANALYSIS_RETURN_IF_ERROR(w.WriteColumn(g, "aps_used", std::span<const int32_t>(aps_used), "1"));
    ANALYSIS_RETURN_IF_ERROR(w.WriteColumn(g, "status", std::span<const uint8_t>(status), ""));
    ANALYSIS_RETURN_IF_ERROR(w.SetStringAttribute(g + "/status", "names", status_names));
    ANALYSIS_RETURN_IF_ERROR(w.WriteColumn(g, "status_name", status_name, ""));
    ANALYSIS_RETURN_IF_ERROR(w.WriteColumn(g, "error_m", D(rows.fix_error_m), "m"));
    ANALYSIS_RETURN_IF_ERROR(w.WriteColumn(
        g, "crlb_m",
        D(RowBounds(out.fixes, [](const est::ClientFix& f) { return f.point; }, crlb.client_m)), "m"));
    if (dataset.obs.floors.count() > 1) {  // schema 6: the fix's floor and height (multi-floor runs)
      std::vector<int32_t> floor(n);
      std::vector<double> z(n);
      for (size_t i = 0; i < n; ++i) {
        floor[i] = out.fixes[i].floor;
        z[i] = out.fixes[i].z_m;
      }
      ANALYSIS_RETURN_IF_ERROR(w.WriteColumn(g, "floor", std::span<const int32_t>(floor), ""));
      ANALYSIS_RETURN_IF_ERROR(w.WriteColumn(g, "z_m", D(z), "m"));
    }
  }
  {  // device offsets
    const std::string g = base + "/device_offsets";
    const size_t n = out.device_offset_ns.size();
    std::vector<int32_t> device(n);
    std::vector<uint8_t> known(n, 1);
    for (size_t i = 0; i < n; ++i) {
      device[i] = static_cast<int32_t>(i);
      if (i < out.device_offset_known.size()) known[i] = out.device_offset_known[i];
    }
    ANALYSIS_RETURN_IF_ERROR(w.WriteColumn(g, "device", std::span<const int32_t>(device), ""));
    ANALYSIS_RETURN_IF_ERROR(
        w.WriteColumn(g, "offset_ns", std::span<const double>(out.device_offset_ns), "ns"));
    ANALYSIS_RETURN_IF_ERROR(w.WriteColumn(g, "known", std::span<const uint8_t>(known), ""));
    std::vector<std::string> model(n);
    for (size_t i = 0; i < n; ++i) {
      model[i] = i < map.devices.size()
                     ? map.devices[i].device_model
                     : DeviceModelName(dataset.obs.device_names, static_cast<int32_t>(i));
    }
    ANALYSIS_RETURN_IF_ERROR(w.WriteColumn(g, "device_model", model, ""));
  }
  for (const StatBlock& block : StatBlocks()) {  // stats/<block>, cdf/<block>
    if (!block.present(errors)) continue;
    const std::string name(block.name);
    ANALYSIS_RETURN_IF_ERROR(
        WriteStats(w, base + "/stats/" + name, block.stats(errors, has_truth), block.ap_names));
    ANALYSIS_RETURN_IF_ERROR(WriteCdf(w, base + "/cdf/" + name, block.errors_m(errors)));
  }
  if (errors.floors) ANALYSIS_RETURN_IF_ERROR(WriteFloorStats(w, base, *errors.floors));
  return Status::Ok();
}

}  // namespace

Status WriteResults(const std::string& path, const Dataset& dataset,
                    const std::vector<NamedOutput>& outputs, const ResultsWriteOptions& options) {
  ANALYSIS_RETURN_IF_ERROR(io::ValidateDataset(dataset, path));
  for (size_t i = 0; i < outputs.size(); ++i) {
    const NamedOutput& o = outputs[i];
    for (size_t j = 0; j < i; ++j) {
      if (outputs[j].name == o.name) {
        Error e;
        e.file = path;
        e.key = "estimators";
        e.message = "estimator \"" + o.name + "\" appears twice";
        return e;
      }
    }
    if (o.name.empty() || o.name.find_first_of("/,") != std::string::npos || o.name == "." ||
        o.name == "..") {
      Error e;
      e.file = path;
      e.key = "estimators";
      e.message = "estimator name \"" + o.name + "\" cannot be an HDF5 group name";
      return e;
    }
  }
  Result<RunErrors> run = ComputeRunErrors(dataset, outputs);
  if (!run.ok()) {
    Error e = run.error();
    e.file = path;
    return e;
  }
  if (options.crlb != nullptr) run->crlb = *options.crlb;
  if (options.tracking != nullptr) run->tracking = *options.tracking;
  std::vector<RowErrors> rows;
  for (const NamedOutput& o : outputs) {
    Result<RowErrors> r = ComputeRowErrors(o.output, dataset);
    if (!r.ok()) return r.error();  // cannot happen: ComputeRunErrors checked
    rows.push_back(std::move(r).value());
  }

  Result<io::H5Writer> created = io::H5Writer::Create(path);
  if (!created.ok()) return created.error();
  io::H5Writer& w = created.value();
  io::DatasetWriteOptions dataset_options;
  dataset_options.include_crowd_rows = options.include_measurements;
  dataset_options.include_test_rows = options.include_measurements;
  ANALYSIS_RETURN_IF_ERROR(io::WriteDatasetTo(w, dataset, dataset_options));

  const std::string root = "/estimators";
  ANALYSIS_RETURN_IF_ERROR(w.CreateGroup(root));
  ANALYSIS_RETURN_IF_ERROR(w.SetStringAttribute(root, "schema", kResultsH5SchemaName));
  ANALYSIS_RETURN_IF_ERROR(w.SetInt64Attribute(root, "schema_version", kResultsH5SchemaVersion));
  std::string order;
  for (const NamedOutput& o : outputs) order += (order.empty() ? "" : ",") + o.name;
  ANALYSIS_RETURN_IF_ERROR(w.SetStringAttribute(root, "order", order));
  ANALYSIS_RETURN_IF_ERROR(w.SetStringAttribute(root, "scenario", run->scenario));
  ANALYSIS_RETURN_IF_ERROR(w.SetUint64Attribute(root, "seed", run->seed));
  ANALYSIS_RETURN_IF_ERROR(w.SetInt64Attribute(root, "has_truth", run->has_truth ? 1 : 0));
  ANALYSIS_RETURN_IF_ERROR(w.SetInt64Attribute(root, "test_points_discarded_lt3_aps",
                                               run->test_points_discarded_lt3_aps));
  ANALYSIS_RETURN_IF_ERROR(
      w.SetInt64Attribute(root, "include_measurements", options.include_measurements ? 1 : 0));
  ANALYSIS_RETURN_IF_ERROR(w.SetStringAttribute(root, "run_json", RunJson(run.value())));
  // Provenance of the run (the embedded /meta holds the data's producer's).
  ANALYSIS_RETURN_IF_ERROR(io::WriteProvenance(w, root, CurrentProvenance()));
  for (size_t i = 0; i < outputs.size(); ++i) {
    ANALYSIS_RETURN_IF_ERROR(
        WriteEstimator(w, outputs[i], rows[i], run->estimators[i], run->has_truth, dataset, run->crlb));
  }
  if (!run->crlb.empty()) ANALYSIS_RETURN_IF_ERROR(WriteCrlb(w, run->crlb));
  ANALYSIS_RETURN_IF_ERROR(WriteRefinedWalks(w, dataset, outputs, run->estimators));
  ANALYSIS_RETURN_IF_ERROR(WriteTracks(w, run->tracking));
  return w.Commit();
}

}  // namespace peeploc::analysis

namespace peeploc::analysis {

Result<ApMap> ReadResultsMap(const std::string& path, const std::string& estimator) {
  Result<io::H5Reader> opened = io::H5Reader::Open(path);
  if (!opened.ok()) return opened.error();
  const io::H5Reader& r = opened.value();
  const std::string g = "/estimators/" + estimator + "/aps";
  if (!r.HasGroup(g)) {
    Error e;
    e.file = path;
    e.key = g;
    e.message = "no such estimator group";
    return e;
  }
  // Every column and attribute is required but the optional fields of
  // core/ap_map_fields.h (0 when absent): a version-1 file lacks bssid,
  // model, ... and the reader's error names the first missing one.
#define READ_OR_RETURN(var, expr) \
  auto var = (expr);              \
  if (!var.ok()) return var.error()
  READ_OR_RETURN(ap, r.ReadColumn<int32_t>(g + "/ap"));
  READ_OR_RETURN(rows, io::ReadApMapColumns(r, g));
  READ_OR_RETURN(map_model, r.ReadStringAttribute(g, "model"));
  READ_OR_RETURN(estimated, r.ReadInt64Attribute(g, "estimated"));
  READ_OR_RETURN(builder, r.ReadStringAttribute(g, "builder"));
  READ_OR_RETURN(params, r.ReadStringAttribute(g, "params"));
  READ_OR_RETURN(data, r.ReadStringAttribute(g, "data"));
  READ_OR_RETURN(bounds, r.ReadDoubleArrayAttribute(g, "bounds_m"));
  const std::string d = "/estimators/" + estimator + "/device_offsets";
  READ_OR_RETURN(dev_offset, r.ReadColumn<double>(d + "/offset_ns"));
  READ_OR_RETURN(dev_known, r.ReadColumn<uint8_t>(d + "/known"));
  READ_OR_RETURN(dev_model, r.ReadColumn<std::string>(d + "/device_model"));
#undef READ_OR_RETURN
  auto bad = [&](const std::string& key, const std::string& message) {
    Error e;
    e.file = path;
    e.key = key;
    e.message = message;
    return e;
  };
  if (rows->size() != ap->size()) return bad(g + "/ap", "columns of unequal length");
  if (bounds->size() != 4) return bad(g + "/bounds_m", "needs 4 numbers");
  auto kind = ParseRangingModelKind(map_model.value());
  if (!kind.ok()) return bad(g + "/model", kind.error().message);
  ApMap map;
  map.model = kind.value();
  map.estimated = estimated.value() != 0;
  map.bounds = Rect{{bounds.value()[0], bounds.value()[1]}, {bounds.value()[2], bounds.value()[3]}};
  map.provenance.builder = builder.value();
  map.provenance.data = data.value();
  map.provenance.params = ParseMapParams(params.value());
  for (size_t i = 0; i < rows->size(); ++i) {
    rows.value()[i].index = ap.value()[i];
    map.aps.push_back(std::move(rows.value()[i]));
  }
  for (size_t i = 0; i < dev_offset->size() && i < dev_known->size() && i < dev_model->size(); ++i) {
    map.devices.push_back({dev_model.value()[i], dev_offset.value()[i], dev_known.value()[i] != 0});
  }
  return map;
}

}  // namespace peeploc::analysis
