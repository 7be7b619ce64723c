// Tests of the HDF5 column-table layer (io/h5.h): round trips of every column
// and attribute type, the on-disk layout (chunking, filters, no time stamps),
// byte-identical output, atomic commit, and exact error messages.
#include "peeploc/io/h5.h"

#include <hdf5.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "common/error_text.h"
#include "common/temp_dir.h"

#if defined(__SANITIZE_ADDRESS__)
#include <sanitizer/lsan_interface.h>
#endif

namespace peeploc::io {
namespace {

namespace fs = std::filesystem;

// A fresh directory per test, removed afterwards.
class H5Test : public ::peeploc::testing::TempDirTest {};

std::string ReadBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

// Writes a small file with one column of every type.
void WriteSample(const std::string& path) {
  Result<H5Writer> writer = H5Writer::Create(path);
  ASSERT_TRUE(writer.ok()) << writer.error().ToString();
  const std::vector<double> d = {1.5, -0.0, 1e300};
  const std::vector<int64_t> i64 = {std::numeric_limits<int64_t>::min(), 0,
                                    std::numeric_limits<int64_t>::max()};
  const std::vector<std::string> s = {"alpha", "", "gr\xc3\xbc\xc3\x9f"};
  ASSERT_TRUE(writer->WriteColumn("/t", "d", std::span<const double>(d), "m").ok());
  ASSERT_TRUE(writer->WriteColumn("/t", "i64", std::span<const int64_t>(i64), "ns").ok());
  ASSERT_TRUE(writer->WriteColumn("/t", "s", s, "").ok());
  ASSERT_TRUE(writer->SetStringAttribute("/t", "note", "hello").ok());
  ASSERT_TRUE(writer->SetDoubleAttribute("/", "x", 2.5).ok());
  ASSERT_TRUE(writer->Commit().ok());
}

TEST_F(H5Test, RoundTripsEveryColumnTypeWithUnits) {
  const std::string path = Path("all.h5");
  const std::vector<double> d = {1.5, -0.0, std::numeric_limits<double>::infinity(),
                                 std::numeric_limits<double>::denorm_min(), 1e300};
  const std::vector<float> f = {1.25f, -3.5f, std::numeric_limits<float>::max()};
  const std::vector<int64_t> i64 = {std::numeric_limits<int64_t>::min(), -1, 0,
                                    std::numeric_limits<int64_t>::max()};
  const std::vector<int32_t> i32 = {std::numeric_limits<int32_t>::min(), 7,
                                    std::numeric_limits<int32_t>::max()};
  const std::vector<uint8_t> u8 = {0, 1, 255};
  const std::vector<std::string> s = {"aa:bb:cc:dd:ee:ff", "", "gr\xc3\xbc\xc3\x9f",
                                      std::string(1000, 'x')};
  {
    Result<H5Writer> writer = H5Writer::Create(path);
    ASSERT_TRUE(writer.ok()) << writer.error().ToString();
    ASSERT_TRUE(writer->WriteColumn("/a/b", "d", std::span<const double>(d), "m").ok());
    ASSERT_TRUE(writer->WriteColumn("/a/b", "f", std::span<const float>(f), "dBm").ok());
    ASSERT_TRUE(writer->WriteColumn("/a/b", "i64", std::span<const int64_t>(i64), "ns").ok());
    ASSERT_TRUE(writer->WriteColumn("/a/b", "i32", std::span<const int32_t>(i32), "1").ok());
    ASSERT_TRUE(writer->WriteColumn("/a/b", "u8", std::span<const uint8_t>(u8), "").ok());
    ASSERT_TRUE(writer->WriteColumn("/a/b", "s", s, "").ok());
    ASSERT_TRUE(writer->Commit().ok());
  }
  Result<H5Reader> reader = H5Reader::Open(path);
  ASSERT_TRUE(reader.ok()) << reader.error().ToString();
  EXPECT_TRUE(reader->HasGroup("/a"));
  EXPECT_TRUE(reader->HasGroup("/a/b"));
  EXPECT_FALSE(reader->HasGroup("/a/b/d"));
  EXPECT_TRUE(reader->HasDataset("/a/b/d"));
  EXPECT_FALSE(reader->HasDataset("/a/b"));
  EXPECT_FALSE(reader->HasDataset("/nope/d"));

  Result<std::vector<double>> d_read = reader->ReadColumn<double>("/a/b/d");
  ASSERT_TRUE(d_read.ok()) << d_read.error().ToString();
  ASSERT_EQ(d_read->size(), d.size());
  for (size_t i = 0; i < d.size(); ++i) {
    // Bit-exact, including the sign of zero.
    EXPECT_EQ(std::signbit(d_read.value()[i]), std::signbit(d[i]));
    EXPECT_EQ(d_read.value()[i], d[i]);
  }
  EXPECT_EQ(reader->ReadColumn<float>("/a/b/f").value(), f);
  EXPECT_EQ(reader->ReadColumn<int64_t>("/a/b/i64").value(), i64);
  EXPECT_EQ(reader->ReadColumn<int32_t>("/a/b/i32").value(), i32);
  EXPECT_EQ(reader->ReadColumn<uint8_t>("/a/b/u8").value(), u8);
  EXPECT_EQ(reader->ReadColumn<std::string>("/a/b/s").value(), s);
  EXPECT_EQ(reader->ReadStringAttribute("/a/b/d", "units").value(), "m");
  EXPECT_EQ(reader->ReadStringAttribute("/a/b/f", "units").value(), "dBm");
  EXPECT_EQ(reader->ReadStringAttribute("/a/b/i64", "units").value(), "ns");
  EXPECT_EQ(reader->ReadStringAttribute("/a/b/i32", "units").value(), "1");
  EXPECT_EQ(reader->ReadStringAttribute("/a/b/u8", "units").value(), "");
  EXPECT_EQ(reader->ColumnLength("/a/b/s").value(), 4);
  EXPECT_EQ(reader->ListChildren("/a/b").value(),
            (std::vector<std::string>{"d", "f", "i32", "i64", "s", "u8"}));
}

TEST_F(H5Test, ZeroRowColumnsWork) {
  const std::string path = Path("empty.h5");
  {
    Result<H5Writer> writer = H5Writer::Create(path);
    ASSERT_TRUE(writer.ok());
    ASSERT_TRUE(writer->WriteColumn("/t", "d", std::span<const double>(), "m").ok());
    ASSERT_TRUE(writer->WriteColumn("/t", "u8", std::span<const uint8_t>(), "").ok());
    ASSERT_TRUE(writer->WriteColumn("/t", "s", std::vector<std::string>(), "").ok());
    ASSERT_TRUE(writer->SetDoubleArrayAttribute("/t", "empty", std::span<const double>()).ok());
    ASSERT_TRUE(writer->Commit().ok());
  }
  Result<H5Reader> reader = H5Reader::Open(path);
  ASSERT_TRUE(reader.ok());
  Result<std::vector<double>> d = reader->ReadColumn<double>("/t/d");
  ASSERT_TRUE(d.ok()) << d.error().ToString();
  EXPECT_TRUE(d->empty());
  EXPECT_TRUE(reader->ReadColumn<uint8_t>("/t/u8").value().empty());
  EXPECT_TRUE(reader->ReadColumn<std::string>("/t/s").value().empty());
  EXPECT_TRUE(reader->ReadDoubleArrayAttribute("/t", "empty").value().empty());
  EXPECT_EQ(reader->ColumnLength("/t/d").value(), 0);
}

// The layout promised in h5.h: chunks of min(n, 65536) rows, shuffle then
// deflate level 4, no object time stamps anywhere (root included).
TEST_F(H5Test, ColumnsAreChunkedCompressedAndUntimed) {
  const std::string path = Path("layout.h5");
  std::vector<int64_t> big(100000);
  for (size_t i = 0; i < big.size(); ++i) big[i] = static_cast<int64_t>(i) * 1000;
  const std::vector<double> small = {1.0, 2.0, 3.0};
  {
    Result<H5Writer> writer = H5Writer::Create(path);
    ASSERT_TRUE(writer.ok());
    ASSERT_TRUE(writer->WriteColumn("/g", "big", std::span<const int64_t>(big), "ns").ok());
    ASSERT_TRUE(writer->WriteColumn("/g", "small", std::span<const double>(small), "m").ok());
    ASSERT_TRUE(writer->WriteColumn("/g", "none", std::span<const double>(), "m").ok());
    ASSERT_TRUE(writer->Commit().ok());
  }
  // Compression must work: 100k int64 (800 kB raw) with a regular pattern.
  EXPECT_LT(fs::file_size(path), 200000u);

  const hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(file, 0);
  auto expect_chunk = [&](const char* name, hsize_t rows) {
    const hid_t dataset = H5Dopen2(file, name, H5P_DEFAULT);
    ASSERT_GE(dataset, 0);
    const hid_t dcpl = H5Dget_create_plist(dataset);
    EXPECT_EQ(H5Pget_layout(dcpl), H5D_CHUNKED) << name;
    hsize_t chunk = 0;
    EXPECT_EQ(H5Pget_chunk(dcpl, 1, &chunk), 1);
    EXPECT_EQ(chunk, rows) << name;
    ASSERT_EQ(H5Pget_nfilters(dcpl), 2);
    unsigned flags = 0;
    size_t n_values = 1;
    unsigned level = 0;
    EXPECT_EQ(H5Pget_filter2(dcpl, 0, &flags, &n_values, &level, 0, nullptr, nullptr),
              H5Z_FILTER_SHUFFLE);
    n_values = 1;
    EXPECT_EQ(H5Pget_filter2(dcpl, 1, &flags, &n_values, &level, 0, nullptr, nullptr),
              H5Z_FILTER_DEFLATE);
    EXPECT_EQ(level, 4u);
    hbool_t track_times = 1;
    EXPECT_GE(H5Pget_obj_track_times(dcpl, &track_times), 0);
    EXPECT_FALSE(track_times) << name;
    H5Pclose(dcpl);
    H5Dclose(dataset);
  };
  expect_chunk("/g/big", 65536);
  expect_chunk("/g/small", 3);
  expect_chunk("/g/none", 1);

  // The object headers carry no times (a reopened file's creation plist does
  // not report the setting, so look at the objects themselves).
  for (const char* name : {"/", "/g", "/g/big", "/g/none"}) {
    const hid_t object = H5Oopen(file, name, H5P_DEFAULT);
    ASSERT_GE(object, 0) << name;
    H5O_info_t info;
    ASSERT_GE(H5Oget_info2(object, &info, H5O_INFO_TIME), 0) << name;
    EXPECT_EQ(info.ctime, 0) << name;
    EXPECT_EQ(info.mtime, 0) << name;
    EXPECT_EQ(info.atime, 0) << name;
    EXPECT_EQ(info.btime, 0) << name;
    H5Oclose(object);
  }
  H5Fclose(file);
}

// Identical content gives identical bytes, even a second later (time stamps off)
// and under another name (the temporary name is not recorded).
TEST_F(H5Test, IdenticalContentGivesIdenticalBytes) {
  WriteSample(Path("one.h5"));
  std::this_thread::sleep_for(std::chrono::milliseconds(1100));
  WriteSample(Path("two.h5"));
  const std::string one = ReadBytes(Path("one.h5"));
  const std::string two = ReadBytes(Path("two.h5"));
  ASSERT_FALSE(one.empty());
  EXPECT_TRUE(one == two) << "files differ (" << one.size() << " vs " << two.size() << " bytes)";
}

TEST_F(H5Test, CommitRenamesTheTemporaryFile) {
  const std::string path = Path("out.h5");
  Result<H5Writer> writer = H5Writer::Create(path);
  ASSERT_TRUE(writer.ok());
  EXPECT_EQ(writer->temp_path(), path + ".tmp." + std::to_string(::getpid()));
  ASSERT_TRUE(writer->SetInt64Attribute("/", "n", 3).ok());
  EXPECT_FALSE(fs::exists(path));
  EXPECT_TRUE(fs::exists(writer->temp_path()));
  ASSERT_TRUE(writer->Commit().ok());
  EXPECT_EQ(Entries(), std::vector<std::string>{"out.h5"});
  // Nothing can be written after Commit.
  Status late = writer->SetInt64Attribute("/", "m", 4);
  ASSERT_FALSE(late.ok());
  EXPECT_EQ(late.error().ToString(), path + ": /: file already committed");
}

TEST_F(H5Test, WriterWithoutCommitLeavesNoFile) {
  const std::string path = Path("abandoned.h5");
  {
    Result<H5Writer> writer = H5Writer::Create(path);
    ASSERT_TRUE(writer.ok());
    const std::vector<double> d = {1, 2, 3};
    ASSERT_TRUE(writer->WriteColumn("/t", "d", std::span<const double>(d), "m").ok());
    // A moved-from writer must not remove the file its successor owns.
    H5Writer moved = std::move(writer.value());
    EXPECT_TRUE(fs::exists(moved.temp_path()));
  }
  EXPECT_TRUE(Entries().empty());
}

TEST_F(H5Test, CreateInMissingDirectoryFails) {
  const std::string path = Path("no/such/dir/out.h5");
  Result<H5Writer> writer = H5Writer::Create(path);
  ASSERT_FALSE(writer.ok());
  EXPECT_EQ(writer.error().ToString(),
            path + ": cannot create " + path + ".tmp." + std::to_string(::getpid()) +
                " (does the directory exist and is it writable?)");
  EXPECT_TRUE(Entries().empty());
}

// When the rename fails (the final name is a directory), the temporary file is
// removed and the existing entry is left alone.
TEST_F(H5Test, FailedCommitLeavesNoFile) {
  const std::string path = Path("taken");
  fs::create_directories(path + "/inside");
  Result<H5Writer> writer = H5Writer::Create(path);
  ASSERT_TRUE(writer.ok());
  ASSERT_TRUE(writer->SetInt64Attribute("/", "n", 3).ok());
  Status committed = writer->Commit();
  ASSERT_FALSE(committed.ok());
  EXPECT_NE(committed.error().ToString().find(path + ": cannot rename"), std::string::npos)
      << committed.error().ToString();
  EXPECT_EQ(Entries(), std::vector<std::string>{"taken"});
  EXPECT_TRUE(fs::is_directory(path + "/inside"));
}

TEST_F(H5Test, AttributesRoundTripAndReplace) {
  const std::string path = Path("attrs.h5");
  const std::vector<double> doubles = {0.5, -2.0, 1e-9};
  const std::vector<int64_t> ints = {-5, 0, 1LL << 40};
  {
    Result<H5Writer> writer = H5Writer::Create(path);
    ASSERT_TRUE(writer.ok());
    ASSERT_TRUE(writer->CreateGroup("/stats/peeploc").ok());
    ASSERT_TRUE(writer->SetStringAttribute("/stats/peeploc", "name", "first").ok());
    ASSERT_TRUE(writer->SetStringAttribute("/stats/peeploc", "name", "second").ok());
    ASSERT_TRUE(writer->SetInt64Attribute("/stats/peeploc", "count", -42).ok());
    ASSERT_TRUE(
        writer->SetUint64Attribute("/stats/peeploc", "seed", 18446744073709551615ULL).ok());
    ASSERT_TRUE(writer->SetDoubleAttribute("/stats/peeploc", "mean_m", 1.25).ok());
    ASSERT_TRUE(
        writer->SetDoubleArrayAttribute("/stats/peeploc", "cdf", std::span<const double>(doubles))
            .ok());
    ASSERT_TRUE(
        writer->SetInt64ArrayAttribute("/stats/peeploc", "ids", std::span<const int64_t>(ints))
            .ok());
    ASSERT_TRUE(writer->SetStringAttribute("/", "root_note", "at the root").ok());
    Status missing = writer->SetInt64Attribute("/nope", "x", 1);
    ASSERT_FALSE(missing.ok());
    EXPECT_EQ(missing.error().ToString(), path + ": /nope: no such group or dataset");
    ASSERT_TRUE(writer->Commit().ok());
  }
  Result<H5Reader> reader = H5Reader::Open(path);
  ASSERT_TRUE(reader.ok());
  EXPECT_EQ(reader->ReadStringAttribute("/stats/peeploc", "name").value(), "second");
  EXPECT_EQ(reader->ReadInt64Attribute("/stats/peeploc", "count").value(), -42);
  EXPECT_EQ(reader->ReadUint64Attribute("/stats/peeploc", "seed").value(),
            18446744073709551615ULL);
  EXPECT_EQ(reader->ReadDoubleAttribute("/stats/peeploc", "mean_m").value(), 1.25);
  EXPECT_EQ(reader->ReadDoubleArrayAttribute("/stats/peeploc", "cdf").value(), doubles);
  EXPECT_EQ(reader->ReadInt64ArrayAttribute("/stats/peeploc", "ids").value(), ints);
  EXPECT_EQ(reader->ReadStringAttribute("/", "root_note").value(), "at the root");
  EXPECT_TRUE(reader->HasAttribute("/stats/peeploc", "cdf"));
  EXPECT_FALSE(reader->HasAttribute("/stats/peeploc", "nope"));

  auto message = [&](const auto& result) { return result.error().ToString(); };
  EXPECT_EQ(message(reader->ReadInt64Attribute("/stats/peeploc", "name")),
            path + ": /stats/peeploc: attribute name: expected int64, got string");
  EXPECT_EQ(message(reader->ReadDoubleAttribute("/stats/peeploc", "count")),
            path + ": /stats/peeploc: attribute count: expected float64, got int64");
  EXPECT_EQ(message(reader->ReadInt64Attribute("/stats/peeploc", "seed")),
            path + ": /stats/peeploc: attribute seed: expected int64, got uint64");
  EXPECT_EQ(message(reader->ReadDoubleAttribute("/stats/peeploc", "cdf")),
            path + ": /stats/peeploc: attribute cdf: expected float64, got 1-D float64");
  EXPECT_EQ(message(reader->ReadDoubleArrayAttribute("/stats/peeploc", "mean_m")),
            path + ": /stats/peeploc: attribute mean_m: expected a 1-D float64 array, got "
                   "scalar float64");
  EXPECT_EQ(message(reader->ReadStringAttribute("/stats/peeploc", "absent")),
            path + ": /stats/peeploc: missing attribute absent");
  EXPECT_EQ(message(reader->ReadStringAttribute("/stats/other", "name")),
            path + ": /stats/other: missing");
}

TEST_F(H5Test, WritingAColumnTwiceIsAnError) {
  const std::string path = Path("twice.h5");
  Result<H5Writer> writer = H5Writer::Create(path);
  ASSERT_TRUE(writer.ok());
  const std::vector<int32_t> v = {1};
  ASSERT_TRUE(writer->WriteColumn("/t", "v", std::span<const int32_t>(v), "").ok());
  Status again = writer->WriteColumn("/t", "v", std::span<const int32_t>(v), "");
  ASSERT_FALSE(again.ok());
  EXPECT_EQ(again.error().ToString(), path + ": /t/v: already exists");
  Status under_dataset = writer->WriteColumn("/t/v", "w", std::span<const int32_t>(v), "");
  ASSERT_FALSE(under_dataset.ok());
  EXPECT_EQ(under_dataset.error().ToString(), path + ": /t/v: exists and is not a group");
}

TEST_F(H5Test, ColumnTypeAndShapeErrorsNameFileAndPath) {
  const std::string path = Path("data.h5");
  const std::vector<int32_t> ints = {1, 2};
  {
    Result<H5Writer> writer = H5Writer::Create(path);
    ASSERT_TRUE(writer.ok());
    ASSERT_TRUE(writer->WriteColumn("/crowd", "rtt_ns", std::span<const int32_t>(ints), "ns").ok());
    ASSERT_TRUE(writer->WriteColumn("/crowd", "name", std::vector<std::string>{"a"}, "").ok());
    ASSERT_TRUE(writer->Commit().ok());
  }
  // A 2-D dataset, which our writer cannot make, written with the C API.
  {
    const hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    ASSERT_GE(file, 0);
    const hsize_t dims[2] = {2, 3};
    const hid_t space = H5Screate_simple(2, dims, nullptr);
    const hid_t dataset = H5Dcreate2(file, "/crowd/matrix", H5T_IEEE_F64LE, space, H5P_DEFAULT,
                                     H5P_DEFAULT, H5P_DEFAULT);
    ASSERT_GE(dataset, 0);
    const double values[6] = {1, 2, 3, 4, 5, 6};
    ASSERT_GE(H5Dwrite(dataset, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, values), 0);
    H5Dclose(dataset);
    H5Sclose(space);
    H5Fclose(file);
  }
  Result<H5Reader> reader = H5Reader::Open(path);
  ASSERT_TRUE(reader.ok());
  auto message = [&](const auto& result) {
    EXPECT_FALSE(result.ok());
    return ::peeploc::testing::ErrorText(result);
  };
  EXPECT_EQ(message(reader->ReadColumn<double>("/crowd/rtt_ns")),
            path + ": /crowd/rtt_ns: expected a 1-D float64 column, got int32");
  EXPECT_EQ(message(reader->ReadColumn<int64_t>("/crowd/rtt_ns")),
            path + ": /crowd/rtt_ns: expected a 1-D int64 column, got int32");
  EXPECT_EQ(message(reader->ReadColumn<uint8_t>("/crowd/name")),
            path + ": /crowd/name: expected a 1-D uint8 column, got string");
  EXPECT_EQ(message(reader->ReadColumn<std::string>("/crowd/rtt_ns")),
            path + ": /crowd/rtt_ns: expected a 1-D string column, got int32");
  EXPECT_EQ(message(reader->ReadColumn<double>("/crowd/matrix")),
            path + ": /crowd/matrix: expected a 1-D float64 column, got 2-D float64");
  EXPECT_EQ(message(reader->ReadColumn<double>("/crowd/rssi_dbm")),
            path + ": /crowd/rssi_dbm: missing (expected a 1-D float64 column)");
  EXPECT_EQ(message(reader->ReadColumn<double>("/nope/rssi_dbm")),
            path + ": /nope/rssi_dbm: missing (expected a 1-D float64 column)");
  EXPECT_EQ(message(reader->ReadColumn<double>("/crowd")),
            path + ": /crowd: expected a 1-D float64 column, got a group");
  EXPECT_EQ(message(reader->ListChildren("/crowd/rtt_ns")), path + ": /crowd/rtt_ns: missing group");
}

// HDF5's own error stack must not be printed, on any thread (its error
// printing switch is per thread in thread-safe builds).
TEST_F(H5Test, HdfErrorStackIsNotPrinted) {
  const std::string path = Path("quiet.h5");
  WriteSample(path);
  Result<H5Reader> reader = H5Reader::Open(path);  // opened on this thread,
  ASSERT_TRUE(reader.ok());
  ::testing::internal::CaptureStderr();
  std::thread other([&] {  // used on another
    EXPECT_FALSE(reader->ReadColumn<double>("/t/missing").ok());
    EXPECT_FALSE(reader->ReadInt64Attribute("/t", "note").ok());
    EXPECT_FALSE(reader->HasDataset("/t/d/deeper"));
    EXPECT_FALSE(H5Reader::Open(Path("absent.h5")).ok());
    Result<H5Writer> writer = H5Writer::Create(Path("x/y.h5"));
    EXPECT_FALSE(writer.ok());
  });
  other.join();
  EXPECT_EQ(::testing::internal::GetCapturedStderr(), "");
}

// h5py writes numpy bytes arrays as fixed-length strings: read them too.
TEST_F(H5Test, ReadsFixedLengthStrings) {
  const std::string path = Path("fixed.h5");
  {
    const hid_t file = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
    ASSERT_GE(file, 0);
    const hid_t type = H5Tcopy(H5T_C_S1);
    H5Tset_size(type, 4);
    H5Tset_strpad(type, H5T_STR_NULLPAD);
    const hsize_t rows = 3;
    const hid_t space = H5Screate_simple(1, &rows, nullptr);
    const hid_t dataset =
        H5Dcreate2(file, "/names", type, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    const char data[12] = {'a', 'b', 'c', 'd', 'x', '\0', '\0', '\0', '\0', '\0', '\0', '\0'};
    ASSERT_GE(H5Dwrite(dataset, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data), 0);
    const hid_t scalar = H5Screate(H5S_SCALAR);
    const hid_t attribute = H5Acreate2(dataset, "units", type, scalar, H5P_DEFAULT, H5P_DEFAULT);
    const char units[4] = {'m', '\0', '\0', '\0'};
    ASSERT_GE(H5Awrite(attribute, type, units), 0);
    H5Aclose(attribute);
    H5Sclose(scalar);
    H5Dclose(dataset);
    H5Sclose(space);
    H5Tclose(type);
    H5Fclose(file);
  }
  Result<H5Reader> reader = H5Reader::Open(path);
  ASSERT_TRUE(reader.ok());
  EXPECT_EQ(reader->ReadColumn<std::string>("/names").value(),
            (std::vector<std::string>{"abcd", "x", ""}));
  EXPECT_EQ(reader->ReadStringAttribute("/names", "units").value(), "m");
}

TEST_F(H5Test, MalformedFilesGiveErrorsNotCrashes) {
  const std::string missing = Path("missing.h5");
  Result<H5Reader> none = H5Reader::Open(missing);
  ASSERT_FALSE(none.ok());
  EXPECT_EQ(none.error().ToString(), missing + ": cannot open: No such file or directory");

  const std::string text = Path("text.h5");
  std::ofstream(text) << "time_ns,rtt_ns\n1,2\n";
  Result<H5Reader> not_hdf5 = H5Reader::Open(text);
  ASSERT_FALSE(not_hdf5.ok());
  EXPECT_EQ(not_hdf5.error().ToString(), text + ": not an HDF5 file");

  // Truncated and corrupted copies of a valid file: every outcome must be a
  // clean error (or, for corruption HDF5 cannot detect, some values), never a crash.
  const std::string good = Path("good.h5");
  WriteSample(good);
  const std::string bytes = ReadBytes(good);
  ASSERT_GT(bytes.size(), 1000u);
  int errors = 0;
  auto probe = [&](const std::string& path) {
    Result<H5Reader> reader = H5Reader::Open(path);
    if (!reader.ok()) {
      EXPECT_EQ(reader.error().file, path);
      ++errors;
      return;
    }
    for (const char* column : {"/t/d", "/t/i64"}) {
      Result<std::vector<double>> d = reader->ReadColumn<double>(column);
      if (!d.ok()) {
        EXPECT_EQ(d.error().file, path);
        EXPECT_EQ(d.error().key, column);
        ++errors;
      }
    }
    Result<std::vector<std::string>> s = reader->ReadColumn<std::string>("/t/s");
    if (!s.ok()) ++errors;
    Result<std::string> note = reader->ReadStringAttribute("/t", "note");
    if (!note.ok()) ++errors;
  };
  for (size_t keep : {size_t{0}, size_t{8}, size_t{100}, bytes.size() / 2, bytes.size() - 1}) {
    const std::string path = Path("truncated_" + std::to_string(keep) + ".h5");
    std::ofstream(path, std::ios::binary) << bytes.substr(0, keep);
    const int before = errors;
    probe(path);
    EXPECT_GT(errors, before) << "a file truncated to " << keep << " bytes read without error";
  }
  // Zero out the last quarter (chunk data and heaps): reads must fail cleanly.
  std::string corrupted = bytes;
  std::fill(corrupted.begin() + static_cast<std::ptrdiff_t>(3 * bytes.size() / 4),
            corrupted.end(), '\0');
  const std::string path = Path("corrupted.h5");
  std::ofstream(path, std::ios::binary) << corrupted;
#if defined(__SANITIZE_ADDRESS__)
  // HDF5 1.10.8 leaks one 56-byte metadata cache entry when H5Lexists meets
  // this corrupted object header (H5O_protect -> H5C_protect): not ours. Empty
  // HDF5's free lists first so the leaked block is a fresh, ignored malloc.
  H5garbage_collect();
  __lsan_disable();
#endif
  probe(path);
#if defined(__SANITIZE_ADDRESS__)
  __lsan_enable();
#endif
}

}  // namespace
}  // namespace peeploc::io
