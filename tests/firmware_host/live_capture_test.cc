// Live capture over a pseudo-terminal: a writer thread plays the sniffer (a
// record stream at the board's real rate, with injected corruption), and
// `peeploc ingest --serial` reads the pty's slave side as it would a board's
// USB-UART. Every intact record must be in the dataset.
#include <pty.h>
#include <termios.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <random>
#include <set>
#include <thread>

#include "common/in_process_cli.h"
#include "peeploc/app/cli.h"
#include "peeploc/firmware/record.h"
#include "peeploc/firmware_host/decoder.h"
#include "peeploc/io/dataset_io.h"

namespace peeploc::fwhost {
namespace {

namespace fs = std::filesystem;

TEST(LiveCapture, IngestFromAPtyKeepsEveryIntactRecord) {
  int master = -1, slave = -1;
  char name[256] = {};
  // Raw from the start, like a USB-UART: no line discipline touches the bytes
  // the writer sends before the reader configures the port.
  termios raw_mode{};
  cfmakeraw(&raw_mode);
  ASSERT_EQ(openpty(&master, &slave, name, &raw_mode, nullptr), 0);
  // The reader opens the device by name; keep our slave fd open so the pty
  // does not hang up before it does.
  const fs::path dir = fs::temp_directory_path() / "peeploc_live_capture";
  fs::create_directories(dir);
  const auto traj = (dir / "walk.csv").string();
  const auto raw = (dir / "raw.bin").string();
  const auto out = (dir / "data.h5").string();
  {
    std::ofstream t(traj);
    t << "time_s,x_m,y_m\n0,0,0\n100,100,0\n";
  }

  // The paper's peak rate is ~30 measurements/s per AP; 10 APs give 300
  // records/s. 1.5 s of that, in bursts every 10 ms as the sniffer flushes.
  constexpr int kRecords = 450;
  constexpr int kPerBurst = 3;
  std::set<uint32_t> intact;
  std::atomic<int64_t> last_write_ns{0};  // steady clock, when the stream ended
  std::thread writer([&] {
    std::mt19937 rng(3);
    std::vector<uint8_t> burst;
    for (int i = 0; i < kRecords; ++i) {
      fw::Record r;
      r.record_seq = static_cast<uint32_t>(i);
      r.time_ns = 1'000'000'000ull + 3'333'333ull * static_cast<uint64_t>(i);
      r.ap = {{0x02, 0, 0, 0, 0, static_cast<uint8_t>(i % 10)}};
      r.rtt_cycles = 2400u + static_cast<uint32_t>(i);
      r.rssi_dbm = -50;
      r.channel = 6;
      uint8_t f[fw::kRecordFrameLen];
      size_t n = fw::EncodeRecordFrame(r, f, sizeof f);
      const int kind = static_cast<int>(rng() % 20);
      if (kind == 0) {
        f[1 + rng() % (n - 2)] ^= 0x10;  // bit flip
      } else if (kind == 1) {
        n = 1 + rng() % (n - 2);  // truncated
      } else {
        if (kind == 2) {  // line noise before an intact frame
          for (int g = 0; g < 5; ++g) burst.push_back(static_cast<uint8_t>(rng()));
        }
        intact.insert(r.record_seq);
      }
      burst.insert(burst.end(), f, f + n);
      if ((i + 1) % kPerBurst == 0) {
        ASSERT_EQ(write(master, burst.data(), burst.size()), static_cast<ssize_t>(burst.size()));
        burst.clear();
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
      }
    }
    // A partial frame at the end of the capture.
    const uint8_t tail[5] = {0x00, 0x12, 0x01, 0x01, 0xbc};
    ASSERT_EQ(write(master, tail, sizeof tail), 5);
    last_write_ns = std::chrono::steady_clock::now().time_since_epoch().count();
  });

  std::string device = name;
  const int status = ::peeploc::testing::RunCliInProcess({"ingest", "--serial", device, "--baud", "3000000",
                                                          "--raw-log", raw, "--idle-timeout-s", "0.5",
                                                          "--trajectory", traj, "-o", out, "-q"});
  const int64_t returned_ns = std::chrono::steady_clock::now().time_since_epoch().count();
  writer.join();
  close(master);
  close(slave);
  ASSERT_EQ(status, 0);
  // Ingest kept up with the stream: it returned at its 0.5 s idle timeout
  // after the last byte (plus writing the dataset), not after catching up on
  // a backlog. Timed from the end of the stream, so the writer's sleeps on a
  // loaded machine do not count.
  const double after_stream_s = 1e-9 * static_cast<double>(returned_ns - last_write_ns.load());
  EXPECT_GT(after_stream_s, 0.4);
  EXPECT_LT(after_stream_s, 2.5);

  auto ds = io::ReadDataset(out);
  ASSERT_TRUE(ds.ok()) << ds.error().ToString();
  const auto& crowd = ds->obs.crowd;
  // Every intact record, and nothing else (rtt_cycles = 2400 + record_seq).
  std::set<uint32_t> got;
  for (size_t i = 0; i < crowd.size(); ++i) {
    got.insert(static_cast<uint32_t>(crowd.rtt_cycles[i] - 2400));
    EXPECT_EQ(crowd.time_ns[i], 1'000'000'000LL + 3'333'333LL * (crowd.rtt_cycles[i] - 2400));
  }
  EXPECT_EQ(got, intact);
  EXPECT_GT(intact.size(), 380u);  // ~90% intact by construction
  // The raw log holds the bytes as read: replaying it gives the same records.
  auto replay = DecodeFile(raw);
  ASSERT_TRUE(replay.ok());
  EXPECT_EQ(replay->records.size(), intact.size());
  EXPECT_EQ(replay->stats.truncated_tail, 1u);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace peeploc::fwhost
