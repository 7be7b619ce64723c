// Sweep YAML -> SweepPlan: validation, grid expansion, resolved point scenarios.
#include "peeploc/sweep/spec.h"

#include <yaml-cpp/yaml.h>

#include <charconv>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <utility>

#include "peeploc/core/random.h"
#include "peeploc/core/text.h"
#include "peeploc/sim/scenario_loader.h"

namespace peeploc::sweep {
namespace {

constexpr int64_t kMaxReplicates = 1000000;
constexpr int64_t kMaxPoints = 1000000;

Error At(const std::string& file, const YAML::Node& node, const std::string& key,
         const std::string& message) {
  Error e;
  e.file = file;
  if (node.IsDefined()) {
    e.line = node.Mark().line + 1;
    e.column = node.Mark().column + 1;
  }
  e.key = key;
  e.message = message;
  return e;
}

std::vector<std::string> SplitPath(const std::string& path) {
  std::vector<std::string> out;
  size_t start = 0;
  while (true) {
    const size_t dot = path.find('.', start);
    out.push_back(path.substr(start, dot == std::string::npos ? std::string::npos : dot - start));
    if (dot == std::string::npos) break;
    start = dot + 1;
  }
  return out;
}

bool SegmentMatches(const std::string& pattern, const std::string& segment) {
  if (segment.empty()) return false;
  if (pattern.size() > 2 && pattern.front() == '<' && pattern.back() == '>') return true;
  return pattern == segment;
}

// Flow YAML of a value node (scalars verbatim).
std::string ValueText(const YAML::Node& node) {
  if (node.IsScalar()) return node.Scalar();
  if (node.IsNull()) return "null";
  YAML::Emitter out;
  out.SetMapFormat(YAML::Flow);
  out.SetSeqFormat(YAML::Flow);
  out << node;
  return out.c_str();
}

// Sets `value` at segs[i..] below `node`, creating mappings on the way. Nodes are
// passed by value: yaml-cpp's Node assignment rebinds shared content, so the
// walk never assigns one Node variable to another.
void SetAt(YAML::Node node, const std::vector<std::string>& segs, size_t i, const YAML::Node& value) {
  if (i + 1 == segs.size()) {
    node[segs[i]] = YAML::Clone(value);
    return;
  }
  if (!node[segs[i]].IsMap()) node[segs[i]] = YAML::Node(YAML::NodeType::Map);
  SetAt(node[segs[i]], segs, i + 1, value);
}

// The base's scalar text at a path, or "" if the base does not write it.
std::string BaseText(const YAML::Node& root, const std::vector<std::string>& segs, size_t i = 0) {
  if (!root.IsMap()) return "";
  const YAML::Node child = root[segs[i]];
  if (!child.IsDefined()) return "";
  if (i + 1 == segs.size()) return ValueText(child);
  return BaseText(child, segs, i + 1);
}

std::string Hex64(uint64_t v) {
  char buf[17];
  std::snprintf(buf, sizeof(buf), "%016llx", static_cast<unsigned long long>(v));
  return buf;
}

struct Fnv {
  uint64_t h = 1469598103934665603ULL;
  void Add(const std::string& s) {
    for (unsigned char c : s) {
      h ^= c;
      h *= 1099511628211ULL;
    }
    h ^= 0xff;  // separator, so ("ab","c") != ("a","bc")
    h *= 1099511628211ULL;
  }
};

Result<int64_t> ParseInteger(const std::string& file, const YAML::Node& node, const std::string& key,
                             int64_t lo, int64_t hi) {
  if (!node.IsScalar()) return At(file, node, key, "expected an integer");
  const std::string& s = node.Scalar();
  int64_t v = 0;
  auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc() || ptr != s.data() + s.size())
    return At(file, node, key, "expected an integer, got " + QuoteValue(s, '\''));
  if (v < lo || v > hi)
    return At(file, node, key,
              "must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " + s);
  return v;
}

constexpr const char* kEstimatorKeyPrefix = "estimators.";

bool IsEstimatorKey(const std::string& path) { return path.rfind(kEstimatorKeyPrefix, 0) == 0; }

// estimators.<label>.<param> -> (label, param); a label has no dots, a
// composition's parameter does (map.loss). Empty parts: not a valid key.
std::pair<std::string, std::string> LabelAndParam(const std::string& path) {
  const std::string rest = path.substr(std::string(kEstimatorKeyPrefix).size());
  const size_t dot = rest.find('.');
  if (dot == std::string::npos) return {rest, ""};
  return {rest.substr(0, dot), rest.substr(dot + 1)};
}

// One item of the spec's `estimators:` list: an entry in -e syntax or a mapping
// {name, label, params} as in a scenario.
Result<eval::EstimatorEntry> ReadEntry(const std::string& file, const YAML::Node& item,
                                       const std::string& key) {
  if (item.IsScalar() && !item.Scalar().empty()) {
    auto entry = eval::ParseEstimatorEntry("", item.Scalar());
    if (!entry.ok()) return At(file, item, key, entry.error().message);
    return entry;
  }
  if (!item.IsMap())
    return At(file, item, key,
              "expected an estimator entry: NAME, LABEL=NAME(K=V,...) or {name, label, params}");
  eval::EstimatorEntry entry;
  for (const auto& kv : item) {
    const std::string k = kv.first.as<std::string>("");
    const YAML::Node& v = kv.second;
    if (k == "name" || k == "label") {
      if (!v.IsScalar() || v.Scalar().empty())
        return At(file, v, key + "." + k, "expected a string");
      (k == "name" ? entry.name : entry.label) = v.Scalar();
    } else if (k == "params") {
      if (!v.IsMap()) return At(file, v, key + ".params", "expected a mapping of scalars");
      for (const auto& p : v) {
        const std::string name = p.first.as<std::string>("");
        if (!p.second.IsScalar())
          return At(file, p.second, key + ".params." + name, "expected a scalar");
        entry.params[name] = p.second.Scalar();
      }
    } else {
      return At(file, kv.first, key + "." + k, "unknown key; valid keys: name, label, params");
    }
  }
  if (entry.name.empty()) return At(file, item, key + ".name", "missing required key");
  if (entry.label.empty()) entry.label = entry.name;
  if (Status st = eval::CheckLabel(entry.label); !st.ok())
    return At(file, item, key + ".label", st.error().message);
  return entry;
}

// `estimators.<label>.<param>` against the labels a point runs (the spec's
// entries, else the base scenario's section, else the registry) and their
// parameters; the error lists them. Without a registry only the shape is
// checked (the runner's configuration checks the rest).
Status CheckEstimatorKey(const std::string& path, const est::Registry* registry,
                         const sim::Scenario& base,
                         const std::vector<eval::EstimatorEntry>& entries) {
  const auto [label, param] = LabelAndParam(path);
  std::string valid;
  std::vector<eval::EstimatorEntry> resolved;
  if (registry != nullptr) {
    eval::EstimatorSelection selection;
    selection.entries = entries;
    auto r = eval::ResolveEstimatorEntries(*registry, &base, selection);
    if (!r.ok()) return r.error();
    resolved = std::move(r).value();
    for (const auto& e : resolved) {
      std::string params;
      if (auto specs = registry->specs(e.name); specs.ok()) {
        for (const auto& p : specs.value()) params += (params.empty() ? "" : ", ") + p.name;
      }
      valid += (valid.empty() ? "" : "; ") + e.label + " (" + params + ")";
    }
  }
  Error e;
  e.key = path;
  const std::string tail = valid.empty() ? "" : "; labels and their parameters: " + valid;
  if (label.empty() || param.empty()) {
    e.message = "an estimator key is estimators.<label>.<param>" + tail;
    return e;
  }
  if (registry == nullptr) return Status::Ok();
  for (const auto& entry : resolved) {
    if (entry.label != label) continue;
    auto specs = registry->specs(entry.name);
    if (!specs.ok()) return specs.error();
    std::string params;
    for (const auto& p : specs.value()) {
      if (p.name == param) return Status::Ok();
      params += (params.empty() ? "" : ", ") + p.name;
    }
    e.message = "estimator \"" + label + "\" (" + entry.name + ") has no parameter \"" + param +
                "\"; valid: " + params;
    return e;
  }
  e.message = "no estimator is labelled \"" + label + "\"" + tail;
  return e;
}

}  // namespace

std::vector<eval::EstimatorEntry> EstimatorEntries(const SweepPlan& plan) {
  std::vector<eval::EstimatorEntry> out;
  for (const auto& text : plan.estimators) {
    auto entry = eval::ParseEstimatorEntry("", text);
    if (entry.ok()) out.push_back(std::move(entry).value());  // written by EntryText
  }
  return out;
}

eval::EstimatorSelection PointSelection(const SweepPlan& plan, size_t point) {
  eval::EstimatorSelection selection;
  selection.entries = EstimatorEntries(plan);
  for (size_t i = 0; i < plan.params.size(); ++i) {
    const std::string& path = plan.params[i];
    if (!IsEstimatorKey(path) || point >= plan.points.size()) continue;
    const std::string& value = plan.points[point].values[i];
    if (value.empty()) continue;  // the point does not set it
    const auto [label, param] = LabelAndParam(path);
    if (!label.empty() && !param.empty()) selection.label_params[label][param] = value;
  }
  return selection;
}

uint64_t RunSeed(uint64_t base_seed, int64_t point, int64_t replicate) {
  uint64_t state = base_seed;
  uint64_t h = SplitMix64(state);
  state = h ^ (static_cast<uint64_t>(point) * 0x9E3779B97F4A7C15ULL);
  h = SplitMix64(state);
  state = h ^ (static_cast<uint64_t>(replicate) * 0xD1B54A32D192ED03ULL);
  return SplitMix64(state) >> 1;
}

std::string Fingerprint(const SweepPlan& plan) {
  Fnv f;
  f.Add(kSweepSchema);
  f.Add(plan.name);
  f.Add(std::to_string(plan.base_seed));
  f.Add(std::to_string(plan.replicates));
  for (const auto& e : plan.estimators) f.Add("estimator " + e);
  for (const auto& p : plan.params) f.Add("param " + p);
  for (const auto& point : plan.points) {
    for (const auto& v : point.values) f.Add(v);
    f.Add(point.scenario_text);
  }
  return Hex64(f.h);
}

Status CheckKeyPath(const std::string& path) {
  const auto segs = SplitPath(path);
  std::set<std::string> valid_next;  // keys valid after the longest matching prefix
  size_t best_prefix = 0;
  for (const auto& key : sim::ScenarioKeys()) {
    if (key.path.find("[]") != std::string::npos) continue;  // list items: not addressable
    const auto pattern = SplitPath(key.path);
    size_t n = 0;
    while (n < pattern.size() && n < segs.size() && SegmentMatches(pattern[n], segs[n])) ++n;
    if (n == segs.size() && n == pattern.size()) return Status::Ok();
    if (n > best_prefix) {
      best_prefix = n;
      valid_next.clear();
    }
    if (n == best_prefix && n < pattern.size()) valid_next.insert(pattern[n]);
  }
  Error e;
  e.key = path;
  std::string under = best_prefix == 0 ? "at the top level" : "under ";
  for (size_t i = 0; i < best_prefix; ++i) under += (i ? "." : "") + segs[i];
  std::string list;
  for (const auto& v : valid_next) list += (list.empty() ? "" : ", ") + v;
  e.message = "unknown scenario key path; valid " + under + ": " + list +
              " (docs/scenarios.md; list items cannot be swept)";
  return e;
}

Result<SweepPlan> LoadSweepFile(const std::string& path, const est::Registry* registry) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    Error e;
    e.file = path;
    e.message = "cannot open sweep file";
    return e;
  }
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string dir = std::filesystem::path(path).parent_path().string();
  return LoadSweepText(ss.str(), path, dir, registry);
}

Result<SweepPlan> LoadSweepText(const std::string& text, const std::string& file,
                                const std::string& base_dir, const est::Registry* registry) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& ex) {
    Error e;
    e.file = file;
    e.line = ex.mark.line + 1;
    e.column = ex.mark.column + 1;
    e.message = "YAML syntax error: " + ex.msg;
    return e;
  }
  if (!root.IsMap()) return At(file, root, "", "a sweep file is a mapping (docs/sweeps.md)");

  SweepPlan plan;
  plan.spec_text = text;
  static const std::set<std::string> kKeys = {"name", "description", "base", "seed", "replicates",
                                              "estimators", "grid", "cases"};
  for (const auto& kv : root) {
    const std::string key = kv.first.as<std::string>("");
    if (!kKeys.count(key)) {
      std::string list;
      for (const auto& k : kKeys) list += (list.empty() ? "" : ", ") + k;
      return At(file, kv.first, key, "unknown key; valid: " + list);
    }
  }
  const YAML::Node name = root["name"];
  if (!name.IsDefined() || !name.IsScalar() || name.Scalar().empty())
    return At(file, name.IsDefined() ? name : root, "name", "required: a non-empty string");
  plan.name = name.Scalar();
  const YAML::Node base = root["base"];
  if (!base.IsDefined() || !base.IsScalar() || base.Scalar().empty())
    return At(file, base.IsDefined() ? base : root, "base", "required: the path of the base scenario");
  std::filesystem::path base_path(base.Scalar());
  if (base_path.is_relative() && !base_dir.empty()) base_path = std::filesystem::path(base_dir) / base_path;
  const std::string base_file = base_path.lexically_normal().string();

  auto base_scenario = sim::LoadScenarioFile(base_file);
  if (!base_scenario.ok()) {
    Error e = base_scenario.error();
    e.message = "base scenario (" + file + ": base): " + e.message;
    return e;
  }
  YAML::Node base_tree;
  try {
    base_tree = YAML::Load(base_scenario->text);
  } catch (const YAML::Exception&) {
    return At(file, base, "base", "base scenario is not valid YAML");
  }
  plan.base_seed = base_scenario->seed;
  if (const YAML::Node seed = root["seed"]; seed.IsDefined()) {
    if (!seed.IsScalar()) return At(file, seed, "seed", "expected an unsigned integer");
    uint64_t v = 0;
    const std::string& s = seed.Scalar();
    auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
    if (ec != std::errc() || ptr != s.data() + s.size())
      return At(file, seed, "seed", "expected an unsigned integer, got " + QuoteValue(s, '\''));
    plan.base_seed = v;
  }
  if (const YAML::Node reps = root["replicates"]; reps.IsDefined()) {
    auto v = ParseInteger(file, reps, "replicates", 1, kMaxReplicates);
    if (!v.ok()) return v.error();
    plan.replicates = v.value();
  }
  std::vector<eval::EstimatorEntry> entries;
  if (const YAML::Node est = root["estimators"]; est.IsDefined()) {
    if (!est.IsSequence() || est.size() == 0)
      return At(file, est, "estimators", "expected a non-empty list of estimator entries");
    for (size_t i = 0; i < est.size(); ++i) {
      auto entry = ReadEntry(file, est[i], "estimators[" + std::to_string(i) + "]");
      if (!entry.ok()) return entry.error();
      entry->file = file;
      entry->line = est[i].Mark().line + 1;
      entry->column = est[i].Mark().column + 1;
      plan.estimators.push_back(eval::EntryText(entry.value()));
      entries.push_back(std::move(entry).value());
    }
    // Two entries with one label are an error naming both (as anywhere else).
    eval::EstimatorSelection selection;
    selection.entries = entries;
    if (registry != nullptr) {
      if (auto r = eval::ResolveEstimatorEntries(*registry, &base_scenario.value(), selection);
          !r.ok())
        return r.error();
    }
  }
  auto check_key = [&](const std::string& path) {
    return IsEstimatorKey(path) ? CheckEstimatorKey(path, registry, base_scenario.value(), entries)
                                : CheckKeyPath(path);
  };

  // Points: (param index -> value node) per point, plus the spec node of each
  // value for error locations.
  struct RawPoint {
    std::vector<YAML::Node> values;
    std::vector<std::string> spec_keys;  // empty: the point does not set the parameter
  };
  std::vector<RawPoint> raw;
  std::map<std::string, size_t> param_index;
  auto param = [&](const std::string& path) {
    auto it = param_index.find(path);
    if (it != param_index.end()) return it->second;
    param_index[path] = plan.params.size();
    plan.params.push_back(path);
    return plan.params.size() - 1;
  };

  const YAML::Node grid = root["grid"];
  std::vector<size_t> grid_params;
  std::vector<YAML::Node> grid_lists;
  if (grid.IsDefined()) {
    if (!grid.IsMap()) return At(file, grid, "grid", "expected a mapping of key path -> list of values");
    for (const auto& kv : grid) {
      const std::string path = kv.first.as<std::string>("");
      if (auto s = check_key(path); !s.ok())
        return At(file, kv.first, "grid." + path, s.error().message);
      if (!kv.second.IsSequence() || kv.second.size() == 0)
        return At(file, kv.second, "grid." + path, "expected a non-empty list of values");
      if (param_index.count(path)) return At(file, kv.first, "grid." + path, "duplicate key path");
      grid_params.push_back(param(path));
      grid_lists.push_back(kv.second);
    }
    int64_t n = 1;
    for (const auto& l : grid_lists) {
      n *= static_cast<int64_t>(l.size());
      if (n > kMaxPoints) return At(file, grid, "grid", "more than 1000000 points");
    }
    std::vector<size_t> idx(grid_lists.size(), 0);
    for (int64_t p = 0; p < n; ++p) {
      RawPoint rp;
      for (size_t g = 0; g < grid_lists.size(); ++g) {
        if (rp.values.size() <= grid_params[g]) rp.values.resize(grid_params[g] + 1);
        rp.values[grid_params[g]] = grid_lists[g][idx[g]];
        rp.spec_keys.resize(rp.values.size());
        rp.spec_keys[grid_params[g]] = "grid." + plan.params[grid_params[g]] + "[" + std::to_string(idx[g]) + "]";
      }
      raw.push_back(std::move(rp));
      // Odometer, last key fastest.
      for (size_t g = grid_lists.size(); g-- > 0;) {
        if (++idx[g] < grid_lists[g].size()) break;
        idx[g] = 0;
      }
    }
  }
  if (const YAML::Node cases = root["cases"]; cases.IsDefined()) {
    if (!cases.IsSequence()) return At(file, cases, "cases", "expected a list of mappings key path -> value");
    for (size_t c = 0; c < cases.size(); ++c) {
      const std::string where = "cases[" + std::to_string(c) + "]";
      if (!cases[c].IsMap() || cases[c].size() == 0)
        return At(file, cases[c], where, "expected a non-empty mapping key path -> value");
      RawPoint rp;
      for (const auto& kv : cases[c]) {
        const std::string path = kv.first.as<std::string>("");
        if (auto s = check_key(path); !s.ok())
          return At(file, kv.first, where + "." + path, s.error().message);
        const size_t i = param(path);
        if (rp.values.size() <= i) rp.values.resize(i + 1);
        rp.spec_keys.resize(rp.values.size());
        rp.values[i] = kv.second;
        rp.spec_keys[i] = where + "." + path;
      }
      raw.push_back(std::move(rp));
    }
  }
  if (raw.empty()) raw.push_back({});  // neither grid nor cases: the base alone

  for (size_t p = 0; p < raw.size(); ++p) {
    RawPoint& rp = raw[p];
    rp.values.resize(plan.params.size());
    rp.spec_keys.resize(plan.params.size());
    YAML::Node tree = YAML::Clone(base_tree);
    SweepPoint point;
    std::string label;
    for (size_t i = 0; i < plan.params.size(); ++i) {
      const auto segs = SplitPath(plan.params[i]);
      if (!rp.spec_keys[i].empty() && IsEstimatorKey(plan.params[i])) {
        if (!rp.values[i].IsScalar())
          return At(file, rp.values[i], rp.spec_keys[i], "expected a scalar parameter value");
        point.values.push_back(ValueText(rp.values[i]));
        label += (label.empty() ? "" : ", ") + plan.params[i] + "=" + point.values.back();
      } else if (IsEstimatorKey(plan.params[i])) {
        point.values.push_back("");  // the entry's own value
      } else if (!rp.spec_keys[i].empty()) {
        SetAt(tree, segs, 0, rp.values[i]);
        point.values.push_back(ValueText(rp.values[i]));
        label += (label.empty() ? "" : ", ") + plan.params[i] + "=" + point.values.back();
      } else {
        point.values.push_back(BaseText(base_tree, segs));
      }
    }
    YAML::Emitter out;
    out << tree;
    point.scenario_text = std::string(out.c_str()) + "\n";
    auto scenario = sim::LoadScenarioText(point.scenario_text, base_file);
    if (!scenario.ok()) {
      const Error& le = scenario.error();
      // Locate the error at the swept value that caused it when there is one.
      for (size_t i = 0; i < plan.params.size(); ++i) {
        if (rp.spec_keys[i].empty()) continue;
        const std::string& path = plan.params[i];
        if (le.key == path || le.key.rfind(path + ".", 0) == 0 || path.rfind(le.key + ".", 0) == 0) {
          return At(file, rp.values[i], rp.spec_keys[i],
                    "point " + std::to_string(p) + " (" + label + "): " + le.key + ": " + le.message);
        }
      }
      Error e = le;
      e.message = "point " + std::to_string(p) + " (" + label + ") of " + file + ": " + le.message +
                  " (location in the resolved scenario)";
      e.file.clear();
      return e;
    }
    plan.points.push_back(std::move(point));
    plan.scenarios.push_back(std::move(scenario).value());
    // A swept estimator value is checked here, located at the value.
    if (registry != nullptr) {
      auto configured = eval::ConfigureEstimators(*registry, &plan.scenarios.back(),
                                                  PointSelection(plan, plan.points.size() - 1));
      if (!configured.ok()) {
        const Error& ce = configured.error();
        for (size_t i = 0; i < plan.params.size(); ++i) {
          if (!rp.spec_keys[i].empty() && IsEstimatorKey(plan.params[i]) &&
              plan.params[i].rfind(ce.key + ".", 0) == 0) {
            return At(file, rp.values[i], rp.spec_keys[i],
                      "point " + std::to_string(p) + " (" + label + "): " + ce.message);
          }
        }
        return ce;
      }
      for (const eval::ConfiguredEstimator& c : configured.value())
        plan.points.back().estimators.push_back({c.name, c.registry_name, c.estimator->params()});
    }
  }
  plan.fingerprint = Fingerprint(plan);
  return plan;
}

}  // namespace peeploc::sweep
