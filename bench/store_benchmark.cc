// The AP map store: crowd-batch updates per second and `locate` latency (load
// the building's map + Eq. 8 fixes) against the store size (1k, 10k, 100k APs),
// SQLite always, PostgreSQL when PEEPLOC_TEST_POSTGRES_URI names a server.
//
// The store holds `size` APs in buildings of 1000 (imported maps) plus one
// simulated 40 x 20 m building with 5 APs that the updates and fixes use: a
// phone downloads one building, a crowd batch touches one building, and the
// other buildings' rows only make the indices deeper.
//
//   build-<you>/bench/store_benchmark --benchmark_filter=Sqlite
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>

#include "peeploc/sim/scenario_loader.h"
#include "peeploc/sim/simulate.h"
#include "peeploc/store/map_store.h"

namespace {

using peeploc::Dataset;
using peeploc::store::MapStore;

constexpr int kApsPerBuilding = 1000;

Dataset SimulateBuilding() {
  auto scenario = peeploc::sim::LoadScenarioText(
      "name: bench\nseed: 5\nbuilding:\n  length_m: 40\n  width_m: 20\n"
      "aps:\n  counts:\n    netgear_r6300v2: 3\n    asus_rt_ac86u: 2\n"
      "crowd:\n  walks: 2\ntest_points:\n  count: 20\nradio:\n  ranging:\n    max_rate_hz: 4\n",
      "bench.yaml");
  PEEPLOC_CHECK(scenario.ok(), "scenario");
  auto d = peeploc::sim::Simulate(scenario.value());
  PEEPLOC_CHECK(d.ok(), "simulate");
  return std::move(d).value();
}

// Opens a fresh store of `total_aps` APs; nullptr (and a skip) when the backend is absent.
std::unique_ptr<MapStore> MakeStore(benchmark::State& state, bool postgres, int64_t total_aps,
                                    const std::string& tag) {
  std::string uri;
  if (postgres) {
    const char* env = std::getenv("PEEPLOC_TEST_POSTGRES_URI");
    if (env == nullptr) {
      state.SkipWithError("PEEPLOC_TEST_POSTGRES_URI not set: no PostgreSQL server");
      return nullptr;
    }
    uri = env;
  } else {
    const std::string path = "/tmp/peeploc_store_bench_" + tag + "_" + std::to_string(getpid()) + ".db";
    for (const char* s : {"", "-wal", "-shm"}) std::remove((path + s).c_str());
    uri = "sqlite://" + path;
  }
  auto store = MapStore::Open(uri);
  if (!store.ok()) {
    state.SkipWithError(store.error().ToString().c_str());
    return nullptr;
  }
  const std::string prefix = tag + "-" + std::to_string(getpid()) + "-";
  for (int64_t b = 0; b * kApsPerBuilding < total_aps; ++b) {
    peeploc::store::BuildingMap map;
    map.building.id = prefix + "filler-" + std::to_string(b);
    map.building.bounds = peeploc::Rect{{0, 0}, {100, 50}};
    map.building.batches = 1;
    for (int j = 0; j < kApsPerBuilding; ++j) {
      peeploc::store::StoredAp a;
      char bssid[32];
      std::snprintf(bssid, sizeof bssid, "0a:%02x:%02x:%02x:%02x:%02x", static_cast<int>(b >> 8 & 255),
                    static_cast<int>(b & 255), j >> 16 & 255, j >> 8 & 255, j & 255);
      a.bssid = bssid;
      a.x_m = j % 100;
      a.y_m = (j / 100) * 5.0;
      a.offset_ns = 10000.0;
      a.slope_ns_per_m = 6.67;
      a.status = peeploc::est::FitStatus::kConverged;
      a.first_batch = a.last_heard_batch = a.version = 1;
      map.aps.push_back(a);
    }
    if (auto s = store.value()->Import(map); !s.ok()) {
      state.SkipWithError(s.error().ToString().c_str());
      return nullptr;
    }
  }
  return std::move(store).value();
}

// The options naming this benchmark's building: `tag`, the process and the
// argument, so runs side by side never share one.
peeploc::store::UpdateOptions BuildingOptions(const std::string& tag, const benchmark::State& state) {
  peeploc::store::UpdateOptions options;
  options.building_id = "bench-" + tag + "-" + std::to_string(getpid()) + "-" + std::to_string(state.range(0));
  return options;
}

void BM_StoreUpdate(benchmark::State& state, bool postgres) {
  const Dataset d = SimulateBuilding();
  auto store = MakeStore(state, postgres, state.range(0), "update");
  if (!store) return;
  const peeploc::store::UpdateOptions options = BuildingOptions("update", state);
  peeploc::Observations batch = d.obs;
  int64_t k = 0;
  for (auto _ : state) {
    batch.crowd.rssi_dbm[0] = d.obs.crowd.rssi_dbm[0] + 1e-3 * static_cast<double>(++k);  // a new batch
    auto r = store->Update(batch, options);
    if (!r.ok()) {
      state.SkipWithError(r.error().ToString().c_str());
      return;
    }
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["crowd_rows"] = static_cast<double>(d.obs.crowd.size());
}

void BM_StoreLocate(benchmark::State& state, bool postgres) {
  const Dataset d = SimulateBuilding();
  auto store = MakeStore(state, postgres, state.range(0), "locate");
  if (!store) return;
  const peeploc::store::UpdateOptions options = BuildingOptions("locate", state);
  if (auto r = store->Update(d.obs, options); !r.ok()) {
    state.SkipWithError(r.error().ToString().c_str());
    return;
  }
  for (auto _ : state) {
    auto map = store->Load(options.building_id);  // the phone downloads the building ...
    if (!map.ok()) {
      state.SkipWithError(map.error().ToString().c_str());
      return;
    }
    auto fixes = peeploc::store::Locate(map.value(), d.obs, {});  // ... and fixes its points
    benchmark::DoNotOptimize(fixes);
  }
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(d.obs.test_points.size()));
}

BENCHMARK_CAPTURE(BM_StoreUpdate, Sqlite, false)
    ->Arg(1000)->Arg(10000)->Arg(100000)->Unit(benchmark::kMillisecond)->Iterations(10)->UseRealTime();
BENCHMARK_CAPTURE(BM_StoreUpdate, Postgres, true)
    ->Arg(1000)->Arg(10000)->Arg(100000)->Unit(benchmark::kMillisecond)->Iterations(10)->UseRealTime();
BENCHMARK_CAPTURE(BM_StoreLocate, Sqlite, false)
    ->Arg(1000)->Arg(10000)->Arg(100000)->Unit(benchmark::kMillisecond)->Iterations(50)->UseRealTime();
BENCHMARK_CAPTURE(BM_StoreLocate, Postgres, true)
    ->Arg(1000)->Arg(10000)->Arg(100000)->Unit(benchmark::kMillisecond)->Iterations(50)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
