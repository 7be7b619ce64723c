// HDF5 column tables: see peeploc/io/h5.h for the contract.
//
// Every HDF5 call's return code is checked; HDF5's own error stack printing is
// switched off (H5Eset_auto2) because our errors already say what went wrong and
// where, and a malformed input file must give one clean message, not a stack.
#include "peeploc/io/h5.h"

#include <hdf5.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <new>
#include <stdexcept>
#include <type_traits>
#include <utility>

static_assert(std::is_same_v<hid_t, int64_t>, "h5.h stores hid_t as int64_t (HDF5 >= 1.10)");

namespace peeploc::io {
namespace {

constexpr hsize_t kMaxChunkRows = 65536;
constexpr unsigned kDeflateLevel = 4;

void SilenceHdf5Errors() {
  // No libhdf5 exit handler: every handle we open is closed by RAII, and after a
  // failed H5Fclose (disk full) libhdf5 1.10's H5_term_library closes that file
  // again at exit() and crashes (null dereference in H5F__close_cb;
  // docs/reliability.md). Only effective before the library initializes, i.e.
  // on the first call; later calls are harmless no-ops.
  H5dont_atexit();
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
}

// Owns one HDF5 identifier and closes it with the matching H5?close.
class Handle {
 public:
  using Closer = herr_t (*)(hid_t);
  Handle() = default;
  Handle(hid_t id, Closer closer) : id_(id), closer_(closer) {}
  Handle(Handle&& other) noexcept : id_(std::exchange(other.id_, -1)), closer_(other.closer_) {}
  Handle& operator=(Handle&& other) noexcept {
    if (this != &other) {
      Reset();
      id_ = std::exchange(other.id_, -1);
      closer_ = other.closer_;
    }
    return *this;
  }
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  ~Handle() { Reset(); }
  bool valid() const { return id_ >= 0; }
  hid_t get() const { return id_; }
  void Reset() {
    if (id_ >= 0 && closer_ != nullptr) closer_(id_);
    id_ = -1;
  }

 private:
  hid_t id_ = -1;
  Closer closer_ = nullptr;
};

Handle Plist(hid_t id) { return Handle(id, H5Pclose); }
Handle Space(hid_t id) { return Handle(id, H5Sclose); }
Handle Type(hid_t id) { return Handle(id, H5Tclose); }
Handle Object(hid_t id) { return Handle(id, H5Oclose); }
Handle Dset(hid_t id) { return Handle(id, H5Dclose); }
Handle Attr(hid_t id) { return Handle(id, H5Aclose); }

// A variable-length UTF-8 string type (what h5py reads as str most easily).
Handle VlenStringType() {
  Handle type = Type(H5Tcopy(H5T_C_S1));
  if (!type.valid()) return type;
  if (H5Tset_size(type.get(), H5T_VARIABLE) < 0 || H5Tset_cset(type.get(), H5T_CSET_UTF8) < 0) {
    return Handle();
  }
  return type;
}

// Human-readable dtype in numpy spelling: float64, int32, uint8, string, ...
std::string DescribeType(hid_t type) {
  const H5T_class_t type_class = H5Tget_class(type);
  const size_t bits = H5Tget_size(type) * 8;
  switch (type_class) {
    case H5T_INTEGER:
      return std::string(H5Tget_sign(type) == H5T_SGN_NONE ? "uint" : "int") +
             std::to_string(bits);
    case H5T_FLOAT:
      return "float" + std::to_string(bits);
    case H5T_STRING:
      return "string";
    case H5T_COMPOUND:
      return "compound";
    case H5T_ENUM:
      return "enum";
    case H5T_ARRAY:
      return "array";
    case H5T_VLEN:
      return "vlen";
    case H5T_OPAQUE:
      return "opaque";
    case H5T_REFERENCE:
      return "reference";
    case H5T_BITFIELD:
      return "bitfield";
    case H5T_TIME:
      return "time";
    default:
      return "unknown type";
  }
}

// What we store and read for each C++ column type: the memory and
// little-endian file types (HDF5's type ids exist only once the library is
// open, hence a function) and the name messages use. Class and signedness
// follow from T.
struct StoredType {
  hid_t memory;
  hid_t file;
  const char* name;
};
// The position of T in Ts... (sizeof...(Ts) when it is not there).
template <typename T, typename... Ts>
constexpr size_t IndexOf() {
  size_t i = 0;
  (void)((!std::is_same_v<T, Ts> && (++i, true)) && ...);
  return i;
}
template <typename T>
StoredType StoredTypeOf() {
  constexpr size_t kIndex = IndexOf<T, double, float, int64_t, uint64_t, int32_t, uint8_t>();
  static_assert(kIndex < 6, "not a stored column type");
  const StoredType types[] = {  // in the order of the list above
      {H5T_NATIVE_DOUBLE, H5T_IEEE_F64LE, "float64"}, {H5T_NATIVE_FLOAT, H5T_IEEE_F32LE, "float32"},
      {H5T_NATIVE_INT64, H5T_STD_I64LE, "int64"},     {H5T_NATIVE_UINT64, H5T_STD_U64LE, "uint64"},
      {H5T_NATIVE_INT32, H5T_STD_I32LE, "int32"},     {H5T_NATIVE_UINT8, H5T_STD_U8LE, "uint8"},
  };
  return types[kIndex];
}
template <typename T>
struct TypeTraits {
  static hid_t Memory() { return StoredTypeOf<T>().memory; }
  static hid_t File() { return StoredTypeOf<T>().file; }
  static const char* Name() { return StoredTypeOf<T>().name; }
  static constexpr H5T_class_t kClass = std::is_floating_point_v<T> ? H5T_FLOAT : H5T_INTEGER;
  static constexpr bool kSigned = std::is_signed_v<T>;
};

// True when the stored type is exactly T (class, size, signedness); byte order
// is converted by HDF5.
template <typename T>
bool Matches(hid_t type) {
  if (H5Tget_class(type) != TypeTraits<T>::kClass) return false;
  if (H5Tget_size(type) != sizeof(T)) return false;
  if (TypeTraits<T>::kClass == H5T_INTEGER) {
    const bool is_signed = H5Tget_sign(type) == H5T_SGN_2;
    if (is_signed != TypeTraits<T>::kSigned) return false;
  }
  return true;
}

// Splits "/a/b/c" into {"a", "b", "c"}; empty components are rejected.
bool SplitPath(const std::string& path, std::vector<std::string>* parts) {
  if (path.empty() || path[0] != '/') return false;
  parts->clear();
  size_t start = 1;
  while (start < path.size()) {
    size_t end = path.find('/', start);
    if (end == std::string::npos) end = path.size();
    if (end == start) return false;
    parts->push_back(path.substr(start, end - start));
    start = end + 1;
  }
  if (path.size() > 1 && path.back() == '/') return false;
  return true;
}

std::string JoinPath(const std::string& group_path, const std::string& name) {
  if (group_path.empty() || group_path == "/") return "/" + name;
  return group_path + "/" + name;
}

// Opens any object (group or dataset) or returns an invalid handle; checks each
// link on the way so that a missing parent is not an HDF5 error.
Handle OpenObject(hid_t file, const std::string& path) {
  SilenceHdf5Errors();  // per thread in thread-safe HDF5 builds: repeat on every entry
  std::vector<std::string> parts;
  if (!SplitPath(path, &parts)) return Handle();
  std::string prefix;
  for (const std::string& part : parts) {
    prefix += "/" + part;
    if (H5Lexists(file, prefix.c_str(), H5P_DEFAULT) <= 0) return Handle();
  }
  return Object(H5Oopen(file, path.c_str(), H5P_DEFAULT));
}

H5I_type_t ObjectType(hid_t file, const std::string& path) {
  Handle object = OpenObject(file, path);
  if (!object.valid()) return H5I_BADID;
  return H5Iget_type(object.get());
}

// Variable-length strings come back as char* that HDF5 allocated; this frees them.
void ReclaimVlen(hid_t memory_type, hid_t space, void* buffer) {
  H5Dvlen_reclaim(memory_type, space, H5P_DEFAULT, buffer);
}

// Copies fixed-length strings out of `buffer`, dropping the padding.
std::vector<std::string> UnpackFixedStrings(const std::vector<char>& buffer, size_t size,
                                            size_t count, H5T_str_t pad) {
  std::vector<std::string> out;
  out.reserve(count);
  for (size_t i = 0; i < count; ++i) {
    const char* begin = buffer.data() + i * size;
    size_t length = size;
    if (pad == H5T_STR_SPACEPAD) {
      while (length > 0 && begin[length - 1] == ' ') --length;
    } else {
      const void* nul = std::memchr(begin, '\0', size);
      if (nul != nullptr) length = static_cast<size_t>(static_cast<const char*>(nul) - begin);
    }
    out.emplace_back(begin, length);
  }
  return out;
}

}  // namespace

// ---- H5Writer -------------------------------------------------------------

H5Writer::H5Writer(std::string final_path, std::string temp_path, int64_t file_id)
    : final_path_(std::move(final_path)), temp_path_(std::move(temp_path)), file_id_(file_id) {}

H5Writer::H5Writer(H5Writer&& other) noexcept
    : final_path_(std::move(other.final_path_)),
      temp_path_(std::exchange(other.temp_path_, std::string())),
      file_id_(std::exchange(other.file_id_, -1)),
      committed_(other.committed_) {}

H5Writer& H5Writer::operator=(H5Writer&& other) noexcept {
  if (this != &other) {
    if (!committed_) Abandon();
    final_path_ = std::move(other.final_path_);
    temp_path_ = std::exchange(other.temp_path_, std::string());
    file_id_ = std::exchange(other.file_id_, -1);
    committed_ = other.committed_;
  }
  return *this;
}

H5Writer::~H5Writer() {
  if (!committed_) Abandon();
}

void H5Writer::Abandon() {
  if (file_id_ >= 0) {
    H5Fclose(file_id_);
    file_id_ = -1;
  }
  if (!temp_path_.empty()) {
    std::remove(temp_path_.c_str());
    temp_path_.clear();
  }
}

Error H5Writer::MakeError(const std::string& object_path, const std::string& message) const {
  Error error;
  error.file = final_path_;
  error.key = object_path;
  error.message = message;
  return error;
}

Status H5Writer::CheckOpen(const std::string& object_path) const {
  SilenceHdf5Errors();  // per thread in thread-safe HDF5 builds: repeat on every entry
  if (file_id_ < 0) {
    return MakeError(object_path, committed_ ? "file already committed" : "file is not open");
  }
  return Status::Ok();
}

Result<H5Writer> H5Writer::Create(const std::string& final_path) {
  SilenceHdf5Errors();
  const std::string temp_path = final_path + ".tmp." + std::to_string(::getpid());
  auto fail = [&](const std::string& message) -> Result<H5Writer> {
    Error error;
    error.file = final_path;
    error.message = message;
    return error;
  };
  // Root group: no time stamps (the file creation plist is a group creation plist).
  Handle fcpl = Plist(H5Pcreate(H5P_FILE_CREATE));
  if (!fcpl.valid() || H5Pset_obj_track_times(fcpl.get(), 0) < 0) {
    return fail("cannot set up the HDF5 file creation properties");
  }
  // Pin the on-disk format so the bytes do not change with the library version.
  Handle fapl = Plist(H5Pcreate(H5P_FILE_ACCESS));
  if (!fapl.valid() || H5Pset_libver_bounds(fapl.get(), H5F_LIBVER_V18, H5F_LIBVER_V18) < 0 ||
      H5Pset_fclose_degree(fapl.get(), H5F_CLOSE_STRONG) < 0) {
    return fail("cannot set up the HDF5 file access properties");
  }
  const hid_t file = H5Fcreate(temp_path.c_str(), H5F_ACC_TRUNC, fcpl.get(), fapl.get());
  if (file < 0) {
    // H5Fcreate may have created the file before failing to write its
    // superblock (disk full): leave nothing behind.
    std::remove(temp_path.c_str());
    return fail("cannot create " + temp_path + " (does the directory exist and is it writable?)");
  }
  return H5Writer(final_path, temp_path, file);
}

Status H5Writer::CreateGroup(const std::string& group_path) {
  if (Status s = CheckOpen(group_path); !s) return s;
  std::vector<std::string> parts;
  if (!SplitPath(group_path, &parts)) {
    return MakeError(group_path, "not an absolute HDF5 path");
  }
  Handle gcpl = Plist(H5Pcreate(H5P_GROUP_CREATE));
  if (!gcpl.valid() || H5Pset_obj_track_times(gcpl.get(), 0) < 0) {
    return MakeError(group_path, "cannot set up the group creation properties");
  }
  std::string prefix;
  for (const std::string& part : parts) {
    prefix += "/" + part;
    const htri_t exists = H5Lexists(file_id_, prefix.c_str(), H5P_DEFAULT);
    if (exists < 0) return MakeError(prefix, "cannot look up link");
    if (exists > 0) {
      if (ObjectType(file_id_, prefix) != H5I_GROUP) {
        return MakeError(prefix, "exists and is not a group");
      }
      continue;
    }
    const hid_t group =
        H5Gcreate2(file_id_, prefix.c_str(), H5P_DEFAULT, gcpl.get(), H5P_DEFAULT);
    if (group < 0) return MakeError(prefix, "cannot create group");
    H5Gclose(group);
  }
  return Status::Ok();
}

namespace {

// Dataset creation properties shared by every column: chunked, shuffle +
// deflate, no time stamps.
Handle ColumnCreationPlist(hsize_t rows) {
  Handle dcpl = Plist(H5Pcreate(H5P_DATASET_CREATE));
  if (!dcpl.valid()) return dcpl;
  const hsize_t chunk = std::max<hsize_t>(1, std::min(rows, kMaxChunkRows));
  if (H5Pset_chunk(dcpl.get(), 1, &chunk) < 0 || H5Pset_shuffle(dcpl.get()) < 0 ||
      H5Pset_deflate(dcpl.get(), kDeflateLevel) < 0 ||
      H5Pset_obj_track_times(dcpl.get(), 0) < 0) {
    return Handle();
  }
  return dcpl;
}

}  // namespace

template <typename T>
Status H5Writer::WriteNumericColumn(const std::string& group_path, const std::string& name,
                                    std::span<const T> values, const std::string& units) {
  const std::string path = JoinPath(group_path, name);
  if (Status s = CheckOpen(path); !s) return s;
  if (Status s = CreateGroup(group_path.empty() ? "/" : group_path); !s) return s;
  if (H5Lexists(file_id_, path.c_str(), H5P_DEFAULT) > 0) {
    return MakeError(path, "already exists");
  }
  const hsize_t rows = values.size();
  const hsize_t max_rows = H5S_UNLIMITED;  // unlimited so zero rows can be chunked
  Handle space = Space(H5Screate_simple(1, &rows, &max_rows));
  Handle dcpl = ColumnCreationPlist(rows);
  if (!space.valid() || !dcpl.valid()) return MakeError(path, "cannot set up the column");
  Handle dataset = Dset(H5Dcreate2(file_id_, path.c_str(), TypeTraits<T>::File(), space.get(),
                                   H5P_DEFAULT, dcpl.get(), H5P_DEFAULT));
  if (!dataset.valid()) return MakeError(path, "cannot create column");
  if (rows > 0 && H5Dwrite(dataset.get(), TypeTraits<T>::Memory(), H5S_ALL, H5S_ALL,
                           H5P_DEFAULT, values.data()) < 0) {
    return MakeError(path, "cannot write column");
  }
  dataset.Reset();
  return SetStringAttribute(path, "units", units);
}

Status H5Writer::WriteColumn(const std::string& group_path, const std::string& name,
                             std::span<const double> values, const std::string& units) {
  return WriteNumericColumn(group_path, name, values, units);
}
Status H5Writer::WriteColumn(const std::string& group_path, const std::string& name,
                             std::span<const float> values, const std::string& units) {
  return WriteNumericColumn(group_path, name, values, units);
}
Status H5Writer::WriteColumn(const std::string& group_path, const std::string& name,
                             std::span<const int64_t> values, const std::string& units) {
  return WriteNumericColumn(group_path, name, values, units);
}
Status H5Writer::WriteColumn(const std::string& group_path, const std::string& name,
                             std::span<const int32_t> values, const std::string& units) {
  return WriteNumericColumn(group_path, name, values, units);
}
Status H5Writer::WriteColumn(const std::string& group_path, const std::string& name,
                             std::span<const uint8_t> values, const std::string& units) {
  return WriteNumericColumn(group_path, name, values, units);
}

Status H5Writer::WriteColumn(const std::string& group_path, const std::string& name,
                             const std::vector<std::string>& values, const std::string& units) {
  const std::string path = JoinPath(group_path, name);
  if (Status s = CheckOpen(path); !s) return s;
  if (Status s = CreateGroup(group_path.empty() ? "/" : group_path); !s) return s;
  if (H5Lexists(file_id_, path.c_str(), H5P_DEFAULT) > 0) {
    return MakeError(path, "already exists");
  }
  const hsize_t rows = values.size();
  const hsize_t max_rows = H5S_UNLIMITED;
  Handle space = Space(H5Screate_simple(1, &rows, &max_rows));
  Handle dcpl = ColumnCreationPlist(rows);
  Handle type = VlenStringType();
  if (!space.valid() || !dcpl.valid() || !type.valid()) {
    return MakeError(path, "cannot set up the column");
  }
  Handle dataset = Dset(H5Dcreate2(file_id_, path.c_str(), type.get(), space.get(), H5P_DEFAULT,
                                   dcpl.get(), H5P_DEFAULT));
  if (!dataset.valid()) return MakeError(path, "cannot create column");
  std::vector<const char*> pointers;
  pointers.reserve(values.size());
  for (const std::string& value : values) pointers.push_back(value.c_str());
  if (rows > 0 && H5Dwrite(dataset.get(), type.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT,
                           pointers.data()) < 0) {
    return MakeError(path, "cannot write column");
  }
  dataset.Reset();
  return SetStringAttribute(path, "units", units);
}

Status H5Writer::WriteAttribute(const std::string& object_path, const std::string& name,
                                int64_t memory_type, int64_t file_type, const void* data,
                                int64_t count) {
  if (Status s = CheckOpen(object_path); !s) return s;
  Handle object = OpenObject(file_id_, object_path);
  if (!object.valid()) return MakeError(object_path, "no such group or dataset");
  const htri_t exists = H5Aexists(object.get(), name.c_str());
  if (exists < 0) return MakeError(object_path, "attribute " + name + ": cannot look up");
  if (exists > 0 && H5Adelete(object.get(), name.c_str()) < 0) {
    return MakeError(object_path, "attribute " + name + ": cannot replace");
  }
  Handle space;
  if (count < 0) {
    space = Space(H5Screate(H5S_SCALAR));
  } else {
    const hsize_t dims = static_cast<hsize_t>(count);
    space = Space(H5Screate_simple(1, &dims, nullptr));
  }
  if (!space.valid()) return MakeError(object_path, "attribute " + name + ": cannot set up");
  Handle attribute =
      Attr(H5Acreate2(object.get(), name.c_str(), file_type, space.get(), H5P_DEFAULT, H5P_DEFAULT));
  if (!attribute.valid()) return MakeError(object_path, "attribute " + name + ": cannot create");
  if (count != 0 && H5Awrite(attribute.get(), memory_type, data) < 0) {
    return MakeError(object_path, "attribute " + name + ": cannot write");
  }
  return Status::Ok();
}

Status H5Writer::SetStringAttribute(const std::string& object_path, const std::string& name,
                                    const std::string& value) {
  Handle type = VlenStringType();
  if (!type.valid()) return MakeError(object_path, "attribute " + name + ": cannot set up");
  const char* pointer = value.c_str();
  return WriteAttribute(object_path, name, type.get(), type.get(), &pointer, -1);
}

Status H5Writer::SetInt64Attribute(const std::string& object_path, const std::string& name,
                                   int64_t value) {
  return WriteAttribute(object_path, name, H5T_NATIVE_INT64, H5T_STD_I64LE, &value, -1);
}

Status H5Writer::SetUint64Attribute(const std::string& object_path, const std::string& name,
                                    uint64_t value) {
  return WriteAttribute(object_path, name, H5T_NATIVE_UINT64, H5T_STD_U64LE, &value, -1);
}

Status H5Writer::SetDoubleAttribute(const std::string& object_path, const std::string& name,
                                    double value) {
  return WriteAttribute(object_path, name, H5T_NATIVE_DOUBLE, H5T_IEEE_F64LE, &value, -1);
}

Status H5Writer::SetDoubleArrayAttribute(const std::string& object_path, const std::string& name,
                                         std::span<const double> values) {
  return WriteAttribute(object_path, name, H5T_NATIVE_DOUBLE, H5T_IEEE_F64LE, values.data(),
                        static_cast<int64_t>(values.size()));
}

Status H5Writer::SetInt64ArrayAttribute(const std::string& object_path, const std::string& name,
                                        std::span<const int64_t> values) {
  return WriteAttribute(object_path, name, H5T_NATIVE_INT64, H5T_STD_I64LE, values.data(),
                        static_cast<int64_t>(values.size()));
}

Status H5Writer::Commit() {
  if (Status s = CheckOpen("/"); !s) return s;
  const herr_t closed = H5Fclose(file_id_);
  file_id_ = -1;
  if (closed < 0) {
    // The message first: Abandon() clears temp_path_.
    Error error = MakeError("", "cannot close " + temp_path_ + " (disk full?)");
    Abandon();
    return error;
  }
  if (std::rename(temp_path_.c_str(), final_path_.c_str()) != 0) {
    const std::string reason = std::strerror(errno);
    Abandon();
    return MakeError("", "cannot rename the temporary file to the final name: " + reason);
  }
  committed_ = true;
  temp_path_.clear();
  return Status::Ok();
}

// ---- H5Reader -------------------------------------------------------------

H5Reader::H5Reader(std::string path, int64_t file_id)
    : path_(std::move(path)), file_id_(file_id) {}

H5Reader::H5Reader(H5Reader&& other) noexcept
    : path_(std::move(other.path_)), file_id_(std::exchange(other.file_id_, -1)) {}

H5Reader& H5Reader::operator=(H5Reader&& other) noexcept {
  if (this != &other) {
    if (file_id_ >= 0) H5Fclose(file_id_);
    path_ = std::move(other.path_);
    file_id_ = std::exchange(other.file_id_, -1);
  }
  return *this;
}

H5Reader::~H5Reader() {
  if (file_id_ >= 0) H5Fclose(file_id_);
}

Error H5Reader::MakeError(const std::string& object_path, const std::string& message) const {
  Error error;
  error.file = path_;
  error.key = object_path;
  error.message = message;
  return error;
}

Result<H5Reader> H5Reader::Open(const std::string& path) {
  SilenceHdf5Errors();
  auto fail = [&](const std::string& message) -> Result<H5Reader> {
    Error error;
    error.file = path;
    error.message = message;
    return error;
  };
  if (::access(path.c_str(), R_OK) != 0) return fail("cannot open: " + std::string(std::strerror(errno)));
  if (H5Fis_hdf5(path.c_str()) <= 0) return fail("not an HDF5 file");
  Handle fapl = Plist(H5Pcreate(H5P_FILE_ACCESS));
  if (!fapl.valid() || H5Pset_fclose_degree(fapl.get(), H5F_CLOSE_STRONG) < 0) {
    return fail("cannot set up the HDF5 file access properties");
  }
  const hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDONLY, fapl.get());
  if (file < 0) return fail("cannot open as HDF5 (corrupt or truncated file?)");
  return H5Reader(path, file);
}

bool H5Reader::HasGroup(const std::string& path) const {
  return file_id_ >= 0 && ObjectType(file_id_, path) == H5I_GROUP;
}

bool H5Reader::HasDataset(const std::string& path) const {
  return file_id_ >= 0 && ObjectType(file_id_, path) == H5I_DATASET;
}

bool H5Reader::HasAttribute(const std::string& object_path, const std::string& name) const {
  if (file_id_ < 0) return false;
  Handle object = OpenObject(file_id_, object_path);
  return object.valid() && H5Aexists(object.get(), name.c_str()) > 0;
}

Result<std::vector<std::string>> H5Reader::ListChildren(const std::string& group_path) const {
  if (!HasGroup(group_path)) return MakeError(group_path, "missing group");
  Handle group = Object(H5Oopen(file_id_, group_path.c_str(), H5P_DEFAULT));
  H5G_info_t info;
  if (!group.valid() || H5Gget_info(group.get(), &info) < 0) {
    return MakeError(group_path, "cannot read group");
  }
  std::vector<std::string> names;
  for (hsize_t i = 0; i < info.nlinks; ++i) {
    const ssize_t length = H5Lget_name_by_idx(group.get(), ".", H5_INDEX_NAME, H5_ITER_INC, i,
                                              nullptr, 0, H5P_DEFAULT);
    if (length < 0) return MakeError(group_path, "cannot read link names");
    std::string name(static_cast<size_t>(length) + 1, '\0');
    if (H5Lget_name_by_idx(group.get(), ".", H5_INDEX_NAME, H5_ITER_INC, i, name.data(),
                           name.size(), H5P_DEFAULT) < 0) {
      return MakeError(group_path, "cannot read link names");
    }
    name.resize(static_cast<size_t>(length));
    names.push_back(std::move(name));
  }
  return names;
}

namespace {

// An open 1-D dataset after the shape check, or the error that says why not.
struct OpenedColumn {
  Handle dataset;
  Handle space;
  Handle type;
  hsize_t rows = 0;
};

template <typename T>
struct ColumnName {
  static std::string Get() { return TypeTraits<T>::Name(); }
};
template <>
struct ColumnName<std::string> {
  static std::string Get() { return "string"; }
};

template <typename T>
bool ColumnMatches(hid_t type) {
  if constexpr (std::is_same_v<T, std::string>) {
    return H5Tget_class(type) == H5T_STRING;
  } else {
    return Matches<T>(type);
  }
}

// Opens `path` and checks that it is a 1-D dataset whose type satisfies
// `matches`; `expected` is the dtype name used in messages.
Result<OpenedColumn> OpenColumn(const H5Reader& reader, hid_t file, const std::string& path,
                                const std::string& expected, bool (*matches)(hid_t)) {
  const std::string want = "expected a 1-D " + expected + " column";
  const H5I_type_t kind = ObjectType(file, path);
  if (kind == H5I_BADID) return reader.MakeError(path, "missing (" + want + ")");
  if (kind != H5I_DATASET) return reader.MakeError(path, want + ", got a group");
  OpenedColumn column;
  column.dataset = Dset(H5Dopen2(file, path.c_str(), H5P_DEFAULT));
  if (!column.dataset.valid()) return reader.MakeError(path, "cannot open dataset");
  column.space = Space(H5Dget_space(column.dataset.get()));
  column.type = Type(H5Dget_type(column.dataset.get()));
  if (!column.space.valid() || !column.type.valid()) {
    return reader.MakeError(path, "cannot read the dataset's shape or type");
  }
  const int rank = H5Sget_simple_extent_ndims(column.space.get());
  if (rank < 0) return reader.MakeError(path, "cannot read the dataset's shape");
  const std::string got = DescribeType(column.type.get());
  if (rank != 1) {
    return reader.MakeError(path, want + ", got " + std::to_string(rank) + "-D " + got);
  }
  if (!matches(column.type.get())) return reader.MakeError(path, want + ", got " + got);
  if (H5Sget_simple_extent_dims(column.space.get(), &column.rows, nullptr) < 0) {
    return reader.MakeError(path, "cannot read the dataset's shape");
  }
  return column;
}

bool AnyType(hid_t) { return true; }

}  // namespace

Result<int64_t> H5Reader::ColumnLength(const std::string& path) const {
  Result<OpenedColumn> column = OpenColumn(*this, file_id_, path, "any-type", AnyType);
  if (!column) return column.error();
  return static_cast<int64_t>(column->rows);
}

template <typename T>
Result<std::vector<T>> H5Reader::ReadColumn(const std::string& path) const {
  Result<OpenedColumn> opened =
      OpenColumn(*this, file_id_, path, ColumnName<T>::Get(), ColumnMatches<T>);
  if (!opened) return opened.error();
  OpenedColumn& column = opened.value();
  const size_t rows = static_cast<size_t>(column.rows);
  std::vector<T> out;
  try {
    if constexpr (std::is_same_v<T, std::string>) {
      const hid_t file_type = column.type.get();
      const htri_t variable = H5Tis_variable_str(file_type);
      if (variable < 0) return MakeError(path, "cannot read the string type");
      if (rows == 0) return out;
      if (variable > 0) {
        Handle memory_type = Type(H5Tcopy(H5T_C_S1));
        if (!memory_type.valid() || H5Tset_size(memory_type.get(), H5T_VARIABLE) < 0 ||
            H5Tset_cset(memory_type.get(), H5Tget_cset(file_type)) < 0) {
          return MakeError(path, "cannot set up the string type");
        }
        std::vector<char*> pointers(rows, nullptr);
        if (H5Dread(column.dataset.get(), memory_type.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT,
                    pointers.data()) < 0) {
          // A read that failed part-way may have allocated some strings.
          ReclaimVlen(memory_type.get(), column.space.get(), pointers.data());
          return MakeError(path, "cannot read data (corrupt file?)");
        }
        out.reserve(rows);
        for (char* pointer : pointers) out.emplace_back(pointer == nullptr ? "" : pointer);
        ReclaimVlen(memory_type.get(), column.space.get(), pointers.data());
      } else {
        const size_t size = H5Tget_size(file_type);
        if (size == 0) return MakeError(path, "string type of size 0");
        Handle memory_type = Type(H5Tcopy(file_type));
        std::vector<char> buffer(rows * size);
        if (!memory_type.valid() ||
            H5Dread(column.dataset.get(), memory_type.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT,
                    buffer.data()) < 0) {
          return MakeError(path, "cannot read data (corrupt file?)");
        }
        out = UnpackFixedStrings(buffer, size, rows, H5Tget_strpad(file_type));
      }
    } else {
      out.resize(rows);
      if (rows > 0 && H5Dread(column.dataset.get(), TypeTraits<T>::Memory(), H5S_ALL, H5S_ALL,
                              H5P_DEFAULT, out.data()) < 0) {
        return MakeError(path, "cannot read data (corrupt file?)");
      }
    }
  } catch (const std::bad_alloc&) {
    return MakeError(path, "too many rows to hold in memory (" + std::to_string(rows) + ")");
  } catch (const std::length_error&) {
    return MakeError(path, "too many rows to hold in memory (" + std::to_string(rows) + ")");
  }
  return out;
}

template Result<std::vector<double>> H5Reader::ReadColumn<double>(const std::string&) const;
template Result<std::vector<float>> H5Reader::ReadColumn<float>(const std::string&) const;
template Result<std::vector<int64_t>> H5Reader::ReadColumn<int64_t>(const std::string&) const;
template Result<std::vector<int32_t>> H5Reader::ReadColumn<int32_t>(const std::string&) const;
template Result<std::vector<uint8_t>> H5Reader::ReadColumn<uint8_t>(const std::string&) const;
template Result<std::vector<std::string>> H5Reader::ReadColumn<std::string>(
    const std::string&) const;

namespace {

// An open attribute with its type and element count, after the shape check.
struct OpenedAttribute {
  Handle attribute;
  Handle space;
  Handle type;
  hsize_t count = 0;
};

// `array`: 1-D (or empty) expected; otherwise a scalar (or one element).
Result<OpenedAttribute> OpenAttribute(const H5Reader& reader, hid_t file,
                                      const std::string& object_path, const std::string& name,
                                      const std::string& expected, bool (*matches)(hid_t),
                                      bool array) {
  Handle object = OpenObject(file, object_path);
  if (!object.valid()) return reader.MakeError(object_path, "missing");
  const htri_t exists = H5Aexists(object.get(), name.c_str());
  if (exists < 0) return reader.MakeError(object_path, "attribute " + name + ": cannot look up");
  if (exists == 0) return reader.MakeError(object_path, "missing attribute " + name);
  OpenedAttribute opened;
  opened.attribute = Attr(H5Aopen(object.get(), name.c_str(), H5P_DEFAULT));
  if (!opened.attribute.valid()) {
    return reader.MakeError(object_path, "attribute " + name + ": cannot open");
  }
  opened.space = Space(H5Aget_space(opened.attribute.get()));
  opened.type = Type(H5Aget_type(opened.attribute.get()));
  if (!opened.space.valid() || !opened.type.valid()) {
    return reader.MakeError(object_path, "attribute " + name + ": cannot read its shape or type");
  }
  const std::string want = array ? "a 1-D " + expected + " array" : expected;
  const std::string got = DescribeType(opened.type.get());
  const H5S_class_t space_class = H5Sget_simple_extent_type(opened.space.get());
  const int rank = H5Sget_simple_extent_ndims(opened.space.get());
  const hssize_t points = H5Sget_simple_extent_npoints(opened.space.get());
  if (rank < 0 || points < 0) {
    return reader.MakeError(object_path, "attribute " + name + ": cannot read its shape");
  }
  const bool shape_ok = array ? (space_class == H5S_NULL || rank == 1)
                              : (space_class == H5S_SCALAR || (rank == 1 && points == 1));
  if (!shape_ok) {
    const std::string shape =
        space_class == H5S_SCALAR ? "scalar " : std::to_string(rank) + "-D ";
    return reader.MakeError(object_path,
                            "attribute " + name + ": expected " + want + ", got " + shape + got);
  }
  if (!matches(opened.type.get())) {
    return reader.MakeError(object_path, "attribute " + name + ": expected " + want + ", got " + got);
  }
  opened.count = space_class == H5S_NULL ? 0 : static_cast<hsize_t>(points);
  return opened;
}

bool IsString(hid_t type) { return H5Tget_class(type) == H5T_STRING; }

template <typename T>
Result<std::vector<T>> ReadNumericAttribute(const H5Reader& reader, hid_t file,
                                            const std::string& object_path,
                                            const std::string& name, bool array) {
  Result<OpenedAttribute> opened = OpenAttribute(reader, file, object_path, name,
                                                 TypeTraits<T>::Name(), Matches<T>, array);
  if (!opened) return opened.error();
  std::vector<T> values;
  try {
    values.resize(static_cast<size_t>(opened->count));
  } catch (const std::exception&) {
    return reader.MakeError(object_path, "attribute " + name + ": too large");
  }
  if (!values.empty() &&
      H5Aread(opened->attribute.get(), TypeTraits<T>::Memory(), values.data()) < 0) {
    return reader.MakeError(object_path, "attribute " + name + ": cannot read");
  }
  return values;
}

// The one value of a scalar numeric attribute.
template <typename T>
Result<T> ReadScalarAttribute(const H5Reader& reader, hid_t file, const std::string& object_path,
                              const std::string& name) {
  Result<std::vector<T>> values = ReadNumericAttribute<T>(reader, file, object_path, name, false);
  if (!values) return values.error();
  return values->front();
}

}  // namespace

Result<std::string> H5Reader::ReadStringAttribute(const std::string& object_path,
                                                  const std::string& name) const {
  Result<OpenedAttribute> opened =
      OpenAttribute(*this, file_id_, object_path, name, "string", IsString, false);
  if (!opened) return opened.error();
  const hid_t file_type = opened->type.get();
  const htri_t variable = H5Tis_variable_str(file_type);
  if (variable < 0) return MakeError(object_path, "attribute " + name + ": cannot read");
  if (variable > 0) {
    Handle memory_type = Type(H5Tcopy(H5T_C_S1));
    char* pointer = nullptr;
    if (!memory_type.valid() || H5Tset_size(memory_type.get(), H5T_VARIABLE) < 0 ||
        H5Tset_cset(memory_type.get(), H5Tget_cset(file_type)) < 0 ||
        H5Aread(opened->attribute.get(), memory_type.get(), &pointer) < 0) {
      if (pointer != nullptr) ReclaimVlen(memory_type.get(), opened->space.get(), &pointer);
      return MakeError(object_path, "attribute " + name + ": cannot read");
    }
    std::string value = pointer == nullptr ? "" : pointer;
    ReclaimVlen(memory_type.get(), opened->space.get(), &pointer);
    return value;
  }
  const size_t size = H5Tget_size(file_type);
  if (size == 0) return MakeError(object_path, "attribute " + name + ": string of size 0");
  Handle memory_type = Type(H5Tcopy(file_type));
  std::vector<char> buffer(size);
  if (!memory_type.valid() ||
      H5Aread(opened->attribute.get(), memory_type.get(), buffer.data()) < 0) {
    return MakeError(object_path, "attribute " + name + ": cannot read");
  }
  return UnpackFixedStrings(buffer, size, 1, H5Tget_strpad(file_type)).front();
}

Result<int64_t> H5Reader::ReadInt64Attribute(const std::string& object_path,
                                             const std::string& name) const {
  return ReadScalarAttribute<int64_t>(*this, file_id_, object_path, name);
}

Result<uint64_t> H5Reader::ReadUint64Attribute(const std::string& object_path,
                                               const std::string& name) const {
  return ReadScalarAttribute<uint64_t>(*this, file_id_, object_path, name);
}

Result<double> H5Reader::ReadDoubleAttribute(const std::string& object_path,
                                             const std::string& name) const {
  return ReadScalarAttribute<double>(*this, file_id_, object_path, name);
}

Result<std::vector<double>> H5Reader::ReadDoubleArrayAttribute(const std::string& object_path,
                                                               const std::string& name) const {
  return ReadNumericAttribute<double>(*this, file_id_, object_path, name, true);
}

Result<std::vector<int64_t>> H5Reader::ReadInt64ArrayAttribute(const std::string& object_path,
                                                               const std::string& name) const {
  return ReadNumericAttribute<int64_t>(*this, file_id_, object_path, name, true);
}

}  // namespace peeploc::io
