// `peeploc validate` and `peeploc simulate`.
#include <unistd.h>

#include <charconv>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <set>
#include <string>

#include "commands.h"
#include "peeploc/app/pipeline.h"
#include "peeploc/io/dataset_io.h"
#include "peeploc/sim/aps.h"
#include "peeploc/sim/building.h"
#include "peeploc/sim/firmware_loop.h"
#include "peeploc/sim/geojson_building.h"
#include "peeploc/sim/scenario_loader.h"
#include "peeploc/sim/simulate.h"
#include "peeploc/sweep/spec.h"

namespace peeploc::app {
namespace {

// Whether the file is a sweep spec (docs/sweeps.md) rather than a scenario: it
// has a top-level `base:`, `grid:` or `cases:` key, which no scenario has. An
// unreadable file is left to the scenario loader's error.
bool IsSweepSpec(const std::string& path) {
  std::ifstream in(path);
  for (std::string line; std::getline(in, line);) {
    for (const char* key : {"base:", "grid:", "cases:"}) {
      if (line.rfind(key, 0) == 0) return true;
    }
  }
  return false;
}

// `peeploc validate SPEC` on a sweep spec: the checks `peeploc sweep` makes
// before running (every point's scenario, key path and estimator key), nothing run.
int ValidateSweep(const std::string& path, bool quiet) {
  auto plan = sweep::LoadSweepFile(path, &BuiltinRegistry());
  if (!plan.ok()) return FailCommand("validate", plan.error(), 2);
  if (!quiet) {
    std::printf("%s: ok: sweep '%s', %zu points x %lld replicates = %lld runs\n", path.c_str(),
                plan->name.c_str(), plan->points.size(), static_cast<long long>(plan->replicates),
                static_cast<long long>(plan->num_runs()));
  }
  return 0;
}

// `validate --write-geojson FILE`: the built building as a floorplan
// (sim/geojson_building.h), via a temporary file renamed at the end.
int WriteGeoJson(const sim::Scenario& scenario, const std::string& path) {
  auto building = sim::BuildBuilding(scenario);
  if (!building.ok()) return FailCommand("validate", building.error(), 2);
  const std::string temp = path + ".tmp-" + std::to_string(::getpid());
  std::ofstream(temp, std::ios::binary | std::ios::trunc) << sim::BuildingToGeoJson(scenario, building.value());
  std::error_code ec;
  if (std::filesystem::file_size(temp, ec) == 0 || ec) {
    std::filesystem::remove(temp, ec);
    return FailCommand("validate", MakeError("cannot write " + path), 1);
  }
  std::filesystem::rename(temp, path, ec);
  if (ec) {
    std::filesystem::remove(temp, ec);
    return FailCommand("validate", MakeError("cannot rename " + temp + " to " + path + ": " + ec.message()), 1);
  }
  return 0;
}

}  // namespace

CommandSpec ValidateSpec() {
  return {"validate",
          "check a scenario or sweep spec YAML without simulating",
          "SCENARIO | SWEEP_SPEC",
          "Loads SCENARIO and validates every key (types, ranges, unknown and missing\n"
          "keys, cross references) before any work. Errors name file:line:column and\n"
          "the key path, and exit with status 2. docs/scenarios.md lists every key.\n"
          "A sweep spec (a file with a top-level base:, grid: or cases:, docs/sweeps.md)\n"
          "is validated as `peeploc sweep` would before running: its base scenario,\n"
          "every key path and every point's resolved scenario.\n"
          "--write-geojson FILE writes the scenario's building (generated or explicit)\n"
          "as a GeoJSON floorplan in the local frame, a start for `building.file`\n"
          "(docs/scenarios.md \"GeoJSON floorplan\").",
          {"SCENARIO"},
          {{"quiet", 'q', "", "print nothing on success"},
           {"write-geojson", 0, "FILE", "write the building's walls, outline and entrances as a GeoJSON floorplan (written via a temporary file)"},
           {"overlay", 0, "FILE", "apply a model-level overlay (radio, materials, ap_models, client_models; e.g. from `peeploc calibrate`); repeatable, later wins"}}};
}

int RunValidate(const ParsedArgs& args) {
  if (IsSweepSpec(args.positionals[0])) return ValidateSweep(args.positionals[0], args.Has("quiet"));
  auto scenario = sim::LoadScenarioFileWithOverlays(args.positionals[0], args.GetAll("overlay"));
  if (!scenario.ok()) return FailCommand("validate", scenario.error(), 2);
  if (auto path = args.Get("write-geojson")) {
    if (int status = WriteGeoJson(scenario.value(), *path); status != 0) return status;
  }
  if (!args.Has("quiet")) {
    const auto& s = scenario.value();
    std::printf("%s: ok: scenario '%s', %.2f x %.2f m, %d APs, %d walks, %d test points\n",
                args.positionals[0].c_str(), s.name.c_str(), s.building.length_m,
                s.building.width_m, sim::ScenarioApCount(s), s.crowd.walks, s.test_points.count);
  }
  return 0;
}

CommandSpec SimulateSpec() {
  return {"simulate",
          "simulate a scenario and write the dataset (HDF5)",
          "SCENARIO (-o FILE | --firmware-in-the-loop DIR) [--seed N] [--threads N]",
          "Simulates the building, APs, the crowd's walks and the test points of\n"
          "SCENARIO and writes what the phones saw (/crowd, /walks, /trajectory,\n"
          "/test) and, apart, the ground truth (/truth) to FILE (docs/hdf5-schema.md).\n"
          "The same scenario and seed give a byte-identical file, whatever --threads.\n"
          "\n"
          "--firmware-in-the-loop DIR runs the same scenario through the injector and\n"
          "sniffer firmware (firmware/core on a host HAL, driven by the radio model)\n"
          "and writes what the boards and the phone would have recorded: the sniffer's\n"
          "serial stream and the phone's trajectory per walk (walk_NNN.bin,\n"
          "walk_NNN_trajectory.csv) and the test points (test_points.bin,\n"
          "test_points.csv), ready for `peeploc ingest` (docs/firmware.md). Slower than\n"
          "the default path and single-threaded; with -o the simulator's own dataset\n"
          "is written as well.",
          {"SCENARIO"},
          {{"output", 'o', "FILE",
            "output HDF5 file (required unless --firmware-in-the-loop); written via a temporary file"},
           {"firmware-in-the-loop", 0, "DIR",
            "run the firmware in the loop and write its recording files to DIR (with -o, the simulator's dataset too)"},
           {"seed", 's', "N", "random seed (default: the scenario's seed)"},
           {"threads", 'j', "N", "cores it may use, for walks and test points (default: all cores; the file does not depend on it)"},
           {"quiet", 'q', "", "print no summary"},
           {"overlay", 0, "FILE", "apply a model-level overlay (radio, materials, ap_models, client_models; e.g. from `peeploc calibrate`); repeatable, later wins"}}};
}

// `simulate --firmware-in-the-loop DIR`: the recording files and the ingest
// command that reads them.
int RunFirmwareInTheLoop(const sim::Scenario& scenario, const sim::SimulateOptions& options,
                         const std::string& dir, bool quiet) {
  const auto start = std::chrono::steady_clock::now();
  auto recording = sim::SimulateFirmwareInTheLoop(scenario, options);
  if (!recording.ok()) return FailCommand("simulate", recording.error(), 1);
  auto files = sim::WriteFirmwareRecording(recording.value(), dir);
  if (!files.ok()) return FailCommand("simulate", files.error(), 1);
  if (quiet) return 0;
  const sim::FirmwareLoopStats& s = recording->stats;
  const double run_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("firmware in the loop: %zu walks, %lld walk records, %lld test points "
              "(%lld discarded), %lld test records\n",
              recording->walks.size(), static_cast<long long>(s.walk_records),
              static_cast<long long>(s.test_points), static_cast<long long>(s.test_discarded),
              static_cast<long long>(s.test_records));
  auto u = [](auto count) { return static_cast<unsigned long long>(count); };  // for %llu
  std::printf(
      "  injector: %llu beacons (%llu taken), %llu probes, %llu dummy frames, %llu intervals\n",
      u(s.injector.beacons), u(s.injector.beacons_taken), u(s.injector.probes_sent),
      u(s.injector.dummies_sent), u(s.injector.intervals));
  std::printf(
      "  sniffer: %llu dummies (%llu retries), %llu paired, %llu timeouts, %llu superseded\n",
      u(s.sniffer.dummies), u(s.sniffer.retries), u(s.sniffer.paired), u(s.sniffer.timeouts),
      u(s.sniffer.no_ack));
  std::string streams, trajectories;
  for (size_t w = 0; w < files->walk_streams.size(); ++w) {
    streams += (w ? "," : "") + files->walk_streams[w];
    trajectories += (w ? "," : "") + files->walk_trajectories[w];
  }
  // The building outline: the recording has no floor plan, and the
  // estimators bound their fits by the world (docs/firmware.md).
  auto building = sim::BuildBuilding(scenario);
  if (!building.ok()) return FailCommand("simulate", building.error(), 1);
  const Rect& outline = building->outline;
  std::string bounds;
  for (double v : {outline.min.x, outline.min.y, outline.max.x, outline.max.y}) {
    char text[32];
    // Shortest text that reads back as the same double: ingest gets the exact outline.
    const auto end = std::to_chars(text, text + sizeof text, v).ptr;
    if (!bounds.empty()) bounds += ',';
    bounds.append(text, end);
  }
  std::printf("  wrote %s in %.3f s; ingest with:\n", dir.c_str(), run_s);
  std::printf("  peeploc ingest --replay %s --trajectory %s --test-points %s --test-replay %s "
              "--bounds %s -o FILE\n",
              streams.empty() ? "''" : streams.c_str(),
              trajectories.empty() ? "''" : trajectories.c_str(), files->test_points.c_str(),
              files->test_stream.c_str(), bounds.c_str());
  return 0;
}

int RunSimulate(const ParsedArgs& args) {
  const auto output = args.Get("output");
  const auto fil_dir = args.Get("firmware-in-the-loop");
  if (fil_dir && fil_dir->empty()) {
    return FailCommand("simulate",
                       UsageError("option --firmware-in-the-loop: expected a directory"), 2);
  }
  if ((!output || output->empty()) && !fil_dir) {
    return FailCommand("simulate", UsageError("missing -o FILE (see `peeploc simulate --help`)"),
                       2);
  }
  sim::SimulateOptions options;
  if (auto seed = args.Get("seed")) {
    auto v = ParseUnsigned("seed", *seed);
    if (!v.ok()) return FailCommand("simulate", v.error(), 2);
    options.seed = v.value();
  }
  auto threads = ParseThreadsOption(args, AllCores());
  if (!threads.ok()) return FailCommand("simulate", threads.error(), 2);
  options.threads = threads.value();
  auto scenario = sim::LoadScenarioFileWithOverlays(args.positionals[0], args.GetAll("overlay"));
  if (!scenario.ok()) return FailCommand("simulate", scenario.error(), 2);
  if (fil_dir) {
    if (const int rc = RunFirmwareInTheLoop(scenario.value(), options, *fil_dir,
                                            args.Has("quiet"));
        rc != 0 || !output || output->empty()) {
      return rc;
    }
  }

  const auto start = std::chrono::steady_clock::now();
  sim::SimulateStats stats;
  auto dataset = sim::Simulate(scenario.value(), options, &stats);
  if (!dataset.ok()) return FailCommand("simulate", dataset.error(), 1);
  const auto simulated = std::chrono::steady_clock::now();
  if (auto status = io::WriteDataset(dataset.value(), *output); !status.ok()) {
    return FailCommand("simulate", status.error(), 1);
  }
  const auto written = std::chrono::steady_clock::now();
  if (!args.Has("quiet")) {
    const auto& obs = dataset->obs;
    const double sim_s = std::chrono::duration<double>(simulated - start).count();
    const double write_s = std::chrono::duration<double>(written - simulated).count();
    std::set<int32_t> heard(obs.crowd.ap.begin(), obs.crowd.ap.end());
    std::printf("scenario %s (seed %llu): %.2f x %.2f m, %zu walls, %zu APs\n",
                obs.meta.scenario_name.c_str(), static_cast<unsigned long long>(obs.meta.seed),
                obs.world.bounds.width_m(), obs.world.bounds.height_m(), obs.world.walls.size(),
                obs.aps.size());
    std::printf("  crowd: %zu walks, %zu ranging measurements to %zu APs, %zu trajectory samples\n",
                obs.walks.size(), obs.crowd.size(), heard.size(), obs.trajectory.size());
    if (stats.crowd_rows_kept < stats.crowd_measurements) {
      // crowd.max_samples_per_ap: the file holds a per-AP sample of the rows.
      std::printf("  crowd row budget: kept %lld of %lld delivered crowd measurements\n",
                  static_cast<long long>(stats.crowd_rows_kept),
                  static_cast<long long>(stats.crowd_measurements));
    }
    std::printf("  test points: %zu evaluated, %lld discarded (< 3 APs), %zu readings\n",
                obs.test_points.size(), static_cast<long long>(obs.test_points.discarded),
                obs.test.size());
    std::printf("  protocol: %lld beacons (%lld below cutoff), %lld dummy frames, %lld lost\n",
                static_cast<long long>(stats.beacons), static_cast<long long>(stats.beacons_below_cutoff),
                static_cast<long long>(stats.frames_sent), static_cast<long long>(stats.frames_lost));
    std::printf("  simulated in %.3f s, wrote %s in %.3f s\n", sim_s, output->c_str(), write_s);
  }
  return 0;
}

}  // namespace peeploc::app
