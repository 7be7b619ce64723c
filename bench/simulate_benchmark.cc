// End-to-end simulation throughput and the DES core.
//
//   BM_SimulateScenarioA/keep_rows: scenarios/paper/A.yaml (floorplan A of the
//     paper, Table 2) simulated in memory on one thread, no file output (1 =
//     keep the crowd rows, the full Dataset; 0 = count them only). Items are
//     delivered ranging measurements (crowd + test points), so items_per_second
//     is measurements per second of CPU time.
//   BM_SimulateWalks/walks: the same floorplan with a crowd of `walks` walks
//     (crowd rows kept): the cost per measurement must stay flat (linear
//     scaling in the number of walks).
//   BM_PhoneCalendar/aps: one event of the phone's calendar (sim/des.h) with
//     `aps` beacon schedules and the interval boundary, items = events.
//
//   build-perf/bench/simulate_benchmark --benchmark_repetitions=5
//     --benchmark_report_aggregates_only=true
//
// Page faults: by default the benchmark first sets glibc's M_MMAP_THRESHOLD to
// 256 MiB and M_TRIM_THRESHOLD to 1 GiB (the process-wide settings peeploc's
// main uses), so the multi-MB row columns of every Simulate() come from the
// heap instead of fresh mmaps whose first touch page-faults (sys time). Pass
// --malloc_defaults to keep glibc's defaults and see the difference.
#include <benchmark/benchmark.h>
#include <malloc.h>

#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "peeploc/core/random.h"
#include "peeploc/sim/des.h"
#include "peeploc/sim/scenario_loader.h"
#include "peeploc/sim/simulate.h"
#include "source_dir.h"

namespace {

using peeploc::bench::SourceDir;

void RunSimulation(benchmark::State& state, const peeploc::sim::Scenario& scenario,
                   bool keep_rows) {
  peeploc::sim::SimulateOptions options;
  options.threads = 1;
  options.keep_crowd_rows = keep_rows;
  int64_t measurements = 0;
  int64_t events = 0;
  for (auto _ : state) {
    peeploc::sim::SimulateStats stats;
    auto dataset = peeploc::sim::Simulate(scenario, options, &stats);
    if (!dataset.ok()) {
      state.SkipWithError(dataset.error().ToString().c_str());
      return;
    }
    benchmark::DoNotOptimize(dataset.value().obs.crowd.rtt_cycles.data());
    measurements += stats.crowd_measurements + stats.test_measurements;
    events += stats.events;
  }
  state.SetItemsProcessed(measurements);
  state.counters["events_per_s"] =
      benchmark::Counter(static_cast<double>(events), benchmark::Counter::kIsRate);
  state.counters["measurements"] = benchmark::Counter(
      static_cast<double>(measurements) / static_cast<double>(state.iterations()));
}

void BM_SimulateScenarioA(benchmark::State& state) {
  const auto scenario = peeploc::sim::LoadScenarioFile(SourceDir() + "/scenarios/paper/A.yaml");
  if (!scenario.ok()) {
    state.SkipWithError(scenario.error().ToString().c_str());
    return;
  }
  RunSimulation(state, scenario.value(), state.range(0) != 0);
}
BENCHMARK(BM_SimulateScenarioA)->ArgName("keep_rows")->Arg(1)->Arg(0)->Unit(benchmark::kMillisecond);

void BM_SimulateWalks(benchmark::State& state) {
  auto scenario = peeploc::sim::LoadScenarioFile(SourceDir() + "/scenarios/paper/A.yaml");
  if (!scenario.ok()) {
    state.SkipWithError(scenario.error().ToString().c_str());
    return;
  }
  scenario.value().crowd.walks = static_cast<int>(state.range(0));
  RunSimulation(state, scenario.value(), true);
}
BENCHMARK(BM_SimulateWalks)->ArgName("walks")->RangeMultiplier(4)->Range(4, 256)->Unit(benchmark::kMillisecond);

void BM_PhoneCalendar(benchmark::State& state) {
  // `aps` beacon schedules (102.4 ms, random phases) and the 1 s boundary,
  // as the protocol and firmware in the loop run them.
  std::vector<peeploc::sim::SimAp> aps(static_cast<size_t>(state.range(0)));
  peeploc::RandomStream rng(1, peeploc::EntityKind::kWorld, 0, peeploc::Purpose::kBeacon);
  for (peeploc::sim::SimAp& ap : aps) {
    ap.beacon_phase_ns = static_cast<int64_t>(rng.UniformInt(102'400'000));
  }
  peeploc::sim::PhoneCalendar calendar;
  calendar.Start(0, 1'000'000'000, 102'400'000, aps);
  for (auto _ : state) {
    if (calendar.BeaconFirst()) {
      calendar.NextBeacon();
    } else {
      calendar.NextBoundary();
    }
    benchmark::DoNotOptimize(calendar.boundary());
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()));
}
BENCHMARK(BM_PhoneCalendar)->ArgName("aps")->RangeMultiplier(4)->Range(4, 1024);

}  // namespace

int main(int argc, char** argv) {
  bool malloc_defaults = false;
  int kept = 1;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--malloc_defaults") == 0) {
      malloc_defaults = true;
    } else {
      argv[kept++] = argv[i];
    }
  }
  argc = kept;
  if (!malloc_defaults) {
    mallopt(M_MMAP_THRESHOLD, 256 << 20);  // 256 MiB
    mallopt(M_TRIM_THRESHOLD, 1 << 30);    // 1 GiB
  }
  benchmark::AddCustomContext("malloc", malloc_defaults ? "glibc defaults"
                                                         : "mmap_threshold=256MiB,trim_threshold=1GiB");
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
