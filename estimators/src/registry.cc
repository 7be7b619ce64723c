#include "peeploc/estimators/registry.h"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <set>

#include "peeploc/core/text.h"

namespace peeploc::est {
namespace {

std::string Join(const std::vector<std::string>& items) {
  std::string s;
  for (size_t i = 0; i < items.size(); ++i) {
    if (i > 0) s += ", ";
    s += items[i];
  }
  return s;
}

std::string Range(const ParamSpec& spec) {
  std::string s = "[";  // built by appending: GCC 12 warns (-Wrestrict) on "[" + string
  s += FormatNumber(spec.min);
  s += ", ";
  s += FormatNumber(spec.max);
  s += "]";
  return s;
}

}  // namespace

double ParamValues::Number(std::string_view name) const {
  const auto it = numbers.find(name);
  PEEPLOC_CHECK(it != numbers.end(), "undeclared numeric parameter " + std::string(name));
  return it->second;
}

int ParamValues::Int(std::string_view name) const {
  return static_cast<int>(std::lround(Number(name)));
}

const std::string& ParamValues::Choice(std::string_view name) const {
  const auto it = choices.find(name);
  PEEPLOC_CHECK(it != choices.end(), "undeclared choice parameter " + std::string(name));
  return it->second;
}

Status Registry::Register(std::string name, std::string help, std::vector<ParamSpec> specs,
                          EstimatorFactory factory) {
  if (entries_.count(name) != 0) {
    return MakeError("estimator \"" + name + "\" is already registered");
  }
  std::set<std::string> seen;
  for (const ParamSpec& s : specs) {
    if (!seen.insert(s.name).second) {
      return MakeError("estimator \"" + name + "\": parameter \"" + s.name +
                              "\" declared twice");
    }
    if (s.is_choice()) {
      bool found = false;
      for (const auto& c : s.choices) found = found || c == s.default_choice;
      if (!found) {
        return MakeError("estimator \"" + name + "\": parameter \"" + s.name +
                                "\" default \"" + s.default_choice + "\" is not a choice");
      }
    } else if (!(s.default_value >= s.min && s.default_value <= s.max)) {
      return MakeError("estimator \"" + name + "\": parameter \"" + s.name +
                              "\" default " + FormatNumber(s.default_value) +
                              " is outside " + Range(s));
    }
  }
  entries_.emplace(std::move(name), Entry{std::move(help), std::move(specs), std::move(factory)});
  return Status::Ok();
}

Error Registry::UnknownName(std::string_view name) const {
  return MakeError("unknown estimator \"" + std::string(name) + "\"; valid: " +
                          Join(names()));
}

Result<std::unique_ptr<Estimator>> Registry::Create(
    std::string_view name, const std::map<std::string, std::string>& params) const {
  const auto it = entries_.find(name);
  if (it == entries_.end()) return UnknownName(name);
  const Entry& entry = it->second;
  const std::string est = std::string(name);

  ParamValues values;
  for (const ParamSpec& s : entry.specs) {
    if (s.is_choice()) {
      values.choices[s.name] = s.default_choice;
    } else {
      values.numbers[s.name] = s.default_value;
    }
  }
  for (const auto& [key, text] : params) {
    const ParamSpec* spec = nullptr;
    for (const ParamSpec& s : entry.specs) {
      if (s.name == key) spec = &s;
    }
    if (spec == nullptr) {
      std::vector<std::string> valid;
      for (const ParamSpec& s : entry.specs) valid.push_back(s.name);
      return MakeError("unknown parameter \"" + key + "\" for estimator \"" + est +
                              "\"; valid: " + Join(valid));
    }
    const std::string prefix = "parameter \"" + key + "\" of estimator \"" + est + "\": ";
    if (spec->is_choice()) {
      bool found = false;
      for (const auto& c : spec->choices) found = found || c == text;
      if (!found) {
        return MakeError(prefix + "\"" + text + "\" is not one of " + Join(spec->choices));
      }
      values.choices[key] = text;
      continue;
    }
    double v = 0.0;
    const char* first = text.data();
    const char* last = text.data() + text.size();
    const auto [ptr, ec] = std::from_chars(first, last, v);
    if (text.empty() || ec != std::errc() || ptr != last || !std::isfinite(v)) {
      return MakeError(prefix + "\"" + text + "\" is not a number; valid range " +
                              Range(*spec));
    }
    if (spec->integer && v != std::floor(v)) {
      return MakeError(prefix + text + " is not an integer; valid range " + Range(*spec));
    }
    if (v < spec->min || v > spec->max) {
      return MakeError(prefix + text + " is out of range " + Range(*spec));
    }
    values.numbers[key] = v;
  }
  return entry.factory(values);
}

std::vector<std::string> Registry::names() const {
  std::vector<std::string> out;
  for (const auto& [name, entry] : entries_) out.push_back(name);
  return out;
}

bool Registry::contains(std::string_view name) const { return entries_.find(name) != entries_.end(); }

Result<std::vector<ParamSpec>> Registry::specs(std::string_view name) const {
  const auto it = entries_.find(name);
  if (it == entries_.end()) return UnknownName(name);
  return it->second.specs;
}

Result<std::string> Registry::help(std::string_view name) const {
  const auto it = entries_.find(name);
  if (it == entries_.end()) return UnknownName(name);
  return it->second.help;
}

}  // namespace peeploc::est
