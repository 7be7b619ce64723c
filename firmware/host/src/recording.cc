// A Dataset as a sniffer recording (the inverse of ingest, for round trips).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>

#include "peeploc/core/text.h"
#include "peeploc/firmware_host/ingest.h"

namespace peeploc::fwhost {
namespace {

Error RowError(const std::string& key, size_t row, const std::string& message) {
  Error e;
  e.key = key;
  e.message = "row " + std::to_string(row) + ": " + message;
  return e;
}

Result<fw::Record> MakeRecord(const std::vector<fw::MacAddress>& macs, int32_t ap, int64_t time_ns,
                              int64_t cycles, double rssi_dbm, uint32_t seq, const std::string& key,
                              size_t row) {
  if (time_ns < 0) return RowError(key, row, "negative time cannot be recorded");
  if (cycles < 0 || cycles > 0xFFFFFFFFLL) return RowError(key, row, "rtt_cycles outside 32 bits");
  if (ap < 0 || static_cast<size_t>(ap) >= macs.size()) return RowError(key, row, "AP index out of range");
  fw::Record r;
  r.record_seq = seq;
  r.frame_seq = static_cast<uint16_t>(seq & 0x0fff);
  r.time_ns = static_cast<uint64_t>(time_ns);
  r.ap = macs[static_cast<size_t>(ap)];
  r.rtt_cycles = static_cast<uint32_t>(cycles);
  r.rssi_dbm = static_cast<int8_t>(std::clamp(std::lround(rssi_dbm), -128L, 127L));
  r.channel = 1;
  return r;
}

void Append(std::vector<uint8_t>* stream, const fw::Record& r) {
  uint8_t frame[fw::kRecordFrameLen];
  const size_t n = fw::EncodeRecordFrame(r, frame, sizeof frame);
  stream->insert(stream->end(), frame, frame + n);
}

std::string Num(double v) { return FormatNumber(v); }

}  // namespace

Result<Recording> EncodeRecording(const Dataset& dataset) {
  const Observations& o = dataset.obs;
  std::vector<fw::MacAddress> macs(o.aps.size());
  for (size_t j = 0; j < o.aps.size(); ++j) {
    if (!ParseMac(o.aps.bssid[j], &macs[j])) {
      return RowError("/aps/bssid", j, "not a MAC address: " + QuoteValue(o.aps.bssid[j], '\''));
    }
  }
  Recording rec;
  uint32_t seq = 0;
  int64_t latest_ns = 0;
  for (size_t w = 0; w < o.walks.size(); ++w) {
    struct Sample { double x, y; uint8_t source; };
    std::map<int64_t, Sample> samples;
    for (size_t i = 0; i < o.trajectory.size(); ++i) {
      if (o.trajectory.walk[i] != static_cast<int32_t>(w)) continue;
      samples[o.trajectory.time_ns[i]] = {o.trajectory.est_x_m[i], o.trajectory.est_y_m[i],
                                          o.trajectory.source[i]};
    }
    std::map<int64_t, size_t> crowd_at;  // a crowd row's position overrides a sample
    std::vector<uint8_t> stream;
    for (size_t i = 0; i < o.crowd.size(); ++i) {
      if (o.crowd.walk[i] != static_cast<int32_t>(w)) continue;
      const int64_t t = o.crowd.time_ns[i];
      const Sample s{o.crowd.est_x_m[i], o.crowd.est_y_m[i],
                     static_cast<uint8_t>(t <= o.walks.switch_ns[w] ? 0 : 1)};
      auto [it, fresh] = crowd_at.emplace(t, i);
      if (!fresh) {
        const size_t k = it->second;
        if (o.crowd.est_x_m[k] != s.x || o.crowd.est_y_m[k] != s.y) {
          return RowError("/crowd/est_x_m", i, "same walk and time as row " + std::to_string(k) +
                                                   " but a different position");
        }
      }
      const uint8_t source = samples.count(t) != 0 ? samples[t].source : s.source;
      samples[t] = {s.x, s.y, source};
      auto r = MakeRecord(macs, o.crowd.ap[i], t, o.crowd.rtt_cycles[i], o.crowd.rssi_dbm[i], seq++,
                          "/crowd", i);
      if (!r.ok()) return r.error();
      Append(&stream, r.value());
    }
    if (samples.empty()) return RowError("/walks", w, "walk has no trajectory samples");
    std::string csv = "time_ns,x_m,y_m,source\n";
    for (const auto& [t, s] : samples) {
      csv += std::to_string(t) + "," + Num(s.x) + "," + Num(s.y) + "," + (s.source == 0 ? "gps" : "pdr") + "\n";
      latest_ns = std::max(latest_ns, t);
    }
    rec.walk_streams.push_back(std::move(stream));
    rec.walk_trajectories.push_back(std::move(csv));
  }

  // Test points one after another on the sniffer clock, 1 s apart, after every walk.
  int64_t cursor = latest_ns + 1'000'000'000;
  rec.test_points_csv = "id,x_m,y_m,start_ns,end_ns\n";
  for (size_t k = 0; k < o.test_points.size(); ++k) {
    int64_t longest = 0;
    for (size_t i = 0; i < o.test.size(); ++i) {
      if (o.test.point[i] != static_cast<int32_t>(k)) continue;
      if (o.test.time_ns[i] < 0) return RowError("/test/time_ns", i, "negative time cannot be recorded");
      longest = std::max(longest, o.test.time_ns[i]);
      auto r = MakeRecord(macs, o.test.ap[i], cursor + o.test.time_ns[i], o.test.rtt_cycles[i],
                          o.test.rssi_dbm[i], seq++, "/test", i);
      if (!r.ok()) return r.error();
      Append(&rec.test_stream, r.value());
    }
    const bool has_truth = dataset.truth && k < dataset.truth->test_x_m.size();
    rec.test_points_csv += "tp" + std::to_string(k) + "," +
                           Num(has_truth ? dataset.truth->test_x_m[k] : 0.0) + "," +
                           Num(has_truth ? dataset.truth->test_y_m[k] : 0.0) + "," +
                           std::to_string(cursor) + "," + std::to_string(cursor + longest) + "\n";
    cursor += longest + 1'000'000'000;
  }
  return rec;
}

}  // namespace peeploc::fwhost
