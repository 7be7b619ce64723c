// The join (records + trajectory + test points -> Dataset), the GPS -> PDR
// hand-off, the round trip Dataset -> recording -> `peeploc ingest` -> Dataset,
// and the command's error handling.
#include "peeploc/firmware_host/ingest.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <utility>
#include <vector>

#include "common/dataset_compare.h"
#include "common/in_process_cli.h"
#include "peeploc/app/cli.h"
#include "peeploc/core/units.h"
#include "peeploc/firmware_host/decoder.h"
#include "peeploc/io/dataset_io.h"

namespace peeploc::fwhost {
namespace {

namespace fs = std::filesystem;

fw::Record Rec(uint8_t ap, int64_t t_ns, uint32_t cycles, int8_t rssi) {
  fw::Record r;
  r.ap = {{0x02, 0, 0, 0, 0, ap}};
  r.time_ns = static_cast<uint64_t>(t_ns);
  r.rtt_cycles = cycles;
  r.rssi_dbm = rssi;
  r.channel = 6;
  return r;
}

TEST(Ingest, JoinsRecordsWithTheTrajectoryAndTestWindows) {
  WalkInput w;
  w.name = "walk.bin";
  w.pdr = {{1'000, 0.0, 0.0, 1}, {3'000, 2.0, 4.0, 1}};
  w.clock_offset_ns = 500;
  w.records = {Rec(9, 500, 100, -50),     // t = 1000: first sample
               Rec(3, 1'500, 101, -51),   // t = 2000: halfway
               Rec(9, 9'000, 102, -52),   // t = 9500: after the walk, outside windows
               Rec(3, 19'600, 103, -53)}; // t = 20100: in test window B
  std::vector<TestPointEntry> points = {{"A", 5, 6, 10'000, 15'000}, {"B", 7, 8, 20'000, 25'000}};
  IngestStats stats;
  auto ds = BuildDataset({w}, {Rec(1, 12'000, 104, -54)}, 0, points, {}, &stats);
  ASSERT_TRUE(ds.ok()) << ds.error().ToString();
  const auto& o = ds->obs;
  EXPECT_EQ(o.meta.source, "ingested");
  EXPECT_EQ(o.aps.bssid, (std::vector<std::string>{"02:00:00:00:00:01", "02:00:00:00:00:03",
                                                   "02:00:00:00:00:09"}));
  ASSERT_EQ(o.crowd.size(), 2u);
  EXPECT_EQ(o.crowd.time_ns, (std::vector<int64_t>{1'000, 2'000}));
  EXPECT_EQ(o.crowd.ap, (std::vector<int32_t>{2, 1}));
  EXPECT_EQ(o.crowd.est_x_m, (std::vector<double>{0.0, 1.0}));
  EXPECT_EQ(o.crowd.est_y_m, (std::vector<double>{0.0, 2.0}));
  EXPECT_EQ(o.crowd.rtt_cycles, (std::vector<int64_t>{100, 101}));
  EXPECT_EQ(o.crowd.rtt_ns[1], CyclesToNs(101));
  EXPECT_EQ(o.crowd.rssi_dbm, (std::vector<double>{-50, -51}));
  ASSERT_EQ(o.test.size(), 2u);
  EXPECT_EQ(o.test.point, (std::vector<int32_t>{1, 0}));
  EXPECT_EQ(o.test.time_ns, (std::vector<int64_t>{100, 2'000}));  // since the point's start
  EXPECT_EQ(stats.dropped, 1);
  EXPECT_EQ(stats.records, 5);
  ASSERT_TRUE(ds->truth.has_value());
  EXPECT_EQ(ds->truth->test_x_m, (std::vector<double>{5, 7}));
  EXPECT_TRUE(io::ValidateDataset(ds.value(), "mem").ok());
  EXPECT_EQ(o.world.bounds.min.x, 0.0);
  EXPECT_EQ(o.world.bounds.max.y, 8.0);
}

TEST(Ingest, SwitchesFromGpsToPdrWhereAccuracyCrossesTheThreshold) {
  IngestOptions options;
  options.switch_accuracy_m = 10;
  options.has_origin = true;
  options.origin_lat_deg = 39.9937;
  options.origin_lon_deg = -0.0690;
  WalkInput w;
  w.name = "w";
  // Two good fixes at the origin, then the accuracy degrades at t = 2 s.
  w.gps = {{0, 39.9937, -0.0690, 4.0, 1}, {1'000'000'000, 39.9937, -0.0690, 9.9, 2},
           {2'000'000'000, 39.9937, -0.0690, 30.0, 3}};
  // PDR in its own frame: 1 m/s along x starting at (100, 50).
  for (int k = 0; k <= 5; ++k) {
    w.pdr.push_back({k * 1'000'000'000LL, 100.0 + k, 50.0, 1});
  }
  w.records = {Rec(1, 3'000'000'000LL, 10, -40)};
  auto ds = BuildDataset({w}, {}, 0, {}, options);
  ASSERT_TRUE(ds.ok()) << ds.error().ToString();
  const auto& o = ds->obs;
  // Anchored at the last good fix (t = 1 s, local (0, 0)): p(3 s) = (2, 0).
  ASSERT_EQ(o.crowd.size(), 1u);
  EXPECT_NEAR(o.crowd.est_x_m[0], 2.0, 1e-6);
  EXPECT_NEAR(o.crowd.est_y_m[0], 0.0, 1e-6);
  EXPECT_EQ(o.walks.switch_ns[0], 1'000'000'000LL);
  EXPECT_EQ(o.trajectory.source, (std::vector<uint8_t>{0, 0, 1, 1, 1, 1}));
  EXPECT_FALSE(ds->truth.has_value());  // no test points: nothing to score against
  // Without PDR to take over, the degraded GPS is an error.
  w.pdr.clear();
  auto bad = BuildDataset({w}, {}, 0, {}, options);
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.error().ToString(),
            "w: GPS accuracy exceeds the switch threshold at line 3 but no PDR trajectory was "
            "given to take over");
}

// A small dataset like the simulator's: two walks on overlapping clocks,
// three APs, test points whose readings start at 0.
Dataset Synthetic() {
  Dataset d;
  auto& o = d.obs;
  o.aps.bssid = {"02:00:00:00:00:00", "02:00:00:00:00:01", "02:00:00:00:00:02"};
  o.device_names = {"phone"};
  o.walks.device = {0, 0};
  o.walks.start_ns = {0, 100'000'000};
  o.walks.switch_ns = {2'000'000'000, 2'500'000'000};
  o.walks.end_ns = {10'000'000'000, 9'000'000'000};
  for (int w = 0; w < 2; ++w) {
    for (int k = 0; k <= 10; ++k) {
      o.trajectory.walk.push_back(w);
      o.trajectory.time_ns.push_back(o.walks.start_ns[w] + k * 890'000'000LL);
      o.trajectory.est_x_m.push_back(1.5 * k + w);
      o.trajectory.est_y_m.push_back(std::sin(k) * 3.0);
      o.trajectory.source.push_back(k < 3 ? 0 : 1);
    }
  }
  for (int i = 0; i < 300; ++i) {
    const int w = i % 2;
    o.crowd.walk.push_back(w);
    o.crowd.time_ns.push_back(o.walks.start_ns[w] + 17 + i * 29'333'333LL);
    o.crowd.est_x_m.push_back(0.1 * i + 0.123456789);
    o.crowd.est_y_m.push_back(-0.05 * i);
    o.crowd.ap.push_back(i % 3);
    o.crowd.rtt_cycles.push_back(2400 + (i * 37) % 500);
    o.crowd.rtt_ns.push_back(CyclesToNs(o.crowd.rtt_cycles.back()));
    o.crowd.rssi_dbm.push_back(-40.0 - (i % 35));
  }
  o.test_points.device = {0, 0, 0};
  for (int i = 0; i < 90; ++i) {
    o.test.point.push_back(i / 30);
    o.test.time_ns.push_back((i % 30) * 33'333'333LL);
    o.test.ap.push_back((i * 7) % 3);
    o.test.rtt_cycles.push_back(2500 + i);
    o.test.rtt_ns.push_back(CyclesToNs(2500 + i));
    o.test.rssi_dbm.push_back(-55.0 - (i % 9));
  }
  Truth t;
  t.test_x_m = {1.25, 2.5, 3.75};
  t.test_y_m = {-1.0, -2.0, -3.0};
  d.truth = t;
  return d;
}

void WriteFile(const std::string& path, const void* data, size_t n) {
  std::ofstream(path, std::ios::binary).write(static_cast<const char*>(data), static_cast<std::streamsize>(n));
}

// The files of an `ingest --replay` in a fresh `dir`: a sniffer stream of the
// one `record` and the trajectory CSV `trajectory`; `out` is not written yet.
struct ReplayFiles {
  std::string stream, traj, out;
};
ReplayFiles WriteReplayFiles(const fs::path& dir, const fw::Record& record, const std::string& trajectory) {
  fs::create_directories(dir);
  const ReplayFiles files{(dir / "s.bin").string(), (dir / "t.csv").string(), (dir / "out.h5").string()};
  uint8_t frame[fw::kRecordFrameLen];
  WriteFile(files.stream, frame, fw::EncodeRecordFrame(record, frame, sizeof frame));
  WriteFile(files.traj, trajectory.data(), trajectory.size());
  return files;
}

int Cli(std::vector<std::string> args) { return ::peeploc::testing::RunCliInProcess(std::move(args)); }

TEST(Ingest, RecordingRoundTripThroughTheCliReproducesTheRows) {
  const Dataset original = Synthetic();
  auto rec = EncodeRecording(original);
  ASSERT_TRUE(rec.ok()) << rec.error().ToString();
  const fs::path dir = fs::temp_directory_path() / "peeploc_ingest_roundtrip";
  fs::create_directories(dir);
  std::string streams, trajectories;
  for (size_t w = 0; w < rec->walk_streams.size(); ++w) {
    const auto s = (dir / ("walk" + std::to_string(w) + ".bin")).string();
    const auto t = (dir / ("walk" + std::to_string(w) + ".csv")).string();
    WriteFile(s, rec->walk_streams[w].data(), rec->walk_streams[w].size());
    WriteFile(t, rec->walk_trajectories[w].data(), rec->walk_trajectories[w].size());
    streams += (w ? "," : "") + s;
    trajectories += (w ? "," : "") + t;
  }
  const auto test_bin = (dir / "test.bin").string();
  const auto points = (dir / "points.csv").string();
  const auto out = (dir / "data.h5").string();
  WriteFile(test_bin, rec->test_stream.data(), rec->test_stream.size());
  WriteFile(points, rec->test_points_csv.data(), rec->test_points_csv.size());
  ASSERT_EQ(Cli({"ingest", "--replay", streams, "--trajectory", trajectories, "--test-points",
                 points, "--test-replay", test_bin, "-o", out, "-q"}),
            0);
  auto read = io::ReadDataset(out);
  ASSERT_TRUE(read.ok()) << read.error().ToString();
  const auto& a = original.obs;
  const auto& b = read->obs;
  EXPECT_EQ(b.aps.bssid, a.aps.bssid);
  // Crowd rows come back walk by walk; the original interleaves the walks.
  ASSERT_EQ(b.crowd.size(), a.crowd.size());
  size_t j = 0;
  for (int w = 0; w < 2; ++w) {
    for (size_t i = 0; i < a.crowd.size(); ++i) {
      if (a.crowd.walk[i] != w) continue;
      EXPECT_EQ(b.crowd.walk[j], w);
      EXPECT_TRUE(::peeploc::testing::SameRow(b.crowd, j, a.crowd, i, ::peeploc::testing::kCrowdColumnsButRssi))
          << i;
      EXPECT_EQ(b.crowd.rssi_dbm[j], a.crowd.rssi_dbm[i]) << i;
      ++j;
    }
  }
  ::peeploc::testing::ExpectSameTestRows(b, a);
  EXPECT_EQ(b.test_points.size(), a.test_points.size());
  ASSERT_TRUE(read->truth.has_value());
  EXPECT_EQ(read->truth->test_x_m, original.truth->test_x_m);
  EXPECT_EQ(read->truth->test_y_m, original.truth->test_y_m);
  fs::remove_all(dir);
}

TEST(Ingest, BadInputExitsTwoAndWritesNothing) {
  const fs::path dir = fs::temp_directory_path() / "peeploc_ingest_bad";
  const auto [stream, traj, out] = WriteReplayFiles(dir, Rec(1, 5, 10, -40), "time_s,x_m,y_m\n0,0,0\n1,zz,0\n");
  ::testing::internal::CaptureStderr();
  EXPECT_EQ(Cli({"ingest", "--replay", stream, "--trajectory", traj, "-o", out}), 2);
  const std::string err = ::testing::internal::GetCapturedStderr();
  EXPECT_EQ(err, "peeploc ingest: " + traj + ":3:3: x_m: expected a finite number, got 'zz'\n");
  EXPECT_FALSE(fs::exists(out));
  ::testing::internal::CaptureStderr();
  EXPECT_EQ(Cli({"ingest", "--replay", stream + "," + stream, "--trajectory", traj, "-o", out}), 2);
  EXPECT_NE(::testing::internal::GetCapturedStderr().find("1 files for 2 sniffer streams"), std::string::npos);
  EXPECT_FALSE(fs::exists(out));
  fs::remove_all(dir);
}

// --bounds is the building outline the estimators bound their fits by; without
// it the world is the extent of the trajectory (docs/firmware.md).
TEST(Ingest, BoundsOptionSetsTheWorldAndBadValuesNameTheOption) {
  const fs::path dir = fs::temp_directory_path() / "peeploc_ingest_bounds";
  const auto [stream, traj, out] =
      WriteReplayFiles(dir, Rec(1, 500'000'000, 10, -40), "time_s,x_m,y_m\n0,1,2\n1,3,5\n");

  ASSERT_EQ(Cli({"ingest", "--replay", stream, "--trajectory", traj, "-o", out, "-q"}), 0);
  auto extent = io::ReadDataset(out);
  ASSERT_TRUE(extent.ok()) << extent.error().ToString();
  EXPECT_EQ(extent->obs.world.bounds.min.x, 1.0);
  EXPECT_EQ(extent->obs.world.bounds.min.y, 2.0);
  EXPECT_EQ(extent->obs.world.bounds.max.x, 3.0);
  EXPECT_EQ(extent->obs.world.bounds.max.y, 5.0);
  fs::remove(out);

  ASSERT_EQ(Cli({"ingest", "--replay", stream, "--trajectory", traj, "--bounds",
                 "-2.5,-1e-3,60.25,24", "-o", out, "-q"}),
            0);
  auto given = io::ReadDataset(out);
  ASSERT_TRUE(given.ok()) << given.error().ToString();
  EXPECT_EQ(given->obs.world.bounds.min.x, -2.5);
  EXPECT_EQ(given->obs.world.bounds.min.y, -1e-3);
  EXPECT_EQ(given->obs.world.bounds.max.x, 60.25);
  EXPECT_EQ(given->obs.world.bounds.max.y, 24.0);
  EXPECT_EQ(given->obs.crowd.size(), 1u);  // the rows do not depend on it
  fs::remove(out);

  const std::string help = " (see `peeploc ingest --help`)\n";
  for (const auto& [value, message] : std::vector<std::pair<std::string, std::string>>{
           {"0,0,10", "option --bounds: expected XMIN,YMIN,XMAX,YMAX, got '0,0,10'" + help},
           {"0,0,10,10,1",
            "option --bounds: expected XMIN,YMIN,XMAX,YMAX, got '0,0,10,10,1'" + help},
           {"0,nan,10,10", "option --bounds: expected a number, got 'nan'\n"},
           {"0,0,inf,10", "option --bounds: expected a number, got 'inf'\n"},
           {"0,0,1x,10", "option --bounds: expected a number, got '1x'\n"},
           {"5,0,5,10", "option --bounds: xmin must be < xmax, got '5,0,5,10'" + help},
           {"0,10,5,-10", "option --bounds: ymin must be < ymax, got '0,10,5,-10'" + help}}) {
    ::testing::internal::CaptureStderr();
    EXPECT_EQ(Cli({"ingest", "--replay", stream, "--trajectory", traj, "--bounds", value, "-o",
                   out}),
              2)
        << value;
    EXPECT_EQ(::testing::internal::GetCapturedStderr(), "peeploc ingest: " + message) << value;
    EXPECT_FALSE(fs::exists(out)) << value;
  }
  fs::remove_all(dir);
}

TEST(Ingest, BuildDatasetRejectsAnInvalidOutline) {
  WalkInput walk;
  walk.name = "w";
  walk.pdr = {{0, 0.0, 0.0, 0}, {1'000'000'000, 1.0, 1.0, 0}};
  IngestOptions options;
  for (const Rect& bad : {Rect{{0, 0}, {0, 1}}, Rect{{0, 1}, {1, 1}},
                          Rect{{0, 0}, {std::nan(""), 1}},
                          Rect{{-std::numeric_limits<double>::infinity(), 0}, {1, 1}}}) {
    options.bounds = bad;
    auto d = BuildDataset({walk}, {}, 0, {}, options);
    ASSERT_FALSE(d.ok());
    EXPECT_EQ(d.error().ToString(),
              "bounds: the building outline must be finite with xmin < xmax and ymin < ymax");
  }
  options.bounds = Rect{{-1, -2}, {3, 4}};
  auto d = BuildDataset({walk}, {}, 0, {}, options);
  ASSERT_TRUE(d.ok()) << d.error().ToString();
  EXPECT_EQ(d->obs.world.bounds.min.x, -1.0);
  EXPECT_EQ(d->obs.world.bounds.max.y, 4.0);
}

}  // namespace
}  // namespace peeploc::fwhost
