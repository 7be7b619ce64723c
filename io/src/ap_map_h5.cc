#include "peeploc/io/ap_map_h5.h"

#include <cstdint>
#include <variant>

#include "peeploc/core/ap_map_fields.h"

namespace peeploc::io {

std::string FitStatusCodeNames() {
  std::string out;
  for (int code = 0; code < kFitStatusCount; ++code) {
    if (code > 0) out += ",";
    out += std::to_string(code) + "=" + ToString(static_cast<FitStatus>(code));
  }
  return out;
}

Status WriteApMapColumns(H5Writer& w, const std::string& group, std::span<const MappedAp> aps) {
  const size_t n = aps.size();
  for (const ApMapField& f : ApMapFields()) {
    Status s = Status::Ok();
    switch (f.type) {
      case MapFieldType::kReal: {
        std::vector<double> v(n);
        for (size_t i = 0; i < n; ++i) v[i] = std::get<double>(f.get(aps[i]));
        s = w.WriteColumn(group, f.name, std::span<const double>(v), f.unit);
        break;
      }
      case MapFieldType::kInteger: {
        std::vector<int32_t> v(n);
        for (size_t i = 0; i < n; ++i) v[i] = static_cast<int32_t>(std::get<int64_t>(f.get(aps[i])));
        s = w.WriteColumn(group, f.name, std::span<const int32_t>(v), f.unit);
        break;
      }
      case MapFieldType::kText: {
        std::vector<std::string> v(n);
        for (size_t i = 0; i < n; ++i) v[i] = std::get<std::string>(f.get(aps[i]));
        s = w.WriteColumn(group, f.name, v, f.unit);
        break;
      }
      case MapFieldType::kStatus: {
        std::vector<uint8_t> code(n);
        std::vector<std::string> name(n);
        for (size_t i = 0; i < n; ++i) {
          code[i] = static_cast<uint8_t>(aps[i].status);
          name[i] = std::get<std::string>(f.get(aps[i]));
        }
        s = w.WriteColumn(group, f.name, std::span<const uint8_t>(code), f.unit);
        if (s.ok()) s = w.SetStringAttribute(group + "/" + f.name, "names", FitStatusCodeNames());
        if (s.ok()) s = w.WriteColumn(group, std::string(f.name) + "_name", name, f.unit);
        break;
      }
    }
    if (!s.ok()) return s;
  }
  return Status::Ok();
}

Result<std::vector<MappedAp>> ReadApMapColumns(const H5Reader& r, const std::string& group) {
  std::vector<MappedAp> aps;
  bool sized = false;
  for (const ApMapField& f : ApMapFields()) {
    // The status is read by its name column (the codes are for numpy users).
    const std::string path =
        group + "/" + f.name + (f.type == MapFieldType::kStatus ? "_name" : "");
    if (f.optional && !r.HasDataset(path)) continue;  // older file: stays 0
    std::vector<MapFieldValue> values;
    switch (f.type) {
      case MapFieldType::kReal: {
        auto c = r.ReadColumn<double>(path);
        if (!c.ok()) return c.error();
        values.assign(c->begin(), c->end());
        break;
      }
      case MapFieldType::kInteger: {
        auto c = r.ReadColumn<int32_t>(path);
        if (!c.ok()) return c.error();
        for (const int32_t v : c.value()) values.emplace_back(static_cast<int64_t>(v));
        break;
      }
      case MapFieldType::kText:
      case MapFieldType::kStatus: {
        auto c = r.ReadColumn<std::string>(path);
        if (!c.ok()) return c.error();
        values.assign(c->begin(), c->end());
        break;
      }
    }
    if (!sized) {
      // Rows start as empty fixed-slope APs; `model` (read early) resizes the covariance.
      aps.assign(values.size(), EmptyMappedAp(RangingModelKind::kRttFixedSlope, "", -1));
      sized = true;
    }
    if (values.size() != aps.size()) {
      return r.MakeError(path, "has " + std::to_string(values.size()) + " rows, " + group + "/" +
                                   ApMapFields()[0].name + " has " + std::to_string(aps.size()));
    }
    for (size_t i = 0; i < aps.size(); ++i) {
      if (Status s = f.set(&aps[i], values[i]); !s.ok()) {
        return r.MakeError(path, "row " + std::to_string(i) + ": " + s.error().message);
      }
    }
  }
  return aps;
}

}  // namespace peeploc::io
