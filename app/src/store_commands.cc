// `peeploc map update|show|export` and `peeploc locate`: the AP map store
// (paper Sections 3.2 and 4.1; docs/store.md).
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <initializer_list>
#include <string>
#include <utility>

#include "commands.h"
#include "peeploc/analysis/errors.h"
#include "peeploc/analysis/json.h"
#include "peeploc/analysis/report.h"
#include "peeploc/eval/crlb.h"
#include "peeploc/eval/run.h"
#include "peeploc/io/dataset_io.h"
#include "peeploc/store/map_store.h"

namespace peeploc::app {
namespace {

int Fail(const char* command, const Error& error, int status) {
  std::fprintf(stderr, "peeploc %s: %s\n", command, error.ToString().c_str());
  return status;
}

Error Usage(std::string message) {
  Error e;
  e.message = std::move(message);
  return e;
}

// "k=v,k=v" -> map (values of the `peeploc` estimator's parameters).
Result<std::map<std::string, std::string>> ParseParams(const std::string& text) {
  std::map<std::string, std::string> out;
  size_t b = 0;
  while (b <= text.size()) {
    size_t e = text.find(',', b);
    if (e == std::string::npos) e = text.size();
    const std::string item = text.substr(b, e - b);
    const size_t eq = item.find('=');
    if (eq == std::string::npos || eq == 0) {
      return Usage("option --param: expected NAME=VALUE[,NAME=VALUE...], got '" + item + "'");
    }
    out[item.substr(0, eq)] = item.substr(eq + 1);
    b = e + 1;
  }
  return out;
}

Result<store::GeodeticOrigin> ParseOrigin(const std::string& text) {
  store::GeodeticOrigin o;
  double v[3] = {0, 0, 0};
  int n = 0;
  size_t b = 0;
  while (b <= text.size() && n < 4) {
    size_t e = text.find(',', b);
    if (e == std::string::npos) e = text.size();
    const std::string item = text.substr(b, e - b);
    char* end = nullptr;
    const double x = std::strtod(item.c_str(), &end);
    if (item.empty() || end != item.c_str() + item.size() || n >= 3) {
      return Usage("option --origin: expected LAT,LON[,ALT] in degrees and m, got '" + text + "'");
    }
    v[n++] = x;
    b = e + 1;
  }
  if (n < 2 || v[0] < -90 || v[0] > 90 || v[1] < -180 || v[1] > 180) {
    return Usage("option --origin: expected LAT in [-90, 90], LON in [-180, 180], got '" + text + "'");
  }
  o.lat_deg = v[0];
  o.lon_deg = v[1];
  o.alt_m = v[2];
  return o;
}

Result<int64_t> ParsePositive(const ParsedArgs& args, const std::string& name, int64_t def) {
  auto text = args.Get(name);
  if (!text) return def;
  auto v = ParseUnsigned(name, *text);
  if (!v.ok()) return v.error();
  if (v.value() < 1 || v.value() > (1ULL << 40)) {
    return Usage("option --" + name + ": expected an integer >= 1, got '" + *text + "'");
  }
  return static_cast<int64_t>(v.value());
}

// --walks B:E keeps the crowd rows of walks [B, E): one "day" of a simulated crowd.
Status SelectWalks(const std::string& text, Observations* obs) {
  const size_t colon = text.find(':');
  auto bad = [&] {
    return Usage("option --walks: expected B:E with 0 <= B < E <= " +
                 std::to_string(obs->walks.size()) + ", got '" + text + "'");
  };
  if (colon == std::string::npos) return bad();
  auto b = ParseUnsigned("walks", text.substr(0, colon));
  auto e = ParseUnsigned("walks", text.substr(colon + 1));
  if (!b.ok() || !e.ok() || b.value() >= e.value() || e.value() > obs->walks.size()) return bad();
  const auto lo = static_cast<int32_t>(b.value()), hi = static_cast<int32_t>(e.value());
  CrowdTable out;
  const CrowdTable& c = obs->crowd;
  for (size_t i = 0; i < c.size(); ++i) {
    if (c.walk[i] < lo || c.walk[i] >= hi) continue;
    out.time_ns.push_back(c.time_ns[i]);
    out.walk.push_back(c.walk[i]);
    out.est_x_m.push_back(c.est_x_m[i]);
    out.est_y_m.push_back(c.est_y_m[i]);
    out.ap.push_back(c.ap[i]);
    out.rtt_cycles.push_back(c.rtt_cycles[i]);
    out.rtt_ns.push_back(c.rtt_ns[i]);
    if (!c.rssi_dbm.empty()) out.rssi_dbm.push_back(c.rssi_dbm[i]);
  }
  obs->crowd = std::move(out);
  return Status::Ok();
}

}  // namespace

// Which building: --building, else the only building of the store, else the
// dataset's scenario name.
Result<std::string> ResolveBuilding(store::MapStore& s, const ParsedArgs& args,
                                    const Observations* obs) {
  if (auto b = args.Get("building")) return *b;
  if (obs != nullptr && !obs->meta.scenario_name.empty()) return obs->meta.scenario_name;
  auto all = s.Buildings();
  if (!all.ok()) return all.error();
  if (all->size() == 1) return all->front();
  if (all->empty()) return Usage("the store holds no building yet (run `peeploc map update`)");
  std::string list;
  for (const auto& b : all.value()) list += (list.empty() ? "" : ", ") + b;
  return Usage("the store holds several buildings (" + list + "); choose one with --building");
}

namespace {

// ---- map --------------------------------------------------------------------

// `map show`'s mark of an AP's change state (docs/store.md).
std::string ChangeMark(const store::StoredAp& a) {
  std::string mark;
  if (!a.change_kind.empty()) mark += " [" + a.change_kind + " in batch " + std::to_string(a.changed_batch) + "]";
  if (a.held) mark += " [held after " + std::to_string(a.moves) + " moves]";
  return mark;
}

// `map update --json`: peeploc-map-update/1 (docs/store.md).
using IntFields = std::initializer_list<std::pair<const char*, int64_t>>;
using NumberFields = std::initializer_list<std::pair<const char*, double>>;
void WriteFields(analysis::JsonWriter& w, IntFields ints, NumberFields numbers) {
  for (const auto& [key, value] : ints) w.Key(key).Int(value);
  for (const auto& [key, value] : numbers) w.Key(key).Number(value);
}

std::string UpdateJson(const store::UpdateReport& r) {
  analysis::JsonWriter w;
  w.BeginObject();
  w.Key("schema").String("peeploc-map-update/1");
  w.Key("building").String(r.building_id);
  WriteFields(w,
              {{"batch", r.batch}, {"aps_total", r.aps_total}, {"aps_new", r.aps_new},
               {"aps_aged_out", r.aps_aged_out}, {"aps_converged", r.aps_converged},
               {"samples_added", r.samples_added}},
              {{"change_threshold", r.change_threshold}});
  w.Key("aps_tested").Int(r.aps_tested);
  w.Key("aps").BeginArray();
  for (const auto& a : r.aps) {
    w.BeginObject();
    w.Key("bssid").String(a.bssid);
    w.Key("status").String(est::ToString(a.status));
    WriteFields(w, {}, {{"x_m", a.x_m}, {"y_m", a.y_m}, {"offset_ns", a.offset_ns}});
    w.Key("change_kind").String(a.change_kind);
    WriteFields(w, {{"changed_batch", a.changed_batch}, {"moves", a.moves}}, {});
    w.Key("held").Bool(a.held);
    w.EndObject();
  }
  w.EndArray();
  w.Key("tests").BeginArray();
  for (const auto& t : r.tests) {
    w.BeginObject();
    w.Key("ap").String(t.bssid);
    w.Key("tested").Bool(t.tested);
    WriteFields(w, {}, {{"median_abs_ns", t.median_abs_ns}, {"z", t.z}});
    w.EndObject();
  }
  w.EndArray();
  w.Key("changes").BeginArray();
  for (const auto& c : r.changes) {
    w.BeginObject();
    w.Key("ap").String(c.bssid);
    w.Key("kind").String(c.kind);
    WriteFields(w, {{"batch", c.batch}}, {{"evidence", c.evidence}, {"shift_m", c.shift_m}});
    w.EndObject();
  }
  w.EndArray();
  w.EndObject();
  return w.str();
}

CommandSpec MapSpec() {
  return {"map",
          "update, show or export the AP map store (SQLite or PostgreSQL)",
          "update --store URI --data crowd.h5 [--building ID] | show --store URI [--building ID]"
          " | export --store URI [--format csv|json] [-o FILE]",
          "The AP map store (paper Sections 3.2 and 4.1; docs/store.md). URI forms:\n"
          "sqlite:///abs/path/map.db, sqlite:rel.db or a plain path (SQLite, one file,\n"
          "created on first use) and postgresql://user@host:port/db (shared server).\n"
          "\n"
          "  update  folds the crowd batch of a dataset (from `peeploc simulate`, import or\n"
          "          ingest) into the building's map in one transaction: per-AP sample\n"
          "          reservoirs (Algorithm R), new APs discovered, APs not heard for\n"
          "          --age-out batches dropped, the map refitted with the `peeploc`\n"
          "          estimator (Eq. 6, Eq. 7, per-device offsets; or --estimator's). Several\n"
          "          processes may update one store at once; a batch already applied is\n"
          "          refused (exit 1).\n"
          "          Change detection (on by default): an AP whose batch residuals leave\n"
          "          their batch-to-batch spread is re-mapped from the new samples only and\n"
          "          marked moved or replaced; an AP heard in every batch that goes silent\n"
          "          while its neighbours are heard is marked removed.\n"
          "  show    prints a summary and the AP table of the building.\n"
          "  export  writes the map as CSV (one row per AP) or JSON (peeploc-map/3).",
          {"ACTION"},
          {{"store", 's', "URI", "the map store (required)"},
           {"data", 'd', "FILE", "update: the dataset (HDF5) whose crowd rows are the new batch"},
           {"building", 'b', "ID",
            "building id (default: the dataset's scenario name; for show/export the only "
            "building of the store)"},
           {"walks", 0, "B:E",
            "update: use only the crowd rows of walks [B, E) (a daily batch of one simulated "
            "crowd; the seed also places the APs, so days are walk subsets)"},
           {"reservoir", 0, "N", "update: crowd samples kept per AP (default 4096)"},
           {"age-out", 0, "K", "update: drop APs not heard in the last K batches (default 7)"},
           {"pool-devices", 0, "",
            "update: treat all crowd device models as one (no online device offsets)"},
           {"origin", 0, "LAT,LON[,ALT]",
            "update: geodetic origin of the building's local frame (deg, deg, m)"},
           {"estimator", 'e', "NAME",
            "update: the estimator whose map builder refits the building: peeploc (default) "
            "or peeploc_nlos (docs/store.md \"Map builder\"); locate serves with its locator"},
           {"param", 0, "NAME=VALUE,...",
            "update: parameters of that estimator for the refit (see `peeploc "
            "estimators`)"},
           {"source", 0, "TEXT", "update: provenance label of the batch (default: the data path)"},
           {"format", 'f', "csv|json", "export: output format (default csv)"},
           {"output", 'o', "FILE", "export: write to FILE instead of stdout"},
           {"quiet", 'q', "", "update: print nothing on success"},
           {"no-detect-changes", 0, "",
            "update: no change detection (moved / replaced / removed APs, docs/store.md)"},
           {"change-false-alarm", 0, "P",
            "update: false-alarm rate of the change test per AP and batch (default 0.005)"},
           {"hold-after", 0, "N",
            "update: hold an AP (not served to locate) after N detected moves (default 3)"},
           {"json", 0, "", "update: print 'peeploc-map-update/1' (per-AP status, change tests and changes)"}}};
}

int RunMap(const ParsedArgs& args) {
  const std::string action = args.positionals[0];
  if (action != "update" && action != "show" && action != "export") {
    return Fail("map", Usage("unknown action '" + action + "'; valid: update, show, export"), 2);
  }
  auto uri = args.Get("store");
  if (!uri) return Fail("map", Usage("missing --store URI (see `peeploc map --help`)"), 2);
  if (auto p = store::ParseStoreUri(*uri); !p.ok()) return Fail("map", p.error(), 2);

  if (action == "update") {
    auto data = args.Get("data");
    if (!data) return Fail("map", Usage("update needs --data FILE"), 2);
    store::UpdateOptions options;
    options.building_id = args.Get("building").value_or("");
    options.source = args.Get("source").value_or(*data);
    auto cap = ParsePositive(args, "reservoir", options.reservoir_capacity);
    if (!cap.ok()) return Fail("map", cap.error(), 2);
    options.reservoir_capacity = cap.value();
    auto age = ParsePositive(args, "age-out", options.age_out_batches);
    if (!age.ok()) return Fail("map", age.error(), 2);
    options.age_out_batches = age.value();
    options.learn_device_offsets = !args.Has("pool-devices");
    options.detect_changes = !args.Has("no-detect-changes");
    options.estimator = args.Get("estimator").value_or(options.estimator);
    if (auto p = args.Get("change-false-alarm")) {
      char* end = nullptr;
      const double v = std::strtod(p->c_str(), &end);
      if (p->empty() || *end != '\0' || !(v > 0.0 && v < 1.0)) {
        return Fail("map", Usage("option --change-false-alarm: expected a number in (0, 1), got '" +
                                 *p + "'"), 2);
      }
      options.change_false_alarm = v;
    }
    auto hold = ParsePositive(args, "hold-after", options.hold_after_moves);
    if (!hold.ok()) return Fail("map", hold.error(), 2);
    options.hold_after_moves = hold.value();
    if (auto o = args.Get("origin")) {
      auto origin = ParseOrigin(*o);
      if (!origin.ok()) return Fail("map", origin.error(), 2);
      options.origin = origin.value();
    }
    if (auto p = args.Get("param")) {
      auto params = ParseParams(*p);
      if (!params.ok()) return Fail("map", params.error(), 2);
      options.estimator_params = params.value();
    }
    auto dataset = io::ReadDataset(*data);
    if (!dataset.ok()) return Fail("map", dataset.error(), 2);
    if (auto w = args.Get("walks")) {
      if (Status st = SelectWalks(*w, &dataset->obs); !st.ok()) return Fail("map", st.error(), 2);
    }
    auto s = store::MapStore::Open(*uri);
    if (!s.ok()) return Fail("map", s.error(), 1);
    auto report = s.value()->Update(dataset->obs, options);
    if (!report.ok()) {
      const bool bad_input = report.error().key == "reservoir_capacity" ||
                             report.error().key == "age_out_batches" ||
                             report.error().message.rfind("unknown parameter", 0) == 0 ||
                             report.error().message.rfind("parameter ", 0) == 0 ||
                             report.error().message.rfind("unknown estimator", 0) == 0;
      return Fail("map", report.error(), bad_input ? 2 : 1);
    }
    if (args.Has("json")) {
      std::fputs(UpdateJson(report.value()).c_str(), stdout);
      std::fputc('\n', stdout);
    } else if (!args.Has("quiet")) {
      const auto& r = report.value();
      std::printf("building %s: batch %lld, %lld APs (%lld new, %lld aged out, %lld converged), "
                  "%lld samples, %lld device model(s)\n",
                  r.building_id.c_str(), static_cast<long long>(r.batch),
                  static_cast<long long>(r.aps_total), static_cast<long long>(r.aps_new),
                  static_cast<long long>(r.aps_aged_out), static_cast<long long>(r.aps_converged),
                  static_cast<long long>(r.samples_added), static_cast<long long>(r.devices));
      for (const auto& c : r.changes) {
        std::printf("change: %s %s in batch %lld (evidence %.3g)\n", c.bssid.c_str(), c.kind.c_str(),
                    static_cast<long long>(c.batch), c.evidence);
      }
    }
    return 0;
  }

  auto s = store::MapStore::Open(*uri);
  if (!s.ok()) return Fail("map", s.error(), 1);
  auto building = ResolveBuilding(*s.value(), args, nullptr);
  if (!building.ok()) return Fail("map", building.error(), 2);
  auto map = s.value()->Load(building.value());
  if (!map.ok()) return Fail("map", map.error(), 1);

  if (action == "show") {
    const auto& b = map->building;
    std::printf("building %s: bounds [%g, %g] x [%g, %g] m, %lld batches, map version %lld\n",
                b.id.c_str(), b.bounds.min.x, b.bounds.max.x, b.bounds.min.y, b.bounds.max.y,
                static_cast<long long>(b.batches), static_cast<long long>(b.map_version));
    if (b.origin) {
      std::printf("origin: %.8f, %.8f, %.2f m\n", b.origin->lat_deg, b.origin->lon_deg,
                  b.origin->alt_m);
    }
    for (const auto& d : map->devices) {
      std::printf("device %-20s offset %10.3f ns %s\n", d.device_model.c_str(), d.offset_ns,
                  d.known ? "" : "(unknown)");
    }
    // A multi-floor map (schema 5, docs/store.md "Floors") adds each AP's
    // floor and height after y_m; a 2-D map's table is as it was.
    const bool floors = std::any_of(map->aps.begin(), map->aps.end(),
                                    [](const store::StoredAp& a) { return a.floor >= 0; });
    std::printf("%-17s %9s %9s%s %10s %8s %7s %7s %5s %s\n", "bssid", "x_m", "y_m",
                floors ? " floor     z_m" : "", "offset_ns", "slope", "samples", "heard", "ver",
                "status");
    for (const auto& a : map->aps) {
      char floor[32] = "";
      if (floors) std::snprintf(floor, sizeof floor, " %5d %7.3f", a.floor, a.z_m);
      std::printf("%-17s %9.3f %9.3f%s %10.2f %8.4f %7lld %7lld %5lld %s%s\n", a.bssid.c_str(), a.x_m,
                  a.y_m, floor, a.offset_ns, a.slope_ns_per_m, static_cast<long long>(a.fit_samples),
                  static_cast<long long>(a.last_heard_batch), static_cast<long long>(a.version),
                  est::ToString(a.status), ChangeMark(a).c_str());
    }
    for (const auto& c : map->changes) {
      std::printf("change: batch %lld %s %s (evidence %.3g, shift %.2f m)\n",
                  static_cast<long long>(c.batch), c.bssid.c_str(), c.kind.c_str(), c.evidence,
                  c.shift_m);
    }
    return 0;
  }

  const std::string format = args.Get("format").value_or("csv");
  if (format != "csv" && format != "json") {
    return Fail("map", Usage("option --format: expected csv or json, got '" + format + "'"), 2);
  }
  const std::string text = format == "csv" ? store::MapCsv(map.value()) : store::MapJson(map.value());
  if (auto out = args.Get("output")) {
    std::ofstream f(*out, std::ios::binary | std::ios::trunc);
    f << text;
    f.close();
    if (!f) {
      Error e;
      e.file = *out;
      e.message = "cannot write";
      return Fail("map", e, 1);
    }
  } else {
    std::fputs(text.c_str(), stdout);
  }
  return 0;
}

// ---- locate -------------------------------------------------------------------

CommandSpec LocateSpec() {
  return {"locate",
          "localize test readings against a stored AP map only (the phone's path)",
          "--store URI --data test.h5 [--building ID] [--json]",
          "Reads the test points and readings of the dataset FILE and fixes each point by\n"
          "Eq. 8 against the building's map in the store only (positions, offsets c_j,\n"
          "slopes alpha_j and the device model's offset), as a phone does after\n"
          "downloading the map. The crowd rows of FILE are not used. Prints the client\n"
          "(and AP) error statistics like `peeploc run` (estimator name `peeploc`); when\n"
          "the store holds the map fitted from the same crowd the output equals\n"
          "`peeploc run --data FILE --estimators peeploc`.",
          {},
          {{"store", 's', "URI", "the map store (required)"},
           {"data", 'd', "FILE", "the dataset (HDF5) with the test readings (required)"},
           {"building", 'b', "ID", "building id (default: the dataset's scenario name)"},
           {"no-device-offsets", 0, "", "apply no device offsets (all devices as the reference)"},
           {"param", 0, "NAME=VALUE,...",
            "client-fit parameters of the `peeploc` estimator (margin_m, aggregate, "
            "client_grid_cells, client_starts, max_iterations, floor_prior)"},
           {"json", 0, "", "print the results as JSON ('peeploc-results/1') instead of a table"}}};
}

int RunLocate(const ParsedArgs& args) {
  auto uri = args.Get("store");
  if (!uri) return Fail("locate", Usage("missing --store URI (see `peeploc locate --help`)"), 2);
  if (auto p = store::ParseStoreUri(*uri); !p.ok()) return Fail("locate", p.error(), 2);
  auto data = args.Get("data");
  if (!data) return Fail("locate", Usage("missing --data FILE (see `peeploc locate --help`)"), 2);
  store::LocateOptions options;
  options.apply_device_offsets = !args.Has("no-device-offsets");
  if (auto p = args.Get("param")) {
    auto params = ParseParams(*p);
    if (!params.ok()) return Fail("locate", params.error(), 2);
    options.estimator_params = params.value();
  }
  auto dataset = io::ReadDataset(*data);
  if (!dataset.ok()) return Fail("locate", dataset.error(), 2);
  auto s = store::MapStore::Open(*uri);
  if (!s.ok()) return Fail("locate", s.error(), 1);
  auto building = ResolveBuilding(*s.value(), args, &dataset->obs);
  if (!building.ok()) return Fail("locate", building.error(), 2);
  auto map = s.value()->Load(building.value());
  if (!map.ok()) return Fail("locate", map.error(), 1);
  auto output = store::Locate(map.value(), dataset->obs, options);
  if (!output.ok()) return Fail("locate", output.error(), 2);
  std::vector<analysis::NamedOutput> outputs;
  outputs.push_back({store::ServingEstimator(map.value()), std::move(output).value(),
                     options.estimator_params});
  // Scored by the eval library's path, as `peeploc run --data` scores.
  auto outcome = eval::ScoreOutputs(dataset.value(), std::move(outputs), dataset->obs.meta.scenario_name);
  if (!outcome.ok()) return Fail("locate", outcome.error(), 1);
  analysis::RunErrors* errors = &outcome->errors;
  // The Cramér-Rao bounds, as `peeploc run` attaches them (docs/crlb.md).
  if (auto st = eval::AttachCrlb(nullptr, dataset.value(), errors); !st.ok())
    return Fail("locate", st.error(), 1);
  if (args.Has("json")) {
    // peeploc-results/1 plus `held_aps`: the BSSIDs not served (docs/store.md).
    std::string json = analysis::RunJson(*errors);
    std::string held;
    for (const auto& a : map->aps) {
      if (a.held) held += (held.empty() ? "" : ", ") + analysis::JsonQuote(a.bssid);
    }
    const size_t close = json.find_last_of('}');
    if (close != std::string::npos) {
      json.resize(json.find_last_not_of(" \n", close - 1) + 1);
      json += ",\n  \"held_aps\": [" + held + "]\n}";
    }
    std::fputs(json.c_str(), stdout);
    std::fputc('\n', stdout);
  } else {
    std::fputs(analysis::RunTable(*errors).c_str(), stdout);
  }
  return 0;
}

}  // namespace

void AddStoreCommands(const AddCommand& add) {
  add(MapSpec(), RunMap);
  add(LocateSpec(), RunLocate);
}

}  // namespace peeploc::app
