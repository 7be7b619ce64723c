// The stage helpers of stages.h: data needs, crowd grouping, validation, map
// alignment and the Estimator adapter that runs a builder and a locator.
#include "peeploc/estimators/stages.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <unordered_map>
#include <utility>

namespace peeploc::est {
namespace {

Error MakeError(std::string message, std::string key = "") {
  return Error{"", 0, 0, std::move(key), std::move(message)};
}

bool AnyFinite(const std::vector<double>& v) {
  return std::any_of(v.begin(), v.end(), [](double x) { return std::isfinite(x); });
}
bool AllFinite(const std::vector<double>& v) {
  return std::all_of(v.begin(), v.end(), [](double x) { return std::isfinite(x); });
}
// Crowd rows usable as RSS samples: finite RSSI at a finite estimated position.
bool HasCrowdRssi(const CrowdTable& c) {
  if (c.rssi_dbm.size() != c.size()) return false;
  for (size_t i = 0; i < c.size(); ++i) {
    if (std::isfinite(c.rssi_dbm[i]) && std::isfinite(c.est_x_m[i]) &&
        std::isfinite(c.est_y_m[i])) {
      return true;
    }
  }
  return false;
}

Error RowError(const std::string& key, size_t row, const std::string& what) {
  return MakeError("row " + std::to_string(row) + ": " + what, key);
}

std::string OutsideRange(int64_t v, size_t n) {
  return "index " + std::to_string(v) + " is outside [0, " + std::to_string(n) + ")";
}

struct NeedText {
  DataNeed need;
  const char* name;
};
constexpr std::array<NeedText, 9> kNeeds = {{
    {kNeedApTruth, "ap_truth"},
    {kNeedCrowdRtt, "crowd_rtt"},
    {kNeedTestRtt, "test_rtt"},
    {kNeedTrainingScans, "training_scans"},
    {kNeedTestScans, "test_scans"},
    {kNeedFtmRanges, "ftm_ranges"},
    {kNeedApReported, "ap_reported"},
    {kNeedCrowdRssi, "crowd_rssi"},
    {kNeedTestRssi, "test_rssi"},
}};

}  // namespace

std::optional<std::string> UnmetDataNeed(DataNeeds needs, const Observations& o,
                                         const Truth* truth) {
  for (const NeedText& n : kNeeds) {
    if ((needs & n.need) == 0) continue;
    switch (n.need) {
      case kNeedApTruth:
        // The same condition as the run loop, which skips oracles silently.
        if (truth == nullptr || !AllFinite(truth->aps.x_m) || !AllFinite(truth->aps.y_m) ||
            !AllFinite(truth->aps.processing_ns)) {
          return "an oracle needs every AP's true position and offset (/truth)";
        }
        break;
      case kNeedCrowdRtt:
        if (!AnyFinite(o.crowd.rtt_ns)) return "no RTT readings in /crowd to map the APs from";
        break;
      case kNeedTestRtt:
        if (!AnyFinite(o.test.rtt_ns)) return "no RTT readings at the test points (/test)";
        break;
      case kNeedTrainingScans:
        if (o.fingerprints.size() == 0 && !HasCrowdRssi(o.crowd)) {
          return "no training fingerprints (/fingerprints) and no crowd RSSI to label";
        }
        break;
      case kNeedTestScans:
        if (o.test_scans.size() == 0 && !AnyFinite(o.test.rssi_dbm)) {
          return "no RSSI at the test points (/test_scans or /test)";
        }
        break;
      case kNeedFtmRanges:
        if (o.ftm.size() == 0) return "no FTM ranges at the test points (/ftm)";
        break;
      case kNeedApReported:
        if (!AnyFinite(o.ap_reported.x_m)) return "no self-reported AP positions (/ap_reported)";
        break;
      case kNeedCrowdRssi:
        if (!HasCrowdRssi(o.crowd)) return "no crowd RSSI (/crowd) to fit the path-loss model to";
        break;
      case kNeedTestRssi:
        if (!AnyFinite(o.test.rssi_dbm)) return "no RSSI readings at the test points (/test)";
        break;
    }
  }
  return std::nullopt;
}

std::string DescribeDataNeeds(DataNeeds needs) {
  std::string out;
  for (const NeedText& n : kNeeds) {
    if ((needs & n.need) == 0) continue;
    if (!out.empty()) out += ", ";
    out += n.name;
  }
  return out.empty() ? "nothing" : out;
}

Status ValidateCrowd(const Observations& obs) {
  const Rect& b = obs.world.bounds;
  if (!std::isfinite(b.min.x) || !std::isfinite(b.min.y) || !std::isfinite(b.max.x) ||
      !std::isfinite(b.max.y) || b.min.x > b.max.x || b.min.y > b.max.y) {
    return MakeError("building outline must be finite with min <= max", "world.bounds");
  }
  const size_t m = obs.aps.size();
  const CrowdTable& c = obs.crowd;
  const size_t n = c.ap.size();
  if (c.walk.size() != n || c.est_x_m.size() != n || c.est_y_m.size() != n ||
      c.rtt_ns.size() != n || (!c.rssi_dbm.empty() && c.rssi_dbm.size() != n)) {
    return MakeError("columns ap, walk, est_x_m, est_y_m, rtt_ns (and "
                     "rssi_dbm if present) must have equal length", "crowd");
  }
  for (size_t i = 0; i < n; ++i) {
    if (c.ap[i] < 0 || static_cast<size_t>(c.ap[i]) >= m) {
      return RowError("crowd.ap", i, "AP " + OutsideRange(c.ap[i], m));
    }
    if (c.walk[i] < 0 || static_cast<size_t>(c.walk[i]) >= obs.walks.size()) {
      return RowError("crowd.walk", i, "walk " + OutsideRange(c.walk[i], obs.walks.size()));
    }
  }
  for (size_t w = 0; w < obs.walks.size(); ++w) {
    if (obs.walks.device[w] < 0) return RowError("walks.device", w, "negative device index");
  }
  return Status::Ok();
}

Status ValidateTestReadings(const Observations& obs) {
  const size_t m = obs.aps.size();
  for (size_t p = 0; p < obs.test_points.size(); ++p) {
    if (obs.test_points.device[p] < 0) {
      return RowError("test_points.device", p, "negative device index");
    }
  }
  const TestReadingTable& t = obs.test;
  const size_t k = t.point.size();
  if (t.ap.size() != k || t.rtt_ns.size() != k || (!t.rssi_dbm.empty() && t.rssi_dbm.size() != k)) {
    return MakeError("columns point, ap, rtt_ns (and rssi_dbm if present) "
                     "must have equal length", "test");
  }
  for (size_t i = 0; i < k; ++i) {
    if (t.point[i] < 0 || static_cast<size_t>(t.point[i]) >= obs.test_points.size()) {
      return RowError("test.point", i,
                      "test point " + OutsideRange(t.point[i], obs.test_points.size()));
    }
    if (t.ap[i] < 0 || static_cast<size_t>(t.ap[i]) >= m) {
      return RowError("test.ap", i, "AP " + OutsideRange(t.ap[i], m));
    }
  }
  return Status::Ok();
}

namespace {

size_t DeviceCount(const Observations& obs) {
  size_t devices = obs.device_names.size();
  for (const int32_t d : obs.walks.device) devices = std::max(devices, static_cast<size_t>(d) + 1);
  for (const int32_t d : obs.test_points.device) {
    devices = std::max(devices, static_cast<size_t>(d) + 1);
  }
  return devices;
}

}  // namespace

CrowdSamples GatherCrowdSamples(const Observations& obs) {
  const size_t m = obs.aps.size();
  const CrowdTable& c = obs.crowd;
  const size_t n = c.ap.size();
  CrowdSamples g;
  g.bounds = obs.world.bounds;
  g.bssid = obs.aps.bssid;
  const size_t devices = DeviceCount(obs);
  for (size_t d = 0; d < devices; ++d) {
    g.device_names.push_back(DeviceModelName(obs.device_names, static_cast<int32_t>(d)));
  }
  g.start.assign(m + 1, 0);
  for (size_t i = 0; i < n; ++i) ++g.start[c.ap[i] + 1];
  for (size_t j = 0; j < m; ++j) g.start[j + 1] += g.start[j];
  g.x_m.resize(n);
  g.y_m.resize(n);
  g.rtt_ns.resize(n);
  g.rssi_dbm.resize(n);
  g.device.resize(n);
  std::vector<size_t> next(g.start.begin(), g.start.end() - 1);
  for (size_t i = 0; i < n; ++i) {  // stable: crowd row order within an AP
    const size_t k = next[c.ap[i]]++;
    g.x_m[k] = c.est_x_m[i];
    g.y_m[k] = c.est_y_m[i];
    g.rtt_ns[k] = c.rtt_ns[i];
    g.rssi_dbm[k] = c.rssi_dbm.empty() ? 0.0 : c.rssi_dbm[i];
    g.device[k] = obs.walks.device[c.walk[i]];
  }
  return g;
}

MapBuilder::~MapBuilder() = default;
Locator::~Locator() = default;

Result<ApMap> MapBuilder::BuildFromCrowd(const CrowdSamples&) const {
  return MakeError("map builder \"" + std::string(name()) +
                   "\" cannot build a map from crowd samples alone");
}

std::vector<const MappedAp*> AlignMap(const ApMap& map, const ApDirectory& aps) {
  std::vector<const MappedAp*> out(aps.size(), nullptr);
  std::unordered_map<std::string, const MappedAp*> by_bssid;
  bool indexed = false;
  for (size_t j = 0; j < aps.size(); ++j) {
    if (j < map.aps.size() && map.aps[j].index == static_cast<int32_t>(j) &&
        map.aps[j].bssid == aps.bssid[j]) {
      out[j] = &map.aps[j];
      continue;
    }
    if (!indexed) {
      for (const MappedAp& a : map.aps) by_bssid.emplace(a.bssid, &a);
      indexed = true;
    }
    if (auto it = by_bssid.find(aps.bssid[j]); it != by_bssid.end()) out[j] = it->second;
  }
  return out;
}

AlignedDeviceOffsets AlignDevices(const ApMap& map, const Observations& obs) {
  const size_t devices = DeviceCount(obs);
  AlignedDeviceOffsets out;
  out.offset_ns.assign(devices, 0.0);
  out.known.assign(devices, 0);
  for (size_t d = 0; d < devices; ++d) {
    const std::string name = DeviceModelName(obs.device_names, static_cast<int32_t>(d));
    const DeviceOffsetEstimate* found = nullptr;
    if (d < map.devices.size() && map.devices[d].device_model == name) {
      found = &map.devices[d];
    } else {
      for (const DeviceOffsetEstimate& e : map.devices) {
        if (e.device_model == name) {
          found = &e;
          break;
        }
      }
    }
    if (found != nullptr && found->known) {
      out.known[d] = 1;
      out.offset_ns[d] = found->offset_ns;
    }
  }
  return out;
}

double AggregateReadings(std::vector<double>& v, bool median) {
  // Sorted first in both cases, so that the mean's sum has one order (the
  // same value whatever order the readings arrived in).
  const size_t count = v.size();
  std::sort(v.begin(), v.end());
  if (median) {
    return count % 2 == 1 ? v[count / 2] : 0.5 * (v[count / 2 - 1] + v[count / 2]);
  }
  double value = 0.0;
  for (const double x : v) value += x;
  return value / static_cast<double>(count);
}

std::vector<ApEstimate> ApEstimatesOf(const ApMap& map) {
  std::vector<ApEstimate> out(map.aps.size());
  for (size_t j = 0; j < map.aps.size(); ++j) {
    const MappedAp& a = map.aps[j];
    ApEstimate& e = out[j];
    e.ap = a.index >= 0 ? a.index : static_cast<int32_t>(j);
    e.x_m = a.x_m;
    e.y_m = a.y_m;
    e.offset_ns = a.offset_ns;
    e.slope_ns_per_m = a.model.slope_ns_per_m;
    if (a.covariance.size() == e.covariance.size()) {
      std::copy(a.covariance.begin(), a.covariance.end(), e.covariance.begin());
    }
    e.samples = a.samples;
    e.status = a.status;
    e.floor = a.floor;
  }
  return out;
}

MappedAp MappedApOf(const ApEstimate& e, std::string bssid) {
  MappedAp a = EmptyMappedAp(RangingModelKind::kRttPerApSlope, std::move(bssid), e.ap);
  a.x_m = e.x_m;
  a.y_m = e.y_m;
  a.offset_ns = e.offset_ns;
  a.model.slope_ns_per_m = e.slope_ns_per_m;
  a.covariance.assign(e.covariance.begin(), e.covariance.end());
  a.samples = e.samples;
  a.status = e.status;
  return a;
}

namespace {

class StagedEstimator final : public Estimator {
 public:
  StagedEstimator(std::string name, std::unique_ptr<MapBuilder> builder,
                  std::unique_ptr<Locator> locator)
      : name_(std::move(name)), builder_(std::move(builder)), locator_(std::move(locator)) {}
  std::string_view name() const override { return name_; }
  bool needs_ap_truth() const override { return builder_->needs_ap_truth(); }

  Result<EstimatorOutput> Run(const Observations& obs, const ApTruthView* oracle) const override {
    // The truth goes to the builder only: no locator ever sees it.
    std::optional<RefinedWalks> walks;
    auto map = builder_->BuildRefiningWalks(obs, builder_->needs_ap_truth() ? oracle : nullptr,
                                            &walks);
    if (!map.ok()) return map.error();
    if (!ModelProvides(map->model, locator_->required_model())) {
      return MakeError("locator \"" + std::string(locator_->name()) + "\" needs a " +
                       ToString(locator_->required_model()) + " map; map builder \"" +
                       std::string(builder_->name()) + "\" made a " + ToString(map->model) +
                       " map");
    }
    auto fixes = locator_->Locate(map.value(), obs);
    if (!fixes.ok()) return fixes.error();
    EstimatorOutput out;
    out.has_ap_map = map->estimated;
    out.aps = ApEstimatesOf(map.value());
    out.fixes = std::move(fixes).value();
    out.refined_walks = std::move(walks);
    for (const DeviceOffsetEstimate& d : map->devices) {
      out.device_offset_ns.push_back(d.offset_ns);
      out.device_offset_known.push_back(d.known ? 1 : 0);
    }
    // "peeploc: 5/6 APs usable (1 degenerate_geometry), 10/10 fixes, 1 crowd device(s)".
    auto tally = [](const auto& items) {
      std::array<size_t, kFitStatusCount> count{};
      for (const auto& item : items) {
        const size_t s = static_cast<size_t>(item.status);
        if (s < count.size()) ++count[s];
      }
      std::string why;
      for (size_t s = 1; s < count.size(); ++s) {
        if (count[s] == 0) continue;
        why += (why.empty() ? " (" : ", ") + std::to_string(count[s]) + " " +
               ToString(static_cast<FitStatus>(s));
      }
      if (!why.empty()) why += ")";
      return std::make_pair(count[0], why);
    };
    const auto [resolved, ap_why] = tally(out.aps);
    const auto [fixed, fix_why] = tally(out.fixes);
    out.note = name_ + ": " + std::to_string(resolved) + "/" + std::to_string(out.aps.size()) +
               " APs usable" + ap_why + ", " + std::to_string(fixed) + "/" +
               std::to_string(out.fixes.size()) + " fixes" + fix_why;
    if (!map->provenance.data.empty()) out.note += ", " + map->provenance.data;
    out.map = std::move(map).value();
    return out;
  }

 private:
  std::string name_;
  std::unique_ptr<MapBuilder> builder_;
  std::unique_ptr<Locator> locator_;
};

}  // namespace

std::unique_ptr<Estimator> MakeStagedEstimator(std::string name,
                                               std::unique_ptr<MapBuilder> builder,
                                               std::unique_ptr<Locator> locator) {
  return std::make_unique<StagedEstimator>(std::move(name), std::move(builder),
                                           std::move(locator));
}

}  // namespace peeploc::est
