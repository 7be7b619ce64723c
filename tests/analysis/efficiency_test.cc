// The efficiency statistics against the Cramér-Rao bound (analysis/efficiency.h)
// and where they appear: the run and paper JSON, the text tables and
// results.h5 (crlb_m columns, /crlb), docs/crlb.md and docs/results-schema.md.
#include "peeploc/analysis/efficiency.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

#include "peeploc/analysis/errors.h"
#include "peeploc/analysis/report.h"
#include "peeploc/analysis/results_h5.h"
#include "peeploc/io/h5.h"
#include "test_dataset.h"

namespace peeploc::analysis {
namespace {

using testing::FingerprintOutput;
using testing::MappingOutput;
using testing::SmallDataset;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Bounds for SmallDataset: peeploc's fixed points 0, 1 (errors 5, 2 m) get 1
// and 2 m, its resolved APs 0, 1 (errors 5, 1 m) 2.5 and 0.5 m; the
// fingerprint's points (errors 0, 3, 4 m) 1, 2 and 10 m.
CrlbBounds Bounds() {
  CrlbBounds b;
  b.basis = "truth";
  b.client_m = {1.0, 2.0, 10.0};
  b.ap_m = {2.5, 0.5, 1.0};
  b.grid.x0_m = 0.5;
  b.grid.y0_m = 0.5;
  b.grid.step_m = 1.0;
  b.grid.nx = 2;
  b.grid.ny = 1;
  b.grid.readings_per_ap = 150;
  b.grid.crlb_m = {0.3, kNaN};
  return b;
}

RunErrors ScoredRun(bool with_bounds, uint64_t seed = 42) {
  auto run = ComputeRunErrors(SmallDataset(), {{"peeploc", MappingOutput()},
                                               {"fingerprint_knn", FingerprintOutput()}});
  EXPECT_TRUE(run.ok());
  RunErrors r = std::move(run).value();
  r.seed = seed;
  if (with_bounds) r.crlb = Bounds();
  return r;
}

// The number after `"key": ` at or after `from` in a JSON document (from
// = the position of an object's key, so the first match is inside it).
double NumberAfter(const std::string& json, size_t from, const std::string& key) {
  const size_t at = json.find("\"" + key + "\": ", from);
  EXPECT_NE(at, std::string::npos) << key;
  if (at == std::string::npos) return kNaN;
  return std::strtod(json.c_str() + at + key.size() + 4, nullptr);
}

TEST(Efficiency, RmseOverRmsBoundOfTheSamePoints) {
  const EfficiencyStats s = ComputeEfficiency(std::vector<double>{5.0, 2.0, 7.0, kNaN},
                                              std::vector<double>{1.0, 2.0, kNaN, 3.0});
  EXPECT_EQ(s.count, 2);  // the pairs with a NaN are left out
  EXPECT_DOUBLE_EQ(s.rmse_m, std::sqrt(14.5));
  EXPECT_DOUBLE_EQ(s.crlb_rms_m, std::sqrt(2.5));
  EXPECT_NEAR(s.rmse_over_crlb, std::sqrt(5.8), 1e-14);
  const EfficiencyStats none = ComputeEfficiency(std::vector<double>{}, std::vector<double>{});
  EXPECT_EQ(none.count, 0);
  EXPECT_TRUE(std::isnan(none.rmse_over_crlb));
  std::vector<double> out;
  AppendBounds(std::vector<int32_t>{2, 0, 7, -1}, std::vector<double>{1.0, 2.0, 3.0}, &out);
  ASSERT_EQ(out.size(), 4u);
  EXPECT_EQ(out[0], 3.0);
  EXPECT_EQ(out[1], 1.0);
  EXPECT_TRUE(std::isnan(out[2]) && std::isnan(out[3]));
}

TEST(Efficiency, RunJsonBlockPerEstimator) {
  const std::string json = RunJson(ScoredRun(true));
  const size_t peeploc = json.find("\"peeploc\": {");
  const size_t knn = json.find("\"fingerprint_knn\": {");
  ASSERT_NE(peeploc, std::string::npos);
  ASSERT_NE(knn, std::string::npos);
  const size_t eff = json.find("\"efficiency\": {", peeploc);
  ASSERT_LT(eff, knn);
  EXPECT_NE(json.find("\"basis\": \"truth\"", eff), std::string::npos);
  const size_t client = json.find("\"client\": {", eff);
  EXPECT_EQ(NumberAfter(json, client, "count"), 2.0);
  EXPECT_NEAR(NumberAfter(json, client, "rmse_m"), std::sqrt(14.5), 1e-12);
  EXPECT_NEAR(NumberAfter(json, client, "crlb_rms_m"), std::sqrt(2.5), 1e-12);
  EXPECT_NEAR(NumberAfter(json, client, "rmse_over_crlb"), std::sqrt(5.8), 1e-12);
  const size_t ap = json.find("\"ap\": {", eff);
  ASSERT_LT(ap, knn);
  EXPECT_NEAR(NumberAfter(json, ap, "rmse_over_crlb"), 2.0, 1e-12);  // sqrt(13 / 3.25)
  EXPECT_EQ(json.substr(json.find("\"below_bound\": ", ap), 20), "\"below_bound\": false");
  // The fingerprint has no ap block; its client ratio is sqrt(25 / 105) < 1.
  const size_t knn_eff = json.find("\"efficiency\": {", knn);
  ASSERT_NE(knn_eff, std::string::npos);
  EXPECT_NEAR(NumberAfter(json, knn_eff, "rmse_over_crlb"), std::sqrt(25.0 / 105.0), 1e-12);
  EXPECT_EQ(json.substr(json.find("\"below_bound\": ", knn_eff), 19), "\"below_bound\": true");
  EXPECT_EQ(json.find("\"ap\": {", knn_eff), std::string::npos);
  // Without bounds there is no efficiency block.
  EXPECT_EQ(RunJson(ScoredRun(false)).find("efficiency"), std::string::npos);
}

TEST(Efficiency, PaperJsonPoolsThePairsOfRunsWithBounds) {
  // A run without bounds contributes errors to the statistics but no pairs.
  const std::vector<RunErrors> runs = {ScoredRun(true, 1), ScoredRun(false, 2), ScoredRun(true, 3)};
  const std::string json = PaperJson(runs);
  const size_t pooled = json.find("\"pooled\": {");
  ASSERT_NE(pooled, std::string::npos);
  const size_t eff = json.find("\"efficiency\": {", json.find("\"peeploc\": {", pooled));
  ASSERT_NE(eff, std::string::npos);
  const size_t client = json.find("\"client\": {", eff);
  EXPECT_EQ(NumberAfter(json, client, "count"), 4.0);
  EXPECT_NEAR(NumberAfter(json, client, "rmse_over_crlb"), std::sqrt(5.8), 1e-12);
  const size_t ap = json.find("\"ap\": {", eff);
  EXPECT_EQ(NumberAfter(json, ap, "count"), 4.0);
  EXPECT_NEAR(NumberAfter(json, ap, "rmse_over_crlb"), 2.0, 1e-12);
  const std::vector<RunErrors> without = {ScoredRun(false, 1)};
  EXPECT_EQ(PaperJson(without).find("efficiency"), std::string::npos);
}

TEST(Efficiency, TablesSayWhereTheRatioIsBelowOne) {
  const std::string table = RunTable(ScoredRun(true));
  EXPECT_NE(table.find("efficiency: RMSE / Cramer-Rao bound (from the truth; docs/crlb.md; < 1: bias "
                       "or a prior)"),
            std::string::npos);
  RunErrors fitted = ScoredRun(true);
  fitted.crlb.basis = "fitted";
  EXPECT_NE(RunTable(fitted).find("efficiency: RMSE / Cramer-Rao bound (from noise fitted on the "
                                  "recorded readings;"),
            std::string::npos);
  const size_t knn = table.find("fingerprint_knn", table.find("efficiency:"));
  ASSERT_NE(knn, std::string::npos);
  const std::string knn_row = table.substr(knn, table.find('\n', knn) - knn);
  EXPECT_NE(knn_row.find("0.49"), std::string::npos) << knn_row;
  EXPECT_NE(knn_row.find("client below the bound: bias or a prior"), std::string::npos) << knn_row;
  const size_t peeploc = table.find("peeploc", table.find("efficiency:"));
  const std::string peeploc_row = table.substr(peeploc, table.find('\n', peeploc) - peeploc);
  EXPECT_EQ(peeploc_row.find("below"), std::string::npos) << peeploc_row;
  EXPECT_EQ(RunTable(ScoredRun(false)).find("efficiency"), std::string::npos);
  const std::vector<RunErrors> runs = {ScoredRun(true, 1), ScoredRun(true, 2)};
  EXPECT_NE(PaperTableText(runs).find("client below the bound: bias or a prior"), std::string::npos);
}

std::string TempPath(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() /
                   ("peeploc_efficiency_test_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  return (dir / name).string();
}

std::vector<double> Doubles(const io::H5Reader& r, const std::string& path) {
  auto c = r.ReadColumn<double>(path);
  EXPECT_TRUE(c.ok()) << path << ": " << (c.ok() ? "" : c.error().ToString());
  return c.ok() ? c.value() : std::vector<double>{};
}

TEST(Efficiency, ResultsH5CarriesCrlbBesideTheErrors) {
  const std::vector<NamedOutput> outputs = {{"peeploc", MappingOutput()},
                                            {"fingerprint_knn", FingerprintOutput()}};
  const CrlbBounds bounds = Bounds();
  ResultsWriteOptions options;
  options.crlb = &bounds;
  const std::string path = TempPath("with.h5");
  ASSERT_TRUE(WriteResults(path, SmallDataset(), outputs, options).ok());
  auto opened = io::H5Reader::Open(path);
  ASSERT_TRUE(opened.ok());
  const io::H5Reader& r = opened.value();
  EXPECT_EQ(r.ReadInt64Attribute("/estimators", "schema_version").value(), kResultsH5SchemaVersion);
  // Per row, the bound of the row's test point / AP (rows in the output's order).
  EXPECT_EQ(Doubles(r, "/estimators/peeploc/fixes/crlb_m"), (std::vector<double>{1.0, 2.0, 10.0}));
  EXPECT_EQ(Doubles(r, "/estimators/peeploc/aps/crlb_m"), (std::vector<double>{2.5, 0.5, 1.0}));
  EXPECT_EQ(Doubles(r, "/estimators/fingerprint_knn/fixes/crlb_m"),
            (std::vector<double>{1.0, 2.0, 10.0}));
  EXPECT_EQ(r.ReadStringAttribute("/crlb", "basis").value(), "truth");
  EXPECT_EQ(Doubles(r, "/crlb/client/crlb_m"), bounds.client_m);
  EXPECT_EQ(Doubles(r, "/crlb/aps/crlb_m"), bounds.ap_m);
  const auto grid = Doubles(r, "/crlb/grid/crlb_m");
  ASSERT_EQ(grid.size(), 2u);
  EXPECT_EQ(grid[0], 0.3);
  EXPECT_TRUE(std::isnan(grid[1]));
  EXPECT_EQ(r.ReadDoubleAttribute("/crlb/grid", "step_m").value(), 1.0);
  EXPECT_EQ(r.ReadInt64Attribute("/crlb/grid", "nx").value(), 2);
  EXPECT_EQ(r.ReadInt64Attribute("/crlb/grid", "ny").value(), 1);
  EXPECT_EQ(r.ReadInt64Attribute("/crlb/grid", "readings_per_ap").value(), 150);
  EXPECT_NE(r.ReadStringAttribute("/estimators", "run_json").value().find("\"rmse_over_crlb\""),
            std::string::npos);

  // Bounds without a grid (recorded data): no /crlb/grid.
  CrlbBounds no_grid = Bounds();
  no_grid.basis = "fitted";
  no_grid.grid = CrlbGrid{};
  options.crlb = &no_grid;
  const std::string fitted = TempPath("fitted.h5");
  ASSERT_TRUE(WriteResults(fitted, SmallDataset(), outputs, options).ok());
  auto opened_fitted = io::H5Reader::Open(fitted);
  ASSERT_TRUE(opened_fitted.ok());
  EXPECT_EQ(opened_fitted->ReadStringAttribute("/crlb", "basis").value(), "fitted");
  EXPECT_TRUE(opened_fitted->HasGroup("/crlb/client"));
  EXPECT_FALSE(opened_fitted->HasGroup("/crlb/grid"));

  // Without bounds: the columns are there, NaN; no /crlb.
  const std::string plain = TempPath("without.h5");
  ASSERT_TRUE(WriteResults(plain, SmallDataset(), outputs).ok());
  auto opened_plain = io::H5Reader::Open(plain);
  ASSERT_TRUE(opened_plain.ok());
  const auto fix_bounds = Doubles(opened_plain.value(), "/estimators/peeploc/fixes/crlb_m");
  ASSERT_EQ(fix_bounds.size(), 3u);
  for (double b : fix_bounds) EXPECT_TRUE(std::isnan(b));
  EXPECT_FALSE(opened_plain->HasGroup("/crlb"));
}

}  // namespace
}  // namespace peeploc::analysis
