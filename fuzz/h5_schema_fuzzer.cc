// libFuzzer target: our HDF5 schema layer (io::ReadDataset / ReadDatasetFrom),
// not libhdf5's byte parser. The fuzz input is decoded into a list of edits
// applied with the HDF5 C API to a valid small dataset file written by
// io::WriteDataset; the edited file is structurally valid HDF5 with missing,
// extra, mistyped, mis-shaped, resized or rewritten datasets and attributes,
// dangling links and other schema versions. io::ReadDataset must then return an
// Error naming the file, or a Dataset that passes io::ValidateDataset (the
// checks the writer applies): never a crash, a hang or an exception.
//
// Edit encoding: a sequence of records [op, target, a, b, payload...]; `target`
// indexes the objects of the valid file (groups and datasets, in visit order)
// or, for attribute ops, the attributes.
#include <hdf5.h>
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "../tests/common/small_dataset.h"
#include "peeploc/io/dataset_io.h"

namespace {

struct Base {
  std::string path;                 // the valid file
  std::vector<std::string> objects;  // absolute paths of groups and datasets
  std::vector<std::pair<std::string, std::string>> attributes;  // (object, name)
  std::vector<char> bytes;
};

herr_t VisitObject(hid_t, const char* name, const H5O_info_t*, void* data) {
  auto* base = static_cast<Base*>(data);
  // Appended rather than `"/" + std::string(name)`: GCC 12 warns (-Wrestrict, a known false positive of
  // operator+(const char*, string&&)) on the latter.
  std::string path = "/";
  if (std::string_view(name) != ".") path.append(name);
  base->objects.push_back(path);
  return 0;
}

herr_t VisitAttribute(hid_t, const char* name, const H5A_info_t*, void* data) {
  auto* out = static_cast<std::vector<std::string>*>(data);
  out->push_back(name);
  return 0;
}

std::filesystem::path& TempDir() {
  static std::filesystem::path dir;
  return dir;
}

void RemoveTempDir() {
  std::error_code ec;
  std::filesystem::remove_all(TempDir(), ec);
}

const Base& GetBase() {
  static const Base base = [] {
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    Base b;
    const auto dir = std::filesystem::temp_directory_path() /
                     ("peeploc_h5_fuzz_" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir);
    TempDir() = dir;
    std::atexit(RemoveTempDir);
    b.path = (dir / "base.h5").string();
    if (!peeploc::io::WriteDataset(peeploc::testing::MakeSmallDataset(true), b.path).ok()) {
      __builtin_trap();
    }
    hid_t file = H5Fopen(b.path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    H5Ovisit2(file, H5_INDEX_NAME, H5_ITER_NATIVE, VisitObject, &b, H5O_INFO_BASIC);
    for (const std::string& object : b.objects) {
      std::vector<std::string> names;
      H5Aiterate_by_name(file, object.c_str(), H5_INDEX_NAME, H5_ITER_NATIVE, nullptr,
                         VisitAttribute, &names, H5P_DEFAULT);
      for (const std::string& n : names) b.attributes.emplace_back(object, n);
    }
    H5Fclose(file);
    FILE* f = std::fopen(b.path.c_str(), "rb");
    char buf[4096];
    size_t n;
    while ((n = std::fread(buf, 1, sizeof buf, f)) > 0) b.bytes.insert(b.bytes.end(), buf, buf + n);
    std::fclose(f);
    return b;
  }();
  return base;
}

class Input {
 public:
  Input(const uint8_t* data, size_t size) : data_(data), size_(size) {}
  bool empty() const { return pos_ >= size_; }
  uint8_t Byte() { return pos_ < size_ ? data_[pos_++] : 0; }
  int64_t Int64() {
    uint64_t v = 0;
    for (int i = 0; i < 8; ++i) v |= static_cast<uint64_t>(Byte()) << (8 * i);
    return static_cast<int64_t>(v);
  }
  std::string String(size_t max_len) {
    const size_t n = Byte() % (max_len + 1);
    std::string s;
    for (size_t i = 0; i < n; ++i) s.push_back(static_cast<char>(Byte()));
    return s;
  }

 private:
  const uint8_t* data_;
  size_t size_;
  size_t pos_ = 0;
};

// One of the file types the schema might meet (including ones it never uses).
hid_t PickType(uint8_t k, bool* is_string) {
  *is_string = false;
  switch (k % 10) {
    case 0: return H5T_STD_I8LE;
    case 1: return H5T_STD_U8LE;
    case 2: return H5T_STD_I16LE;
    case 3: return H5T_STD_I32LE;
    case 4: return H5T_STD_U32LE;
    case 5: return H5T_STD_I64LE;
    case 6: return H5T_STD_U64LE;
    case 7: return H5T_IEEE_F32LE;
    case 8: return H5T_IEEE_F64LE;
    default: *is_string = true; return -1;
  }
}

// Creates dataset `path` (its parent must exist) of a type picked from `in`,
// rank 0, 1 or 2 and a small size, filled from the input's bytes.
void CreateDataset(hid_t file, const std::string& path, Input& in) {
  bool is_string = false;
  hid_t type = PickType(in.Byte(), &is_string);
  const uint8_t shape = in.Byte();
  const int rank = shape % 5 == 0 ? 0 : (shape % 5 == 1 ? 2 : 1);
  hsize_t dims[2] = {static_cast<hsize_t>(in.Byte() % 9), static_cast<hsize_t>(1 + in.Byte() % 3)};
  hid_t space = rank == 0 ? H5Screate(H5S_SCALAR) : H5Screate_simple(rank, dims, nullptr);
  const hsize_t count = rank == 0 ? 1 : (rank == 1 ? dims[0] : dims[0] * dims[1]);
  hid_t owned_type = -1;
  if (is_string) {
    owned_type = H5Tcopy(H5T_C_S1);
    if (in.Byte() & 1) {
      H5Tset_size(owned_type, H5T_VARIABLE);
    } else {
      H5Tset_size(owned_type, 1 + in.Byte() % 20);
    }
    H5Tset_cset(owned_type, H5T_CSET_UTF8);
    type = owned_type;
  }
  hid_t ds = H5Dcreate2(file, path.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  if (ds >= 0) {
    if (is_string && H5Tis_variable_str(type) > 0) {
      std::vector<std::string> storage(count);
      std::vector<const char*> ptrs(count);
      for (hsize_t i = 0; i < count; ++i) {
        storage[i] = in.String(24);
        ptrs[i] = storage[i].c_str();
      }
      if (count > 0) H5Dwrite(ds, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, ptrs.data());
    } else {
      const size_t elem = H5Tget_size(type);
      std::vector<uint8_t> buf(count * elem);
      for (auto& b : buf) b = in.Byte();
      if (count > 0) H5Dwrite(ds, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf.data());
    }
    // Sometimes a units attribute, sometimes not.
    if (in.Byte() & 1) {
      hid_t st = H5Tcopy(H5T_C_S1);
      H5Tset_size(st, H5T_VARIABLE);
      hid_t sspace = H5Screate(H5S_SCALAR);
      hid_t attr = H5Acreate2(ds, "units", st, sspace, H5P_DEFAULT, H5P_DEFAULT);
      const std::string u = in.String(4);
      const char* p = u.c_str();
      H5Awrite(attr, st, &p);
      H5Aclose(attr);
      H5Sclose(sspace);
      H5Tclose(st);
    }
    H5Dclose(ds);
  }
  if (owned_type >= 0) H5Tclose(owned_type);
  H5Sclose(space);
}

void CreateAttribute(hid_t file, const std::string& object, const std::string& name, Input& in) {
  H5Adelete_by_name(file, object.c_str(), name.c_str(), H5P_DEFAULT);
  bool is_string = false;
  hid_t type = PickType(in.Byte(), &is_string);
  const uint8_t shape = in.Byte();
  hsize_t dims[1] = {static_cast<hsize_t>(shape % 6)};
  hid_t space = shape & 0x80 ? H5Screate_simple(1, dims, nullptr) : H5Screate(H5S_SCALAR);
  const hsize_t count = shape & 0x80 ? dims[0] : 1;
  hid_t owned = -1;
  if (is_string) {
    owned = H5Tcopy(H5T_C_S1);
    H5Tset_size(owned, H5T_VARIABLE);
    type = owned;
  }
  hid_t attr = H5Acreate_by_name(file, object.c_str(), name.c_str(), type, space, H5P_DEFAULT,
                                 H5P_DEFAULT, H5P_DEFAULT);
  if (attr >= 0) {
    if (is_string) {
      std::vector<std::string> storage(count);
      std::vector<const char*> ptrs(count);
      for (hsize_t i = 0; i < count; ++i) {
        storage[i] = in.String(24);
        ptrs[i] = storage[i].c_str();
      }
      if (count > 0) H5Awrite(attr, type, ptrs.data());
    } else {
      std::vector<uint8_t> buf(count * H5Tget_size(type));
      for (auto& b : buf) b = in.Byte();
      if (count > 0) H5Awrite(attr, type, buf.data());
    }
    H5Aclose(attr);
  }
  if (owned >= 0) H5Tclose(owned);
  H5Sclose(space);
}

void ApplyEdits(hid_t file, const Base& base, Input& in) {
  for (int edits = 0; edits < 16 && !in.empty(); ++edits) {
    const uint8_t op = in.Byte();
    const std::string& object = base.objects[in.Byte() % base.objects.size()];
    switch (op % 9) {
      case 0:  // remove an object
        if (object != "/") H5Ldelete(file, object.c_str(), H5P_DEFAULT);
        break;
      case 1:  // replace an object by a dataset of another type/shape/size
        if (object != "/") {
          H5Ldelete(file, object.c_str(), H5P_DEFAULT);
          CreateDataset(file, object, in);
        }
        break;
      case 2: {  // an extra dataset in some group
        const std::string name = object == "/" ? "/x" + in.String(6) : object + "_x" + in.String(6);
        CreateDataset(file, name, in);
        break;
      }
      case 3: {  // an extra group
        H5Gclose(H5Gcreate2(file, (object == "/" ? "/g" : object + "_g").c_str(), H5P_DEFAULT,
                            H5P_DEFAULT, H5P_DEFAULT));
        break;
      }
      case 4: {  // remove an attribute
        if (base.attributes.empty()) break;
        const auto& [obj, name] = base.attributes[in.Byte() % base.attributes.size()];
        H5Adelete_by_name(file, obj.c_str(), name.c_str(), H5P_DEFAULT);
        break;
      }
      case 5: {  // retype / reshape / rewrite an attribute (schema_version among them)
        if (base.attributes.empty()) break;
        const auto& [obj, name] = base.attributes[in.Byte() % base.attributes.size()];
        CreateAttribute(file, obj, name, in);
        break;
      }
      case 6: {  // replace an object by a soft link (dangling, or to another object)
        if (object == "/") break;
        H5Ldelete(file, object.c_str(), H5P_DEFAULT);
        const uint8_t k = in.Byte();
        const std::string target =
            k & 1 ? "/nowhere" : base.objects[k % base.objects.size()];
        H5Lcreate_soft(target.c_str(), file, object.c_str(), H5P_DEFAULT, H5P_DEFAULT);
        break;
      }
      case 7: {  // an extra attribute on some object
        CreateAttribute(file, object, "extra_" + in.String(4), in);
        break;
      }
      default: {  // schema_version = any int64
        if (!in.empty()) {
          H5Adelete_by_name(file, "/meta", "schema_version", H5P_DEFAULT);
          const int64_t v = in.Byte() & 1 ? in.Int64() : static_cast<int8_t>(in.Byte());
          hid_t space = H5Screate(H5S_SCALAR);
          hid_t attr = H5Acreate_by_name(file, "/meta", "schema_version", H5T_STD_I64LE, space,
                                         H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
          if (attr >= 0) {
            H5Awrite(attr, H5T_NATIVE_INT64, &v);
            H5Aclose(attr);
          }
          H5Sclose(space);
        }
        break;
      }
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const Base& base = GetBase();
  const std::string path = base.path + ".case.h5";
  {
    FILE* f = std::fopen(path.c_str(), "wb");
    std::fwrite(base.bytes.data(), 1, base.bytes.size(), f);
    std::fclose(f);
  }
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  if (file < 0) __builtin_trap();
  Input in(data, size);
  ApplyEdits(file, base, in);
  H5Fclose(file);

  auto read = peeploc::io::ReadDataset(path);
  if (read.ok()) {
    // Whatever it accepted must be a dataset we would write.
    if (!peeploc::io::ValidateDataset(read.value(), path).ok()) __builtin_trap();
  } else if (read.error().file.empty() && read.error().message.find(path) == std::string::npos) {
    __builtin_trap();  // an error that does not name the file
  }
  return 0;
}
