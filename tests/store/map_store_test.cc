// The AP map store against the `peeploc` estimator it wraps: exact equality
// while the reservoirs hold every sample, the stated subset tolerance beyond,
// discovery and aging, device offsets, atomicity under kill -9, and identical
// maps on SQLite and PostgreSQL (those cases need PEEPLOC_TEST_POSTGRES_URI).
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <functional>
#include <map>
#include <set>
#include <string>

#include "common/every_field_map.h"
#include "common/three_floor_data.h"
#include "peeploc/core/ap_map_fields.h"
#include "peeploc/estimators/registry.h"
#include "peeploc/estimators/stages.h"
#include "peeploc/sim/scenario_loader.h"
#include "peeploc/sim/simulate.h"
#include "peeploc/store/map_store.h"

namespace peeploc::store {
namespace {

// A 40 x 20 m building, 5 APs; a low ranging rate keeps each batch small
// (a few thousand crowd rows) so every test stays well under a second.
std::string ScenarioText(const std::string& name, bool mixed, int walks) {
  std::string s = "name: " + name +
                  "\nseed: 11\nbuilding:\n  length_m: 40\n  width_m: 20\n"
                  "aps:\n  counts:\n    netgear_r6300v2: 3\n    asus_rt_ac86u: 2\n"
                  "crowd:\n  walks: " + std::to_string(walks) +
                  "\ntest_points:\n  count: 8\nradio:\n  ranging:\n    max_rate_hz: 4\n";
  if (mixed) {
    s += "client_models:\n  phone_a:\n    offset_ns: 0\n  phone_b:\n    offset_ns: 300\n"
         "client:\n  crowd_devices: [phone_a, phone_b]\n  test_devices: [phone_b]\n";
  }
  return s;
}

// The dataset of a scenario given as YAML text (named `name`) at `seed`.
Dataset SimulateText(const std::string& text, const std::string& name, uint64_t seed) {
  auto scenario = sim::LoadScenarioText(text, name + ".yaml");
  PEEPLOC_CHECK(scenario.ok(), scenario.ok() ? "" : scenario.error().ToString());
  sim::SimulateOptions options;
  options.seed = seed;
  auto d = sim::Simulate(scenario.value(), options);
  PEEPLOC_CHECK(d.ok(), d.ok() ? "" : d.error().ToString());
  return std::move(d).value();
}

// The seed also places the APs, so the batches of one building are walk subsets
// of one simulated crowd (Subset), not different seeds.
Dataset Simulate(const std::string& name, uint64_t seed, bool mixed = false, int walks = 4) {
  return SimulateText(ScenarioText(name, mixed, walks), name, seed);
}

est::EstimatorOutput FitAll(const Observations& obs) {
  est::Registry registry;
  est::RegisterBuiltinEstimators(registry);
  auto e = registry.Create("peeploc", {});
  PEEPLOC_CHECK(e.ok(), "create");
  auto out = e.value()->Run(obs, nullptr);
  PEEPLOC_CHECK(out.ok(), out.ok() ? "" : out.error().ToString());
  return std::move(out).value();
}

// The crowd rows of walks [begin, end): one crowd batch (a "day").
Observations Subset(const Observations& obs, int32_t begin, int32_t end) {
  Observations o = obs;
  o.crowd = CrowdTable{};
  const CrowdTable& c = obs.crowd;
  for (size_t i = 0; i < c.size(); ++i) {
    if (c.walk[i] < begin || c.walk[i] >= end) continue;
    o.crowd.time_ns.push_back(c.time_ns[i]);
    o.crowd.walk.push_back(c.walk[i]);
    o.crowd.est_x_m.push_back(c.est_x_m[i]);
    o.crowd.est_y_m.push_back(c.est_y_m[i]);
    o.crowd.ap.push_back(c.ap[i]);
    o.crowd.rtt_cycles.push_back(c.rtt_cycles[i]);
    o.crowd.rtt_ns.push_back(c.rtt_ns[i]);
    o.crowd.rssi_dbm.push_back(c.rssi_dbm[i]);
  }
  return o;
}

// Keeps only the crowd rows of APs other than `drop`.
Observations WithoutAp(const Observations& obs, int32_t drop) {
  Observations o = obs;
  o.crowd = CrowdTable{};
  const CrowdTable& c = obs.crowd;
  for (size_t i = 0; i < c.size(); ++i) {
    if (c.ap[i] == drop) continue;
    o.crowd.time_ns.push_back(c.time_ns[i]);
    o.crowd.walk.push_back(c.walk[i]);
    o.crowd.est_x_m.push_back(c.est_x_m[i]);
    o.crowd.est_y_m.push_back(c.est_y_m[i]);
    o.crowd.ap.push_back(c.ap[i]);
    o.crowd.rtt_cycles.push_back(c.rtt_cycles[i]);
    o.crowd.rtt_ns.push_back(c.rtt_ns[i]);
    o.crowd.rssi_dbm.push_back(c.rssi_dbm[i]);
  }
  return o;
}

// Unique per process and test, so PostgreSQL runs do not see each other's buildings.
std::string UniqueId(const std::string& what) {
  return what + "-" + std::to_string(getpid()) + "-" + std::to_string(std::time(nullptr));
}

UpdateOptions Options(const std::string& building, int64_t capacity = 1 << 20) {
  UpdateOptions o;
  o.building_id = building;
  o.reservoir_capacity = capacity;
  return o;
}

const StoredAp* FindAp(const BuildingMap& map, const std::string& bssid) {
  for (const auto& a : map.aps) {
    if (a.bssid == bssid) return &a;
  }
  return nullptr;
}

class StoreTest : public ::testing::TestWithParam<Backend> {
 protected:
  // A fresh store URI for this test (SQLite: a new file; PostgreSQL: the
  // server's database, isolated by unique building ids).
  std::string NewUri(const std::string& tag) {
    if (GetParam() == Backend::kPostgres) {
      const char* uri = std::getenv("PEEPLOC_TEST_POSTGRES_URI");
      return uri ? uri : "";
    }
    const std::string path = ::testing::TempDir() + "peeploc_store_" + tag + "_" +
                             std::to_string(getpid()) + ".db";
    for (const char* suffix : {"", "-wal", "-shm"}) std::remove((path + suffix).c_str());
    return "sqlite://" + path;
  }
  void SetUp() override {
    if (GetParam() == Backend::kPostgres && std::getenv("PEEPLOC_TEST_POSTGRES_URI") == nullptr) {
      GTEST_SKIP() << "PostgreSQL case skipped: PEEPLOC_TEST_POSTGRES_URI is not set "
                      "(.ci/tiers/postgres.sh starts a server and sets it)";
    }
  }
  std::unique_ptr<MapStore> Open(const std::string& uri) {
    auto s = MapStore::Open(uri);
    EXPECT_TRUE(s.ok()) << (s.ok() ? "" : s.error().ToString());
    return s.ok() ? std::move(s).value() : nullptr;
  }
};

TEST_P(StoreTest, SingleBatchMapEqualsEstimatorFitExactly) {
  const Dataset d = Simulate("one", 1, /*mixed=*/true, 6);
  auto store = Open(NewUri("one"));
  ASSERT_NE(store, nullptr);
  const std::string b = UniqueId("one");
  auto r = store->Update(d.obs, Options(b));
  ASSERT_TRUE(r.ok()) << r.error().ToString();
  EXPECT_EQ(r->batch, 1);
  EXPECT_EQ(r->aps_new, 5);
  auto map = store->Load(b);
  ASSERT_TRUE(map.ok()) << map.error().ToString();
  const est::EstimatorOutput fit = FitAll(d.obs);
  ASSERT_EQ(map->aps.size(), d.obs.aps.size());
  for (size_t j = 0; j < fit.aps.size(); ++j) {
    const StoredAp* a = FindAp(map.value(), d.obs.aps.bssid[j]);
    ASSERT_NE(a, nullptr);
    // The same estimator on the same samples in the same order: bit-identical.
    EXPECT_EQ(a->x_m, fit.aps[j].x_m);
    EXPECT_EQ(a->y_m, fit.aps[j].y_m);
    EXPECT_EQ(a->offset_ns, fit.aps[j].offset_ns);
    EXPECT_EQ(a->slope_ns_per_m, fit.aps[j].slope_ns_per_m);
    EXPECT_EQ(a->covariance, fit.aps[j].covariance);
    EXPECT_EQ(a->status, fit.aps[j].status);
    EXPECT_EQ(a->fit_samples, fit.aps[j].samples);
    EXPECT_EQ(a->version, 1);
  }
  ASSERT_EQ(map->devices.size(), 2u);
  EXPECT_EQ(map->devices[0].device_model, "phone_a");
  EXPECT_EQ(map->devices[0].offset_ns, 0.0);
  EXPECT_EQ(map->devices[1].device_model, "phone_b");
  const auto b_index = std::find(d.obs.device_names.begin(), d.obs.device_names.end(), "phone_b") -
                       d.obs.device_names.begin();
  ASSERT_LT(static_cast<size_t>(b_index), d.obs.device_names.size());
  EXPECT_EQ(map->devices[1].offset_ns, fit.device_offset_ns[b_index]);
  EXPECT_TRUE(map->devices[1].known);
  ASSERT_EQ(map->batches.size(), 1u);
  EXPECT_EQ(map->batches[0].crowd_rows, static_cast<int64_t>(d.obs.crowd.size()));
  EXPECT_EQ(map->batches[0].devices, "phone_a,phone_b");
}

TEST_P(StoreTest, LocateEqualsEstimatorFixes) {
  const Dataset d = Simulate("loc", 2, /*mixed=*/true, 6);
  auto store = Open(NewUri("loc"));
  ASSERT_NE(store, nullptr);
  const std::string b = UniqueId("loc");
  ASSERT_TRUE(store->Update(d.obs, Options(b)).ok());
  auto map = store->Load(b);
  ASSERT_TRUE(map.ok());
  const est::EstimatorOutput fit = FitAll(d.obs);
  auto located = Locate(map.value(), d.obs, {});
  ASSERT_TRUE(located.ok()) << located.error().ToString();
  ASSERT_EQ(located->fixes.size(), fit.fixes.size());
  int converged = 0;
  for (size_t p = 0; p < fit.fixes.size(); ++p) {
    EXPECT_EQ(located->fixes[p].x_m, fit.fixes[p].x_m) << "point " << p;
    EXPECT_EQ(located->fixes[p].y_m, fit.fixes[p].y_m) << "point " << p;
    EXPECT_EQ(located->fixes[p].status, fit.fixes[p].status);
    EXPECT_EQ(located->fixes[p].aps_used, fit.fixes[p].aps_used);
    converged += fit.fixes[p].status == est::FitStatus::kConverged;
  }
  EXPECT_GT(converged, 0);  // the comparison is not vacuous
  // A device model the store never saw has no offset, as in the estimator.
  Observations other = d.obs;
  other.device_names = {"phone_a", "phone_c"};
  std::fill(other.test_points.device.begin(), other.test_points.device.end(), 1);
  auto unknown = Locate(map.value(), other, {});
  ASSERT_TRUE(unknown.ok());
  for (const auto& f : unknown->fixes) EXPECT_EQ(f.status, est::FitStatus::kUnknownDeviceOffset);
}

TEST_P(StoreTest, MapDoesNotDependOnArrivalOrder) {
  const Dataset d = Simulate("ord", 3);
  const Observations a = Subset(d.obs, 0, 2), b = Subset(d.obs, 2, 4);
  auto store = Open(NewUri("ord"));
  ASSERT_NE(store, nullptr);
  const std::string ab = UniqueId("ord-ab"), ba = UniqueId("ord-ba");
  ASSERT_TRUE(store->Update(a, Options(ab)).ok());
  ASSERT_TRUE(store->Update(b, Options(ab)).ok());
  ASSERT_TRUE(store->Update(b, Options(ba)).ok());
  ASSERT_TRUE(store->Update(a, Options(ba)).ok());
  auto m1 = store->Load(ab), m2 = store->Load(ba);
  ASSERT_TRUE(m1.ok() && m2.ok());
  ASSERT_EQ(m1->aps.size(), m2->aps.size());
  for (size_t j = 0; j < m1->aps.size(); ++j) {
    EXPECT_EQ(m1->aps[j].bssid, m2->aps[j].bssid);
    EXPECT_EQ(m1->aps[j].x_m, m2->aps[j].x_m);
    EXPECT_EQ(m1->aps[j].y_m, m2->aps[j].y_m);
    EXPECT_EQ(m1->aps[j].offset_ns, m2->aps[j].offset_ns);
    EXPECT_EQ(m1->aps[j].slope_ns_per_m, m2->aps[j].slope_ns_per_m);
    EXPECT_EQ(m1->aps[j].seen_samples, m2->aps[j].seen_samples);
  }
}

// With reservoirs that hold everything, two incremental batches give the batch
// fit on all the data; only the sample order differs, so the two agree to the
// LM's convergence tolerance (ranging_fit.cc: ~1e-4 m, ~0.01 ns); we allow 10x.
TEST_P(StoreTest, IncrementalMatchesBatchFitOnAllData) {
  const Dataset d = Simulate("inc", 5);
  const Observations a = Subset(d.obs, 0, 2), b = Subset(d.obs, 2, 4);
  auto store = Open(NewUri("inc"));
  ASSERT_NE(store, nullptr);
  const std::string id = UniqueId("inc");
  ASSERT_TRUE(store->Update(a, Options(id)).ok());
  ASSERT_TRUE(store->Update(b, Options(id)).ok());
  auto map = store->Load(id);
  ASSERT_TRUE(map.ok());
  const est::EstimatorOutput all = FitAll(d.obs);
  for (size_t j = 0; j < all.aps.size(); ++j) {
    const StoredAp* s = FindAp(map.value(), d.obs.aps.bssid[j]);
    ASSERT_NE(s, nullptr);
    ASSERT_EQ(all.aps[j].status, est::FitStatus::kConverged);
    EXPECT_NEAR(s->x_m, all.aps[j].x_m, 1e-3);
    EXPECT_NEAR(s->y_m, all.aps[j].y_m, 1e-3);
    EXPECT_NEAR(s->offset_ns, all.aps[j].offset_ns, 0.1);
    EXPECT_EQ(s->fit_samples, all.aps[j].samples);
    EXPECT_EQ(s->seen_samples, s->fit_samples);
  }
}

// A saturated reservoir keeps a uniform subset of K of the N samples; its fit
// differs from the all-data fit by variance Cov_N (N/K - 1) (map_store.h). Four
// standard deviations per coordinate.
TEST_P(StoreTest, SaturatedReservoirWithinStatedTolerance) {
  const Dataset d = Simulate("res", 7);
  const Observations a = Subset(d.obs, 0, 2), b = Subset(d.obs, 2, 4);
  auto store = Open(NewUri("res"));
  ASSERT_NE(store, nullptr);
  const std::string id = UniqueId("res");
  const int64_t k = 200;
  ASSERT_TRUE(store->Update(a, Options(id, k)).ok());
  ASSERT_TRUE(store->Update(b, Options(id, k)).ok());
  auto map = store->Load(id);
  ASSERT_TRUE(map.ok());
  const est::EstimatorOutput all = FitAll(d.obs);
  int saturated = 0;
  for (size_t j = 0; j < all.aps.size(); ++j) {
    const StoredAp* s = FindAp(map.value(), d.obs.aps.bssid[j]);
    ASSERT_NE(s, nullptr);
    const double n = all.aps[j].samples;
    EXPECT_EQ(s->seen_samples, static_cast<int64_t>(n));
    if (n <= static_cast<double>(k)) continue;
    ++saturated;
    EXPECT_EQ(s->fit_samples, k);
    const double inflate = n / static_cast<double>(k) - 1.0;
    const auto& cov = all.aps[j].covariance;
    EXPECT_NEAR(s->x_m, all.aps[j].x_m, 4.0 * std::sqrt(cov[0] * inflate)) << s->bssid;
    EXPECT_NEAR(s->y_m, all.aps[j].y_m, 4.0 * std::sqrt(cov[4] * inflate)) << s->bssid;
    EXPECT_NEAR(s->offset_ns, all.aps[j].offset_ns, 4.0 * std::sqrt(cov[8] * inflate)) << s->bssid;
  }
  EXPECT_GT(saturated, 0);
}

TEST_P(StoreTest, NewApsDiscoveredAndSilentApsAgeOut) {
  auto store = Open(NewUri("age"));
  ASSERT_NE(store, nullptr);
  const std::string id = UniqueId("age");
  UpdateOptions o = Options(id);
  o.age_out_batches = 2;
  const std::string ap0 = "02:00:00:00:00:00", ap4 = "02:00:00:00:00:04";
  const Dataset d = Simulate("age", 10, false, 8);
  // Batch 1 lacks AP 4; batch 2 brings it (discovered).
  auto r1 = store->Update(WithoutAp(Subset(d.obs, 0, 2), 4), o);
  ASSERT_TRUE(r1.ok()) << r1.error().ToString();
  EXPECT_EQ(r1->aps_new, 4);
  auto r2 = store->Update(Subset(d.obs, 2, 4), o);
  ASSERT_TRUE(r2.ok());
  EXPECT_EQ(r2->aps_new, 1);
  auto m2 = store->Load(id);
  ASSERT_TRUE(m2.ok());
  ASSERT_NE(FindAp(m2.value(), ap4), nullptr);
  EXPECT_EQ(FindAp(m2.value(), ap4)->first_batch, 2);
  // AP 0 falls silent after batch 2: kept after one silent batch, dropped after two.
  auto r3 = store->Update(WithoutAp(Subset(d.obs, 4, 6), 0), o);
  ASSERT_TRUE(r3.ok());
  EXPECT_EQ(r3->aps_aged_out, 0);
  auto m3 = store->Load(id);
  ASSERT_TRUE(m3.ok());
  ASSERT_NE(FindAp(m3.value(), ap0), nullptr);
  EXPECT_EQ(FindAp(m3.value(), ap0)->last_heard_batch, 2);
  auto r4 = store->Update(WithoutAp(Subset(d.obs, 6, 8), 0), o);
  ASSERT_TRUE(r4.ok());
  EXPECT_EQ(r4->aps_aged_out, 1);
  auto m4 = store->Load(id);
  ASSERT_TRUE(m4.ok());
  EXPECT_EQ(FindAp(m4.value(), ap0), nullptr);
  EXPECT_EQ(m4->aps.size(), 4u);
  EXPECT_EQ(m4->building.batches, 4);
}

TEST_P(StoreTest, ReappliedBatchIsRefusedAndChangesNothing) {
  const Dataset d = Simulate("dup", 14);
  auto store = Open(NewUri("dup"));
  ASSERT_NE(store, nullptr);
  const std::string id = UniqueId("dup");
  ASSERT_TRUE(store->Update(d.obs, Options(id)).ok());
  auto again = store->Update(d.obs, Options(id));
  ASSERT_FALSE(again.ok());
  EXPECT_EQ(again.error().key, "batch");
  EXPECT_NE(again.error().message.find("was already applied to building \"" + id + "\" as batch 1"),
            std::string::npos)
      << again.error().message;
  auto map = store->Load(id);
  ASSERT_TRUE(map.ok());
  EXPECT_EQ(map->building.batches, 1);
  EXPECT_EQ(map->batches.size(), 1u);
}

// Mixed crowd (phone_b reads 300 ns more than phone_a): the store learns the
// offset online and locate applies it. The offset's error is bounded by one
// per-sample timing sigma (20 ns, radio.noise.sigma_ns) since it is a median over
// thousands of residuals; without it the 300 ns (45 m of range) bias remains,
// so the fixes must be worse.
TEST_P(StoreTest, DeviceOffsetsLearnedOnlineAndAppliedAtLocate) {
  const Dataset d = Simulate("dev", 15, /*mixed=*/true, 6);
  const Dataset& test = d;
  auto store = Open(NewUri("dev"));
  ASSERT_NE(store, nullptr);
  const std::string id = UniqueId("dev");
  ASSERT_TRUE(store->Update(d.obs, Options(id)).ok());
  auto map = store->Load(id);
  ASSERT_TRUE(map.ok());
  ASSERT_EQ(map->devices.size(), 2u);
  EXPECT_NEAR(map->devices[1].offset_ns, 300.0, 20.0);
  auto with = Locate(map.value(), test.obs, {});
  LocateOptions off;
  off.apply_device_offsets = false;
  auto without = Locate(map.value(), test.obs, off);
  ASSERT_TRUE(with.ok() && without.ok());
  const Truth& t = *test.truth;
  double err_with = 0, err_without = 0;
  int n = 0;
  for (size_t p = 0; p < with->fixes.size(); ++p) {
    if (with->fixes[p].status != est::FitStatus::kConverged ||
        without->fixes[p].status != est::FitStatus::kConverged)
      continue;
    err_with += std::hypot(with->fixes[p].x_m - t.test_x_m[p], with->fixes[p].y_m - t.test_y_m[p]);
    err_without += std::hypot(without->fixes[p].x_m - t.test_x_m[p],
                              without->fixes[p].y_m - t.test_y_m[p]);
    ++n;
  }
  ASSERT_GT(n, 0);
  EXPECT_LT(err_with, err_without);
  // Pooled devices: no offsets learned, every device treated as the reference.
  UpdateOptions pooled = Options(UniqueId("dev-pooled"));
  pooled.learn_device_offsets = false;
  ASSERT_TRUE(store->Update(d.obs, pooled).ok());
  auto pm = store->Load(pooled.building_id);
  ASSERT_TRUE(pm.ok());
  for (const auto& dev : pm->devices) {
    EXPECT_TRUE(dev.known);
    EXPECT_EQ(dev.offset_ns, 0.0);
  }
}

// kill -9 between the last write and the commit: the previous map survives and
// the store takes the next update (the dead writer's lock is gone).
TEST_P(StoreTest, KilledUpdateLeavesPreviousMapIntact) {
  const Dataset d = Simulate("kill", 17);
  const Observations a = Subset(d.obs, 0, 2), b = Subset(d.obs, 2, 4);
  const std::string uri = NewUri("kill");
  auto store = Open(uri);
  ASSERT_NE(store, nullptr);
  const std::string id = UniqueId("kill");
  ASSERT_TRUE(store->Update(a, Options(id)).ok());
  auto before = store->Load(id);
  ASSERT_TRUE(before.ok());
  int fds[2];
  ASSERT_EQ(pipe(fds), 0);
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    close(fds[0]);
    auto child = MapStore::Open(uri);
    if (!child.ok()) _exit(3);
    UpdateOptions o = Options(id);
    o.on_stage = [&](std::string_view stage) {
      if (stage == "written") {
        const char c = 'w';
        if (write(fds[1], &c, 1) != 1) _exit(4);
        for (;;) pause();
      }
    };
    (void)child.value()->Update(b, o);
    _exit(5);  // not reached when the hook fires
  }
  close(fds[1]);
  char c = 0;
  ASSERT_EQ(read(fds[0], &c, 1), 1) << "the child never reached the written stage";
  close(fds[0]);
  ASSERT_EQ(kill(pid, SIGKILL), 0);
  int status = 0;
  ASSERT_EQ(waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFSIGNALED(status));
  store.reset();
  store = Open(uri);  // a fresh connection, as after a crash
  ASSERT_NE(store, nullptr);
  auto after = store->Load(id);
  ASSERT_TRUE(after.ok()) << after.error().ToString();
  EXPECT_EQ(after->building.batches, 1);
  EXPECT_EQ(after->building.map_version, before->building.map_version);
  ASSERT_EQ(after->aps.size(), before->aps.size());
  for (size_t j = 0; j < after->aps.size(); ++j) {
    EXPECT_EQ(after->aps[j].x_m, before->aps[j].x_m);
    EXPECT_EQ(after->aps[j].seen_samples, before->aps[j].seen_samples);
    EXPECT_EQ(after->aps[j].version, before->aps[j].version);
  }
  auto next = store->Update(b, Options(id));
  ASSERT_TRUE(next.ok()) << next.error().ToString();
  EXPECT_EQ(next->batch, 2);
}

// ---- change detection (docs/store.md "Change detection") ---------------------

// 40 x 20 m, five APs placed explicitly (so moves stay inside), 24 walks fed as
// 8 batches of 3; `changes` is the aps.changes list.
Dataset SimulateChanges(const std::string& name, const std::string& changes, uint64_t seed = 5) {
  const std::string text =
      "name: " + name + "\nseed: 5\nbuilding: {length_m: 40, width_m: 20}\n"
      "aps:\n  placement: explicit\n  list:\n"
      "    - {x_m: 6, y_m: 5, model: netgear_r6300v2}\n"
      "    - {x_m: 6, y_m: 15, model: asus_rt_ac86u}\n"
      "    - {x_m: 20, y_m: 10, model: netgear_r6300v2}\n"
      "    - {x_m: 33, y_m: 5, model: asus_rt_ac86u}\n"
      "    - {x_m: 33, y_m: 15, model: netgear_r6300v2}\n" +
      changes + "crowd: {walks: 24}\ntest_points: {count: 8}\n";
  return SimulateText(text, name, seed);
}

constexpr int kChangeBatches = 8;
constexpr int kWalksPerBatch = 3;

// The reports of feeding the 8 batches.
std::vector<UpdateReport> Feed(MapStore& store, const Observations& obs, const std::string& id,
                               const UpdateOptions& base) {
  std::vector<UpdateReport> reports;
  UpdateOptions options = base;
  options.building_id = id;
  for (int b = 0; b < kChangeBatches; ++b) {
    auto r = store.Update(Subset(obs, b * kWalksPerBatch, (b + 1) * kWalksPerBatch), options);
    EXPECT_TRUE(r.ok()) << (r.ok() ? "" : r.error().ToString());
    if (!r.ok()) break;
    reports.push_back(std::move(r).value());
  }
  return reports;
}

// Every ApMap field (core/ap_map_fields.h), including the ranging-model
// parameters a refit with `peeploc` never sets (sigma_j, mu_j, A_j, n_j),
// survives Import + Load exactly, on both backends.
TEST_P(StoreTest, EveryApMapFieldRoundTripsExactly) {
  auto store = Open(NewUri("fields"));
  ASSERT_NE(store, nullptr);
  BuildingMap map;
  map.building.id = UniqueId("fields");
  map.building.bounds = Rect{{0.0, 0.0}, {30.0, 20.0}};
  const std::vector<MappedAp> want = test_maps::EveryFieldAps();
  for (const MappedAp& m : want) {
    StoredAp a;
    SetMapped(&a, m);
    map.aps.push_back(a);
  }
  ASSERT_TRUE(store->Import(map).ok());
  auto back = store->Load(map.building.id);
  ASSERT_TRUE(back.ok()) << back.error().ToString();
  ASSERT_EQ(back->aps.size(), want.size());
  for (size_t j = 0; j < want.size(); ++j) {
    MappedAp expected = want[j];
    expected.index = -1;  // the store keys APs by BSSID
    test_maps::ExpectSameApFields(expected, ToMappedAp(back->aps[j]), "store");
  }
}

TEST_P(StoreTest, DetectsMovedAndReplacedApsAndRemapsThemFromNewSamples) {
  // AP 1 replaced after walk 12 (first heard changed in batch 5), AP 3 moved
  // 8 m after walk 15 (batch 6).
  const Dataset d = SimulateChanges("chg", "  changes:\n"
                                           "    - {ap: 1, after_walk: 12, replace_with: netgear_r6300v2}\n"
                                           "    - {ap: 3, after_walk: 15, move_m: [-8, 0]}\n");
  auto store = Open(NewUri("chg"));
  ASSERT_NE(store, nullptr);
  const std::string id = UniqueId("chg");
  const auto reports = Feed(*store, d.obs, id, UpdateOptions{});
  ASSERT_EQ(reports.size(), static_cast<size_t>(kChangeBatches));
  std::map<std::string, ChangeEvent> first;
  for (const auto& r : reports) {
    for (const auto& c : r.changes) first.emplace(c.bssid, c);
  }
  const std::string replaced = d.obs.aps.bssid[1], moved = d.obs.aps.bssid[3];
  ASSERT_TRUE(first.contains(replaced));
  ASSERT_TRUE(first.contains(moved));
  // Three unchanged APs over ~15 tested AP-batches at P = 0.005: a false
  // alarm is possible (this world has one, AP 0 in batch 7), two are not
  // plausible (P < 0.3%).
  EXPECT_LE(first.size(), 3u) << "false alarms on unchanged APs";
  // Reported in the first or second batch that heard the change.
  EXPECT_GE(first[replaced].batch, 5);
  EXPECT_LE(first[replaced].batch, 6);
  EXPECT_EQ(first[replaced].kind, "replaced");
  EXPECT_GE(first[moved].batch, 6);
  EXPECT_LE(first[moved].batch, 7);
  EXPECT_EQ(first[moved].kind, "moved");
  // Re-mapped from post-change samples only: near the new position and its
  // reservoir holds only the batches from the change on.
  auto map = store->Load(id);
  ASSERT_TRUE(map.ok());
  const StoredAp* m = FindAp(map.value(), moved);
  ASSERT_NE(m, nullptr);
  EXPECT_EQ(m->change_kind, "moved");
  EXPECT_EQ(m->changed_batch, first[moved].batch);
  EXPECT_EQ(m->moves, 1);
  EXPECT_FALSE(m->held);
  // (nearer the new position than the old one, 8 m away)
  const double to_new_m = std::hypot(m->x_m - d.truth->aps.x_m[3], m->y_m - d.truth->aps.y_m[3]);
  const double to_old_m = std::hypot(m->x_m - (d.truth->aps.x_m[3] + 8.0), m->y_m - d.truth->aps.y_m[3]);
  EXPECT_LT(to_new_m, to_old_m);
  int64_t since = 0;
  for (size_t i = 0; i < d.obs.crowd.size(); ++i) {
    since += d.obs.crowd.ap[i] == 3 && d.obs.crowd.walk[i] >= (first[moved].batch - 1) * kWalksPerBatch;
  }
  EXPECT_EQ(m->seen_samples, since);
  // The provenance table keeps every event, in batch order.
  ASSERT_EQ(map->changes.size(), first.size());
  EXPECT_EQ(map->changes[0].bssid, replaced);
  EXPECT_EQ(map->changes[0].kind, "replaced");
  EXPECT_EQ(map->changes[0].batch, first[replaced].batch);
}

TEST_P(StoreTest, ApHeldAfterRepeatedMovesIsNotServedToLocate) {
  const Dataset d = SimulateChanges("hold", "  changes:\n    - {ap: 3, after_walk: 15, move_m: [-8, 0]}\n");
  auto store = Open(NewUri("hold"));
  ASSERT_NE(store, nullptr);
  const std::string id = UniqueId("hold");
  UpdateOptions options;
  options.hold_after_moves = 1;
  Feed(*store, d.obs, id, options);
  auto map = store->Load(id);
  ASSERT_TRUE(map.ok());
  const std::string bssid = d.obs.aps.bssid[3];
  const StoredAp* a = FindAp(map.value(), bssid);
  ASSERT_NE(a, nullptr);
  EXPECT_TRUE(a->held);
  EXPECT_EQ(a->change_kind, "moved");
  auto fixes = Locate(map.value(), d.obs, LocateOptions{});
  ASSERT_TRUE(fixes.ok()) << fixes.error().ToString();
  // The held AP, converged in the store, is not in the map the locator got
  // (reported like an unknown BSSID); the converged others are.
  EXPECT_EQ(a->status, est::FitStatus::kConverged);
  ASSERT_EQ(fixes->aps.size(), d.obs.aps.size());
  EXPECT_EQ(fixes->aps[3].status, est::FitStatus::kTooFewSamples);
  // The same map without the hold serves it.
  BuildingMap unheld = map.value();
  for (StoredAp& s : unheld.aps) s.held = false;
  auto served = Locate(unheld, d.obs, LocateOptions{});
  ASSERT_TRUE(served.ok());
  EXPECT_EQ(served->aps[3].status, est::FitStatus::kConverged);
  EXPECT_EQ(served->aps[3].x_m, a->x_m);
}

TEST_P(StoreTest, RemovedApIsReportedAfterTwoSilentBatchesWhileNeighboursAreHeard) {
  // AP 2 (the middle one, within 30 m of every other) is removed after walk
  // 15: heard in batches 1-5, silent in 6 and 7, so reported removed in batch
  // 7 (kRemovalSilentBatches = 2), once, and kept until the age-out (7).
  const Dataset d = SimulateChanges("rm", "  changes:\n    - {ap: 2, after_walk: 15, remove: true}\n");
  const std::string bssid = d.obs.aps.bssid[2];
  auto store = Open(NewUri("rm"));
  ASSERT_NE(store, nullptr);
  const std::string id = UniqueId("rm");
  const auto reports = Feed(*store, d.obs, id, UpdateOptions{});
  ASSERT_EQ(reports.size(), static_cast<size_t>(kChangeBatches));
  std::vector<int64_t> removed_in;
  for (const auto& r : reports) {
    for (const auto& c : r.changes) {
      if (c.kind == "removed") {
        EXPECT_EQ(c.bssid, bssid);
        EXPECT_EQ(c.evidence, 1.0);
        removed_in.push_back(r.batch);
      }
    }
  }
  EXPECT_EQ(removed_in, std::vector<int64_t>{7});
  auto map = store->Load(id);
  ASSERT_TRUE(map.ok());
  const StoredAp* a = FindAp(map.value(), bssid);
  ASSERT_NE(a, nullptr) << "dropped before the age-out";
  EXPECT_EQ(a->change_kind, "removed");
  EXPECT_EQ(a->changed_batch, 7);
  EXPECT_EQ(a->last_heard_batch, 5);
  bool logged = false;
  for (const auto& c : map->changes) logged = logged || (c.bssid == bssid && c.kind == "removed" && c.batch == 7);
  EXPECT_TRUE(logged) << "no removal event in ap_changes";
  // (Silent for one batch, in batch 6, is not yet a removal: removed_in above.
  // Detection off reports nothing: UnchangedApsRaiseFalseAlarmsAtTheStatedRate.)
}

TEST_P(StoreTest, UnchangedApsRaiseFalseAlarmsAtTheStatedRate) {
  // Four unchanged worlds (seeds) at P = 0.1 (so the binomial band is
  // informative with a few hundred AP-batches): the alarms must fall within
  // 3 sigma of P x tested, and with detection off there are none.
  int64_t tested = 0, alarms = 0;
  auto store = Open(NewUri("fa"));
  ASSERT_NE(store, nullptr);
  UpdateOptions options;
  options.change_false_alarm = 0.1;
  for (uint64_t seed = 1; seed <= 4; ++seed) {
    const Dataset d = SimulateChanges("fa", "", seed);
    for (const auto& r : Feed(*store, d.obs, UniqueId("fa" + std::to_string(seed)), options)) {
      tested += r.aps_tested;
      alarms += static_cast<int64_t>(r.changes.size());
      // The per-AP test rows (update JSON "tests"): one tested row per AP the
      // test ran on, and an alarm exactly where z passed the threshold, its
      // evidence that z.
      int64_t rows_tested = 0, rows_over = 0;
      for (const ChangeTestRow& t : r.tests) {
        rows_tested += t.tested;
        if (!t.tested || t.z <= r.change_threshold) continue;
        ++rows_over;
        bool reported = false;
        for (const auto& c : r.changes) reported = reported || (c.bssid == t.bssid && c.evidence == t.z);
        EXPECT_TRUE(reported) << t.bssid << " z " << t.z << " over " << r.change_threshold << " in batch "
                              << r.batch << " but no change reported";
      }
      EXPECT_EQ(rows_tested, r.aps_tested);
      EXPECT_EQ(rows_over, std::count_if(r.changes.begin(), r.changes.end(),
                                         [](const ChangeEvent& c) { return c.kind != "removed"; }));
    }
  }
  ASSERT_GE(tested, 60);
  const double expected = 0.1 * static_cast<double>(tested);
  const double sigma = std::sqrt(expected * 0.9);
  EXPECT_LE(std::abs(static_cast<double>(alarms) - expected), 3.0 * sigma)
      << alarms << " alarms in " << tested << " tested AP-batches";
  UpdateOptions off = options;
  off.detect_changes = false;
  const Dataset d = SimulateChanges("fa", "", 1);
  for (const auto& r : Feed(*store, d.obs, UniqueId("fa_off"), off)) {
    EXPECT_TRUE(r.changes.empty());
    EXPECT_EQ(r.aps_tested, 0);
  }
}

// A multi-floor map in the store (schema 5, docs/store.md "Floors"): the
// `peeploc` builder's 3-D map of a noise-free three-floor building
// (tests/common/three_floor_data.h) imported, loaded and served to `locate`
// on multi-floor test data gives the floor-deciding fix (floor_fit.h) exactly
// as the locator gives it on the map itself; the same map stripped of its
// floors (a 2-D map) is refused with the locator's explicit error.
TEST_P(StoreTest, MultiFloorMapIsStoredAndLocatesWithTheFloorDecidingFix) {
  std::vector<int32_t> truth;
  Observations obs = test_floors::ThreeFloorCrowd(&truth);
  const std::vector<std::array<double, 3>> points = {
      {10.0, 10.0, 0}, {20.0, 12.0, 1}, {14.0, 4.0, 2}, {26.0, 17.0, 1}};
  test_floors::AddTestPoints(&obs, points, 0.0);
  est::Registry registry;
  est::RegisterBuiltinEstimators(registry);
  auto builder = registry.CreateBuilder("peeploc", {});
  ASSERT_TRUE(builder.ok()) << builder.error().ToString();
  auto built = builder.value()->Build(obs, nullptr);
  ASSERT_TRUE(built.ok()) << built.error().ToString();
  auto locator = registry.CreateLocator("peeploc", {});
  ASSERT_TRUE(locator.ok());
  auto direct = locator.value()->Locate(built.value(), obs);
  ASSERT_TRUE(direct.ok()) << direct.error().ToString();

  BuildingMap map;
  map.building.id = UniqueId("floors");
  map.building.bounds = obs.world.bounds;
  map.building.map_builder = "peeploc";
  for (const MappedAp& m : built->aps) {
    StoredAp a;
    SetMapped(&a, m);
    map.aps.push_back(a);
  }
  for (size_t d = 0; d < built->devices.size(); ++d) {
    const DeviceOffsetEstimate& e = built->devices[d];
    map.devices.push_back(DeviceOffset{e.device_model, static_cast<int64_t>(d), "*", e.offset_ns, e.known, 1});
  }
  auto store = Open(NewUri("floors"));
  ASSERT_NE(store, nullptr);
  ASSERT_TRUE(store->Import(map).ok());
  auto stored = store->Load(map.building.id);
  ASSERT_TRUE(stored.ok()) << stored.error().ToString();
  ASSERT_EQ(stored->aps.size(), test_floors::kAps.size());
  for (size_t j = 0; j < stored->aps.size(); ++j) {
    EXPECT_EQ(stored->aps[j].floor, test_floors::kAps[j].floor) << j;
    EXPECT_EQ(stored->aps[j].z_m, built->aps[j].z_m) << j;
  }
  auto located = Locate(stored.value(), obs, {});
  ASSERT_TRUE(located.ok()) << located.error().ToString();
  ASSERT_EQ(located->fixes.size(), points.size());
  for (size_t p = 0; p < points.size(); ++p) {
    const est::ClientFix& f = located->fixes[p];
    ASSERT_EQ(f.status, est::FitStatus::kConverged) << p;
    EXPECT_EQ(f.floor, static_cast<int32_t>(points[p][2])) << p;
    EXPECT_EQ(f.floor, direct.value()[p].floor) << p;
    EXPECT_EQ(f.x_m, direct.value()[p].x_m) << p;
    EXPECT_EQ(f.y_m, direct.value()[p].y_m) << p;
    EXPECT_EQ(f.z_m, direct.value()[p].z_m) << p;
  }
  EXPECT_EQ(located->aps[1].floor, 1);

  BuildingMap flat = stored.value();
  for (StoredAp& a : flat.aps) a.floor = -1;
  auto refused = Locate(flat, obs, {});
  ASSERT_FALSE(refused.ok());
  EXPECT_EQ(refused.error().message, "the map of AP " + flat.aps[0].bssid +
                                         " has no floor (a 2-D map) but the data has 3 floors");
}

// A small three-floor building (docs/scenarios.md "Floors"): 40 x 20 m, three
// APs per floor 2.8 m and phones 1.4 m above their floor (not the defaults, so
// that the store's own copy of the heights is what the refit uses), one stair;
// short walks at a low ranging rate keep the batches small (about 2,000 crowd
// rows), so the 3-D refit stays fast.
Dataset SimulateFloors(const std::string& name, uint64_t seed, int walks) {
  const std::string text = "name: " + name +
                           "\nseed: 19\nbuilding:\n  length_m: 40\n  width_m: 20\n  floors:\n"
                           "    count: 3\n    height_m: 3.5\n    links:\n"
                           "      - {position: [20, 10], kind: stairs, length_m: 8}\n"
                           "aps:\n  height_m: 2.8\n  counts:\n    netgear_r6300v2: 2\n    asus_rt_ac86u: 1\n"
                           "client:\n  height_m: 1.4\ncrowd:\n  walks: " + std::to_string(walks) +
                           "\ntest_points:\n  count: 9\nradio:\n  ranging:\n    max_rate_hz: 4\n";
  return SimulateText(text, name, seed);
}

// `map update` builds 3-D maps (schema 6, docs/store.md "Floors"): each
// reservoir sample keeps its phone's floor (decided from the batch's
// barometer when the batch arrives) and the building its floor heights, and
// the refit runs the 3-D refinement (floor_fit.h step 2) on the reservoirs.
// While the reservoirs hold every sample: one batch gives `peeploc run`'s map
// bit for bit (the same samples in the same order), floors and heights
// included; two batches (the second refit reading the first's samples and
// floors back from the store) give the same AP floors and positions within
// the LM's convergence tolerance (as IncrementalMatchesBatchFitOnAllData);
// `locate` on the stored map fixes every point with its floor as the
// estimator's locator does.
TEST_P(StoreTest, MultiFloorBatchesBuildTheThreeDimensionalMapOfRun) {
  const Dataset d = SimulateFloors("floors3", 4, 6);
  ASSERT_EQ(d.obs.floors.count(), 3);
  const est::EstimatorOutput fit = FitAll(d.obs);
  auto store = Open(NewUri("floors3"));
  ASSERT_NE(store, nullptr);

  const std::string one = UniqueId("floors3-one");
  ASSERT_TRUE(store->Update(d.obs, Options(one)).ok());
  auto single = store->Load(one);
  ASSERT_TRUE(single.ok()) << single.error().ToString();
  EXPECT_EQ(single->building.floor_base_z_m, d.obs.floors.floor_base_z_m);
  EXPECT_EQ(single->building.ap_height_m, 2.8);
  EXPECT_EQ(single->building.phone_height_m, 1.4);
  ASSERT_EQ(single->aps.size(), fit.aps.size());
  std::set<int32_t> floors_seen;
  for (size_t j = 0; j < fit.aps.size(); ++j) {
    const StoredAp* a = FindAp(single.value(), d.obs.aps.bssid[j]);
    ASSERT_NE(a, nullptr);
    ASSERT_EQ(fit.aps[j].status, est::FitStatus::kConverged) << j;
    EXPECT_EQ(a->floor, fit.aps[j].floor) << j;
    EXPECT_EQ(a->x_m, fit.aps[j].x_m) << j;
    EXPECT_EQ(a->y_m, fit.aps[j].y_m) << j;
    EXPECT_EQ(a->offset_ns, fit.aps[j].offset_ns) << j;
    EXPECT_EQ(a->slope_ns_per_m, fit.aps[j].slope_ns_per_m) << j;
    EXPECT_EQ(a->covariance, fit.aps[j].covariance) << j;
    EXPECT_EQ(a->z_m, d.obs.floors.floor_base_z_m[a->floor] + 2.8) << j;
    EXPECT_EQ(a->floor, d.truth->floors.ap_floor[j]) << j;  // and right (noisy data, 9 APs)
    floors_seen.insert(a->floor);
  }
  EXPECT_EQ(floors_seen.size(), 3u);  // every floor has an AP: the floors are decided, not defaulted

  const std::string two = UniqueId("floors3-two");
  ASSERT_TRUE(store->Update(Subset(d.obs, 0, 3), Options(two)).ok());
  ASSERT_TRUE(store->Update(Subset(d.obs, 3, 6), Options(two)).ok());
  auto incremental = store->Load(two);
  ASSERT_TRUE(incremental.ok()) << incremental.error().ToString();
  for (size_t j = 0; j < fit.aps.size(); ++j) {
    const StoredAp* a = FindAp(incremental.value(), d.obs.aps.bssid[j]);
    ASSERT_NE(a, nullptr);
    EXPECT_EQ(a->floor, fit.aps[j].floor) << j;
    EXPECT_NEAR(a->x_m, fit.aps[j].x_m, 1e-3) << j;
    EXPECT_NEAR(a->y_m, fit.aps[j].y_m, 1e-3) << j;
    EXPECT_NEAR(a->offset_ns, fit.aps[j].offset_ns, 0.1) << j;
    EXPECT_EQ(a->fit_samples, fit.aps[j].samples) << j;
  }

  auto located = Locate(single.value(), d.obs, {});
  ASSERT_TRUE(located.ok()) << located.error().ToString();
  ASSERT_EQ(located->fixes.size(), fit.fixes.size());
  int converged = 0;
  for (size_t p = 0; p < fit.fixes.size(); ++p) {
    const est::ClientFix& f = located->fixes[p];
    EXPECT_EQ(f.status, fit.fixes[p].status) << p;
    EXPECT_EQ(f.floor, fit.fixes[p].floor) << p;
    EXPECT_EQ(f.x_m, fit.fixes[p].x_m) << p;
    EXPECT_EQ(f.y_m, fit.fixes[p].y_m) << p;
    if (f.status != est::FitStatus::kConverged) continue;
    ++converged;
    EXPECT_GE(f.floor, 0) << p;
  }
  EXPECT_GT(converged, 0);  // the comparison is not vacuous
}

// The building's floors are fixed by its first batch: a batch of another
// building shape (here a single floor) or other mounting heights is refused
// naming both, and changes nothing; a builder without floor support (peeploc_nlos) refuses a
// multi-floor batch instead of storing a 2-D map of it.
TEST_P(StoreTest, MultiFloorBuildingRefusesOtherFloorsAndTwoDimensionalBuilders) {
  const Dataset d = SimulateFloors("floors3r", 5, 2);
  auto store = Open(NewUri("floors3r"));
  ASSERT_NE(store, nullptr);
  const std::string id = UniqueId("floors3r");
  ASSERT_TRUE(store->Update(Subset(d.obs, 0, 1), Options(id)).ok());
  Observations flat = Subset(d.obs, 1, 2);
  flat.floors = FloorObservations{};
  auto refused = store->Update(flat, Options(id));
  ASSERT_FALSE(refused.ok());
  EXPECT_EQ(refused.error().key, "floors");
  EXPECT_EQ(refused.error().message,
            "the batch's building has a single floor but building \"" + id +
                "\" has 3 floors at 0, 3.5, 7 m; a building's floors cannot change between batches");
  Observations higher = Subset(d.obs, 1, 2);
  higher.floors.ap_height_m = 3.0;
  auto other_heights = store->Update(higher, Options(id));
  ASSERT_FALSE(other_heights.ok());
  EXPECT_EQ(other_heights.error().message,
            "the batch's mounting heights (AP 3 m, phone 1.4 m above the floor) differ from building \"" + id +
                "\"'s (AP 2.8 m, phone 1.4 m)");
  auto after = store->Load(id);
  ASSERT_TRUE(after.ok());
  EXPECT_EQ(after->building.batches, 1);

  UpdateOptions nlos = Options(UniqueId("floors3r-nlos"));
  nlos.estimator = "peeploc_nlos";
  auto no_floors = store->Update(d.obs, nlos);
  ASSERT_FALSE(no_floors.ok());
  EXPECT_EQ(no_floors.error().message,
            "map builder \"peeploc_nlos\" does not support several floors (the samples are on 3 floors)");
}

INSTANTIATE_TEST_SUITE_P(Backends, StoreTest,
                         ::testing::Values(Backend::kSqlite, Backend::kPostgres),
                         [](const auto& param_info) {
                           return param_info.param == Backend::kSqlite ? "sqlite" : "postgres";
                         });

TEST(StoreUri, ParsesTheDocumentedForms) {
  auto a = ParseStoreUri("sqlite:///var/lib/map.db");
  ASSERT_TRUE(a.ok());
  EXPECT_EQ(a->backend, Backend::kSqlite);
  EXPECT_EQ(a->target, "/var/lib/map.db");
  auto b = ParseStoreUri("maps/b.db");
  ASSERT_TRUE(b.ok());
  EXPECT_EQ(b->backend, Backend::kSqlite);
  EXPECT_EQ(b->target, "maps/b.db");
  auto c = ParseStoreUri("postgresql://peeploc@127.0.0.1:5432/maps");
  ASSERT_TRUE(c.ok());
  EXPECT_EQ(c->backend, Backend::kPostgres);
  EXPECT_EQ(c->target, "postgresql://peeploc@127.0.0.1:5432/maps");
  auto d = ParseStoreUri("mysql://x/y");
  ASSERT_FALSE(d.ok());
  EXPECT_EQ(d.error().ToString(),
            "store: unknown store URI scheme in \"mysql://x/y\"; use sqlite:///path/to/map.db, a "
            "plain path or postgresql://user@host:port/db");
}

TEST(StoreSchema, FreshStoreIsAtCurrentVersionAndReopenIsIdempotent) {
  const std::string path = ::testing::TempDir() + "peeploc_store_schema_" +
                           std::to_string(getpid()) + ".db";
  std::remove(path.c_str());
  {
    auto s = MapStore::Open(path);
    ASSERT_TRUE(s.ok()) << s.error().ToString();
    auto v = s.value()->SchemaVersion();
    ASSERT_TRUE(v.ok());
    EXPECT_EQ(v.value(), kStoreSchemaVersion);
  }
  auto again = MapStore::Open(path);
  ASSERT_TRUE(again.ok()) << again.error().ToString();
  auto buildings = again.value()->Buildings();
  ASSERT_TRUE(buildings.ok());
  EXPECT_TRUE(buildings->empty());
}

TEST(StoreSchema, RefusesAStoreFromANewerBuild) {
  const std::string path = ::testing::TempDir() + "peeploc_store_newer_" +
                           std::to_string(getpid()) + ".db";
  std::remove(path.c_str());
  ASSERT_TRUE(MapStore::Open(path).ok());
  // Pretend a later build migrated it to version 99.
  {
    const std::string cmd = "sqlite3 '" + path + "' \"UPDATE store_meta SET value='99'\" 2>/dev/null";
    if (std::system(cmd.c_str()) != 0) GTEST_SKIP() << "sqlite3 shell not installed";
  }
  auto s = MapStore::Open(path);
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.error().key, "store_meta.schema_version");
  EXPECT_EQ(s.error().message, "store schema version 99 is newer than this build (reads up to " +
                                  std::to_string(kStoreSchemaVersion) + ")");
}

// What migration 3 (change detection) added, dropped again: a fresh store
// taken back to version 2.
// Back from version 6: the reservoirs without their sample floors, the
// buildings without floor heights.
std::string DropVersion6Sql() {
  return "ALTER TABLE ap_reservoirs DROP COLUMN floors;DROP TABLE building_floors;";
}

// Back from version 5 (and 6): the aps without their floor and height.
std::string DropVersion5Sql() {
  return DropVersion6Sql() + "ALTER TABLE aps DROP COLUMN floor;ALTER TABLE aps DROP COLUMN z_m;";
}

// Back from version 4 (and 5): the aps columns' old names, without the model
// parameters.
std::string DropVersion4Sql() {
  std::string sql = DropVersion5Sql();
  for (const char* column : {"ref_rssi_dbm", "path_loss_exponent", "noise_sigma_ns", "excess_mean_ns"}) {
    sql += std::string("ALTER TABLE aps DROP COLUMN ") + column + ";";
  }
  for (const auto& [now, was] : {std::pair{"cov_xx_m2", "cov_xx"}, std::pair{"cov_xy_m2", "cov_xy"},
                                 std::pair{"cov_xc_m_ns", "cov_xc"}, std::pair{"cov_yy_m2", "cov_yy"},
                                 std::pair{"cov_yc_m_ns", "cov_yc"}, std::pair{"cov_cc_ns2", "cov_cc"},
                                 std::pair{"samples", "fit_samples"}}) {
    sql += std::string("ALTER TABLE aps RENAME COLUMN ") + now + " TO " + was + ";";
  }
  return sql;
}

std::string DropVersion3Sql() {
  std::string sql;
  for (const char* column : {"change_kind", "changed_batch", "moves", "held", "heard_batches",
                             "resid_batches", "resid_mean_ns", "resid_m2_ns2"}) {
    sql += std::string("ALTER TABLE aps DROP COLUMN ") + column + ";";
  }
  return sql + "DROP TABLE ap_changes;";
}

// A fresh store at a temporary path (named by `version`), then taken back to an
// older schema by `sql` through the sqlite3 shell (scripts/setup.sh installs it).
// Returns the path, or "" when the shell failed.
std::string OldStore(const std::string& version, const std::string& sql) {
  const std::string path = ::testing::TempDir() + "peeploc_store_" + version + "_" +
                           std::to_string(getpid()) + ".db";
  std::remove(path.c_str());
  if (!MapStore::Open(path).ok()) return "";
  const std::string cmd = "sqlite3 '" + path + "' \"" + sql + "\"";
  return std::system(cmd.c_str()) == 0 ? path : "";
}

// Opens an old store (migrating it) and loads its building "hall"; an error
// too when the store does not report kStoreSchemaVersion after the migration.
Result<BuildingMap> MigrateAndLoad(const std::string& path) {
  auto s = MapStore::Open(path);
  if (!s.ok()) return s.error();
  auto v = s.value()->SchemaVersion();
  if (!v.ok()) return v.error();
  if (v.value() != kStoreSchemaVersion) return MakeError("migrated to version " + std::to_string(v.value()));
  return s.value()->Load("hall");
}

// The rows the old-store tests write: building "hall" (with the version-2
// provenance columns) and its AP in version-1 columns plus `extra` columns.
const char* const kHallRow =
    "INSERT INTO buildings VALUES ('hall', 0, 0, 30, 20, NULL, NULL, NULL, 1, 1, 1700000000,"
    " 'peeploc', 'margin_m=0');";
std::string HallApRow(const std::string& extra) {
  return "INSERT INTO aps VALUES ('hall', '02:00:00:00:00:07', 12.5, 7.25, 10010, 7.5,"
         " 0.01, 0.002, 0.3, 0.02, 0.4, 9, 'converged', 120, 130, 1, 1, 1, 1700000000" +
         extra + ");";
}

// A store as a version-1 build left it (the schema before the ApMap): a fresh
// store taken back to version 1 by dropping what migrations 3 and 2 added, with
// one building and one AP written in version-1 columns.
TEST(StoreSchema, MigratesAVersion1StoreAndKeepsItsMap) {
  const std::string sql =
      DropVersion4Sql() + DropVersion3Sql() +
      "ALTER TABLE aps DROP COLUMN model;"
      "ALTER TABLE buildings DROP COLUMN map_builder;"
      "ALTER TABLE buildings DROP COLUMN map_params;"
      "UPDATE store_meta SET value = '1' WHERE key = 'schema_version';"
      "INSERT INTO buildings VALUES ('hall', 0, 0, 30, 20, NULL, NULL, NULL, 1, 1, 1700000000);" +
      HallApRow("");
  const std::string path = OldStore("v1", sql);
  if (path.empty()) GTEST_SKIP() << "sqlite3 shell not installed";

  auto map = MigrateAndLoad(path);
  ASSERT_TRUE(map.ok()) << map.error().ToString();
  EXPECT_EQ(map->building.map_builder, "peeploc");
  EXPECT_EQ(map->building.map_params, "");
  ASSERT_EQ(map->aps.size(), 1u);
  const StoredAp& a = map->aps[0];
  EXPECT_EQ(a.bssid, "02:00:00:00:00:07");
  EXPECT_EQ(a.x_m, 12.5);
  EXPECT_EQ(a.y_m, 7.25);
  EXPECT_EQ(a.offset_ns, 10010.0);
  EXPECT_EQ(a.slope_ns_per_m, 7.5);
  EXPECT_EQ(a.model, RangingModelKind::kRttPerApSlope);
  EXPECT_EQ(a.covariance, (std::array<double, 9>{0.01, 0.002, 0.3, 0.002, 0.02, 0.4, 0.3, 0.4, 9}));
  EXPECT_EQ(a.status, est::FitStatus::kConverged);
  EXPECT_EQ(a.fit_samples, 120);
  // The migrated map is the ApMap a locator takes.
  const ApMap m = ToApMap(map.value());
  EXPECT_EQ(m.model, RangingModelKind::kRttPerApSlope);
  EXPECT_EQ(m.provenance.builder, "peeploc");
  ASSERT_EQ(m.aps.size(), 1u);
  EXPECT_EQ(m.aps[0].model.slope_ns_per_m, 7.5);
  EXPECT_EQ(m.aps[0].covariance.size(), 9u);
}

// What a version-2 build left (before change detection): a fresh store taken
// back by DropVersion4Sql and DropVersion3Sql, with one building and one AP in
// version-2 columns.
std::string Version2Sql() {
  return DropVersion4Sql() + DropVersion3Sql() +
         "UPDATE store_meta SET value = '2' WHERE key = 'schema_version';" + kHallRow +
         HallApRow(", 'rtt_per_ap_slope'");
}

// Opens the store at `uri` (migrating it to kStoreSchemaVersion) and checks
// Version2Sql's map kept and every AP without change history.
void ExpectMigratedVersion2(const std::string& uri) {
  auto map = MigrateAndLoad(uri);
  ASSERT_TRUE(map.ok()) << map.error().ToString();
  EXPECT_EQ(map->building.map_params, "margin_m=0");
  ASSERT_EQ(map->aps.size(), 1u);
  const StoredAp& a = map->aps[0];
  EXPECT_EQ(a.x_m, 12.5);
  EXPECT_EQ(a.offset_ns, 10010.0);
  EXPECT_EQ(a.fit_samples, 120);
  EXPECT_EQ(a.change_kind, "");
  EXPECT_EQ(a.changed_batch, 0);
  EXPECT_EQ(a.moves, 0);
  EXPECT_FALSE(a.held);
  EXPECT_EQ(a.resid_batches, 0);
  EXPECT_TRUE(map->changes.empty());
  // Migration 5: a 2-D map.
  EXPECT_EQ(a.floor, -1);
  EXPECT_EQ(a.z_m, 0.0);
}

// A store as a version-2 build left it: migrated on open to the latest.
TEST(StoreSchema, MigratesAVersion2StoreAndKeepsItsMap) {
  const std::string path = OldStore("v2", Version2Sql());
  ASSERT_FALSE(path.empty()) << "sqlite3 shell failed (apt-get install sqlite3)";
  ExpectMigratedVersion2(path);
}

// SQL through the psql shell (Debian's postgresql-client, which the postgres
// tier's postgresql brings) on the libpq URI `conn`.
bool Psql(const std::string& conn, const std::string& sql) {
  const std::string cmd = "psql -q -v ON_ERROR_STOP=1 '" + conn + "' -c \"" + sql + "\" >/dev/null 2>&1";
  return std::system(cmd.c_str()) == 0;
}

// A schema of its own on the server `base` (search_path through libpq's
// `options`), so that the other PostgreSQL cases, which share the database,
// never see the downgraded tables of a migration test; dropped at the end.
class PostgresSchema {
 public:
  PostgresSchema(std::string base, const std::string& tag)
      : base_(std::move(base)), schema_(tag + "_" + std::to_string(getpid())) {
    uri_ = base_ + (base_.find('?') == std::string::npos ? "?" : "&") + "options=-csearch_path%3D" + schema_;
    created_ = Psql(base_, "DROP SCHEMA IF EXISTS " + schema_ + " CASCADE; CREATE SCHEMA " + schema_);
  }
  ~PostgresSchema() { Psql(base_, "DROP SCHEMA IF EXISTS " + schema_ + " CASCADE"); }
  PostgresSchema(const PostgresSchema&) = delete;
  PostgresSchema& operator=(const PostgresSchema&) = delete;
  bool created() const { return created_; }
  const std::string& uri() const { return uri_; }

 private:
  std::string base_, schema_, uri_;
  bool created_ = false;
};

// The same migration on PostgreSQL (the postgres tier, .ci/tiers/postgres.sh,
// sets PEEPLOC_TEST_POSTGRES_URI; skipped without it), in a PostgresSchema,
// taken back to version 2 with psql.
TEST(StoreSchema, PostgresMigratesAVersion2StoreAndKeepsItsMap) {
  const char* base = std::getenv("PEEPLOC_TEST_POSTGRES_URI");
  if (base == nullptr) {
    GTEST_SKIP() << "PostgreSQL case skipped: PEEPLOC_TEST_POSTGRES_URI is not set "
                    "(.ci/tiers/postgres.sh starts a server and sets it)";
  }
  const PostgresSchema pg(base, "peeploc_migration");
  ASSERT_TRUE(pg.created()) << "psql failed (apt-get install postgresql-client)";
  ASSERT_TRUE(MapStore::Open(pg.uri()).ok());  // a fresh store at the current version
  ASSERT_TRUE(Psql(pg.uri(), Version2Sql())) << "psql could not take the store back to version 2";
  ExpectMigratedVersion2(pg.uri());
}

// A store as a version-3 build left it (before the one serialization): its
// covariance and sample columns renamed on open, the model parameters 0.
TEST(StoreSchema, MigratesAVersion3StoreAndKeepsItsMap) {
  const std::string sql =
      DropVersion4Sql() +
      "UPDATE store_meta SET value = '3' WHERE key = 'schema_version';" + kHallRow +
      HallApRow(", 'rtt_per_ap_slope', 'moved', 1, 1, 0, 1, 2, 0.5, 0.25");
  const std::string path = OldStore("v3", sql);
  ASSERT_FALSE(path.empty()) << "sqlite3 shell failed (apt-get install sqlite3)";

  auto map = MigrateAndLoad(path);
  ASSERT_TRUE(map.ok()) << map.error().ToString();
  ASSERT_EQ(map->aps.size(), 1u);
  const StoredAp& a = map->aps[0];
  EXPECT_EQ(a.covariance, (std::array<double, 9>{0.01, 0.002, 0.3, 0.002, 0.02, 0.4, 0.3, 0.4, 9}));
  EXPECT_EQ(a.fit_samples, 120);
  EXPECT_EQ(a.seen_samples, 130);
  EXPECT_EQ(a.change_kind, "moved");
  EXPECT_EQ(a.resid_m2_ns2, 0.25);
  EXPECT_EQ(a.noise_sigma_ns, 0.0);
  EXPECT_EQ(a.excess_mean_ns, 0.0);
  EXPECT_EQ(a.ref_rssi_dbm, 0.0);
  EXPECT_EQ(a.path_loss_exponent, 0.0);
}

// A store as a version-4 build left it (before multi-floor maps): every AP
// of the migrated map is 2-D (floor -1, height 0), the rest as stored; a
// floor and height written after the migration read back.
TEST(StoreSchema, MigratesAVersion4StoreToTwoDimensionalApsThatTakeAFloor) {
  const std::string sql =
      DropVersion5Sql() + "UPDATE store_meta SET value = '4' WHERE key = 'schema_version';" + kHallRow +
      HallApRow(", 'rtt_per_ap_slope', '', 0, 0, 0, 1, 0, 0, 0, -40.5, 2.25, 1.5, 0.75");
  const std::string path = OldStore("v4", sql);
  ASSERT_FALSE(path.empty()) << "sqlite3 shell failed (apt-get install sqlite3)";

  auto map = MigrateAndLoad(path);
  ASSERT_TRUE(map.ok()) << map.error().ToString();
  ASSERT_EQ(map->aps.size(), 1u);
  StoredAp a = map->aps[0];
  EXPECT_EQ(a.x_m, 12.5);
  EXPECT_EQ(a.fit_samples, 120);
  EXPECT_EQ(a.ref_rssi_dbm, -40.5);
  EXPECT_EQ(a.excess_mean_ns, 0.75);
  EXPECT_EQ(a.floor, -1);
  EXPECT_EQ(a.z_m, 0.0);
  a.floor = 1;
  a.z_m = 6.0;
  BuildingMap three_d = map.value();
  three_d.aps = {a};
  auto s = MapStore::Open(path);
  ASSERT_TRUE(s.ok()) << s.error().ToString();
  ASSERT_TRUE(s.value()->Import(three_d).ok());
  auto back = s.value()->Load("hall");
  ASSERT_TRUE(back.ok()) << back.error().ToString();
  EXPECT_EQ(back->aps[0].floor, 1);
  EXPECT_EQ(back->aps[0].z_m, 6.0);
}

// Version 6 (3-D maps from `map update`) keeps a 2-D building's reservoir
// blobs as they were: the store at `uri` gets a first batch, is taken back to
// version 5 by `run_sql` (its reservoirs then are what a version-5 build
// wrote, with no floors column), reopened (migrated) and given a second batch,
// whose refit reads the old blobs; the map equals that of a store never taken
// back (a fresh SQLite file), field for field.
void ExpectVersion5ReservoirsRead(const std::string& uri, const std::function<bool(const std::string&)>& run_sql) {
  const Dataset d = Simulate("v5", 8);
  const Observations a = Subset(d.obs, 0, 2), b = Subset(d.obs, 2, 4);
  {
    auto s = MapStore::Open(uri);
    ASSERT_TRUE(s.ok()) << s.error().ToString();
    ASSERT_TRUE(s.value()->Update(a, Options("hall5")).ok());
  }
  ASSERT_TRUE(run_sql(DropVersion6Sql() + "UPDATE store_meta SET value = '5' WHERE key = 'schema_version';"))
      << "could not take the store back to version 5";
  auto migrated = MapStore::Open(uri);
  ASSERT_TRUE(migrated.ok()) << migrated.error().ToString();
  auto v = migrated.value()->SchemaVersion();
  ASSERT_TRUE(v.ok());
  EXPECT_EQ(v.value(), kStoreSchemaVersion);
  ASSERT_TRUE(migrated.value()->Update(b, Options("hall5")).ok());
  auto got = migrated.value()->Load("hall5");
  ASSERT_TRUE(got.ok()) << got.error().ToString();

  const std::string fresh_path = ::testing::TempDir() + "peeploc_store_v5_fresh_" + std::to_string(getpid()) + ".db";
  std::remove(fresh_path.c_str());
  auto fresh = MapStore::Open(fresh_path);
  ASSERT_TRUE(fresh.ok());
  ASSERT_TRUE(fresh.value()->Update(a, Options("hall5")).ok());
  ASSERT_TRUE(fresh.value()->Update(b, Options("hall5")).ok());
  auto want = fresh.value()->Load("hall5");
  ASSERT_TRUE(want.ok());
  EXPECT_TRUE(got->building.floor_base_z_m.empty());
  ASSERT_EQ(got->aps.size(), want->aps.size());
  for (size_t j = 0; j < want->aps.size(); ++j) {
    const MappedAp g = ToMappedAp(got->aps[j]), w = ToMappedAp(want->aps[j]);
    for (const ApMapField& f : ApMapFields()) EXPECT_TRUE(f.get(g) == f.get(w)) << j << " " << f.name;
    EXPECT_EQ(got->aps[j].seen_samples, want->aps[j].seen_samples) << j;
    EXPECT_EQ(got->aps[j].fit_samples, want->aps[j].seen_samples) << j;  // every sample of both batches
  }
}

TEST(StoreSchema, MigratesAVersion5StoreAndReadsItsReservoirs) {
  const std::string path = ::testing::TempDir() + "peeploc_store_v5_" + std::to_string(getpid()) + ".db";
  std::remove(path.c_str());
  ExpectVersion5ReservoirsRead(path, [&](const std::string& sql) {
    return std::system(("sqlite3 '" + path + "' \"" + sql + "\"").c_str()) == 0;
  });
}

// The same on PostgreSQL, in a PostgresSchema (skipped without a server).
TEST(StoreSchema, PostgresMigratesAVersion5StoreAndReadsItsReservoirs) {
  const char* server = std::getenv("PEEPLOC_TEST_POSTGRES_URI");
  if (server == nullptr) GTEST_SKIP() << "PostgreSQL case skipped: PEEPLOC_TEST_POSTGRES_URI is not set";
  const PostgresSchema pg(server, "peeploc_migration5");
  ASSERT_TRUE(pg.created()) << "psql failed (apt-get install postgresql-client)";
  ExpectVersion5ReservoirsRead(pg.uri(), [&](const std::string& sql) { return Psql(pg.uri(), sql); });
}

BuildingMap SmallMap() {
  BuildingMap map;
  map.building.id = "hall \"A\"";
  map.building.bounds = Rect{{-1.5, 0.0}, {30.0, 20.25}};
  map.building.origin = GeodeticOrigin{39.99, 116.3, 50.0};
  map.building.batches = 2;
  map.building.map_version = 3;
  map.building.updated_unix_s = 1700000001;
  map.building.map_params = "margin_m=0;starts=3";
  StoredAp a;
  a.bssid = "02:00:00:00:00:01";
  a.x_m = 0.1;
  a.y_m = 1.0 / 3.0;
  a.offset_ns = 10012.345678901234;
  a.slope_ns_per_m = 7.0;
  a.covariance = {1, 2, 3, 2, 5, 6, 3, 6, 9};
  a.status = est::FitStatus::kDegenerateGeometry;
  a.fit_samples = 10;
  a.seen_samples = 11;
  a.first_batch = 1;
  a.last_heard_batch = 2;
  a.version = 2;
  a.updated_unix_s = 1700000000;
  map.aps.push_back(a);
  map.devices.push_back(DeviceOffset{"esp32", 0, "*", 0.0, true, 2});
  map.devices.push_back(DeviceOffset{"pixel", 1, "*", -3.25, false, 2});
  map.batches.push_back(BatchRecord{1, "0123456789abcdef", "a.h5", "A", "7", 100, 4, "esp32", 5});
  return map;
}

TEST(MapJson, RoundTripsExactly) {
  const BuildingMap map = SmallMap();
  const std::string text = MapJson(map);
  EXPECT_NE(text.find("\"schema\": \"peeploc-map/3\""), std::string::npos);
  auto back = ParseMapJson(text);
  ASSERT_TRUE(back.ok()) << back.error().ToString();
  EXPECT_EQ(MapJson(back.value()), text);
  EXPECT_EQ(back->aps[0].offset_ns, map.aps[0].offset_ns);
  EXPECT_EQ(back->aps[0].y_m, map.aps[0].y_m);
  EXPECT_EQ(back->building.id, map.building.id);
  EXPECT_EQ(back->devices[1].offset_ns, -3.25);
  EXPECT_FALSE(back->devices[1].known);
}

// A peeploc-map/3 file of a build before multi-floor maps (no `floor`, `z_m`
// keys) reads as a 2-D map; a 3-D AP's keys come after `status`.
TEST(MapJson, FileWithoutFloorKeysReadsAsTwoDimensional) {
  BuildingMap map = SmallMap();
  map.aps[0].floor = 4;
  map.aps[0].z_m = 16.5;
  std::string text = MapJson(map);
  const std::string keys = ", \"floor\": 4, \"z_m\": 16.5";
  const size_t at = text.find("\"status\": \"degenerate_geometry\"" + keys);
  ASSERT_NE(at, std::string::npos) << text;
  auto three_d = ParseMapJson(text);
  ASSERT_TRUE(three_d.ok()) << three_d.error().ToString();
  EXPECT_EQ(three_d->aps[0].floor, 4);
  EXPECT_EQ(three_d->aps[0].z_m, 16.5);
  text.erase(text.find(keys), keys.size());
  auto old = ParseMapJson(text);
  ASSERT_TRUE(old.ok()) << old.error().ToString();
  EXPECT_EQ(old->aps[0].floor, -1);
  EXPECT_EQ(old->aps[0].z_m, 0.0);
  EXPECT_EQ(old->aps[0].x_m, map.aps[0].x_m);
}

// Every ApMap field (core/ap_map_fields.h) through peeploc-map/3 and back, and
// the CSV export's columns are the table's names with the same values.
TEST(MapJson, EveryApMapFieldRoundTripsExactly) {
  BuildingMap map = SmallMap();
  map.aps.clear();
  const std::vector<MappedAp> want = test_maps::EveryFieldAps();
  for (const MappedAp& m : want) {
    StoredAp a;
    SetMapped(&a, m);
    map.aps.push_back(a);
  }
  auto back = ParseMapJson(MapJson(map));
  ASSERT_TRUE(back.ok()) << back.error().ToString();
  ASSERT_EQ(back->aps.size(), want.size());
  for (size_t j = 0; j < want.size(); ++j) {
    MappedAp expected = want[j];
    expected.index = -1;
    test_maps::ExpectSameApFields(expected, ToMappedAp(back->aps[j]), "peeploc-map/3");
  }

  const std::string csv = MapCsv(map);
  const std::string header = csv.substr(0, csv.find('\n'));
  std::string expected_header = "building";
  for (const ApMapField& f : ApMapFields()) expected_header.append(",").append(f.name);
  EXPECT_EQ(header, expected_header + ",seen_samples,first_batch,last_heard_batch,version");
  const std::string row = csv.substr(header.size() + 1, csv.find('\n', header.size() + 1) - header.size() - 1);
  std::string expected_row = "\"hall \"\"A\"\"\"";
  for (const ApMapField& f : ApMapFields()) expected_row.append(",").append(FormatMapFieldValue(f.get(want[0])));
  EXPECT_EQ(row, expected_row + ",0,0,0,0");
}

// peeploc-map/2 as a version-2 build wrote it (covariance as 9 numbers,
// fit_samples) and peeploc-map/1 (no model, builder or parameters) still read.
std::string Version2Json() {
  return "{\"schema\": \"peeploc-map/2\", \"building\": {\"id\": \"hall\", \"bounds_m\": [-1.5, 0, 30, 20.25],"
         " \"origin\": null, \"batches\": 2, \"map_version\": 3, \"updated_unix_s\": 1700000001,"
         " \"map_builder\": \"peeploc\", \"map_params\": \"margin_m=0;starts=3\"},\n \"aps\": [\n"
         "  {\"bssid\": \"02:00:00:00:00:01\", \"x_m\": 0.10000000000000001, \"y_m\": 0.33333333333333331,"
         " \"offset_ns\": 10012.345678901234, \"slope_ns_per_m\": 7, \"covariance\": [1, 2, 3, 2, 5, 6, 3, 6, 9],"
         " \"status\": \"degenerate_geometry\", \"fit_samples\": 10, \"seen_samples\": 11, \"first_batch\": 1,"
         " \"last_heard_batch\": 2, \"version\": 2, \"updated_unix_s\": 1700000000, \"model\": \"rtt_per_ap_slope\"}],\n"
         " \"device_offsets\": [{\"device_model\": \"esp32\", \"ordinal\": 0, \"ap_model\": \"*\", \"offset_ns\": 0,"
         " \"known\": true, \"updated_batch\": 2}],\n \"batches\": []}\n";
}

TEST(MapJson, ReadsVersions1And2AndNamesBadFields) {
  auto v2 = ParseMapJson(Version2Json());
  ASSERT_TRUE(v2.ok()) << v2.error().ToString();
  const StoredAp& a = v2->aps[0];
  EXPECT_EQ(a.x_m, 0.1);
  EXPECT_EQ(a.y_m, 1.0 / 3.0);
  EXPECT_EQ(a.covariance, (std::array<double, 9>{1, 2, 3, 2, 5, 6, 3, 6, 9}));
  EXPECT_EQ(a.fit_samples, 10);
  EXPECT_EQ(a.status, est::FitStatus::kDegenerateGeometry);
  EXPECT_EQ(a.noise_sigma_ns, 0.0);
  EXPECT_EQ(v2->building.map_params, "margin_m=0;starts=3");

  std::string v1 = Version2Json();
  auto erase = [&](const std::string& what) {
    const size_t p = v1.find(what);
    ASSERT_NE(p, std::string::npos) << what;
    v1.erase(p, what.size());
  };
  erase(", \"model\": \"rtt_per_ap_slope\"");
  erase(", \"map_builder\": \"peeploc\"");
  erase(", \"map_params\": \"margin_m=0;starts=3\"");
  v1.replace(v1.find("peeploc-map/2"), 13, "peeploc-map/1");
  auto old = ParseMapJson(v1);
  ASSERT_TRUE(old.ok()) << old.error().ToString();
  EXPECT_EQ(old->aps[0].model, RangingModelKind::kRttPerApSlope);
  EXPECT_EQ(old->building.map_builder, "peeploc");
  EXPECT_EQ(old->aps[0].x_m, 0.1);

  std::string missing = MapJson(SmallMap());
  const std::string x = "\"x_m\": 0.1, ";  // FormatNumber: the shortest that reads back
  ASSERT_NE(missing.find(x), std::string::npos);
  missing.erase(missing.find(x), x.size());
  auto e = ParseMapJson(missing);
  ASSERT_FALSE(e.ok());
  EXPECT_EQ(e.error().key, "aps[0].x_m");
  EXPECT_EQ(e.error().message, "missing");

  std::string typed = MapJson(SmallMap());
  const std::string samples = "\"samples\": 10";
  ASSERT_NE(typed.find(samples), std::string::npos) << typed;
  typed.replace(typed.find(samples), samples.size(), "\"samples\": \"ten\"");
  auto t = ParseMapJson(typed);
  ASSERT_FALSE(t.ok());
  EXPECT_EQ(t.error().key, "aps[0].samples");
  EXPECT_EQ(t.error().message, "has the wrong type");

  std::string model = MapJson(SmallMap());
  const std::string kind = "\"model\": \"rtt_per_ap_slope\"";
  ASSERT_NE(model.find(kind), std::string::npos) << model;
  model.replace(model.find(kind), kind.size(), "\"model\": \"rtt\"");
  auto k = ParseMapJson(model);
  ASSERT_FALSE(k.ok());
  EXPECT_EQ(k.error().key, "aps[0].model");
  EXPECT_EQ(k.error().message.rfind("unknown ranging model \"rtt\"; valid: position, ", 0), 0u)
      << k.error().message;

  std::string newer = MapJson(SmallMap());
  newer.replace(newer.find("peeploc-map/3"), 13, "peeploc-map/4");
  auto n = ParseMapJson(newer);
  ASSERT_FALSE(n.ok());
  EXPECT_EQ(n.error().key, "schema");
  EXPECT_EQ(n.error().message,
            "\"peeploc-map/4\" is not peeploc-map/1, peeploc-map/2 or peeploc-map/3");
}

}  // namespace
}  // namespace peeploc::store
