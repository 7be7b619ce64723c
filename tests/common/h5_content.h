// The content of an HDF5 file as canonical text, provenance left out: for
// tests that compare two files whose provenance differs by design (another
// output path, --resume, a merge of shards; docs/hdf5-schema.md,
// "Provenance"), where comparing bytes would compare the command lines.
//
// Every group and dataset by path (in name order), every attribute (name
// order) and every dataset's dtype, shape and values, except the attributes
// software_version, git_commit and command_line, and the "provenance" member
// at the end of a results file's run_json. Needs the HDF5 C API (link
// HDF5::HDF5).
#pragma once

#include <hdf5.h>

#include <string>
#include <vector>

namespace peeploc::testing {
namespace h5_content_internal {

inline bool IsProvenanceAttribute(const std::string& name) {
  return name == "software_version" || name == "git_commit" || name == "command_line";
}

// The values of an attribute (is_attribute) or dataset `id` of file type
// `type` and `points` elements, as bytes; strings as their text, each ended by
// a NUL.
inline std::string ReadValues(hid_t id, bool is_attribute, hid_t type, hssize_t points) {
  std::string out;
  if (H5Tget_class(type) == H5T_STRING) {
    const hid_t mem = H5Tcopy(H5T_C_S1);
    if (H5Tis_variable_str(type) > 0) {
      H5Tset_size(mem, H5T_VARIABLE);
      H5Tset_cset(mem, H5Tget_cset(type));
      std::vector<char*> strings(static_cast<size_t>(points), nullptr);
      const herr_t read = is_attribute ? H5Aread(id, mem, strings.data())
                                       : H5Dread(id, mem, H5S_ALL, H5S_ALL, H5P_DEFAULT, strings.data());
      if (read < 0) out = "<unreadable>";
      for (char* s : strings) {
        out += s != nullptr ? s : "<null>";
        out += '\0';
        if (s != nullptr) H5free_memory(s);
      }
    } else {
      const size_t size = H5Tget_size(type);
      H5Tset_size(mem, size);
      std::string buffer(size * static_cast<size_t>(points), '\0');
      const herr_t read = is_attribute ? H5Aread(id, mem, buffer.data())
                                       : H5Dread(id, mem, H5S_ALL, H5S_ALL, H5P_DEFAULT, buffer.data());
      out = read < 0 ? "<unreadable>" : buffer;
    }
    H5Tclose(mem);
    return out;
  }
  const hid_t mem = H5Tget_native_type(type, H5T_DIR_ASCEND);
  std::string buffer(H5Tget_size(mem) * static_cast<size_t>(points), '\0');
  const herr_t read = is_attribute ? H5Aread(id, mem, buffer.data())
                                   : H5Dread(id, mem, H5S_ALL, H5S_ALL, H5P_DEFAULT, buffer.data());
  H5Tclose(mem);
  return read < 0 ? "<unreadable>" : buffer;
}

// "class size sign, shape" of a type and space, so that a retyped column differs.
inline std::string Describe(hid_t type, hid_t space) {
  std::string out = std::to_string(static_cast<int>(H5Tget_class(type))) + "/" +
                    std::to_string(H5Tget_size(type)) + "/" +
                    std::to_string(static_cast<int>(H5Tget_sign(type))) + " [";
  const int rank = H5Sget_simple_extent_ndims(space);
  std::vector<hsize_t> dims(static_cast<size_t>(rank > 0 ? rank : 0));
  if (rank > 0) H5Sget_simple_extent_dims(space, dims.data(), nullptr);
  for (hsize_t d : dims) out += std::to_string(d) + ",";
  return out + "]";
}

inline herr_t AddAttribute(hid_t object, const char* name, const H5A_info_t*, void* data) {
  std::string& out = *static_cast<std::string*>(data);
  const std::string n = name;
  if (IsProvenanceAttribute(n)) return 0;
  const hid_t attribute = H5Aopen(object, name, H5P_DEFAULT);
  const hid_t type = H5Aget_type(attribute);
  const hid_t space = H5Aget_space(attribute);
  std::string value = ReadValues(attribute, true, type, H5Sget_simple_extent_npoints(space));
  if (n == "run_json") {
    const size_t at = value.find(",\n  \"provenance\": {");
    if (at != std::string::npos) value.erase(at);
  }
  out += "  @" + n + " " + Describe(type, space) + " = " + value + "\n";
  H5Sclose(space);
  H5Tclose(type);
  H5Aclose(attribute);
  return 0;
}

inline herr_t AddObject(hid_t root, const char* name, const H5O_info_t* info, void* data) {
  std::string& out = *static_cast<std::string*>(data);
  const hid_t object = H5Oopen(root, name, H5P_DEFAULT);
  out += std::string(name) + (info->type == H5O_TYPE_GROUP ? " group" : " dataset");
  if (info->type == H5O_TYPE_DATASET) {
    const hid_t type = H5Dget_type(object);
    const hid_t space = H5Dget_space(object);
    out += " " + Describe(type, space) + " = " +
           ReadValues(object, false, type, H5Sget_simple_extent_npoints(space));
    H5Sclose(space);
    H5Tclose(type);
  }
  out += "\n";
  hsize_t index = 0;
  H5Aiterate2(object, H5_INDEX_NAME, H5_ITER_INC, &index, AddAttribute, data);
  H5Oclose(object);
  return 0;
}

}  // namespace h5_content_internal

// The file's content without provenance; "<cannot open PATH>" if it is not an
// HDF5 file.
inline std::string H5ContentButProvenance(const std::string& path) {
  const hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (file < 0) return "<cannot open " + path + ">";
  std::string out;
  H5Ovisit(file, H5_INDEX_NAME, H5_ITER_INC, h5_content_internal::AddObject, &out);
  H5Fclose(file);
  return out;
}

}  // namespace peeploc::testing
