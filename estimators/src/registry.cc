#include "peeploc/estimators/registry.h"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <set>
#include <utility>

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

Status CheckSpecs(const std::string& name, const std::vector<ParamSpec>& specs) {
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
      return MakeError("estimator \"" + name + "\": parameter \"" + s.name + "\" default " +
                       FormatNumber(s.default_value) + " is outside " + Range(s));
    }
  }
  return Status::Ok();
}

std::vector<std::string> SpecNames(const std::vector<ParamSpec>& specs) {
  std::vector<std::string> out;
  for (const ParamSpec& s : specs) out.push_back(s.name);
  return out;
}

const ParamSpec* FindSpec(const std::vector<ParamSpec>& specs, std::string_view name) {
  for (const ParamSpec& s : specs) {
    if (s.name == name) return &s;
  }
  return nullptr;
}

// Defaults filled in, then every given value checked against its spec; `est`
// names the estimator in the messages (registry.h lists them).
Result<ParamValues> Resolve(const std::vector<ParamSpec>& specs,
                            const std::map<std::string, std::string>& params,
                            const std::string& est, const char* kind = "estimator") {
  ParamValues values;
  values.estimator = est;
  for (const ParamSpec& s : specs) {
    if (s.is_choice()) {
      values.choices[s.name] = s.default_choice;
    } else {
      values.numbers[s.name] = s.default_value;
    }
  }
  for (const auto& [key, text] : params) {
    const ParamSpec* spec = FindSpec(specs, key);
    if (spec == nullptr) {
      return MakeError("unknown parameter \"" + key + "\" for " + kind + " \"" + est +
                       "\"; valid: " + Join(SpecNames(specs)));
    }
    const std::string prefix =
        "parameter \"" + key + "\" of " + kind + " \"" + est + "\": ";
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
      return MakeError(prefix + "\"" + text + "\" is not a number; valid range " + Range(*spec));
    }
    if (spec->integer && v != std::floor(v)) {
      return MakeError(prefix + text + " is not an integer; valid range " + Range(*spec));
    }
    if (v < spec->min || v > spec->max) {
      return MakeError(prefix + text + " is out of range " + Range(*spec));
    }
    values.numbers[key] = v;
  }
  return values;
}

// A pair's parameters: the builder's that the locator does not declare, then
// the locator's (so a shared parameter such as margin_m is listed once).
std::vector<ParamSpec> UnionSpecs(const std::vector<ParamSpec>& builder,
                                  const std::vector<ParamSpec>& locator) {
  std::vector<ParamSpec> out;
  for (const ParamSpec& s : builder) {
    if (FindSpec(locator, s.name) == nullptr) out.push_back(s);
  }
  out.insert(out.end(), locator.begin(), locator.end());
  return out;
}

std::vector<ParamSpec> Prefixed(const std::string& prefix, std::vector<ParamSpec> specs) {
  for (ParamSpec& s : specs) s.name = prefix + s.name;
  return specs;
}

}  // namespace

std::map<std::string, std::string> ParamValues::AsStrings() const {
  std::map<std::string, std::string> out;
  for (const auto& [k, v] : numbers) out[k] = FormatNumber(v);
  for (const auto& [k, v] : choices) out[k] = v;
  return out;
}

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
                          EstimatorFactory factory, DataNeeds needs) {
  if (entries_.count(name) != 0) {
    return MakeError("estimator \"" + name + "\" is already registered");
  }
  if (Status s = CheckSpecs(name, specs); !s.ok()) return s;
  Entry entry;
  entry.help = std::move(help);
  entry.specs = std::move(specs);
  entry.factory = std::move(factory);
  entry.needs = needs;
  entries_.emplace(std::move(name), std::move(entry));
  return Status::Ok();
}

namespace {

// Adds a builder or locator entry to `entries` (builders_ or locators_).
template <typename Entries, typename Factory>
Status AddStage(Entries& entries, const char* kind, std::string name, StageInfo info,
                Factory factory) {
  if (entries.count(name) != 0) {
    return MakeError(std::string(kind) + " \"" + name + "\" is already registered");
  }
  if (Status s = CheckSpecs(name, info.specs); !s.ok()) return s;
  entries.emplace(std::move(name), typename Entries::mapped_type{std::move(info), std::move(factory)});
  return Status::Ok();
}

}  // namespace

Status Registry::RegisterBuilder(std::string name, std::string help, std::vector<ParamSpec> specs,
                                 DataNeeds needs, RangingModelKind model,
                                 MapBuilderFactory factory) {
  return AddStage(builders_, "map builder", std::move(name),
                  StageInfo{std::move(help), std::move(specs), needs, model}, std::move(factory));
}

Status Registry::RegisterLocator(std::string name, std::string help, std::vector<ParamSpec> specs,
                                 DataNeeds needs, RangingModelKind model, LocatorFactory factory) {
  return AddStage(locators_, "locator", std::move(name),
                  StageInfo{std::move(help), std::move(specs), needs, model}, std::move(factory));
}

Status Registry::RegisterPair(std::string name, std::string help, const std::string& builder,
                              const std::string& locator) {
  if (entries_.count(name) != 0) {
    return MakeError("estimator \"" + name + "\" is already registered");
  }
  auto stages = Composition(builder + ":" + locator);
  if (!stages.ok()) return stages.error();
  Entry entry;
  entry.help = std::move(help);
  entry.specs = UnionSpecs(stages->first->info.specs, stages->second->info.specs);
  entry.needs = stages->first->info.needs | stages->second->info.needs;
  entry.builder = builder;
  entry.locator = locator;
  entries_.emplace(std::move(name), std::move(entry));
  return Status::Ok();
}

Error Registry::UnknownName(std::string_view name) const {
  return MakeError("unknown estimator \"" + std::string(name) + "\"; valid: " +
                          Join(names()));
}

Result<std::pair<const Registry::BuilderEntry*, const Registry::LocatorEntry*>>
Registry::Composition(std::string_view name) const {
  const size_t colon = name.find(':');
  if (colon == std::string_view::npos) return UnknownName(name);
  const std::string_view b = name.substr(0, colon), l = name.substr(colon + 1);
  const auto bit = builders_.find(b);
  if (bit == builders_.end()) {
    return MakeError("unknown map builder \"" + std::string(b) + "\" in \"" + std::string(name) +
                     "\"; valid: " + Join(builder_names()));
  }
  const auto lit = locators_.find(l);
  if (lit == locators_.end()) {
    return MakeError("unknown locator \"" + std::string(l) + "\" in \"" + std::string(name) +
                     "\"; valid: " + Join(locator_names()));
  }
  const StageInfo& bi = bit->second.info;
  const StageInfo& li = lit->second.info;
  if (!ModelProvides(bi.model, li.model)) {
    return MakeError("locator \"" + std::string(l) + "\" needs a " + ToString(li.model) +
                     " map; map builder \"" + std::string(b) + "\" makes " + ToString(bi.model));
  }
  return std::make_pair(&bit->second, &lit->second);
}

Result<Stages> Registry::MakeStages(std::string_view name, const std::string& builder,
                                    const std::string& locator, bool composed,
                                    const std::map<std::string, std::string>& params) const {
  auto stages = Composition(builder + ":" + locator);
  if (!stages.ok()) return stages.error();
  const auto& [b, l] = stages.value();
  const std::string est(name);
  std::map<std::string, std::string> bp, lp;
  for (const auto& [key, text] : params) {
    if (composed) {
      if (key.rfind("map.", 0) == 0 && FindSpec(b->info.specs, key.substr(4)) != nullptr) {
        bp[key.substr(4)] = text;
        continue;
      }
      if (key.rfind("locate.", 0) == 0 && FindSpec(l->info.specs, key.substr(7)) != nullptr) {
        lp[key.substr(7)] = text;
        continue;
      }
    } else {
      // A plain name goes to every stage that declares it (margin_m: both).
      const bool in_b = FindSpec(b->info.specs, key) != nullptr;
      const bool in_l = FindSpec(l->info.specs, key) != nullptr;
      if (in_b) bp[key] = text;
      if (in_l) lp[key] = text;
      if (in_b || in_l) continue;
    }
    std::vector<ParamSpec> valid = UnionSpecs(b->info.specs, l->info.specs);
    if (composed) {
      valid = Prefixed("map.", b->info.specs);
      const auto w = Prefixed("locate.", l->info.specs);
      valid.insert(valid.end(), w.begin(), w.end());
    }
    return MakeError("unknown parameter \"" + key + "\" for estimator \"" + est +
                     "\"; valid: " + Join(SpecNames(valid)));
  }
  auto bv = Resolve(b->info.specs, bp, est);
  if (!bv.ok()) return bv.error();
  auto lv = Resolve(l->info.specs, lp, est);
  if (!lv.ok()) return lv.error();
  auto bs = b->factory(bv.value());
  if (!bs.ok()) return bs.error();
  auto ls = l->factory(lv.value());
  if (!ls.ok()) return ls.error();
  return Stages{std::move(bs).value(), std::move(ls).value()};
}

Result<Stages> Registry::CreateStages(std::string_view name,
                                      const std::map<std::string, std::string>& params) const {
  const auto it = entries_.find(name);
  if (it != entries_.end()) {
    if (it->second.builder.empty()) {
      return MakeError("estimator \"" + std::string(name) + "\" has no map builder and locator");
    }
    return MakeStages(name, it->second.builder, it->second.locator, false, params);
  }
  const size_t colon = name.find(':');
  if (colon == std::string_view::npos) return UnknownName(name);
  return MakeStages(name, std::string(name.substr(0, colon)), std::string(name.substr(colon + 1)),
                    true, params);
}

Result<std::unique_ptr<Estimator>> Registry::Create(
    std::string_view name, const std::map<std::string, std::string>& params) const {
  const auto it = entries_.find(name);
  if (it != entries_.end() && it->second.builder.empty()) {
    auto values = Resolve(it->second.specs, params, std::string(name));
    if (!values.ok()) return values.error();
    auto created = it->second.factory(values.value());
    if (created.ok()) created.value()->params_ = values->AsStrings();
    return created;
  }
  auto stages = CreateStages(name, params);
  if (!stages.ok()) return stages.error();
  std::unique_ptr<Estimator> staged = MakeStagedEstimator(
      std::string(name), std::move(stages->builder), std::move(stages->locator));
  // The pair's (or composition's) parameters under the names `params` uses:
  // its specs are the union of the stages' (map.X, locate.X for compositions),
  // and CreateStages has validated `params` against them.
  auto specs = this->specs(name);
  if (specs.ok()) {
    auto values = Resolve(specs.value(), params, std::string(name));
    if (values.ok()) staged->params_ = values->AsStrings();
  }
  return staged;
}

namespace {

template <typename Entries>
std::vector<std::string> KeysOf(const Entries& entries) {
  std::vector<std::string> out;
  for (const auto& [name, entry] : entries) out.push_back(name);
  return out;
}

// The stage `name` of `entries` (builders_ or locators_), or an error listing them.
template <typename Entries>
Result<const typename Entries::mapped_type*> FindStage(const Entries& entries,
                                                       std::string_view name, const char* kind) {
  const auto it = entries.find(name);
  if (it == entries.end()) {
    return MakeError("unknown " + std::string(kind) + " \"" + std::string(name) + "\"; valid: " +
                     Join(KeysOf(entries)));
  }
  return &it->second;
}

// A stage created directly under its own name (not through an estimator).
template <typename Entries>
auto CreateStage(const Entries& entries, std::string_view name, const char* kind,
                 const std::map<std::string, std::string>& params)
    -> decltype(entries.begin()->second.factory(ParamValues{})) {
  auto entry = FindStage(entries, name, kind);
  if (!entry.ok()) return entry.error();
  auto values = Resolve(entry.value()->info.specs, params, std::string(name));
  if (!values.ok()) return values.error();
  return entry.value()->factory(values.value());
}

}  // namespace

Result<std::unique_ptr<MapBuilder>> Registry::CreateBuilder(
    std::string_view name, const std::map<std::string, std::string>& params) const {
  return CreateStage(builders_, name, "map builder", params);
}

Result<std::unique_ptr<Locator>> Registry::CreateLocator(
    std::string_view name, const std::map<std::string, std::string>& params) const {
  return CreateStage(locators_, name, "locator", params);
}

std::vector<std::string> Registry::names() const { return KeysOf(entries_); }
std::vector<std::string> Registry::builder_names() const { return KeysOf(builders_); }
std::vector<std::string> Registry::locator_names() const { return KeysOf(locators_); }

bool Registry::contains(std::string_view name) const {
  return entries_.find(name) != entries_.end() || Composition(name).ok();
}

Result<std::vector<ParamSpec>> Registry::specs(std::string_view name) const {
  const auto it = entries_.find(name);
  if (it != entries_.end()) return it->second.specs;
  auto c = Composition(name);
  if (!c.ok()) return c.error();
  auto v = Prefixed("map.", c->first->info.specs);
  auto w = Prefixed("locate.", c->second->info.specs);
  v.insert(v.end(), w.begin(), w.end());
  return v;
}

Result<std::string> Registry::help(std::string_view name) const {
  const auto it = entries_.find(name);
  if (it != entries_.end()) return it->second.help;
  auto c = Composition(name);
  if (!c.ok()) return c.error();
  return "map: " + c->first->info.help + "; locate: " + c->second->info.help;
}

Result<DataNeeds> Registry::needs(std::string_view name) const {
  const auto it = entries_.find(name);
  if (it != entries_.end()) return it->second.needs;
  auto c = Composition(name);
  if (!c.ok()) return c.error();
  return c->first->info.needs | c->second->info.needs;
}

Result<StageInfo> Registry::builder_info(std::string_view name) const {
  auto entry = FindStage(builders_, name, "map builder");
  if (!entry.ok()) return entry.error();
  return entry.value()->info;
}

Result<StageInfo> Registry::locator_info(std::string_view name) const {
  auto entry = FindStage(locators_, name, "locator");
  if (!entry.ok()) return entry.error();
  return entry.value()->info;
}

std::optional<std::pair<std::string, std::string>> Registry::stages_of(
    std::string_view name) const {
  const auto it = entries_.find(name);
  if (it != entries_.end()) {
    if (it->second.builder.empty()) return std::nullopt;
    return std::make_pair(it->second.builder, it->second.locator);
  }
  if (!Composition(name).ok()) return std::nullopt;
  const size_t colon = name.find(':');
  return std::make_pair(std::string(name.substr(0, colon)), std::string(name.substr(colon + 1)));
}

std::string DescribeParam(const ParamSpec& spec) {
  if (spec.is_choice()) {
    std::string s;
    for (const std::string& c : spec.choices) {
      if (!s.empty()) s += "|";
      s += c;
    }
    s += " (default ";
    s += spec.default_choice;
    s += ")";
    return s;
  }
  std::string s = "default ";
  s += FormatNumber(spec.default_value);
  if (!spec.unit.empty()) {
    s += " ";
    s += spec.unit;
  }
  s += ", range ";
  s += Range(spec);
  return s;
}

Result<bool> Registry::supports_floors(std::string_view name) const {
  if (!contains(name)) return UnknownName(name);
  if (auto stages = stages_of(name)) {
    return builders_.find(stages->first)->second.info.supports_floors &&
           locators_.find(stages->second)->second.info.supports_floors;
  }
  return entries_.find(name)->second.supports_floors;
}

Status Registry::DeclareSupportsFloors(std::string_view name) {
  bool found = false;
  if (auto it = entries_.find(name); it != entries_.end() && it->second.builder.empty()) {
    it->second.supports_floors = found = true;
  }
  if (auto it = builders_.find(name); it != builders_.end()) it->second.info.supports_floors = found = true;
  if (auto it = locators_.find(name); it != locators_.end()) it->second.info.supports_floors = found = true;
  if (!found) return UnknownName(name);
  return Status::Ok();
}

// ---- trackers (tracker.h) ----------------------------------------------------

Status Registry::RegisterTracker(std::string name, std::string help, std::vector<ParamSpec> specs,
                                 RangingModelKind model, TrackerFactory factory) {
  if (trackers_.count(name) != 0) return MakeError("tracker \"" + name + "\" registered twice");
  if (Status s = CheckSpecs(name, specs); !s.ok()) return s;
  trackers_[name] = TrackerEntry{StageInfo{std::move(help), std::move(specs), 0, model},
                                 std::move(factory)};
  return Status::Ok();
}

Result<std::unique_ptr<Tracker>> Registry::CreateTracker(
    std::string_view name, const std::map<std::string, std::string>& params) const {
  const auto it = trackers_.find(name);
  if (it == trackers_.end()) {
    return MakeError("unknown tracker \"" + std::string(name) + "\"; valid: " +
                     Join(tracker_names()));
  }
  auto values = Resolve(it->second.info.specs, params, std::string(name), "tracker");
  if (!values.ok()) return values.error();
  return it->second.factory(values.value());
}

std::vector<std::string> Registry::tracker_names() const {
  std::vector<std::string> out;
  for (const auto& [name, entry] : trackers_) out.push_back(name);
  return out;
}

Result<StageInfo> Registry::tracker_info(std::string_view name) const {
  const auto it = trackers_.find(name);
  if (it == trackers_.end()) {
    return MakeError("unknown tracker \"" + std::string(name) + "\"; valid: " +
                     Join(tracker_names()));
  }
  return it->second.info;
}

}  // namespace peeploc::est
