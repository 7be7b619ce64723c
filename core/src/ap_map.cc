#include "peeploc/core/ap_map.h"

#include <iterator>
#include <utility>

namespace peeploc {
namespace {

// The enum value of `count` whose ToString is `name`, else an error listing them.
template <typename Enum>
Result<Enum> ParseEnum(std::string_view what, std::string_view name, int count) {
  std::string valid;
  for (int k = 0; k < count; ++k) {
    const auto s = static_cast<Enum>(k);
    if (name == ToString(s)) return s;
    valid += (k ? ", " : "") + std::string(ToString(s));
  }
  Error e;
  e.message = "unknown " + std::string(what) + " \"" + std::string(name) + "\"; valid: " + valid;
  return e;
}

}  // namespace

// Names in enum order (the enums are dense from 0).
constexpr const char* kFitStatusNames[kFitStatusCount] = {
    "converged",   "too_few_samples", "degenerate_geometry",
    "no_convergence", "too_few_aps", "unknown_device_offset"};
constexpr const char* kModelNames[kRangingModelKindCount] = {
    "position", "rtt_fixed_slope", "rtt_per_ap_slope", "log_distance"};

const char* ToString(FitStatus status) {
  const auto k = static_cast<size_t>(status);
  return k < std::size(kFitStatusNames) ? kFitStatusNames[k] : "unknown";
}

Result<FitStatus> ParseFitStatus(std::string_view name) {
  return ParseEnum<FitStatus>("fit status", name, kFitStatusCount);
}

const char* ToString(RangingModelKind kind) {
  const auto k = static_cast<size_t>(kind);
  return k < std::size(kModelNames) ? kModelNames[k] : "unknown";
}

Result<RangingModelKind> ParseRangingModelKind(std::string_view name) {
  return ParseEnum<RangingModelKind>("ranging model", name, kRangingModelKindCount);
}

bool ModelProvides(RangingModelKind have, RangingModelKind need) {
  if (need == RangingModelKind::kPosition || have == need) return true;
  return have == RangingModelKind::kRttPerApSlope && need == RangingModelKind::kRttFixedSlope;
}

int CovarianceDim(RangingModelKind kind) {
  switch (kind) {
    case RangingModelKind::kRttFixedSlope:
    case RangingModelKind::kRttPerApSlope:
      return 3;
    case RangingModelKind::kPosition:
    case RangingModelKind::kLogDistance:
      return 2;
  }
  return 0;
}

MappedAp EmptyMappedAp(RangingModelKind kind, std::string bssid, int32_t index) {
  MappedAp a;
  a.bssid = std::move(bssid);
  a.index = index;
  a.model.kind = kind;
  const int n = CovarianceDim(kind);
  a.covariance.assign(static_cast<size_t>(n * n), 0.0);
  return a;
}

std::string FormatMapParams(const std::map<std::string, std::string>& params) {
  std::string out;
  for (const auto& [k, v] : params) out += (out.empty() ? "" : ";") + k + "=" + v;
  return out;
}

std::map<std::string, std::string> ParseMapParams(std::string_view text) {
  std::map<std::string, std::string> out;
  for (size_t b = 0; b < text.size();) {
    size_t e = text.find(';', b);
    if (e == std::string_view::npos) e = text.size();
    const std::string_view item = text.substr(b, e - b);
    const size_t eq = item.find('=');
    if (eq != std::string_view::npos) out[std::string(item.substr(0, eq))] = std::string(item.substr(eq + 1));
    b = e + 1;
  }
  return out;
}

std::string DeviceModelName(const std::vector<std::string>& device_names, int32_t d) {
  if (d >= 0 && static_cast<size_t>(d) < device_names.size()) return device_names[d];
  return "device" + std::to_string(d);
}

}  // namespace peeploc
