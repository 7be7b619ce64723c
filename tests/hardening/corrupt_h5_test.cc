// Byte-corrupt HDF5 files (issue 8): a fixed set made from one valid dataset
// file by truncation, zero-filled regions and random bytes. libhdf5's own byte
// parser is not ours to fuzz, but what it hands us must end cleanly: every case
// is read in a forked child (so a crash inside libhdf5 is caught and named, not
// fatal to the suite) through io::ReadDataset, which must return an Error naming
// the file or, only where the damage missed every byte that is read, a dataset
// that still validates. `peeploc run --data` on the same files must exit 1 or 2
// naming the file and write no results.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "../common/cli_runner.h"
#include "peeploc/core/random.h"
#include "peeploc/io/dataset_io.h"
#include "common/small_dataset.h"

namespace peeploc {
namespace {

namespace fs = std::filesystem;

// Child exit codes.
constexpr int kCleanError = 0;
constexpr int kValidDataset = 4;
constexpr int kInvalidDataset = 5;   // accepted something the validator rejects
constexpr int kErrorWithoutFile = 6;

struct Case {
  std::string name;
  std::vector<char> bytes;
  bool may_still_read = false;  // damage that may miss every byte read
};

std::vector<char> ReadAll(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

std::vector<Case> MakeCases(const std::vector<char>& valid) {
  std::vector<Case> cases;
  const size_t n = valid.size();
  for (size_t len : {size_t{0}, size_t{1}, size_t{7}, size_t{8}, size_t{96}, size_t{512}, n / 4,
                     n / 2, 3 * n / 4, n - 1}) {
    cases.push_back({"truncated_to_" + std::to_string(len),
                     std::vector<char>(valid.begin(), valid.begin() + static_cast<long>(len))});
  }
  // Zeroed 64-byte regions: the superblock, the root group's object header,
  // and spots through the metadata and the chunk data.
  for (size_t offset : {size_t{0}, size_t{8}, size_t{96}, size_t{800}, n / 8, n / 3, n / 2,
                        2 * n / 3, n - 64}) {
    Case c{"zeroed_64_at_" + std::to_string(offset), valid, true};
    for (size_t i = offset; i < offset + 64 && i < n; ++i) c.bytes[i] = 0;
    cases.push_back(std::move(c));
  }
  RandomStream random(20240508, EntityKind::kWorld, 8, Purpose::kBuilding);
  {
    Case c{"all_random", valid, false};
    for (char& b : c.bytes) b = static_cast<char>(random.UniformInt(256));
    cases.push_back(std::move(c));
  }
  {
    Case c{"random_after_superblock", valid, false};
    for (size_t i = 96; i < n; ++i) c.bytes[i] = static_cast<char>(random.UniformInt(256));
    cases.push_back(std::move(c));
  }
  for (int k = 0; k < 12; ++k) {
    const size_t offset = random.UniformInt(n - 16);
    Case c{"random_16_at_" + std::to_string(offset), valid, true};
    for (size_t i = offset; i < offset + 16; ++i) c.bytes[i] = static_cast<char>(random.UniformInt(256));
    cases.push_back(std::move(c));
  }
  return cases;
}

class CorruptH5Test : public testing::TempDirTest {
 protected:
  void SetUp() override {
    TempDirTest::SetUp();
    const std::string valid = (dir_ / "valid.h5").string();
    ASSERT_TRUE(io::WriteDataset(::peeploc::testing::MakeSmallDataset(true), valid).ok());
    valid_bytes_ = ReadAll(valid);
    ASSERT_GT(valid_bytes_.size(), 1024u);
    cases_ = MakeCases(valid_bytes_);
  }
  std::string Write(const Case& c) const {
    const std::string path = (dir_ / (c.name + ".h5")).string();
    std::ofstream(path, std::ios::binary).write(c.bytes.data(), static_cast<long>(c.bytes.size()));
    return path;
  }

  std::vector<char> valid_bytes_;
  std::vector<Case> cases_;
};

// Reads `path` in a child and returns how the child ended.
int ReadInChild(const std::string& path) {
  const pid_t child = fork();
  if (child == 0) {
    auto read = io::ReadDataset(path);
    if (read.ok()) _exit(io::ValidateDataset(read.value(), path).ok() ? kValidDataset : kInvalidDataset);
    const std::string text = read.error().ToString();
    _exit(text.find(path) != std::string::npos ? kCleanError : kErrorWithoutFile);
  }
  int status = 0;
  waitpid(child, &status, 0);
  return status;
}

TEST_F(CorruptH5Test, EveryCaseFailsCleanlyThroughReadDataset) {
  ASSERT_EQ(cases_.size(), 33u);
  int read_anyway = 0;
  for (const Case& c : cases_) {
    SCOPED_TRACE(c.name);
    const int status = ReadInChild(Write(c));
    ASSERT_TRUE(WIFEXITED(status)) << "crashed with signal " << WTERMSIG(status);
    const int code = WEXITSTATUS(status);
    if (code == kValidDataset && c.may_still_read) {
      ++read_anyway;
      continue;
    }
    EXPECT_EQ(code, kCleanError);
  }
  // Most spot damage lands in bytes that are read (metadata or compressed chunks).
  EXPECT_LT(read_anyway, 21);
}

TEST_F(CorruptH5Test, PeeplocRunDataExitsNonZeroAndWritesNothing) {
  for (const Case& c : cases_) {
    if (c.may_still_read) continue;  // may legitimately run
    SCOPED_TRACE(c.name);
    const std::string path = Write(c);
    const std::string out = (dir_ / (c.name + ".results.h5")).string();
    const auto r = testing::RunPeeploc("run --data " + path + " -o " + out);
    EXPECT_TRUE(r.status == 1 || r.status == 2) << r.status << "\n" << r.out;
    EXPECT_NE(r.out.find(path), std::string::npos) << r.out;
    EXPECT_FALSE(fs::exists(out));
  }
}

}  // namespace
}  // namespace peeploc
