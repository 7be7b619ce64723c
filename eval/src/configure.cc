// Estimator configuration (configure.h).
#include "peeploc/eval/configure.h"

#include <algorithm>
#include <cstdio>
#include <map>
#include <set>

namespace peeploc::eval {
namespace {

bool HasParam(const est::Registry& registry, const std::string& name, const std::string& param) {
  auto specs = registry.specs(name);
  if (!specs.ok()) return false;  // Create names the unknown estimator
  return std::any_of(specs->begin(), specs->end(),
                     [&](const est::ParamSpec& p) { return p.name == param; });
}

std::string Shortest(double v) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.17g", v);  // reads back to the same double
  return buf;
}

}  // namespace

Result<std::vector<ConfiguredEstimator>> ConfigureEstimators(const est::Registry& registry,
                                                             const sim::Scenario* scenario,
                                                             const std::vector<std::string>& names,
                                                             const EstimatorOverrides& overrides) {
  std::vector<std::string> list = names;
  if (list.empty() && scenario != nullptr) {
    for (const auto& spec : scenario->estimators) list.push_back(spec.name);
  }
  if (list.empty()) list = registry.names();

  std::vector<ConfiguredEstimator> out;
  std::set<std::string> seen;
  for (const auto& name : list) {
    if (!seen.insert(name).second) continue;
    const sim::EstimatorSpec* spec = nullptr;
    if (scenario != nullptr) {
      for (const auto& s : scenario->estimators) {
        if (s.name == name) {
          spec = &s;
          break;
        }
      }
    }
    std::map<std::string, std::string> params;
    if (spec != nullptr) params = spec->params;
    // An override is a parameter of the scenario section that the command line
    // wrote, so an error in it is located like one of the section's.
    bool overridden = false;
    if (overrides.offset_bounds_ns && HasParam(registry, name, "offset_min_ns")) {
      params["offset_min_ns"] = Shortest(overrides.offset_bounds_ns->first);
      params["offset_max_ns"] = Shortest(overrides.offset_bounds_ns->second);
      overridden = true;
    }
    auto created = registry.Create(name, params);
    if (!created.ok()) {
      Error e = created.error();
      if (scenario != nullptr && (spec != nullptr || overridden)) {
        e.file = scenario->source_file;
        e.line = spec != nullptr ? spec->line : 0;
        e.column = spec != nullptr ? spec->column : 0;
        e.key = "estimators." + name;
      }
      return e;
    }
    out.push_back({name, std::move(created).value()});
  }
  return out;
}

}  // namespace peeploc::eval
