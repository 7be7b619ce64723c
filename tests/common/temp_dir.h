// What the tests that write files share: a fresh, empty directory for each
// test (removed after it) and reading back what was written.
#pragma once

#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <system_error>
#include <vector>

#include <gtest/gtest.h>

namespace peeploc::testing {

class TempDirTest : public ::testing::Test {
 protected:
  // The name holds the process id and the suite and test names, so that test
  // binaries ctest runs in parallel never share a directory; '/' (from
  // parameterized names) becomes '_' to keep it one directory deep.
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    std::string name = std::string("peeploc_") + info->test_suite_name() + "_" + std::to_string(::getpid()) +
                       "_" + info->name();
    std::replace(name.begin(), name.end(), '/', '_');
    dir_ = std::filesystem::temp_directory_path() / name;
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string Path(const std::string& name) const { return (dir_ / name).string(); }
  // The names in the directory, sorted.
  std::vector<std::string> Entries() const {
    std::vector<std::string> names;
    for (const auto& entry : std::filesystem::directory_iterator(dir_)) {
      names.push_back(entry.path().filename().string());
    }
    std::sort(names.begin(), names.end());
    return names;
  }

  std::filesystem::path dir_;
};

// The whole file as bytes ("" if it cannot be read).
inline std::string ReadBytes(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// How many files in `dir` end in `extension` (0 if it cannot be listed).
inline size_t CountFilesWithExtension(const std::filesystem::path& dir, const std::string& extension) {
  size_t n = 0;
  std::error_code ec;
  for (auto it = std::filesystem::directory_iterator(dir, ec); !ec && it != std::filesystem::directory_iterator();
       it.increment(ec))
    if (it->path().extension() == extension) ++n;
  return n;
}

}  // namespace peeploc::testing
