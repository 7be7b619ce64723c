// The join of sniffer records with the phone's trajectory (see ingest.h).
#include "peeploc/firmware_host/ingest.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>

#include "peeploc/core/provenance.h"
#include "peeploc/core/text.h"
#include "peeploc/core/units.h"

namespace peeploc::fwhost {
namespace {

Error InputError(const std::string& file, const std::string& message) {
  Error e;
  e.file = file;
  e.message = message;
  return e;
}

// Position on a trajectory at t (linear between samples; exact at a sample).
Vec2 Interpolate(const std::vector<TrajectorySample>& s, int64_t t) {
  auto it = std::lower_bound(s.begin(), s.end(), t,
                             [](const TrajectorySample& a, int64_t v) { return a.time_ns < v; });
  if (it == s.end()) return {s.back().x_m, s.back().y_m};
  if (it->time_ns == t || it == s.begin()) return {it->x_m, it->y_m};
  const auto& b = *it;
  const auto& a = *(it - 1);
  const double w = static_cast<double>(t - a.time_ns) / static_cast<double>(b.time_ns - a.time_ns);
  return {a.x_m + w * (b.x_m - a.x_m), a.y_m + w * (b.y_m - a.y_m)};
}

struct FusedWalk {
  std::vector<TrajectorySample> samples;
  int64_t switch_ns = 0;
};

// GPS while accurate, then PDR anchored at the last accurate fix (ingest.h).
Result<FusedWalk> Fuse(const WalkInput& walk, const LocalFrame* frame, double switch_accuracy_m) {
  FusedWalk out;
  if (walk.gps.empty()) {
    out.samples = walk.pdr;
    out.switch_ns = walk.pdr.front().time_ns;
    for (const auto& s : walk.pdr) {
      if (s.source == 0) out.switch_ns = s.time_ns;  // the last GPS-sourced sample
    }
    return out;
  }
  size_t good = 0;
  while (good < walk.gps.size() && walk.gps[good].accuracy_m <= switch_accuracy_m) ++good;
  for (size_t i = 0; i < good; ++i) {
    auto p = ToLocal(*frame, walk.gps[i].lat_deg, walk.gps[i].lon_deg);
    if (!p.ok()) {
      Error e = p.error();
      e.file = walk.name;
      e.line = walk.gps[i].line;
      return e;
    }
    out.samples.push_back({walk.gps[i].time_ns, p->first, p->second, 0});
  }
  if (good == walk.gps.size()) {
    out.switch_ns = out.samples.back().time_ns;  // never switched
    return out;
  }
  if (walk.pdr.empty()) {
    return InputError(walk.name, "GPS accuracy exceeds the switch threshold at line " +
                                     std::to_string(walk.gps[good].line) +
                                     " but no PDR trajectory was given to take over");
  }
  // Anchor: the last accurate fix (or, if none, the PDR's own frame).
  int64_t t_s = walk.gps[good].time_ns;
  Vec2 anchor = Interpolate(walk.pdr, t_s);
  Vec2 pdr_at_switch = anchor;
  if (good > 0) {
    t_s = out.samples.back().time_ns;
    anchor = {out.samples.back().x_m, out.samples.back().y_m};
    pdr_at_switch = Interpolate(walk.pdr, t_s);
  }
  out.switch_ns = t_s;
  for (const auto& s : walk.pdr) {
    if (s.time_ns <= t_s) continue;
    out.samples.push_back({s.time_ns, anchor.x + (s.x_m - pdr_at_switch.x),
                           anchor.y + (s.y_m - pdr_at_switch.y), 1});
  }
  return out;
}

}  // namespace

std::string FormatMac(const fw::MacAddress& mac) {
  char buf[18];
  std::snprintf(buf, sizeof buf, "%02x:%02x:%02x:%02x:%02x:%02x", mac.octets[0], mac.octets[1],
                mac.octets[2], mac.octets[3], mac.octets[4], mac.octets[5]);
  return buf;
}

bool ParseMac(const std::string& text, fw::MacAddress* mac) {
  return ParseBssid(text, mac->octets);
}

Result<Dataset> BuildDataset(const std::vector<WalkInput>& walks,
                             const std::vector<fw::Record>& test_records,
                             int64_t test_clock_offset_ns,
                             const std::vector<TestPointEntry>& test_points,
                             const IngestOptions& options, IngestStats* stats_out) {
  if (const auto& b = options.bounds) {
    if (!std::isfinite(b->min.x) || !std::isfinite(b->min.y) || !std::isfinite(b->max.x) ||
        !std::isfinite(b->max.y) || !(b->min.x < b->max.x) || !(b->min.y < b->max.y)) {
      Error e;
      e.key = "bounds";
      e.message = "the building outline must be finite with xmin < xmax and ymin < ymax";
      return e;
    }
  }
  IngestStats stats;
  Dataset ds;
  Observations& obs = ds.obs;
  obs.meta.scenario_name = options.name;
  StampProvenance(obs.meta);
  obs.meta.source = "ingested";
  obs.device_names = {options.device_name};

  // The local frame: the given origin, else the first GPS fix of any walk.
  std::optional<LocalFrame> frame;
  if (options.has_origin) {
    auto f = MakeLocalFrame(options.origin_lat_deg, options.origin_lon_deg);
    if (!f.ok()) return f.error();
    frame = f.value();
  }
  for (const auto& w : walks) {
    if (w.pdr.empty() && w.gps.empty()) return InputError(w.name, "walk has neither a trajectory nor GPS");
    if (!frame && !w.gps.empty()) {
      auto f = MakeLocalFrame(w.gps.front().lat_deg, w.gps.front().lon_deg);
      if (!f.ok()) return f.error();
      frame = f.value();
    }
  }

  // APs: every BSSID heard, sorted, so indices do not depend on stream order.
  std::map<std::string, int32_t> ap_index;
  for (const auto& w : walks)
    for (const auto& r : w.records) ap_index.emplace(FormatMac(r.ap), 0);
  for (const auto& r : test_records) ap_index.emplace(FormatMac(r.ap), 0);
  for (auto& [mac, index] : ap_index) {
    index = static_cast<int32_t>(obs.aps.bssid.size());
    obs.aps.bssid.push_back(mac);
  }

  Rect bounds{{std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity()},
              {-std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity()}};
  auto grow = [&](double x, double y) {
    bounds.min.x = std::min(bounds.min.x, x);
    bounds.min.y = std::min(bounds.min.y, y);
    bounds.max.x = std::max(bounds.max.x, x);
    bounds.max.y = std::max(bounds.max.y, y);
  };

  auto test_window = [&](int64_t t) -> int32_t {
    for (size_t k = 0; k < test_points.size(); ++k)
      if (t >= test_points[k].start_ns && t <= test_points[k].end_ns) return static_cast<int32_t>(k);
    return -1;
  };
  auto add_test = [&](const fw::Record& r, int64_t t, int32_t k) {
    obs.test.point.push_back(k);
    obs.test.time_ns.push_back(t - test_points[static_cast<size_t>(k)].start_ns);
    obs.test.ap.push_back(ap_index.at(FormatMac(r.ap)));
    obs.test.rtt_cycles.push_back(r.rtt_cycles);
    obs.test.rtt_ns.push_back(CyclesToNs(r.rtt_cycles));
    obs.test.rssi_dbm.push_back(r.rssi_dbm);
    ++stats.test_rows;
  };

  for (size_t w = 0; w < walks.size(); ++w) {
    auto fused = Fuse(walks[w], frame ? &*frame : nullptr, options.switch_accuracy_m);
    if (!fused.ok()) return fused.error();
    const auto& samples = fused->samples;
    const int32_t walk = static_cast<int32_t>(w);
    obs.walks.device.push_back(0);
    obs.walks.start_ns.push_back(samples.front().time_ns);
    obs.walks.switch_ns.push_back(fused->switch_ns);
    obs.walks.end_ns.push_back(samples.back().time_ns);
    for (const auto& s : samples) {
      obs.trajectory.walk.push_back(walk);
      obs.trajectory.time_ns.push_back(s.time_ns);
      obs.trajectory.est_x_m.push_back(s.x_m);
      obs.trajectory.est_y_m.push_back(s.y_m);
      obs.trajectory.source.push_back(s.source);
      grow(s.x_m, s.y_m);
    }
    for (const auto& r : walks[w].records) {
      ++stats.records;
      const int64_t t = static_cast<int64_t>(r.time_ns) + walks[w].clock_offset_ns;
      if (const int32_t k = test_window(t); k >= 0) {
        add_test(r, t, k);
        continue;
      }
      if (t < samples.front().time_ns || t > samples.back().time_ns) {
        ++stats.dropped;
        continue;
      }
      const Vec2 p = Interpolate(samples, t);
      obs.crowd.time_ns.push_back(t);
      obs.crowd.walk.push_back(walk);
      obs.crowd.est_x_m.push_back(p.x);
      obs.crowd.est_y_m.push_back(p.y);
      obs.crowd.ap.push_back(ap_index.at(FormatMac(r.ap)));
      obs.crowd.rtt_cycles.push_back(r.rtt_cycles);
      obs.crowd.rtt_ns.push_back(CyclesToNs(r.rtt_cycles));
      obs.crowd.rssi_dbm.push_back(r.rssi_dbm);
      ++stats.crowd_rows;
    }
  }
  for (const auto& r : test_records) {
    ++stats.records;
    const int64_t t = static_cast<int64_t>(r.time_ns) + test_clock_offset_ns;
    if (const int32_t k = test_window(t); k >= 0) add_test(r, t, k);
    else ++stats.dropped;
  }

  obs.test_points.device.assign(test_points.size(), 0);
  for (const auto& p : test_points) grow(p.x_m, p.y_m);
  if (options.bounds) {
    obs.world.bounds = *options.bounds;
  } else if (std::isfinite(bounds.min.x)) {
    obs.world.bounds = bounds;
  }

  // The truth a recording has: the surveyed test points. The rest is unknown
  // (NaN positions, -1 wall counts), so oracle estimators and AP-error metrics
  // have nothing to compare with.
  if (!test_points.empty()) {
    Truth t;
    constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
    t.ap_model_names = {"unknown"};
    const size_t n_aps = obs.aps.size();
    t.aps.x_m.assign(n_aps, kNaN);
    t.aps.y_m.assign(n_aps, kNaN);
    t.aps.z_m.assign(n_aps, kNaN);
    t.aps.processing_ns.assign(n_aps, kNaN);
    t.aps.model.assign(n_aps, 0);
    t.aps.tx_power_dbm.assign(n_aps, kNaN);
    t.device_offset_ns = {kNaN};
    t.crowd_x_m.assign(obs.crowd.size(), kNaN);
    t.crowd_y_m.assign(obs.crowd.size(), kNaN);
    t.crowd_walls.assign(obs.crowd.size(), -1);
    t.crowd_los.assign(obs.crowd.size(), 0);
    t.trajectory_x_m.assign(obs.trajectory.size(), kNaN);
    t.trajectory_y_m.assign(obs.trajectory.size(), kNaN);
    for (const auto& p : test_points) {
      t.test_x_m.push_back(p.x_m);
      t.test_y_m.push_back(p.y_m);
    }
    t.test_walls.assign(obs.test.size(), -1);
    t.test_los.assign(obs.test.size(), 0);
    ds.truth = std::move(t);
  }
  if (stats_out != nullptr) *stats_out = stats;
  return ds;
}

}  // namespace peeploc::fwhost
