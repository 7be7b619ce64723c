#include "peeploc/analysis/results_h5.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "peeploc/io/dataset_io.h"
#include "peeploc/io/h5.h"
#include "common/every_field_map.h"
#include "peeploc/core/ap_map_fields.h"
#include "peeploc/estimators/stages.h"
#include "test_dataset.h"

namespace peeploc::analysis {
namespace {

using testing::FingerprintOutput;
using testing::MappingOutput;
using testing::SmallDataset;

std::string TempPath(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() /
                   ("peeploc_results_h5_test_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  return (dir / name).string();
}

template <typename T>
std::vector<T> Column(const io::H5Reader& r, const std::string& path) {
  auto c = r.ReadColumn<T>(path);
  EXPECT_TRUE(c.ok()) << c.error().ToString();
  return c.ok() ? c.value() : std::vector<T>{};
}

TEST(WriteResults, WritesEstimatesErrorsStatsAndCdfsThatReadBack) {
  const std::string path = TempPath("full.h5");
  const Dataset dataset = SmallDataset();
  const std::vector<NamedOutput> outputs = {{"peeploc", MappingOutput()},
                                            {"fingerprint_knn", FingerprintOutput()}};
  const Status st = WriteResults(path, dataset, outputs);
  ASSERT_TRUE(st.ok()) << st.error().ToString();

  auto opened = io::H5Reader::Open(path);
  ASSERT_TRUE(opened.ok()) << opened.error().ToString();
  const io::H5Reader& r = opened.value();

  // Root of the estimators, with the run's provenance and order.
  EXPECT_EQ(r.ReadStringAttribute("/estimators", "schema").value(), "peeploc-results-h5");
  EXPECT_EQ(r.ReadInt64Attribute("/estimators", "schema_version").value(), 6);
  // One floor: the fixes carry no floor columns (schema 6 adds them on multi-floor runs only).
  EXPECT_FALSE(r.HasDataset("/estimators/peeploc/fixes/floor"));
  EXPECT_FALSE(r.HasDataset("/estimators/peeploc/fixes/z_m"));
  EXPECT_EQ(r.ReadStringAttribute("/estimators", "order").value(), "peeploc,fingerprint_knn");
  EXPECT_EQ(r.ReadUint64Attribute("/estimators", "seed").value(), 42u);
  EXPECT_EQ(r.ReadInt64Attribute("/estimators", "test_points_discarded_lt3_aps").value(), 2);
  EXPECT_NE(r.ReadStringAttribute("/estimators", "run_json").value().find("peeploc-results/1"),
            std::string::npos);

  // AP estimates, verbatim, with covariance upper triangle, status and error.
  const std::string aps = "/estimators/peeploc/aps/";
  EXPECT_EQ(Column<int32_t>(r, aps + "ap"), (std::vector<int32_t>{0, 1, 2}));
  EXPECT_EQ(Column<double>(r, aps + "x_m"), (std::vector<double>{5.0, 10.6, 0.0}));
  EXPECT_EQ(Column<double>(r, aps + "offset_ns")[1], 10099.0);
  EXPECT_EQ(Column<double>(r, aps + "slope_ns_per_m")[0], 0.0075);
  EXPECT_EQ(Column<double>(r, aps + "cov_xx_m2")[0], 0.25);
  EXPECT_EQ(Column<double>(r, aps + "cov_xy_m2")[0], 0.01);
  EXPECT_EQ(Column<double>(r, aps + "cov_xc_m_ns")[0], 0.5);
  EXPECT_EQ(Column<double>(r, aps + "cov_yy_m2")[0], 0.36);
  EXPECT_EQ(Column<double>(r, aps + "cov_yc_m_ns")[0], 0.2);
  EXPECT_EQ(Column<double>(r, aps + "cov_cc_ns2")[0], 4.0);
  EXPECT_EQ(Column<int32_t>(r, aps + "samples"), (std::vector<int32_t>{120, 80, 3}));
  EXPECT_EQ(Column<uint8_t>(r, aps + "status"), (std::vector<uint8_t>{0, 0, 1}));
  EXPECT_EQ(Column<std::string>(r, aps + "status_name"),
            (std::vector<std::string>{"converged", "converged", "too_few_samples"}));
  EXPECT_EQ(r.ReadStringAttribute(aps + "status", "names").value(),
            "0=converged,1=too_few_samples,2=degenerate_geometry,3=no_convergence,"
            "4=too_few_aps,5=unknown_device_offset");
  const auto ap_err = Column<double>(r, aps + "error_m");
  ASSERT_EQ(ap_err.size(), 3u);
  EXPECT_NEAR(ap_err[0], 5.0, 1e-12);
  EXPECT_NEAR(ap_err[1], 1.0, 1e-12);
  EXPECT_TRUE(std::isnan(ap_err[2]));
  EXPECT_EQ(r.ReadStringAttribute(aps + "x_m", "units").value(), "m");
  // Counts carry unit "1" (docs/hdf5-schema.md conventions), indices "".
  EXPECT_EQ(r.ReadStringAttribute(aps + "samples", "units").value(), "1");
  EXPECT_EQ(r.ReadStringAttribute(aps + "ap", "units").value(), "");
  EXPECT_EQ(r.ReadStringAttribute("/estimators/peeploc/fixes/aps_used", "units").value(), "1");

  // Fixes.
  const std::string fixes = "/estimators/peeploc/fixes/";
  EXPECT_EQ(Column<int32_t>(r, fixes + "point"), (std::vector<int32_t>{0, 1, 2}));
  EXPECT_EQ(Column<int32_t>(r, fixes + "aps_used"), (std::vector<int32_t>{3, 3, 1}));
  EXPECT_EQ(Column<std::string>(r, fixes + "status_name")[2], "too_few_aps");
  const auto fix_err = Column<double>(r, fixes + "error_m");
  ASSERT_EQ(fix_err.size(), 3u);
  EXPECT_NEAR(fix_err[1], 2.0, 1e-12);
  EXPECT_TRUE(std::isnan(fix_err[2]));

  // Statistics under the fixed names: client {5, 2}; AP {5, 1}.
  const std::string sc = "/estimators/peeploc/stats/client";
  EXPECT_EQ(r.ReadInt64Attribute(sc, "count").value(), 2);
  EXPECT_EQ(r.ReadInt64Attribute(sc, "discarded").value(), 1);
  EXPECT_NEAR(r.ReadDoubleAttribute(sc, "mean_m").value(), 3.5, 1e-12);
  EXPECT_NEAR(r.ReadDoubleAttribute(sc, "p90_m").value(), 4.7, 1e-12);  // 2 + 0.9 * 3
  EXPECT_NEAR(r.ReadDoubleAttribute(sc, "max_m").value(), 5.0, 1e-12);
  const std::string sa = "/estimators/peeploc/stats/ap";
  EXPECT_EQ(r.ReadInt64Attribute(sa, "count").value(), 2);
  EXPECT_EQ(r.ReadInt64Attribute(sa, "unresolved").value(), 1);
  EXPECT_FALSE(r.HasAttribute(sa, "discarded"));
  EXPECT_NEAR(r.ReadDoubleAttribute(sa, "median_m").value(), 3.0, 1e-12);

  // CDFs.
  const auto cdf_e = Column<double>(r, "/estimators/peeploc/cdf/client/error_m");
  ASSERT_EQ(cdf_e.size(), 2u);
  EXPECT_NEAR(cdf_e[0], 2.0, 1e-12);
  EXPECT_NEAR(cdf_e[1], 5.0, 1e-12);
  EXPECT_EQ(Column<double>(r, "/estimators/peeploc/cdf/client/probability"),
            (std::vector<double>{0.5, 1.0}));
  EXPECT_EQ(Column<double>(r, "/estimators/peeploc/cdf/ap/probability").size(), 2u);

  // No AP blocks for an estimator without a map.
  EXPECT_FALSE(r.HasGroup("/estimators/fingerprint_knn/stats/ap"));
  EXPECT_FALSE(r.HasGroup("/estimators/fingerprint_knn/cdf/ap"));
  EXPECT_NEAR(r.ReadDoubleAttribute("/estimators/fingerprint_knn/stats/client", "mean_m").value(),
              7.0 / 3.0, 1e-12);

  // The dataset groups read back as the dataset.
  auto back = io::ReadDatasetFrom(r);
  ASSERT_TRUE(back.ok()) << back.error().ToString();
  EXPECT_EQ(back->obs.crowd.rtt_cycles, dataset.obs.crowd.rtt_cycles);
  ASSERT_TRUE(back->truth.has_value());
  EXPECT_EQ(back->truth->test_x_m, dataset.truth->test_x_m);
  std::filesystem::remove(path);
}

TEST(WriteResults, NoMeasurementsLeavesOutRawRows) {
  const std::string path = TempPath("lean.h5");
  ResultsWriteOptions options;
  options.include_measurements = false;
  ASSERT_TRUE(WriteResults(path, SmallDataset(), {{"peeploc", MappingOutput()}}, options).ok());
  auto r = io::H5Reader::Open(path);
  ASSERT_TRUE(r.ok());
  EXPECT_FALSE(r->HasGroup("/crowd"));
  EXPECT_FALSE(r->HasGroup("/test"));
  EXPECT_TRUE(r->HasGroup("/estimators/peeploc/fixes"));
  EXPECT_EQ(r->ReadInt64Attribute("/estimators", "include_measurements").value(), 0);
  std::filesystem::remove(path);
}

TEST(WriteResults, WithoutTruthErrorsAreNaNAndStatsCountsOnly) {
  const std::string path = TempPath("notruth.h5");
  ASSERT_TRUE(WriteResults(path, SmallDataset(false), {{"peeploc", MappingOutput()}}).ok());
  auto r = io::H5Reader::Open(path);
  ASSERT_TRUE(r.ok());
  EXPECT_FALSE(r->HasGroup("/truth"));
  for (double e : Column<double>(r.value(), "/estimators/peeploc/fixes/error_m")) {
    EXPECT_TRUE(std::isnan(e));
  }
  EXPECT_EQ(r->ReadInt64Attribute("/estimators/peeploc/stats/client", "count").value(), 2);
  EXPECT_TRUE(
      std::isnan(r->ReadDoubleAttribute("/estimators/peeploc/stats/client", "mean_m").value()));
  EXPECT_EQ(r->ReadInt64Attribute("/estimators", "has_truth").value(), 0);
  EXPECT_EQ(Column<double>(r.value(), "/estimators/peeploc/cdf/client/error_m").size(), 0u);
  std::filesystem::remove(path);
}

TEST(WriteResults, BadOutputLeavesNoFile) {
  const std::string path = TempPath("bad.h5");
  est::EstimatorOutput out = MappingOutput();
  out.aps[0].ap = 9;
  const Status st = WriteResults(path, SmallDataset(), {{"peeploc", out}});
  ASSERT_FALSE(st.ok());
  EXPECT_EQ(st.error().ToString(),
            path + ": estimators.peeploc.aps[0].ap: AP index 9 outside the directory of 3 APs");
  EXPECT_FALSE(std::filesystem::exists(path));
  const Status slash = WriteResults(path, SmallDataset(), {{"a/b", MappingOutput()}});
  ASSERT_FALSE(slash.ok());
  EXPECT_FALSE(std::filesystem::exists(path));
  const Status twice =
      WriteResults(path, SmallDataset(), {{"naive", MappingOutput()}, {"naive", MappingOutput()}});
  ASSERT_FALSE(twice.ok());
  EXPECT_EQ(twice.error().ToString(), path + ": estimators: estimator \"naive\" appears twice");
  EXPECT_FALSE(std::filesystem::exists(path));
}

// The ApMap of an estimator made of stages is written with its provenance and
// read back by ReadResultsMap; a file without the ApMap fields (schema 1) is an
// error naming the missing column.
TEST(ReadResultsMap, ReadsTheEstimatorsMapBackAndNamesAMissingColumn) {
  const std::string path = TempPath("map.h5");
  const Dataset dataset = SmallDataset();
  est::EstimatorOutput out = MappingOutput();
  ApMap map;
  map.model = RangingModelKind::kRttPerApSlope;
  map.bounds = dataset.obs.world.bounds;
  map.provenance = {"peeploc", {{"starts", "3"}, {"loss", "huber"}}, "1 crowd device(s)"};
  for (const est::ApEstimate& a : out.aps) map.aps.push_back(est::MappedApOf(a, dataset.obs.aps.bssid[a.ap]));
  map.devices = {{DeviceModelName(dataset.obs.device_names, 0), 0.0, true}};
  out.map = map;
  ASSERT_TRUE(WriteResults(path, dataset, {{"peeploc", out}}).ok());

  auto back = ReadResultsMap(path, "peeploc");
  ASSERT_TRUE(back.ok()) << back.error().ToString();
  EXPECT_EQ(back->model, RangingModelKind::kRttPerApSlope);
  EXPECT_TRUE(back->estimated);
  EXPECT_EQ(back->provenance.builder, "peeploc");
  EXPECT_EQ(back->provenance.params, map.provenance.params);
  EXPECT_EQ(back->provenance.data, "1 crowd device(s)");
  ASSERT_EQ(back->aps.size(), 3u);
  for (size_t j = 0; j < 3; ++j) {
    EXPECT_EQ(back->aps[j].bssid, map.aps[j].bssid);
    EXPECT_EQ(back->aps[j].index, map.aps[j].index);
    EXPECT_EQ(back->aps[j].x_m, map.aps[j].x_m);
    EXPECT_EQ(back->aps[j].offset_ns, map.aps[j].offset_ns);
    EXPECT_EQ(back->aps[j].model.slope_ns_per_m, map.aps[j].model.slope_ns_per_m);
    EXPECT_EQ(back->aps[j].covariance, map.aps[j].covariance);
    EXPECT_EQ(back->aps[j].status, map.aps[j].status);
  }
  ASSERT_EQ(back->devices.size(), 1u);
  EXPECT_EQ(back->devices[0].device_model, map.devices[0].device_model);
  EXPECT_TRUE(back->devices[0].known);

  const std::string old = TempPath("v1.h5");
  {
    auto w = io::H5Writer::Create(old);
    ASSERT_TRUE(w.ok());
    ASSERT_TRUE(w->CreateGroup("/estimators").ok());
    ASSERT_TRUE(w->CreateGroup("/estimators/peeploc").ok());
    ASSERT_TRUE(w->CreateGroup("/estimators/peeploc/aps").ok());
    const std::vector<int32_t> ap = {0};
    ASSERT_TRUE(w->WriteColumn("/estimators/peeploc/aps", "ap", std::span<const int32_t>(ap), "").ok());
    ASSERT_TRUE(w->Commit().ok());
  }
  auto e = ReadResultsMap(old, "peeploc");
  ASSERT_FALSE(e.ok());
  EXPECT_NE(e.error().ToString().find("/estimators/peeploc/aps/bssid: missing"), std::string::npos)
      << e.error().ToString();
  auto none = ReadResultsMap(path, "naive");
  ASSERT_FALSE(none.ok());
  EXPECT_EQ(none.error().key, "/estimators/naive/aps");
  EXPECT_EQ(none.error().message, "no such estimator group");
}

// /refined_walks (docs/results-schema.md, "Walks"): an estimator that refined
// the walks gets its table, aligned with /trajectory, and the ATE/RTE
// attributes; one whose table is not aligned is an error before any file.
TEST(WriteResults, RefinedWalksTableAlignedWithTheTrajectory) {
  const std::string path = TempPath("walks.h5");
  const Dataset dataset = SmallDataset();
  est::EstimatorOutput joint = MappingOutput();
  // SmallDataset: row 0 before the hand-off (t = 0 < 1 s), row 1 indoor with
  // truth (1.6, 0.9) and believed (1.5, 1.0).
  joint.refined_walks = est::RefinedWalks{{0.5, 1.6}, {0.5, 0.9}};
  const Status st =
      WriteResults(path, dataset, {{"peeploc", MappingOutput()}, {"peeploc_joint", joint}});
  ASSERT_TRUE(st.ok()) << st.error().ToString();
  auto opened = io::H5Reader::Open(path);
  ASSERT_TRUE(opened.ok());
  const io::H5Reader& r = opened.value();
  EXPECT_FALSE(r.HasGroup("/refined_walks/peeploc"));
  const std::string g = "/refined_walks/peeploc_joint/";
  EXPECT_EQ(r.ReadStringAttribute("/refined_walks", "order").value(), "peeploc_joint");
  EXPECT_EQ(Column<int32_t>(r, g + "walk"), (std::vector<int32_t>{0, 0}));
  EXPECT_EQ(Column<int64_t>(r, g + "time_ns"), (std::vector<int64_t>{0, 1'000'000'000}));
  EXPECT_EQ(Column<double>(r, g + "x_m"), (std::vector<double>{0.5, 1.6}));
  EXPECT_EQ(Column<double>(r, g + "y_m"), (std::vector<double>{0.5, 0.9}));
  EXPECT_EQ(r.ReadInt64Attribute(g.substr(0, g.size() - 1), "indoor_samples").value(), 1);
  EXPECT_NEAR(r.ReadDoubleAttribute(g.substr(0, g.size() - 1), "ate_raw_pdr_m").value(),
              std::hypot(0.1, 0.1), 1e-12);
  EXPECT_EQ(r.ReadDoubleAttribute(g.substr(0, g.size() - 1), "ate_refined_m").value(), 0.0);
  EXPECT_EQ(r.ReadInt64Attribute(g.substr(0, g.size() - 1), "rte_pairs").value(), 0);
  EXPECT_NE(r.ReadStringAttribute("/estimators", "run_json").value().find("\"walks\""),
            std::string::npos);
  std::filesystem::remove(path);

  joint.refined_walks = est::RefinedWalks{{0.5}, {0.5}};
  const Status bad = WriteResults(path, dataset, {{"peeploc_joint", joint}});
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.error().ToString(),
            path + ": estimators.peeploc_joint.refined_walks: refined walks have 1 x and 1 y "
                   "values for 2 trajectory rows");
  EXPECT_FALSE(std::filesystem::exists(path));
}

// Every ApMap field (core/ap_map_fields.h) through /estimators/<name>/aps and
// ReadResultsMap, exactly; a row the map lacks is the output's ApEstimate. A
// version-3 file (no noise_sigma_ns / excess_mean_ns columns) reads them as 0.
TEST(ReadResultsMap, EveryApMapFieldRoundTripsExactly) {
  ApMap map;
  map.aps = test_maps::EveryFieldAps();  // indices 0 and 1; the output has 3 rows
  est::EstimatorOutput out = MappingOutput();
  out.map = map;
  const Dataset dataset = SmallDataset();
  const std::string path = TempPath("fields.h5");
  ASSERT_TRUE(WriteResults(path, dataset, {{"peeploc", out}}).ok());
  auto back = ReadResultsMap(path, "peeploc");
  ASSERT_TRUE(back.ok()) << back.error().ToString();
  ASSERT_EQ(back->aps.size(), 3u);
  for (size_t j = 0; j < 2; ++j) {
    test_maps::ExpectSameApFields(map.aps[j], back->aps[j], "results.h5");
    EXPECT_EQ(back->aps[j].index, map.aps[j].index);
  }
  EXPECT_EQ(back->aps[2].bssid, dataset.obs.aps.bssid[2]);
  EXPECT_EQ(back->aps[2].samples, out.aps[2].samples);
  EXPECT_EQ(back->aps[2].status, out.aps[2].status);

  // The same file as a version-3 writer left it: without the two columns.
  const std::string old = TempPath("v3.h5");
  {
    auto r = io::H5Reader::Open(path);
    ASSERT_TRUE(r.ok());
    auto w = io::H5Writer::Create(old);
    ASSERT_TRUE(w.ok());
    const std::string g = "/estimators/peeploc/aps";
    for (const ApMapField& f : ApMapFields()) {
      if (f.optional) continue;
      if (f.type == MapFieldType::kReal) {
        auto c = r->ReadColumn<double>(g + "/" + f.name);
        ASSERT_TRUE(w->WriteColumn(g, f.name, std::span<const double>(c.value()), f.unit).ok());
      } else if (f.type == MapFieldType::kInteger) {
        auto c = r->ReadColumn<int32_t>(g + "/" + f.name);
        ASSERT_TRUE(w->WriteColumn(g, f.name, std::span<const int32_t>(c.value()), f.unit).ok());
      } else {
        const std::string name = std::string(f.name) + (f.type == MapFieldType::kStatus ? "_name" : "");
        ASSERT_TRUE(w->WriteColumn(g, name, r->ReadColumn<std::string>(g + "/" + name).value(), "").ok());
      }
    }
    auto ap = r->ReadColumn<int32_t>(g + "/ap");
    ASSERT_TRUE(w->WriteColumn(g, "ap", std::span<const int32_t>(ap.value()), "").ok());
    ASSERT_TRUE(w->SetStringAttribute(g, "model", "rtt_per_ap_slope").ok());
    ASSERT_TRUE(w->SetInt64Attribute(g, "estimated", 1).ok());
    for (const char* a : {"builder", "params", "data"}) ASSERT_TRUE(w->SetStringAttribute(g, a, "").ok());
    ASSERT_TRUE(w->SetDoubleArrayAttribute(g, "bounds_m", std::vector<double>{0, 0, 1, 1}).ok());
    const std::string d = "/estimators/peeploc/device_offsets";
    ASSERT_TRUE(w->WriteColumn(d, "offset_ns", std::span<const double>(), "ns").ok());
    ASSERT_TRUE(w->WriteColumn(d, "known", std::span<const uint8_t>(), "").ok());
    ASSERT_TRUE(w->WriteColumn(d, "device_model", std::vector<std::string>{}, "").ok());
    ASSERT_TRUE(w->Commit().ok());
  }
  auto v3 = ReadResultsMap(old, "peeploc");
  ASSERT_TRUE(v3.ok()) << v3.error().ToString();
  EXPECT_EQ(v3->aps[0].model.noise_sigma_ns, 0.0);
  EXPECT_EQ(v3->aps[0].model.excess_mean_ns, 0.0);
  EXPECT_EQ(v3->aps[0].x_m, map.aps[0].x_m);
  EXPECT_EQ(v3->aps[0].covariance, map.aps[0].covariance);
}

}  // namespace
}  // namespace peeploc::analysis
