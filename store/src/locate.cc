// The client path against a stored map (paper Section 4.3, Eq. 8):
//
//   min over p of  sum_j (t_j - delta_dev - (alpha_j ||p - a_j|| + c_j))^2,  p in the box
//
// with (a_j, c_j, alpha_j) and the device offset delta_dev read from the store.
// It mirrors the `peeploc` estimator's client loop step by step (same filtering,
// same (AP index, RTT) ordering, same median, same est::FitClientPosition call),
// so `peeploc locate` equals `peeploc run --estimators peeploc` whenever the
// store's map equals the one `run` fits.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <unordered_map>
#include <utility>

#include "peeploc/core/ranging_model.h"
#include "peeploc/estimators/ranging_fit.h"
#include "peeploc/estimators/registry.h"
#include "peeploc/store/map_store.h"

namespace peeploc::store {
namespace {

std::string DeviceName(const Observations& obs, int32_t d) {
  if (d >= 0 && static_cast<size_t>(d) < obs.device_names.size()) return obs.device_names[d];
  return "device" + std::to_string(d);
}

}  // namespace

Result<est::EstimatorOutput> Locate(const BuildingMap& map, const Observations& obs,
                                    const LocateOptions& options) {
  // Client parameters: validated by the registry, defaults from its specs.
  est::Registry registry;
  est::RegisterBuiltinEstimators(registry);
  if (auto e = registry.Create("peeploc", options.estimator_params); !e.ok()) return e.error();
  auto specs = registry.specs("peeploc");
  if (!specs.ok()) return specs.error();
  auto number = [&](const std::string& name) {
    if (auto it = options.estimator_params.find(name); it != options.estimator_params.end()) {
      return std::strtod(it->second.c_str(), nullptr);
    }
    for (const auto& s : specs.value()) {
      if (s.name == name) return s.default_value;
    }
    return 0.0;
  };
  std::string aggregate = "median";
  if (auto it = options.estimator_params.find("aggregate"); it != options.estimator_params.end()) {
    aggregate = it->second;
  }
  const bool aggregate_median = aggregate == "median";
  est::ClientFitOptions client;
  client.grid_cells = static_cast<int>(number("client_grid_cells"));
  client.starts = static_cast<int>(number("client_starts"));
  client.max_iterations = static_cast<int>(number("max_iterations"));
  client.bounds = map.building.bounds.Expanded(number("margin_m"));

  const TestReadingTable& test = obs.test;
  const size_t k = test.point.size();
  if (test.ap.size() != k || test.rtt_ns.size() != k) {
    return MakeError("columns point, ap, rtt_ns must have equal length", "test");
  }
  const size_t points = obs.test_points.size();
  const size_t m = obs.aps.size();
  for (size_t i = 0; i < k; ++i) {
    if (test.point[i] < 0 || static_cast<size_t>(test.point[i]) >= points) {
      return MakeError("row " + std::to_string(i) + ": test point index out of range", "test.point");
    }
    if (test.ap[i] < 0 || static_cast<size_t>(test.ap[i]) >= m) {
      return MakeError("row " + std::to_string(i) + ": AP index out of range", "test.ap");
    }
  }
  for (const int32_t d : obs.test_points.device) {
    if (d < 0) return MakeError("negative device index", "test_points.device");
  }

  // The map, aligned with the test's AP directory.
  std::unordered_map<std::string, const StoredAp*> by_bssid;
  for (const StoredAp& a : map.aps) by_bssid[a.bssid] = &a;
  est::EstimatorOutput out;
  out.has_ap_map = true;
  out.aps.resize(m);
  for (size_t j = 0; j < m; ++j) {
    est::ApEstimate& e = out.aps[j];
    e.ap = static_cast<int32_t>(j);
    e.slope_ns_per_m = kTwoOverC_ns_per_m;
    auto it = by_bssid.find(obs.aps.bssid[j]);
    if (it == by_bssid.end()) continue;  // unknown to the map: too_few_samples
    const StoredAp& a = *it->second;
    e.x_m = a.x_m;
    e.y_m = a.y_m;
    e.offset_ns = a.offset_ns;
    e.slope_ns_per_m = a.slope_ns_per_m;
    e.covariance = a.covariance;
    e.samples = static_cast<int32_t>(a.fit_samples);
    e.status = a.status;
  }

  // Device offsets by model name.
  size_t devices = obs.device_names.size();
  for (const int32_t d : obs.test_points.device) devices = std::max(devices, static_cast<size_t>(d) + 1);
  for (const int32_t d : obs.walks.device) devices = std::max(devices, static_cast<size_t>(d) + 1);
  out.device_offset_ns.assign(devices, 0.0);
  out.device_offset_known.assign(devices, 0);
  std::unordered_map<std::string, const DeviceOffset*> by_model;
  for (const DeviceOffset& d : map.devices) by_model[d.device_model] = &d;
  for (size_t d = 0; d < devices; ++d) {
    if (!options.apply_device_offsets) {
      out.device_offset_known[d] = 1;
      continue;
    }
    auto it = by_model.find(DeviceName(obs, static_cast<int32_t>(d)));
    if (it != by_model.end() && it->second->known) {
      out.device_offset_known[d] = 1;
      out.device_offset_ns[d] = it->second->offset_ns;
    }
  }

  // Readings grouped by point (CSR), as the estimator does.
  std::vector<size_t> pstart(points + 1, 0);
  for (const int32_t p : test.point) ++pstart[p + 1];
  for (size_t p = 0; p < points; ++p) pstart[p + 1] += pstart[p];
  std::vector<std::pair<int32_t, double>> readings(k);
  {
    std::vector<size_t> next(pstart.begin(), pstart.end() - 1);
    for (size_t i = 0; i < k; ++i) readings[next[test.point[i]]++] = {test.ap[i], test.rtt_ns[i]};
  }
  out.fixes.resize(points);
  std::vector<std::pair<int32_t, double>> local;
  std::vector<est::ClientAp> heard;
  size_t fixed = 0;
  for (size_t p = 0; p < points; ++p) {
    est::ClientFix& fix = out.fixes[p];
    fix = est::ClientFix{};
    fix.point = static_cast<int32_t>(p);
    local.clear();
    for (size_t q = pstart[p]; q < pstart[p + 1]; ++q) {
      const auto& r = readings[q];
      if (std::isfinite(r.second) && out.aps[r.first].status == est::FitStatus::kConverged) {
        local.push_back(r);
      }
    }
    std::sort(local.begin(), local.end());
    heard.clear();
    const int32_t device = obs.test_points.device[p];
    const double delta = out.device_offset_ns[device];
    for (size_t q = 0; q < local.size();) {
      size_t e = q;
      while (e < local.size() && local[e].first == local[q].first) ++e;
      const size_t count = e - q;
      double value;
      if (aggregate_median) {
        value = count % 2 == 1 ? local[q + count / 2].second
                               : 0.5 * (local[q + count / 2 - 1].second + local[q + count / 2].second);
      } else {
        value = 0.0;
        for (size_t u = q; u < e; ++u) value += local[u].second;
        value /= static_cast<double>(count);
      }
      const est::ApEstimate& a = out.aps[local[q].first];
      heard.push_back(est::ClientAp{a.x_m, a.y_m, a.offset_ns, a.slope_ns_per_m, value - delta});
      q = e;
    }
    fix.aps_used = static_cast<int32_t>(heard.size());
    if (out.device_offset_known[device] == 0) {
      fix.status = est::FitStatus::kUnknownDeviceOffset;
      continue;
    }
    const est::ClientPosition pos = est::FitClientPosition(heard, client);
    fix.x_m = pos.x_m;
    fix.y_m = pos.y_m;
    fix.status = pos.status;
    fixed += pos.status == est::FitStatus::kConverged;
  }
  out.note = "locate against stored map \"" + map.building.id + "\" (version " +
             std::to_string(map.building.map_version) + "): " + std::to_string(fixed) + "/" +
             std::to_string(points) + " fixes";
  return out;
}

// ---- Export ------------------------------------------------------------------------

namespace {

std::string Num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

std::string JsonString(const std::string& s) {
  std::string out = "\"";
  for (const char c : s) {
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\t': out += "\\t"; break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          char buf[8];
          std::snprintf(buf, sizeof buf, "\\u%04x", c);
          out += buf;
        } else {
          out += c;
        }
    }
  }
  return out + "\"";
}

std::string CsvField(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string out = "\"";
  for (const char c : s) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

}  // namespace

std::string MapCsv(const BuildingMap& map) {
  std::string out =
      "building,bssid,x_m,y_m,offset_ns,slope_ns_per_m,cov_xx,cov_xy,cov_xc,cov_yy,cov_yc,cov_cc,"
      "status,fit_samples,seen_samples,first_batch,last_heard_batch,version\n";
  for (const StoredAp& a : map.aps) {
    const auto& c = a.covariance;
    out += CsvField(map.building.id) + "," + CsvField(a.bssid) + "," + Num(a.x_m) + "," +
           Num(a.y_m) + "," + Num(a.offset_ns) + "," + Num(a.slope_ns_per_m) + "," + Num(c[0]) +
           "," + Num(c[1]) + "," + Num(c[2]) + "," + Num(c[4]) + "," + Num(c[5]) + "," +
           Num(c[8]) + "," + est::ToString(a.status) + "," + std::to_string(a.fit_samples) + "," +
           std::to_string(a.seen_samples) + "," + std::to_string(a.first_batch) + "," +
           std::to_string(a.last_heard_batch) + "," + std::to_string(a.version) + "\n";
  }
  return out;
}

std::string MapJson(const BuildingMap& map) {
  const BuildingInfo& b = map.building;
  std::string out = "{\"schema\": \"peeploc-map/1\", \"building\": {\"id\": " + JsonString(b.id) +
                    ", \"bounds_m\": [" + Num(b.bounds.min.x) + ", " + Num(b.bounds.min.y) + ", " +
                    Num(b.bounds.max.x) + ", " + Num(b.bounds.max.y) + "], \"origin\": ";
  if (b.origin) {
    out += "{\"lat_deg\": " + Num(b.origin->lat_deg) + ", \"lon_deg\": " + Num(b.origin->lon_deg) +
           ", \"alt_m\": " + Num(b.origin->alt_m) + "}";
  } else {
    out += "null";
  }
  out += ", \"batches\": " + std::to_string(b.batches) +
         ", \"map_version\": " + std::to_string(b.map_version) +
         ", \"updated_unix_s\": " + std::to_string(b.updated_unix_s) + "},\n \"aps\": [";
  for (size_t i = 0; i < map.aps.size(); ++i) {
    const StoredAp& a = map.aps[i];
    out += std::string(i ? ",\n  " : "\n  ") + "{\"bssid\": " + JsonString(a.bssid) +
           ", \"x_m\": " + Num(a.x_m) + ", \"y_m\": " + Num(a.y_m) +
           ", \"offset_ns\": " + Num(a.offset_ns) + ", \"slope_ns_per_m\": " +
           Num(a.slope_ns_per_m) + ", \"covariance\": [";
    for (size_t k = 0; k < 9; ++k) out += (k ? ", " : "") + Num(a.covariance[k]);
    out += "], \"status\": \"" + std::string(est::ToString(a.status)) +
           "\", \"fit_samples\": " + std::to_string(a.fit_samples) +
           ", \"seen_samples\": " + std::to_string(a.seen_samples) +
           ", \"first_batch\": " + std::to_string(a.first_batch) +
           ", \"last_heard_batch\": " + std::to_string(a.last_heard_batch) +
           ", \"version\": " + std::to_string(a.version) +
           ", \"updated_unix_s\": " + std::to_string(a.updated_unix_s) + "}";
  }
  out += "],\n \"device_offsets\": [";
  for (size_t i = 0; i < map.devices.size(); ++i) {
    const DeviceOffset& d = map.devices[i];
    out += std::string(i ? ", " : "") + "{\"device_model\": " + JsonString(d.device_model) +
           ", \"ordinal\": " + std::to_string(d.ordinal) + ", \"ap_model\": " +
           JsonString(d.ap_model) + ", \"offset_ns\": " + Num(d.offset_ns) +
           ", \"known\": " + (d.known ? "true" : "false") +
           ", \"updated_batch\": " + std::to_string(d.updated_batch) + "}";
  }
  out += "],\n \"batches\": [";
  for (size_t i = 0; i < map.batches.size(); ++i) {
    const BatchRecord& r = map.batches[i];
    out += std::string(i ? ",\n  " : "\n  ") + "{\"batch\": " + std::to_string(r.batch) +
           ", \"content_hash\": " + JsonString(r.content_hash) + ", \"source\": " +
           JsonString(r.source) + ", \"scenario_name\": " + JsonString(r.scenario_name) +
           ", \"dataset_seed\": " + JsonString(r.dataset_seed) +
           ", \"crowd_rows\": " + std::to_string(r.crowd_rows) +
           ", \"walks\": " + std::to_string(r.walks) + ", \"devices\": " + JsonString(r.devices) +
           ", \"applied_unix_s\": " + std::to_string(r.applied_unix_s) + "}";
  }
  out += "]}\n";
  return out;
}

}  // namespace peeploc::store
