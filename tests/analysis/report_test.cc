#include "peeploc/analysis/report.h"

#include <gtest/gtest.h>

#include "peeploc/analysis/stats.h"
#include "peeploc/core/provenance.h"
#include "peeploc/core/text.h"
#include "peeploc/core/version.h"

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

namespace peeploc::analysis {
namespace {

// analysis/paper_numbers.csv, the one source of the paper's numbers, read with
// a parser of its own (the library's table is generated from it at build time).
struct PaperNumbers {
  double ap_median_m = 0.0;
  struct Row {
    std::string system, estimator;
    double mean_m, median_m, std_m;
  };
  std::vector<Row> table3;
};
PaperNumbers ReadPaperNumbers() {
  PaperNumbers out;
  std::ifstream in(std::string(PEEPLOC_SOURCE_DIR) + "/analysis/paper_numbers.csv");
  EXPECT_TRUE(in.good()) << "analysis/paper_numbers.csv missing";
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#' || line.rfind("figure,", 0) == 0) continue;
    const std::vector<std::string> f = SplitList(line);
    EXPECT_EQ(f.size(), 6u) << line;
    if (f.size() != 6) continue;
    if (f[0] == "ap_median") out.ap_median_m = std::stod(f[4]);
    if (f[0] == "table3") out.table3.push_back({f[1], f[2], std::stod(f[3]), std::stod(f[4]), std::stod(f[5])});
  }
  return out;
}

EstimatorErrors Make(std::string name, bool maps_aps, std::vector<double> client, int64_t failed,
                     std::vector<double> ap, int64_t unresolved) {
  EstimatorErrors e;
  e.name = std::move(name);
  e.maps_aps = maps_aps;
  e.client_fixed = static_cast<int64_t>(client.size());
  e.client_errors_m = std::move(client);
  e.client_discarded = failed;
  e.ap_resolved = static_cast<int64_t>(ap.size());
  e.ap_errors_m = std::move(ap);
  e.ap_unresolved = unresolved;
  return e;
}

// The one block table every writer iterates: its rows select exactly the
// EstimatorErrors members each block is made of (a row wired to the wrong
// member would move a number in every document at once).
TEST(StatBlocks, DeclaresClientThenApWithTheirMembers) {
  ASSERT_EQ(StatBlocks().size(), kNumStatBlocks);
  const StatBlock& client = StatBlocks()[kClientBlock];
  const StatBlock& ap = StatBlocks()[kApBlock];
  EXPECT_EQ(client.name, "client");
  EXPECT_EQ(ap.name, "ap");
  EXPECT_FALSE(client.ap_names);
  EXPECT_TRUE(ap.ap_names);
  EXPECT_EQ(client.table_title, "client error (m)");
  EXPECT_EQ(ap.table_title, "AP error (m)");
  EXPECT_EQ(client.table_width, 9u);
  EXPECT_EQ(ap.table_width, 10u);
  const EstimatorErrors e = Make("peeploc", false, {1.0, 2.0}, 3, {4.0}, 5);
  EXPECT_TRUE(client.present(e));
  EXPECT_FALSE(ap.present(e));
  EXPECT_EQ(client.errors_m(e), (std::vector<double>{1.0, 2.0}));
  EXPECT_EQ(ap.errors_m(e), (std::vector<double>{4.0}));
  EXPECT_EQ(client.count(e), 2);
  EXPECT_EQ(client.discarded(e), 3);
  EXPECT_EQ(ap.count(e), 1);
  EXPECT_EQ(ap.discarded(e), 5);
  EXPECT_EQ(client.stats(e, true).mean_m, 1.5);
  EXPECT_EQ(ap.stats(e, true).mean_m, 4.0);
}

// An estimator without an AP map has no "ap" member in either document; one
// with a map has "client" then "ap".
TEST(StatBlocks, DocumentsWriteOnlyPresentBlocksInTableOrder) {
  RunErrors run;
  run.scenario = "A";
  run.estimators.push_back(Make("fingerprint_knn", false, {1.0}, 0, {}, 0));
  run.estimators.push_back(Make("peeploc", true, {1.0}, 0, {2.0}, 0));
  for (const std::string& json : {RunJson(run), PaperJson(std::vector<RunErrors>{run})}) {
    const size_t knn = json.find("\"fingerprint_knn\": {");
    const size_t peeploc = json.find("\"peeploc\": {");
    ASSERT_NE(knn, std::string::npos) << json;
    ASSERT_NE(peeploc, std::string::npos) << json;
    ASSERT_LT(knn, peeploc);
    const std::string knn_part = json.substr(knn, peeploc - knn);
    EXPECT_NE(knn_part.find("\"client\": {"), std::string::npos) << json;
    EXPECT_EQ(knn_part.find("\"ap\": {"), std::string::npos) << json;
    const size_t client = json.find("\"client\": {", peeploc);
    const size_t ap = json.find("\"ap\": {", peeploc);
    ASSERT_NE(client, std::string::npos) << json;
    ASSERT_NE(ap, std::string::npos) << json;
    EXPECT_LT(client, ap);
  }
}

TEST(RunJson, ExactDocumentForOneRun) {
  RunErrors run;
  run.scenario = "A";
  run.seed = 7;
  run.test_points_discarded_lt3_aps = 2;
  run.estimators.push_back(Make("peeploc", true, {1.0, 2.0, 3.0, 4.0}, 1, {0.5, 1.5}, 1));
  run.estimators.push_back(Make("fingerprint_knn", false, {5.0}, 0, {}, 0));
  run.estimators[0].params = {{"loss", "huber"}, {"starts", "3"}};
  // The provenance member: this build, the recorded command line, and each
  // estimator's resolved parameters (none recorded for fingerprint_knn here).
  peeploc::SetProvenanceCommandLine("peeploc run 'it'\\''s.yaml' --json");
  // Hand-computed: {1,2,3,4}: mean 2.5, median 2.5, std sqrt(5/3) = 1.2909944487358056,
  // p75 3.25, p90 3.7, p95 3.85 (numpy: 3.8499999999999996), rmse sqrt(7.5) =
  // 2.7386127875258306; {0.5,1.5}: mean 1, std sqrt(0.5) = 0.7071067811865476,
  // p75 1.25, p90 1.4, p95 1.45, rmse sqrt(1.25) = 1.118033988749895.
  EXPECT_EQ(RunJson(run),
            R"({
  "schema": "peeploc-results/1",
  "scenario": "A",
  "seed": 7,
  "has_truth": true,
  "test_points_discarded_lt3_aps": 2,
  "estimators": {
    "peeploc": {
      "client": {
        "count": 4,
        "discarded": 1,
        "mean_m": 2.5,
        "median_m": 2.5,
        "std_m": 1.2909944487358056,
        "p75_m": 3.25,
        "p90_m": 3.7,
        "p95_m": 3.8499999999999996,
        "rmse_m": 2.7386127875258306,
        "max_m": 4
      },
      "ap": {
        "count": 2,
        "unresolved": 1,
        "mean_m": 1,
        "median_m": 1,
        "std_m": 0.7071067811865476,
        "p75_m": 1.25,
        "p90_m": 1.4,
        "p95_m": 1.45,
        "rmse_m": 1.118033988749895,
        "max_m": 1.5
      }
    },
    "fingerprint_knn": {
      "client": {
        "count": 1,
        "discarded": 0,
        "mean_m": 5,
        "median_m": 5,
        "std_m": null,
        "p75_m": 5,
        "p90_m": 5,
        "p95_m": 5,
        "rmse_m": 5,
        "max_m": 5
      }
    }
  },
  "provenance": {
    "software_version": ")" + std::string(peeploc::SoftwareVersion()) + R"(",
    "git_commit": ")" + std::string(peeploc::GitCommit()) + R"(",
    "command_line": "peeploc run 'it'\\''s.yaml' --json",
    "estimators": {
      "peeploc": {
        "loss": "huber",
        "starts": "3"
      },
      "fingerprint_knn": {}
    }
  }
}
)");
  peeploc::SetProvenanceCommandLine("");
}

TEST(RunJson, WithoutTruthCarriesCountsAndNullStatistics) {
  RunErrors run;
  run.scenario = "recorded \"lab\"";
  run.seed = 0;
  run.has_truth = false;
  EstimatorErrors e;
  e.name = "peeploc";
  e.maps_aps = true;
  e.client_fixed = 9;
  e.client_discarded = 1;
  e.ap_resolved = 5;
  e.ap_unresolved = 2;
  run.estimators.push_back(e);
  const std::string json = RunJson(run);
  EXPECT_NE(json.find("\"scenario\": \"recorded \\\"lab\\\"\""), std::string::npos);
  EXPECT_NE(json.find("\"has_truth\": false"), std::string::npos);
  EXPECT_NE(json.find("\"count\": 9,\n        \"discarded\": 1,\n        \"mean_m\": null"),
            std::string::npos)
      << json;
  EXPECT_NE(json.find("\"count\": 5,\n        \"unresolved\": 2,\n        \"mean_m\": null"),
            std::string::npos)
      << json;
}

std::vector<RunErrors> TwoFloorplansTwoSeeds() {
  std::vector<RunErrors> runs;
  auto add = [&](std::string scenario, uint64_t seed, std::vector<double> c,
                 std::vector<double> ap) {
    RunErrors r;
    r.scenario = std::move(scenario);
    r.seed = seed;
    r.test_points_discarded_lt3_aps = 1;
    r.estimators.push_back(Make("peeploc", true, std::move(c), 0, std::move(ap), 0));
    runs.push_back(std::move(r));
  };
  add("B", 2, {4.0, 6.0}, {1.0});
  add("A", 1, {1.0, 3.0}, {2.0});
  add("A", 2, {2.0, 2.0}, {3.0});
  add("B", 1, {5.0, 7.0}, {4.0});
  return runs;
}

TEST(PaperJson, PoolsConcatenatedErrorsAndIntervalsAcrossSeeds) {
  const std::string json = PaperJson(TwoFloorplansTwoSeeds());
  EXPECT_EQ(json.rfind("{\n  \"schema\": \"peeploc-paper/1\",\n  \"seeds\": [1, 2],", 0), 0u)
      << json;
  // Floorplans in order of first appearance: B before A.
  EXPECT_LT(json.find("\"B\": {"), json.find("\"A\": {"));
  // Pooled client errors {4,6,1,3,2,2,5,7}: mean 3.75, count 8, max 7.
  const size_t pooled = json.find("\"pooled\": {");
  ASSERT_NE(pooled, std::string::npos);
  const std::string tail = json.substr(pooled);
  EXPECT_NE(tail.find("\"runs\": 4,\n    \"test_points_discarded_lt3_aps\": 4"), std::string::npos)
      << tail;
  EXPECT_NE(tail.find("\"count\": 8,"), std::string::npos);
  EXPECT_NE(tail.find("\"mean_m\": 3.75,"), std::string::npos);
  EXPECT_NE(tail.find("\"max_m\": 7,"), std::string::npos);
  // Per seed pooled over floorplans: seed 1 {1,3,5,7} -> 4, seed 2 {4,6,2,2} -> 3.5.
  // CI: mean 3.75, s = sqrt(0.125), half = t_{0.975,1} * s / sqrt(2)
  //   = 12.706204736432095 * 0.25 = 3.1765511841080237 -> [0.5734..., 6.9265...].
  EXPECT_NE(tail.find("\"seeds\": 2,\n          \"seed_means_m\": [4, 3.5],\n"
                      "          \"mean_of_seed_means_m\": 3.75,"),
            std::string::npos)
      << tail;
  const size_t low = tail.find("\"ci95_low_m\": ");
  ASSERT_NE(low, std::string::npos);
  EXPECT_NEAR(std::stod(tail.substr(low + 14)), 3.75 - 3.1765511841080237, 1e-9);
  const size_t high = tail.find("\"ci95_high_m\": ");
  EXPECT_NEAR(std::stod(tail.substr(high + 15)), 3.75 + 3.1765511841080237, 1e-9);
  // The paper's own figures, from their one source.
  const PaperNumbers paper = ReadPaperNumbers();
  EXPECT_NE(tail.find("\"median_m\": " + FormatNumber(paper.ap_median_m)), std::string::npos);
  const auto& p = paper.table3.back();
  EXPECT_NE(tail.find("\"system\": \"" + p.system + "\",\n        \"estimator\": \"" + p.estimator +
                      "\",\n        \"mean_m\": " + FormatNumber(p.mean_m) +
                      ",\n        \"median_m\": " + FormatNumber(p.median_m) +
                      ",\n        \"std_m\": " + FormatNumber(p.std_m)),
            std::string::npos)
      << tail;
  EXPECT_NE(tail.find("\"system\": \"Core Location (iOS)\",\n        \"estimator\": null,"),
            std::string::npos);
}

// `peeploc paper --csv-dir`'s CSVs (docs/results-schema.md, "Paper CSVs"): the
// exact header, the pooled rows of the paper table (the numbers of the JSON
// above: errors {4,6,1,3,2,2,5,7}, seed means 4 and 3.5), the paper-only
// Table 3 rows, and the pooled CDF steps.
TEST(PaperCsv, ExactHeaderRowsAndPooledCdf) {
  const PaperCsvText csv = PaperCsv(TwoFloorplansTwoSeeds());
  const std::string header =
      "scope,estimator,block,count,discarded,mean_m,median_m,std_m,p75_m,p90_m,p95_m,rmse_m,max_m,"
      "seeds,seed_mean_ci95_low_m,seed_mean_ci95_high_m,paper_system,paper_mean_m,paper_median_m,"
      "paper_std_m\n";
  ASSERT_EQ(csv.table.rfind(header, 0), 0u) << csv.table;
  std::vector<std::string> lines;
  for (size_t at = 0; at < csv.table.size();) {
    const size_t end = csv.table.find('\n', at);
    lines.push_back(csv.table.substr(at, end - at));
    at = end + 1;
  }
  // Floorplans in first-appearance order (B, A), then pooled: client and ap
  // rows each, then the three Table 3 systems without an estimator of ours.
  ASSERT_EQ(lines.size(), 1u + 3 * 2 + 3) << csv.table;
  EXPECT_EQ(lines[1].rfind("B,peeploc,client,4,0,5.5,", 0), 0u) << lines[1];
  EXPECT_EQ(lines[3].rfind("A,peeploc,client,4,0,2,", 0), 0u) << lines[3];
  const std::string& pooled = lines[5];
  EXPECT_EQ(pooled.rfind("pooled,peeploc,client,8,0,3.75,3.5,", 0), 0u) << pooled;
  const ErrorStats s = ComputeErrorStats(std::vector<double>{4, 6, 1, 3, 2, 2, 5, 7}, 0);
  const MeanCi ci = ComputeMeanCi(std::vector<double>{4, 3.5});
  EXPECT_NEAR(ci.low, 3.75 - 3.1765511841080237, 1e-9);  // as the JSON test
  EXPECT_EQ(pooled, "pooled,peeploc,client,8,0,3.75,3.5," + FormatNumber(s.std_m) + "," +
                        FormatNumber(s.p75_m) + "," + FormatNumber(s.p90_m) + "," +
                        FormatNumber(s.p95_m) + "," + FormatNumber(s.rmse_m) + ",7,2," +
                        FormatNumber(ci.low) + "," + FormatNumber(ci.high) +
                        ",PeepLoc,3.41,3.06,1.63");
  // AP errors {1,2,3,4}: the paper's AP median on peeploc's ap row.
  EXPECT_EQ(lines[6].rfind("pooled,peeploc,ap,4,0,2.5,2.5,", 0), 0u) << lines[6];
  EXPECT_EQ(lines[6].substr(lines[6].size() - 15), ",PeepLoc,,1.43,") << lines[6];
  EXPECT_EQ(lines[7], "pooled,,client,,,,,,,,,,,,,,Core Location (iOS),13.33,13.77,5.03");
  EXPECT_EQ(lines[9],
            "pooled,,client,,,,,,,,,,,,,,Fused Location Provider + OpenLocate,7.71,6.74,3.98");
  for (const std::string& line : lines)  // every row has the header's 20 fields
    EXPECT_EQ(std::count(line.begin(), line.end(), ','), 19) << line;

  // The CDF: one row per step of the pooled errors of each estimator and block.
  const Cdf client = ComputeCdf(std::vector<double>{4, 6, 1, 3, 2, 2, 5, 7});
  const Cdf ap = ComputeCdf(std::vector<double>{1, 2, 3, 4});
  ASSERT_EQ(csv.cdf.rfind("estimator,block,error_m,probability\npeeploc,client,1,", 0), 0u) << csv.cdf;
  EXPECT_EQ(std::count(csv.cdf.begin(), csv.cdf.end(), '\n'),
            static_cast<long>(1 + client.error_m.size() + ap.error_m.size()));
  EXPECT_NE(csv.cdf.find("\npeeploc,client,7,1\npeeploc,ap,1,0.25\n"), std::string::npos) << csv.cdf;
  EXPECT_EQ(csv.cdf.substr(csv.cdf.size() - 16), "\npeeploc,ap,4,1\n");
}

TEST(PaperJson, DeterministicWhateverTheRunOrder) {
  std::vector<RunErrors> runs = TwoFloorplansTwoSeeds();
  std::vector<RunErrors> swapped = {runs[0], runs[3], runs[2], runs[1]};  // same first floorplan
  // Pooled statistics are over sorted errors, so only the floorplan order can
  // differ; here it does not.
  EXPECT_EQ(PaperJson(runs), PaperJson(swapped));
}

// The generated table is the file's, row for row (the file read here with
// its own parser, so a generator that drops or reorders rows fails).
TEST(PaperTable3, PaperFiguresAreTheOneSources) {
  const PaperNumbers paper = ReadPaperNumbers();
  const auto rows = PaperTable3();
  ASSERT_EQ(rows.size(), paper.table3.size());
  ASSERT_EQ(rows.size(), 4u);  // Table 3 has four systems
  EXPECT_EQ(rows[3].system, "PeepLoc");
  for (size_t r = 0; r < rows.size(); ++r) {
    EXPECT_EQ(rows[r].system, paper.table3[r].system);
    EXPECT_EQ(rows[r].estimator, paper.table3[r].estimator) << rows[r].system;
    EXPECT_EQ(rows[r].mean_m, paper.table3[r].mean_m) << rows[r].system;
    EXPECT_EQ(rows[r].median_m, paper.table3[r].median_m) << rows[r].system;
    EXPECT_EQ(rows[r].std_m, paper.table3[r].std_m) << rows[r].system;
  }
  EXPECT_EQ(PaperApMedianM(), paper.ap_median_m);
}

TEST(TextTables, OneRowPerEstimatorWithPaperFiguresBeside) {
  const std::vector<RunErrors> runs = TwoFloorplansTwoSeeds();
  const std::string run_table = RunTable(runs[1]);
  EXPECT_NE(run_table.find("scenario A, seed 1"), std::string::npos) << run_table;
  EXPECT_NE(run_table.find("peeploc"), std::string::npos);
  EXPECT_NE(run_table.find("2.00"), std::string::npos);  // mean of {1, 3}

  const std::string paper = PaperTableText(runs);
  // Ours: mean 3.75, median 3.5; the paper's PeepLoc mean and median on the same row.
  const PaperNumbers numbers = ReadPaperNumbers();
  auto fixed2 = [](double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.2f", v);
    return std::string(buf);
  };
  const size_t row = paper.find("peeploc ");
  ASSERT_NE(row, std::string::npos) << paper;
  const std::string line = paper.substr(row, paper.find('\n', row) - row);
  EXPECT_NE(line.find("3.75"), std::string::npos) << line;
  EXPECT_NE(line.find(fixed2(numbers.table3.back().mean_m)), std::string::npos) << line;
  EXPECT_NE(line.find(fixed2(numbers.table3.back().median_m)), std::string::npos) << line;
  EXPECT_NE(line.find("[0.57, 6.93]"), std::string::npos) << line;
  EXPECT_NE(paper.find("Core Location (iOS)"), std::string::npos);
  EXPECT_NE(paper.find("paper median " + fixed2(numbers.ap_median_m)), std::string::npos);
}

}  // namespace
}  // namespace peeploc::analysis
