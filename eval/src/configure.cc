// Estimator configuration (configure.h).
#include "peeploc/eval/configure.h"
#include "peeploc/core/text.h"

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

std::string Shortest(double v) { return FormatNumber(v); }  // reads back to the same double

bool LabelChar(char c) {
  return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_' ||
         c == ':' || c == '-';
}

std::string Trim(const std::string& s) {
  const size_t a = s.find_first_not_of(" \t");
  if (a == std::string::npos) return "";
  const size_t b = s.find_last_not_of(" \t");
  return s.substr(a, b - a + 1);
}

Error OptionError(const std::string& context, const std::string& message) {
  Error e;
  e.message = context.empty() ? message : context + ": " + message;
  return e;
}

// A plain entry: the estimator under its own name.
EstimatorEntry Plain(const std::string& name) {
  EstimatorEntry e;
  e.label = e.name = name;
  return e;
}

// Where an entry was written, for the duplicate-label message.
std::string WhereOf(const EstimatorEntry& e) {
  if (e.file.empty() || e.line == 0) return "on the command line";
  return e.file + ":" + std::to_string(e.line) + ":" + std::to_string(e.column);
}

Error Located(Error e, const EstimatorEntry& entry) {
  if (!entry.file.empty() && entry.line > 0) {
    e.file = entry.file;
    e.line = entry.line;
    e.column = entry.column;
  }
  e.key = "estimators." + entry.label;
  return e;
}

}  // namespace

std::string EntryText(const EstimatorEntry& entry) {
  std::string s;
  if (entry.label != entry.name) s = entry.label + "=";
  s += entry.name;
  if (!entry.params.empty()) {
    s += "(";
    bool first = true;
    for (const auto& [k, v] : entry.params) {
      if (!first) s += ",";
      first = false;
      s += k + "=" + v;
    }
    s += ")";
  }
  return s;
}

Status CheckLabel(const std::string& label) {
  if (!label.empty() && std::all_of(label.begin(), label.end(), LabelChar)) return Status::Ok();
  Error e;
  e.message = "estimator label \"" + label +
              "\": use only letters, digits, '_', ':' and '-' (at least one)";
  return e;
}

Result<std::vector<std::string>> SplitEstimatorList(const std::string& context,
                                                    const std::string& text) {
  std::vector<std::string> out;
  std::string item;
  int depth = 0;
  auto flush = [&]() -> Status {
    if (Trim(item).empty()) return OptionError(context, "empty item in '" + text + "'");
    out.push_back(Trim(item));
    item.clear();
    return Status::Ok();
  };
  for (char c : text) {
    if (c == '(') ++depth;
    if (c == ')' && --depth < 0) return OptionError(context, "unbalanced ')' in '" + text + "'");
    if (c == ',' && depth == 0) {
      if (Status s = flush(); !s.ok()) return s.error();
      continue;
    }
    item += c;
  }
  if (depth != 0) return OptionError(context, "unclosed '(' in '" + text + "'");
  if (Status s = flush(); !s.ok()) return s.error();
  return out;
}

Result<EstimatorEntry> ParseEstimatorEntry(const std::string& context, const std::string& item) {
  EstimatorEntry entry;
  std::string rest = Trim(item);
  const size_t paren = rest.find('(');
  std::string head = rest.substr(0, paren);
  const size_t eq = head.find('=');
  if (eq != std::string::npos) {
    entry.label = Trim(head.substr(0, eq));
    head = head.substr(eq + 1);
  }
  entry.name = Trim(head);
  const std::string expected = "expected [LABEL=]NAME[(KEY=VALUE,...)], got '" + item + "'";
  if (entry.name.empty()) return OptionError(context, expected);
  if (entry.label.empty()) entry.label = entry.name;
  if (Status s = CheckLabel(entry.label); !s.ok()) return OptionError(context, s.error().message);
  if (Status s = CheckLabel(entry.name); !s.ok()) return OptionError(context, expected);
  if (paren != std::string::npos) {
    if (rest.back() != ')') return OptionError(context, expected);
    const std::string inner = rest.substr(paren + 1, rest.size() - paren - 2);
    if (Trim(inner).empty()) return entry;  // NAME(): no parameters
    auto pairs = SplitEstimatorList(context, inner);
    if (!pairs.ok()) return pairs.error();
    for (const auto& pair : pairs.value()) {
      const size_t peq = pair.find('=');
      const std::string key = Trim(pair.substr(0, peq));
      if (peq == std::string::npos || key.empty()) {
        return OptionError(context, "expected KEY=VALUE in '" + item + "', got '" + pair + "'");
      }
      if (!entry.params.emplace(key, Trim(pair.substr(peq + 1))).second) {
        return OptionError(context, "parameter \"" + key + "\" given twice in '" + item + "'");
      }
    }
  }
  return entry;
}

Result<std::vector<EstimatorEntry>> ParseEstimatorList(const std::string& context,
                                                       const std::string& text) {
  auto items = SplitEstimatorList(context, text);
  if (!items.ok()) return items.error();
  std::vector<EstimatorEntry> out;
  for (const auto& item : items.value()) {
    auto entry = ParseEstimatorEntry(context, item);
    if (!entry.ok()) return entry.error();
    out.push_back(std::move(entry).value());
  }
  return out;
}

std::vector<EstimatorEntry> EntriesFromSpecs(const std::vector<sim::EstimatorSpec>& specs,
                                             const std::string& file) {
  std::vector<EstimatorEntry> out;
  for (const auto& s : specs) {
    EstimatorEntry e;
    e.name = s.name;
    e.label = s.label.empty() ? s.name : s.label;
    e.params = s.params;
    e.file = file;
    e.line = s.line;
    e.column = s.column;
    out.push_back(std::move(e));
  }
  return out;
}

Result<std::vector<EstimatorEntry>> ResolveEstimatorEntries(const est::Registry& registry,
                                                            const sim::Scenario* scenario,
                                                            const EstimatorSelection& selection) {
  // Levels, highest precedence first (configure.h).
  std::vector<std::vector<EstimatorEntry>> levels = {selection.entries, selection.config};
  if (scenario != nullptr) {
    levels.push_back(EntriesFromSpecs(scenario->estimators, scenario->source_file));
  } else {
    levels.emplace_back();
  }
  std::vector<EstimatorEntry> all;
  for (const auto& name : registry.names()) {
    all.push_back(Plain(name));
  }
  levels.push_back(std::move(all));
  size_t chosen = 0;
  while (levels[chosen].empty()) ++chosen;  // the registry level is never empty

  // Every list given is checked, also one a higher level replaces: a bad
  // section is a mistake wherever it is.
  for (const auto& level : levels) {
    std::map<std::string, const EstimatorEntry*> seen;
    for (const EstimatorEntry& entry : level) {
      if (Status s = CheckLabel(entry.label); !s.ok()) return Located(s.error(), entry);
      const auto [it, fresh] = seen.emplace(entry.label, &entry);
      if (fresh) continue;
      const EstimatorEntry& first = *it->second;
      Error e;
      e.message = "two estimator entries are labelled \"" + entry.label +
                  "\": " + EntryText(first) + " (" + WhereOf(first) + ") and " + EntryText(entry) +
                  " (" + WhereOf(entry) +
                  "); give one its own label (`label:` in YAML, LABEL=NAME(...) with -e)";
      return Located(e, entry);
    }
  }

  std::vector<EstimatorEntry> out;
  std::map<std::string, size_t> by_label;
  for (const EstimatorEntry& entry : levels[chosen]) {
    by_label.emplace(entry.label, out.size());
    // The parameters of the same label and estimator below, lowest first.
    EstimatorEntry merged = entry;
    merged.params.clear();
    for (size_t level = levels.size(); level-- > chosen + 1;) {
      for (const EstimatorEntry& lower : levels[level]) {
        if (lower.label != entry.label || lower.name != entry.name) continue;
        for (const auto& [k, v] : lower.params) merged.params[k] = v;
        if (merged.file.empty()) {
          merged.file = lower.file;
          merged.line = lower.line;
          merged.column = lower.column;
        }
      }
    }
    for (const auto& [k, v] : entry.params) merged.params[k] = v;
    out.push_back(std::move(merged));
  }
  for (const auto& [label, params] : selection.label_params) {
    const auto it = by_label.find(label);
    if (it == by_label.end()) {
      std::string valid;
      for (const auto& e : out) valid += (valid.empty() ? "" : ", ") + e.label;
      Error e;
      e.key = "estimators." + label;
      e.message = "no estimator is labelled \"" + label + "\"; labels: " + valid;
      return e;
    }
    for (const auto& [k, v] : params) out[it->second].params[k] = v;
  }
  return out;
}

Result<std::vector<ConfiguredEstimator>> ConfigureEstimators(const est::Registry& registry,
                                                             const sim::Scenario* scenario,
                                                             const EstimatorSelection& selection) {
  auto entries = ResolveEstimatorEntries(registry, scenario, selection);
  if (!entries.ok()) return entries.error();
  const EstimatorOverrides& overrides = selection.overrides;
  std::vector<ConfiguredEstimator> out;
  for (EstimatorEntry& entry : entries.value()) {
    // An override is a parameter the command line wrote over the section's, so
    // an error in it is located at the scenario when the entry has no place.
    if (overrides.offset_bounds_ns && HasParam(registry, entry.name, "offset_min_ns")) {
      entry.params["offset_min_ns"] = Shortest(overrides.offset_bounds_ns->first);
      entry.params["offset_max_ns"] = Shortest(overrides.offset_bounds_ns->second);
      if (entry.file.empty() && scenario != nullptr) entry.file = scenario->source_file;
    }
    auto created = registry.Create(entry.name, entry.params);
    if (!created.ok()) {
      Error e = Located(created.error(), entry);
      if (e.file.empty() && !entry.file.empty()) e.file = entry.file;
      if (e.file.empty() && entry.label != entry.name) {
        e.message = "estimator " + EntryText(entry) + ": " + e.message;
      }
      return e;
    }
    out.push_back({entry.label, std::move(created).value(), entry.name, entry.params});
  }
  return out;
}

Result<std::vector<ConfiguredEstimator>> ConfigureEstimators(const est::Registry& registry,
                                                             const sim::Scenario* scenario,
                                                             const std::vector<std::string>& names,
                                                             const EstimatorOverrides& overrides) {
  EstimatorSelection selection;
  for (const auto& name : names) {
    selection.entries.push_back(Plain(name));
  }
  selection.overrides = overrides;
  return ConfigureEstimators(registry, scenario, selection);
}

}  // namespace peeploc::eval
