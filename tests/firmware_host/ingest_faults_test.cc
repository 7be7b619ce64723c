// Faults during a live `peeploc ingest --serial` (issue 8, docs/reliability.md):
//   - SIGKILL mid-capture: nothing under the output name, and the raw log,
//     written as bytes arrive, holds every byte read: `ingest --replay` of it
//     recovers every record the sniffer had sent;
//   - the serial device disappears mid-capture (the pty's master side is
//     closed mid-stream, as when a USB-UART is unplugged): the capture ends,
//     every record received is in the dataset, stderr names the device, and
//     the exit is 1 when --duration-s had not elapsed (0 without it, where a
//     hang-up is how a capture ends);
//   - SIGINT / SIGTERM mid-capture: the capture ends, every record is written,
//     exit 0;
//   - the raw log's disk is full: the capture goes on, every record is
//     written, stderr names the log, exit 1.
// The ingest runs in a forked child (it must be killable and its stderr
// captured); the parent plays the sniffer on the pty master.
#include <pty.h>
#include <signal.h>
#include <sys/wait.h>
#include <termios.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "common/in_process_cli.h"
#include "common/temp_dir.h"
#include "peeploc/app/cli.h"
#include "peeploc/firmware/record.h"
#include "peeploc/io/dataset_io.h"

namespace peeploc::fwhost {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

// rtt_cycles = 2400 + seq identifies a record in the dataset.
std::vector<uint8_t> Frame(uint32_t seq) {
  fw::Record r;
  r.record_seq = seq;
  r.time_ns = 1'000'000'000ull + 3'333'333ull * seq;
  r.ap = {{0x02, 0, 0, 0, 0, static_cast<uint8_t>(seq % 10)}};
  r.rtt_cycles = 2400u + seq;
  r.rssi_dbm = -50;
  r.channel = 6;
  std::vector<uint8_t> f(fw::kRecordFrameLen);
  f.resize(fw::EncodeRecordFrame(r, f.data(), f.size()));
  return f;
}

// Records 0 .. n-1, as Send(0, n) sent them.
std::set<uint32_t> FirstRecords(uint32_t n) {
  std::set<uint32_t> records;
  for (uint32_t s = 0; s < n; ++s) records.insert(s);
  return records;
}

std::set<uint32_t> RecordsIn(const std::string& h5) {
  std::set<uint32_t> got;
  auto ds = io::ReadDataset(h5);
  EXPECT_TRUE(ds.ok()) << ds.error().ToString();
  if (!ds.ok()) return got;
  for (int64_t c : ds->obs.crowd.rtt_cycles) got.insert(static_cast<uint32_t>(c - 2400));
  return got;
}

using ::peeploc::testing::ReadBytes;

using ::peeploc::testing::RunCliInProcess;

class IngestFaultsTest : public ::peeploc::testing::TempDirTest {
 protected:
  void SetUp() override {
    TempDirTest::SetUp();
    traj_ = (dir_ / "walk.csv").string();
    std::ofstream(traj_) << "time_s,x_m,y_m\n0,0,0\n100,100,0\n";
    termios raw_mode{};
    cfmakeraw(&raw_mode);
    ASSERT_EQ(openpty(&master_, &slave_, name_, &raw_mode, nullptr), 0);
  }
  void TearDown() override {
    if (master_ >= 0) close(master_);
    if (slave_ >= 0) close(slave_);
    TempDirTest::TearDown();
  }

  // Forks `peeploc ingest --serial <pty> ... extra`, stdout/stderr to files.
  pid_t StartIngest(const std::vector<std::string>& extra, const std::string& raw_log = "") {
    std::fflush(nullptr);
    const pid_t pid = fork();
    if (pid == 0) {
      close(master_);  // else the child keeps the master open and never sees the hang-up
      std::freopen((dir_ / "stdout").c_str(), "w", stdout);
      std::freopen((dir_ / "stderr").c_str(), "w", stderr);
      std::vector<std::string> args = {"ingest", "--serial", name_, "--raw-log",
                                       raw_log.empty() ? raw() : raw_log, "--trajectory", traj_,
                                       "-o", out(), "-q"};
      args.insert(args.end(), extra.begin(), extra.end());
      const int status = RunCliInProcess(args);
      std::fflush(nullptr);
      _exit(status);
    }
    return pid;
  }

  // Sends records [from, to) in bursts of 3 every 5 ms (the board's ~300/s peak).
  void Send(uint32_t from, uint32_t to) {
    for (uint32_t s = from; s < to;) {
      std::vector<uint8_t> burst;
      for (int k = 0; k < 3 && s < to; ++k, ++s) {
        const auto f = Frame(s);
        burst.insert(burst.end(), f.begin(), f.end());
      }
      ASSERT_EQ(write(master_, burst.data(), burst.size()), static_cast<ssize_t>(burst.size()));
      sent_bytes_ += burst.size();
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  }

  // Waits until the raw log holds `bytes` bytes (the reader has read and
  // logged them); false after 5 s.
  bool WaitForRawLog(uint64_t bytes) {
    const auto deadline = Clock::now() + std::chrono::seconds(5);
    while (Clock::now() < deadline) {
      std::error_code ec;
      if (fs::exists(raw(), ec) && fs::file_size(raw(), ec) >= bytes) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    return false;
  }

  static int WaitExit(pid_t pid) {
    int status = 0;
    EXPECT_EQ(waitpid(pid, &status, 0), pid);
    return status;
  }

  // The device disappears, as a USB-UART unplugged: master closed (our slave
  // fd too, so nothing holds the pty open but the reader).
  void Unplug() {
    close(master_);
    master_ = -1;
    close(slave_);
    slave_ = -1;
  }

  std::string raw() const { return (dir_ / "raw.bin").string(); }
  std::string out() const { return (dir_ / "data.h5").string(); }

  std::string traj_;
  int master_ = -1, slave_ = -1;
  char name_[256] = {};
  uint64_t sent_bytes_ = 0;
};

TEST_F(IngestFaultsTest, SigkillMidCaptureLosesNoRecordOfTheRawLog) {
  const pid_t pid = StartIngest({"--duration-s", "30"});
  constexpr uint32_t kRecords = 300;
  Send(0, kRecords);
  // Killed once the reader has every byte (the raw log is the proof), while it
  // still waits for more: no buffered byte may be missing from the log.
  const bool logged = WaitForRawLog(sent_bytes_);
  kill(pid, SIGKILL);
  const int status = WaitExit(pid);
  ASSERT_TRUE(WIFSIGNALED(status));
  EXPECT_EQ(WTERMSIG(status), SIGKILL);
  ASSERT_TRUE(logged) << "raw log has " << fs::file_size(raw()) << " of " << sent_bytes_
                      << " bytes read";
  EXPECT_EQ(fs::file_size(raw()), sent_bytes_);
  // Nothing under the final name, and no temporary either (the dataset is
  // only written after the capture).
  EXPECT_FALSE(fs::exists(out()));
  for (const auto& entry : fs::directory_iterator(dir_)) {
    EXPECT_EQ(entry.path().string().find("data.h5"), std::string::npos) << entry.path();
  }
  // Re-ingesting the raw log recovers every record sent.
  const std::string again = (dir_ / "again.h5").string();
  ASSERT_EQ(RunCliInProcess({"ingest", "--replay", raw(), "--trajectory", traj_, "-o", again, "-q"}), 0);
  EXPECT_EQ(RecordsIn(again), FirstRecords(kRecords));
}

TEST_F(IngestFaultsTest, DeviceLostMidCaptureKeepsEveryRecordAndNamesTheDevice) {
  const pid_t pid = StartIngest({"--duration-s", "30"});
  constexpr uint32_t kRecords = 200;
  Send(0, kRecords);
  ASSERT_TRUE(WaitForRawLog(sent_bytes_));
  Unplug();
  const auto t0 = Clock::now();
  const int status = WaitExit(pid);
  const double end_s = std::chrono::duration<double>(Clock::now() - t0).count();
  ASSERT_TRUE(WIFEXITED(status));
  // --duration-s 30 had not elapsed: the capture is shorter than asked, exit 1.
  EXPECT_EQ(WEXITSTATUS(status), 1);
  // It ends at the hang-up, not at --duration-s (one poll period is 20 ms;
  // writing the dataset takes well under a second).
  EXPECT_LT(end_s, 5.0);
  const std::string err = ReadBytes(dir_ / "stderr");
  EXPECT_NE(err.find(std::string("peeploc ingest: ") + name_ + ": serial device hung up after "),
            std::string::npos)
      << err;
  EXPECT_NE(err.find("bytes read); keeping the 200 records received"), std::string::npos) << err;
  EXPECT_EQ(RecordsIn(out()), FirstRecords(kRecords));
  EXPECT_EQ(fs::file_size(raw()), sent_bytes_);
}

TEST_F(IngestFaultsTest, HangUpWithoutDurationIsTheDocumentedEndAndExitsZero) {
  const pid_t pid = StartIngest({});
  constexpr uint32_t kRecords = 60;
  Send(0, kRecords);
  ASSERT_TRUE(WaitForRawLog(sent_bytes_));
  Unplug();
  const int status = WaitExit(pid);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0);
  const std::string err = ReadBytes(dir_ / "stderr");
  EXPECT_NE(err.find(std::string(name_) + ": serial device hung up"), std::string::npos) << err;
  EXPECT_EQ(RecordsIn(out()).size(), kRecords);
}

TEST_F(IngestFaultsTest, SigintOrSigtermEndsTheCaptureAndWritesEveryRecord) {
  for (const int sig : {SIGINT, SIGTERM}) {
    SCOPED_TRACE(sig);
    std::error_code ec;
    fs::remove(out(), ec);
    sent_bytes_ = 0;
    const pid_t pid = StartIngest({"--duration-s", "30"});
    constexpr uint32_t kRecords = 90;
    Send(0, kRecords);
    ASSERT_TRUE(WaitForRawLog(sent_bytes_));
    kill(pid, sig);
    const int status = WaitExit(pid);
    ASSERT_TRUE(WIFEXITED(status));
    EXPECT_EQ(WEXITSTATUS(status), 0);
    EXPECT_EQ(RecordsIn(out()).size(), kRecords);
  }
}

TEST_F(IngestFaultsTest, RawLogOnAFullDiskKeepsCapturingAndExitsOne) {
  // /dev/full fails every write with ENOSPC, as a full disk does.
  if (!fs::exists("/dev/full")) GTEST_SKIP() << "no /dev/full";
  const pid_t pid = StartIngest({"--idle-timeout-s", "0.5"}, "/dev/full");
  constexpr uint32_t kRecords = 60;
  Send(0, kRecords);
  const int status = WaitExit(pid);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 1);
  const std::string err = ReadBytes(dir_ / "stderr");
  EXPECT_NE(err.find("peeploc ingest: /dev/full: cannot write the raw log: No space left on "
                     "device; the capture went on, the raw log is incomplete"),
            std::string::npos)
      << err;
  EXPECT_EQ(RecordsIn(out()).size(), kRecords);
}

}  // namespace
}  // namespace peeploc::fwhost
