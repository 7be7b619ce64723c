// `peeploc ingest`: the two boards' recording (or a live serial capture) plus
// the phone's logs -> a Dataset (docs/firmware.md).
#include <signal.h>

#include <atomic>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "commands.h"
#include "peeploc/core/text.h"
#include "peeploc/core/units.h"
#include "peeploc/firmware_host/decoder.h"
#include "peeploc/firmware_host/ingest.h"
#include "peeploc/firmware_host/inputs.h"
#include "peeploc/firmware_host/serial.h"
#include "peeploc/io/dataset_io.h"

namespace peeploc::app {
namespace {

int Fail(const Error& error, int status) {
  std::fprintf(stderr, "peeploc ingest: %s\n", error.ToString().c_str());
  return status;
}

Error Usage(const std::string& message) {
  return MakeError(message + " (see `peeploc ingest --help`)");
}

Result<double> ParseDouble(const std::string& option, const std::string& text) {
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || end != text.c_str() + text.size() || errno == ERANGE || !std::isfinite(v)) {
    return MakeError("option --" + option + ": expected a number, got " + QuoteValue(text, '\''));
  }
  return v;
}

// --bounds XMIN,YMIN,XMAX,YMAX: the building outline (world.bounds).
Result<Rect> ParseBounds(const std::string& text) {
  const auto parts = SplitList(text);
  if (parts.size() != 4) {
    return Usage("option --bounds: expected XMIN,YMIN,XMAX,YMAX, got " + QuoteValue(text, '\''));
  }
  double v[4];
  for (size_t i = 0; i < 4; ++i) {
    auto d = ParseDouble("bounds", parts[i]);
    if (!d.ok()) return d.error();
    v[i] = d.value();
  }
  if (!(v[0] < v[2]))
    return Usage("option --bounds: xmin must be < xmax, got " + QuoteValue(text, '\''));
  if (!(v[1] < v[3]))
    return Usage("option --bounds: ymin must be < ymax, got " + QuoteValue(text, '\''));
  return Rect{{v[0], v[1]}, {v[2], v[3]}};
}

Result<std::vector<std::string>> ListOption(const ParsedArgs& args, const std::string& name,
                                            size_t expected) {
  auto v = args.Get(name);
  if (!v) return std::vector<std::string>{};
  auto list = SplitList(*v);
  if (list.size() != expected) {
    return Usage("option --" + name + ": " + std::to_string(list.size()) + " files for " +
                 std::to_string(expected) + " sniffer streams (give one per stream, '-' for none)");
  }
  return list;
}

void PrintStats(const std::string& name, const fw::DecoderStats& s) {
  std::printf("  %s: %llu bytes, %llu records, %llu debug lines, %llu corrupt frames skipped"
              " (%llu unknown version, %llu truncated at the end)\n",
              name.c_str(), static_cast<unsigned long long>(s.bytes),
              static_cast<unsigned long long>(s.records), static_cast<unsigned long long>(s.debug_lines),
              static_cast<unsigned long long>(s.corrupt), static_cast<unsigned long long>(s.bad_version),
              static_cast<unsigned long long>(s.truncated_tail));
}

// Set by SIGINT / SIGTERM while a serial capture runs.
std::atomic<bool> g_capture_stop{false};

extern "C" void OnCaptureSignal(int) { g_capture_stop.store(true); }

// Installs the handlers for the capture and restores the previous ones.
class StopOnSignals {
 public:
  StopOnSignals() {
    g_capture_stop.store(false);
    struct sigaction sa {};
    sa.sa_handler = OnCaptureSignal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, &old_int_);
    sigaction(SIGTERM, &sa, &old_term_);
  }
  ~StopOnSignals() {
    sigaction(SIGINT, &old_int_, nullptr);
    sigaction(SIGTERM, &old_term_, nullptr);
  }
  StopOnSignals(const StopOnSignals&) = delete;
  StopOnSignals& operator=(const StopOnSignals&) = delete;

 private:
  struct sigaction old_int_ {}, old_term_ {};
};

}  // namespace

CommandSpec IngestSpec() {
  return {"ingest",
          "turn a sniffer recording and the phone's logs into a dataset (HDF5)",
          "(--serial DEV | --replay FILE[,FILE...]) [--trajectory CSV[,...]] [--gps FILE[,...]]\n"
          "       [--test-points CSV [--test-replay FILE]] [--bounds XMIN,YMIN,XMAX,YMAX] -o FILE",
          "Decodes the ESP32-S3 sniffer's record stream, live from a serial device\n"
          "(--serial, the raw bytes also saved with --raw-log) or from recorded files\n"
          "(--replay, one per walk), skipping and counting corrupt frames. Each\n"
          "stream is joined with its walk's trajectory: --trajectory (CSV time_s|time_ns,\n"
          "x_m, y_m[, source]) and/or --gps (NMEA GGA/RMC or CSV time, lat_deg,\n"
          "lon_deg, accuracy_m, converted to UTM around --origin). GPS is used while its\n"
          "accuracy is <= --switch-accuracy-m, then PDR takes over. Records inside a\n"
          "window of --test-points (CSV id, x_m, y_m, start_s|start_ns, end_s|end_ns)\n"
          "become test-point readings. The world is --bounds (the building outline),\n"
          "else the extent of the trajectories and test points. Writes the Dataset\n"
          "`peeploc run --data` reads; bad input exits 2 with nothing written.\n"
          "A serial device that goes away (hang-up, unplugged) ends the capture: the\n"
          "records received are written, a message names the device, and the exit is 1\n"
          "if --duration-s had not elapsed.\n"
          "SIGINT/SIGTERM end a capture the same way, with exit 0.\n"
          "--raw-log is written as bytes arrive: after a crash or kill, `--replay` of it\n"
          "recovers every record received. See docs/firmware.md and docs/reliability.md.",
          {},
          {{"serial", 0, "DEV", "capture live from this serial device"},
           {"baud", 0, "N", "serial baud rate (default 3000000)"},
           {"raw-log", 0, "FILE", "save every byte read from --serial to FILE"},
           {"duration-s", 0, "S",
            "stop the capture after S seconds (default: at hang-up); a device lost before "
            "then keeps what it sent and exits 1"},
           {"idle-timeout-s", 0, "S", "stop the capture after S seconds without data"},
           {"replay", 0, "FILES", "recorded sniffer streams, comma-separated (one per walk)"},
           {"trajectory", 0, "FILES", "PDR/trajectory CSV per stream ('-' for none)"},
           {"gps", 0, "FILES", "GPS log per stream, NMEA or CSV ('-' for none)"},
           {"test-points", 0, "FILE", "test-point log (id, x_m, y_m, start, end)"},
           {"test-replay", 0, "FILE", "a stream recorded at the test points only"},
           {"clock-offset-s", 0, "S", "phone clock minus sniffer clock (default 0)"},
           {"switch-accuracy-m", 0, "M", "GPS accuracy above which PDR takes over (default 10)"},
           {"origin", 0, "LAT,LON", "origin of the local UTM frame (default: first GPS fix)"},
           {"bounds", 0, "XMIN,YMIN,XMAX,YMAX",
            "building outline in metres, local frame (default: the extent of the "
            "trajectories and test points); the estimators bound their fits by it"},
           {"device", 0, "NAME", "the phone model (default 'phone')"},
           {"name", 0, "NAME", "the dataset's name (default 'recording')"},
           {"output", 'o', "FILE", "output HDF5 file (required)"},
           {"quiet", 'q', "", "print no summary"}}};
}

int RunIngest(const ParsedArgs& args) {
  const auto output = args.Get("output");
  if (!output || output->empty()) return Fail(Usage("missing -o FILE"), 2);
  if (args.Has("serial") == args.Has("replay")) return Fail(Usage("give exactly one of --serial or --replay"), 2);

  fwhost::IngestOptions options;
  int64_t offset_ns = 0;
  if (auto v = args.Get("clock-offset-s")) {
    auto d = ParseDouble("clock-offset-s", *v);
    if (!d.ok()) return Fail(d.error(), 2);
    offset_ns = SToNs(d.value());
  }
  if (auto v = args.Get("switch-accuracy-m")) {
    auto d = ParseDouble("switch-accuracy-m", *v);
    if (!d.ok()) return Fail(d.error(), 2);
    if (d.value() < 0) return Fail(Usage("option --switch-accuracy-m: must be >= 0"), 2);
    options.switch_accuracy_m = d.value();
  }
  if (auto v = args.Get("origin")) {
    const auto parts = SplitList(*v);
    if (parts.size() != 2) return Fail(Usage("option --origin: expected LAT,LON"), 2);
    auto lat = ParseDouble("origin", parts[0]);
    if (!lat.ok()) return Fail(lat.error(), 2);
    auto lon = ParseDouble("origin", parts[1]);
    if (!lon.ok()) return Fail(lon.error(), 2);
    options.has_origin = true;
    options.origin_lat_deg = lat.value();
    options.origin_lon_deg = lon.value();
  }
  if (auto v = args.Get("bounds")) {
    auto b = ParseBounds(*v);
    if (!b.ok()) return Fail(b.error(), 2);
    options.bounds = b.value();
  }
  if (auto v = args.Get("device")) options.device_name = *v;
  if (auto v = args.Get("name")) options.name = *v;

  // Inputs first (all of them, so a bad file fails before a long capture).
  std::vector<fwhost::TestPointEntry> points;
  if (auto v = args.Get("test-points")) {
    auto p = fwhost::LoadTestPoints(*v);
    if (!p.ok()) return Fail(p.error(), 2);
    points = std::move(p).value();
  }
  std::vector<std::string> streams = args.Has("replay") ? SplitList(*args.Get("replay"))
                                                        : std::vector<std::string>{*args.Get("serial")};
  auto trajectories = ListOption(args, "trajectory", streams.size());
  if (!trajectories.ok()) return Fail(trajectories.error(), 2);
  auto gps_files = ListOption(args, "gps", streams.size());
  if (!gps_files.ok()) return Fail(gps_files.error(), 2);
  std::vector<fwhost::WalkInput> walks(streams.size());
  std::vector<bool> is_walk(streams.size(), false);
  for (size_t i = 0; i < streams.size(); ++i) {
    walks[i].name = streams[i];
    walks[i].clock_offset_ns = offset_ns;
    if (!trajectories->empty() && trajectories.value()[i] != "-") {
      auto t = fwhost::LoadTrajectory(trajectories.value()[i]);
      if (!t.ok()) return Fail(t.error(), 2);
      walks[i].pdr = std::move(t).value();
      is_walk[i] = true;
    }
    if (!gps_files->empty() && gps_files.value()[i] != "-") {
      auto g = fwhost::LoadGps(gps_files.value()[i]);
      if (!g.ok()) return Fail(g.error(), 2);
      walks[i].gps = std::move(g).value();
      is_walk[i] = true;
    }
  }

  const bool quiet = args.Has("quiet");
  if (!quiet) std::printf("ingest:\n");
  std::vector<fw::Record> test_records;
  if (auto v = args.Get("test-replay")) {
    auto d = fwhost::DecodeFile(*v);
    if (!d.ok()) return Fail(d.error(), 2);
    if (!quiet) PrintStats(*v, d->stats);
    test_records = std::move(d->records);
  }
  int capture_status = 0;  // 1 when a capture ended early (see below)
  for (size_t i = 0; i < streams.size(); ++i) {
    Result<fwhost::DecodedStream> decoded = fwhost::DecodedStream{};
    if (args.Has("serial")) {
      fwhost::SerialOptions so;
      so.device = streams[i];
      if (auto v = args.Get("baud")) {
        auto b = ParseUnsigned("baud", *v);
        if (!b.ok()) return Fail(b.error(), 2);
        so.baud = static_cast<int>(b.value());
      }
      if (auto v = args.Get("raw-log")) so.raw_log = *v;
      if (auto v = args.Get("duration-s")) {
        auto d = ParseDouble("duration-s", *v);
        if (!d.ok()) return Fail(d.error(), 2);
        so.duration_s = d.value();
      }
      if (auto v = args.Get("idle-timeout-s")) {
        auto d = ParseDouble("idle-timeout-s", *v);
        if (!d.ok()) return Fail(d.error(), 2);
        so.idle_timeout_s = d.value();
      }
      fwhost::CaptureEnd end;
      {
        // SIGINT / SIGTERM (Ctrl-C, a service stop) end the capture like
        // --duration-s: the records received are written (issue 8).
        StopOnSignals guard;
        decoded = fwhost::CaptureSerial(so, &g_capture_stop, &end);
      }
      if (decoded.ok()) {
        // A device that goes away mid-capture ends it: every record received
        // is kept and written; the message names the device (issue 8).
        if (end.reason == fwhost::CaptureEndReason::kDeviceLost) {
          std::fprintf(stderr, "peeploc ingest: %s: %s; keeping the %zu records received\n",
                       so.device.c_str(), fwhost::DescribeDeviceLoss(end).c_str(),
                       decoded->records.size());
          // Without --duration-s a hang-up is how a capture ends; with it, the
          // capture is shorter than asked for.
          if (so.duration_s > 0) capture_status = 1;
        }
        if (!end.raw_log_error.empty()) {
          std::fprintf(stderr, "peeploc ingest: %s; the capture went on, the raw log is incomplete\n",
                       end.raw_log_error.c_str());
          capture_status = 1;
        }
      }
    } else {
      decoded = fwhost::DecodeFile(streams[i]);
    }
    if (!decoded.ok()) return Fail(decoded.error(), 2);
    if (!quiet) PrintStats(streams[i], decoded->stats);
    walks[i].records = std::move(decoded->records);
  }
  // Streams without a trajectory were recorded at the test points only.
  std::vector<fwhost::WalkInput> walk_inputs;
  for (size_t i = 0; i < streams.size(); ++i) {
    if (is_walk[i]) {
      walk_inputs.push_back(std::move(walks[i]));
    } else {
      if (points.empty()) {
        return Fail(Usage("stream " + streams[i] + " has no --trajectory or --gps and there are no --test-points"), 2);
      }
      test_records.insert(test_records.end(), walks[i].records.begin(), walks[i].records.end());
    }
  }

  fwhost::IngestStats stats;
  auto dataset = fwhost::BuildDataset(walk_inputs, test_records, offset_ns, points, options, &stats);
  if (!dataset.ok()) return Fail(dataset.error(), 2);
  if (auto s = io::WriteDataset(dataset.value(), *output); !s.ok()) return Fail(s.error(), 1);
  if (!quiet) {
    const auto& o = dataset->obs;
    std::printf("  %lld records: %lld crowd rows in %zu walks, %lld test readings at %zu points,"
                " %lld outside every walk and test window\n",
                static_cast<long long>(stats.records), static_cast<long long>(stats.crowd_rows),
                o.walks.size(), static_cast<long long>(stats.test_rows), o.test_points.size(),
                static_cast<long long>(stats.dropped));
    std::printf("  %zu APs, %zu trajectory samples; wrote %s\n", o.aps.size(), o.trajectory.size(),
                output->c_str());
  }
  return capture_status;
}

void AddIngestCommands(const AddCommand& add) { add(IngestSpec(), RunIngest); }

}  // namespace peeploc::app
