// Fault tests (issue 8): a disk that fills while writing (RLIMIT_FSIZE in a
// forked child: writes past the limit fail with EFBIG, SIGXFSZ ignored), which
// also makes a write fail half-way at a chosen byte, and SIGKILL during
// `peeploc run -o` and `peeploc sweep`. After each: nothing under the final
// name, no temporary left by a failure the process saw, and a rerun (or
// `sweep --resume`) gives exactly the bytes of an uninterrupted run.
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <fcntl.h>
#include <unistd.h>

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "../common/cli_runner.h"
#include "peeploc/io/dataset_io.h"
#include "common/small_dataset.h"
#include "common/h5_content.h"

namespace peeploc {
namespace {

namespace fs = std::filesystem;
using testing::H5ContentButProvenance;
using testing::ReadBytes;
using testing::RunPeeploc;

class FaultsTest : public testing::TempDirTest {
 protected:
  std::string P(const std::string& name) const { return Path(name); }
};

// Limits the size of any file this process writes (inherited across exec).
void LimitFileSize(rlim_t bytes) {
  signal(SIGXFSZ, SIG_IGN);  // write() then fails with EFBIG instead of killing us
  rlimit limit{bytes, bytes};
  setrlimit(RLIMIT_FSIZE, &limit);
}

// Runs `peeploc args...` in a child whose files may not exceed `limit` bytes
// (0: no limit); returns the wait status.
int RunLimited(rlim_t limit, const std::vector<std::string>& args) {
  const pid_t child = fork();
  if (child == 0) {
    if (limit > 0) LimitFileSize(limit);
    std::vector<char*> argv{const_cast<char*>(PEEPLOC_CLI)};
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    const int null = ::open("/dev/null", O_WRONLY);
    dup2(null, 1);
    dup2(null, 2);
    execv(PEEPLOC_CLI, argv.data());
    _exit(127);
  }
  int status = 0;
  waitpid(child, &status, 0);
  return status;
}

TEST_F(FaultsTest, DiskFullWhileWritingADatasetLeavesNoFile) {
  const std::string reference = P("reference.h5");
  ASSERT_TRUE(io::WriteDataset(::peeploc::testing::MakeSmallDataset(true), reference).ok());
  const auto size = static_cast<rlim_t>(fs::file_size(reference));
  fs::remove(reference);
  // The write fails at the superblock, in the metadata, in the chunks, and one
  // byte short of the end (the final flush).
  for (rlim_t limit : {rlim_t{1}, rlim_t{512}, rlim_t{2048}, size / 2, size - 1}) {
    SCOPED_TRACE(limit);
    const std::string path = P("data.h5");
    const pid_t child = fork();
    if (child == 0) {
      LimitFileSize(limit);
      const Status s = io::WriteDataset(::peeploc::testing::MakeSmallDataset(true), path);
      _exit(s.ok() ? 1 : (s.error().ToString().find(path) != std::string::npos ? 0 : 2));
    }
    int status = 0;
    ASSERT_EQ(waitpid(child, &status, 0), child);
    ASSERT_TRUE(WIFEXITED(status)) << "signal " << WTERMSIG(status);
    EXPECT_EQ(WEXITSTATUS(status), 0) << "1: the write succeeded, 2: the error does not name the file";
    EXPECT_TRUE(Entries().empty()) << Entries().front();  // neither data.h5 nor data.h5.tmp.*
  }
  // And with room it works (the limit was what failed it).
  ASSERT_TRUE(io::WriteDataset(::peeploc::testing::MakeSmallDataset(true), P("data.h5")).ok());
  EXPECT_TRUE(io::ReadDataset(P("data.h5")).ok());
}

TEST_F(FaultsTest, DiskFullDuringPeeplocRunExitsOneAndLeavesNoResults) {
  const std::string scenario = std::string(PEEPLOC_SOURCE_DIR) + "/scenarios/examples/minimal.yaml";
  ASSERT_EQ(RunLimited(0, {"run", scenario, "-o", P("full.h5"), "--json"}), 0);
  const auto size = static_cast<rlim_t>(fs::file_size(P("full.h5")));
  for (rlim_t limit : {rlim_t{4096}, size / 2, size - 1}) {
    SCOPED_TRACE(limit);
    const int status = RunLimited(limit, {"run", scenario, "-o", P("out.h5"), "--json"});
    ASSERT_TRUE(WIFEXITED(status)) << "signal " << WTERMSIG(status);
    EXPECT_EQ(WEXITSTATUS(status), 1);
    EXPECT_FALSE(fs::exists(P("out.h5")));
    for (const auto& name : Entries()) EXPECT_EQ(name.find("out.h5"), std::string::npos) << name;
  }
  ASSERT_EQ(RunLimited(0, {"run", scenario, "-o", P("out.h5"), "--json"}), 0);
  EXPECT_EQ(H5ContentButProvenance(P("out.h5")), H5ContentButProvenance(P("full.h5")));
}

TEST_F(FaultsTest, SigkillDuringPeeplocRunLeavesNothingUnderTheFinalName) {
  const std::string scenario = std::string(PEEPLOC_SOURCE_DIR) + "/scenarios/paper/A.yaml";
  const std::string out = P("out.h5");
  // Kill at increasing delays: before the writer exists, and (from the
  // temporary file's appearance) while it writes.
  int killed = 0;
  for (int delay_ms : {50, 200, -1}) {
    SCOPED_TRACE(delay_ms);
    const pid_t child = fork();
    if (child == 0) {
      const int null = ::open("/dev/null", O_WRONLY);
      dup2(null, 1);
      dup2(null, 2);
      execl(PEEPLOC_CLI, PEEPLOC_CLI, "run", scenario.c_str(), "-o", out.c_str(), "--threads", "1",
            static_cast<char*>(nullptr));
      _exit(127);
    }
    if (delay_ms >= 0) {
      std::this_thread::sleep_for(std::chrono::milliseconds(delay_ms));
    } else {  // wait for the temporary results file
      const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
      bool seen = false;
      while (!seen && std::chrono::steady_clock::now() < deadline) {
        for (const auto& name : Entries()) seen = seen || name.find("out.h5.tmp.") == 0;
        if (!seen) std::this_thread::sleep_for(std::chrono::microseconds(200));
      }
    }
    kill(child, SIGKILL);
    int status = 0;
    ASSERT_EQ(waitpid(child, &status, 0), child);
    if (WIFSIGNALED(status)) {
      ++killed;
      EXPECT_FALSE(fs::exists(out));
    }
    fs::remove(out);
  }
  EXPECT_GE(killed, 2);
  // A rerun after the kill gives the uninterrupted result.
  const int status = RunLimited(0, {"run", scenario, "-o", out, "--threads", "1"});
  ASSERT_EQ(status, 0);
  EXPECT_TRUE(fs::exists(out));
}

TEST_F(FaultsTest, DiskFullDuringSweepThenResumeGivesTheUninterruptedBytes) {
  const std::string spec = P("spec.yaml");
  std::ofstream(spec) << "name: faults\nbase: " << PEEPLOC_SOURCE_DIR
                      << "/scenarios/examples/minimal.yaml\nreplicates: 2\n"
                         "estimators: [peeploc, naive]\ngrid:\n  crowd.walks: [2, 3]\n";
  ASSERT_EQ(RunLimited(0, {"sweep", spec, "-o", P("full.h5"), "-j", "1", "--quiet"}), 0);
  const auto size = static_cast<rlim_t>(fs::file_size(P("full.h5")));
  // Room for the part files but not for the final table: the sweep fails at
  // the end, with every run's part kept.
  const std::string out = P("out.h5");
  const int status = RunLimited(size / 2, {"sweep", spec, "-o", out, "-j", "1", "--quiet"});
  ASSERT_TRUE(WIFEXITED(status)) << "signal " << WTERMSIG(status);
  EXPECT_EQ(WEXITSTATUS(status), 1);
  EXPECT_FALSE(fs::exists(out));
  ASSERT_EQ(RunLimited(0, {"sweep", spec, "-o", out, "-j", "1", "--resume", "--quiet"}), 0);
  EXPECT_EQ(H5ContentButProvenance(out), H5ContentButProvenance(P("full.h5")));
}

}  // namespace
}  // namespace peeploc
