#include "peeploc/io/provenance.h"

#include <array>
#include <utility>

namespace peeploc::io {
namespace {

// The attributes in the order they are written.
std::array<std::pair<const char*, std::string Provenance::*>, 3> Fields() {
  return {{{"software_version", &Provenance::software_version},
           {"git_commit", &Provenance::git_commit},
           {"command_line", &Provenance::command_line}}};
}

}  // namespace

Status WriteProvenance(H5Writer& w, const std::string& object_path, const Provenance& provenance) {
  for (const auto& [name, member] : Fields()) {
    if (Status s = w.SetStringAttribute(object_path, name, provenance.*member); !s.ok()) return s;
  }
  return Status::Ok();
}

Result<Provenance> ReadProvenance(const H5Reader& r, const std::string& object_path) {
  Provenance out;
  int present = 0;
  for (const auto& [name, member] : Fields()) present += r.HasAttribute(object_path, name) ? 1 : 0;
  if (present == 0) return out;  // written before provenance existed
  for (const auto& [name, member] : Fields()) {
    auto value = r.ReadStringAttribute(object_path, name);
    if (!value.ok()) return value.error();
    out.*member = std::move(value).value();
  }
  return out;
}

}  // namespace peeploc::io
