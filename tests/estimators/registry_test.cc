// The estimator registry: names, parameter validation and its exact messages.
#include "peeploc/estimators/registry.h"
#include "synthetic.h"

#include <map>
#include <string>

#include <gtest/gtest.h>

namespace peeploc::est {
namespace {

Registry Builtins() {
  Registry r;
  RegisterBuiltinEstimators(r);
  return r;
}

std::string CreateError(const Registry& r, std::string_view name,
                        const std::map<std::string, std::string>& params) {
  auto est = r.Create(name, params);
  return est.ok() ? "<ok>" : est.error().message;
}

TEST(Registry, BuiltinNamesAreSorted) {
  EXPECT_EQ(Builtins().names(),
            (std::vector<std::string>{"naive", "oracle_naive", "oracle_slope", "peeploc", "peeploc_joint", "peeploc_nlos"}));
}

TEST(Registry, UnknownEstimatorListsValidNames) {
  EXPECT_EQ(CreateError(Builtins(), "foo", {}),
            "unknown estimator \"foo\"; valid: naive, oracle_naive, oracle_slope, peeploc, peeploc_joint, peeploc_nlos");
  auto specs = Builtins().specs("foo");
  ASSERT_FALSE(specs.ok());
  EXPECT_EQ(specs.error().message,
            "unknown estimator \"foo\"; valid: naive, oracle_naive, oracle_slope, peeploc, peeploc_joint, peeploc_nlos");
}

TEST(Registry, UnknownParameterListsValidParameters) {
  EXPECT_EQ(CreateError(Builtins(), "oracle_naive", {{"startz", "3"}}),
            "unknown parameter \"startz\" for estimator \"oracle_naive\"; valid: margin_m, "
            "aggregate, client_grid_cells, client_starts, max_iterations");
}

TEST(Registry, BadValuesStateTheValidRange) {
  const Registry r = Builtins();
  EXPECT_EQ(CreateError(r, "peeploc", {{"starts", "abc"}}),
            "parameter \"starts\" of estimator \"peeploc\": \"abc\" is not a number; valid "
            "range [1, 64]");
  EXPECT_EQ(CreateError(r, "peeploc", {{"starts", "3x"}}),
            "parameter \"starts\" of estimator \"peeploc\": \"3x\" is not a number; valid "
            "range [1, 64]");
  EXPECT_EQ(CreateError(r, "peeploc", {{"starts", "nan"}}),
            "parameter \"starts\" of estimator \"peeploc\": \"nan\" is not a number; valid "
            "range [1, 64]");
  EXPECT_EQ(CreateError(r, "peeploc", {{"starts", "65"}}),
            "parameter \"starts\" of estimator \"peeploc\": 65 is out of range [1, 64]");
  EXPECT_EQ(CreateError(r, "peeploc", {{"starts", "2.5"}}),
            "parameter \"starts\" of estimator \"peeploc\": 2.5 is not an integer; valid "
            "range [1, 64]");
  EXPECT_EQ(CreateError(r, "peeploc", {{"min_spread_m", "-1"}}),
            "parameter \"min_spread_m\" of estimator \"peeploc\": -1 is out of range [0, 1e+06]");
  EXPECT_EQ(CreateError(r, "peeploc", {{"loss", "l1"}}),
            "parameter \"loss\" of estimator \"peeploc\": \"l1\" is not one of squared, huber, "
            "cauchy");
  EXPECT_EQ(CreateError(r, "naive", {{"aggregate", "max"}}),
            "parameter \"aggregate\" of estimator \"naive\": \"max\" is not one of median, mean");
  EXPECT_EQ(CreateError(r, "peeploc", {{"offset_min_ns", "13000"}}),
            "peeploc: offset_min_ns must be <= offset_max_ns");
  EXPECT_EQ(CreateError(r, "oracle_slope", {{"slope_min_ns_per_m", "40"}}),
            "oracle_slope: slope_min_ns_per_m must be <= slope_max_ns_per_m");
}

// The listing of `peeploc estimators`: integer ranges as integers (XGBoost's
// seed range is [0, 2^31 - 1], not 2.14748e+09), no blank before a missing unit.
TEST(Registry, DescribeParamPrintsShortestNumbersAndTheUnit) {
  ParamSpec seed;
  seed.max = 2147483647;
  seed.integer = true;
  EXPECT_EQ(DescribeParam(seed), "default 0, range [0, 2147483647]");
  ParamSpec window;
  window.unit = "s";
  window.default_value = 1;
  window.min = 0.001;
  window.max = 3600;
  EXPECT_EQ(DescribeParam(window), "default 1 s, range [0.001, 3600]");
  ParamSpec loss;
  loss.choices = {"squared", "huber"};
  loss.default_choice = "squared";
  EXPECT_EQ(DescribeParam(loss), "squared|huber (default squared)");
}

// Every created estimator knows the parameters it was made with, defaults
// filled in (provenance of results): a registered pair under plain names, a
// composition under map.X / locate.X.
TEST(Registry, CreatedEstimatorsCarryTheirResolvedParameters) {
  const Registry r = Builtins();
  auto plain = r.Create("peeploc", {{"loss", "huber"}});
  ASSERT_TRUE(plain.ok()) << plain.error().message;
  const auto& params = plain.value()->params();
  EXPECT_EQ(params.at("loss"), "huber");
  EXPECT_EQ(params.at("starts"), "3");  // a default
  EXPECT_EQ(params.size(), r.specs("peeploc").value().size());
  auto composed = r.Create("peeploc:naive", {{"map.loss", "cauchy"}});
  ASSERT_TRUE(composed.ok()) << composed.error().message;
  EXPECT_EQ(composed.value()->params().at("map.loss"), "cauchy");
  EXPECT_EQ(composed.value()->params().size(), r.specs("peeploc:naive").value().size());
  for (const auto& [name, value] : composed.value()->params())
    EXPECT_TRUE(name.rfind("map.", 0) == 0 || name.rfind("locate.", 0) == 0) << name;
}

TEST(Registry, GoodValuesAndDefaultsCreate) {
  const Registry r = Builtins();
  for (const std::string& name : r.names()) {
    auto est = r.Create(name, {});
    ASSERT_TRUE(est.ok()) << est.error().message;
    EXPECT_EQ(est.value()->name(), name);
    auto specs = r.specs(name);
    ASSERT_TRUE(specs.ok());
    for (const ParamSpec& s : specs.value()) {
      EXPECT_FALSE(s.help.empty()) << name << "." << s.name;
      if (!s.is_choice()) {
        EXPECT_GE(s.default_value, s.min);
        EXPECT_LE(s.default_value, s.max);
      }
    }
  }
  EXPECT_EQ(CreateError(r, "peeploc",
                        {{"starts", "5"}, {"loss", "cauchy"}, {"offset_min_ns", "-50"},
                         {"offset_max_ns", "500"}, {"aggregate", "mean"}}),
            "<ok>");
}

TEST(Registry, RejectsDuplicatesAndBadSpecs) {
  Registry r = Builtins();
  const Status dup = r.Register("peeploc", "again", {}, nullptr);
  ASSERT_FALSE(dup.ok());
  EXPECT_EQ(dup.error().message, "estimator \"peeploc\" is already registered");
  ParamSpec bad;
  bad.name = "k";
  bad.default_value = 5;
  bad.min = 0;
  bad.max = 1;
  const Status s = r.Register("x", "", {bad}, nullptr);
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.error().message, "estimator \"x\": parameter \"k\" default 5 is outside [0, 1]");
  EXPECT_FALSE(r.contains("x"));
}

TEST(FitStatus, SnakeCaseNames) {
  EXPECT_STREQ(ToString(FitStatus::kConverged), "converged");
  EXPECT_STREQ(ToString(FitStatus::kTooFewSamples), "too_few_samples");
  EXPECT_STREQ(ToString(FitStatus::kDegenerateGeometry), "degenerate_geometry");
  EXPECT_STREQ(ToString(FitStatus::kNoConvergence), "no_convergence");
  EXPECT_STREQ(ToString(FitStatus::kTooFewAps), "too_few_aps");
  EXPECT_STREQ(ToString(FitStatus::kUnknownDeviceOffset), "unknown_device_offset");
}

// ---- stages and composition -------------------------------------------------

EstimatorOutput RunNamed(const Registry& r, const std::string& name,
                         const std::map<std::string, std::string>& params,
                         const testing::Synthetic& data) {
  auto est = r.Create(name, params);
  EXPECT_TRUE(est.ok()) << (est.ok() ? "" : est.error().message);
  if (!est.ok()) return {};
  auto view = MakeApTruthView(data.obs, data.truth);
  EXPECT_TRUE(view.ok());
  auto out = est.value()->Run(data.obs, est.value()->needs_ap_truth() ? &view.value() : nullptr);
  EXPECT_TRUE(out.ok()) << (out.ok() ? "" : out.error().ToString());
  return out.ok() ? std::move(out).value() : EstimatorOutput{};
}

void ExpectSameFixes(const EstimatorOutput& a, const EstimatorOutput& b) {
  ASSERT_EQ(a.fixes.size(), b.fixes.size());
  for (size_t p = 0; p < a.fixes.size(); ++p) {
    EXPECT_EQ(a.fixes[p].x_m, b.fixes[p].x_m) << p;  // bit for bit
    EXPECT_EQ(a.fixes[p].y_m, b.fixes[p].y_m) << p;
    EXPECT_EQ(a.fixes[p].status, b.fixes[p].status) << p;
    EXPECT_EQ(a.fixes[p].aps_used, b.fixes[p].aps_used) << p;
  }
}

TEST(Composition, MapLocatorGivesExactlyTheRegisteredPair) {
  const Registry r = Builtins();
  testing::SyntheticSpec spec;
  spec.per_ap_slope = true;
  spec.noise_ns = 3.0;
  const testing::Synthetic data = testing::MakeSynthetic(spec);
  ExpectSameFixes(RunNamed(r, "peeploc:naive", {}, data), RunNamed(r, "naive", {}, data));
  ExpectSameFixes(RunNamed(r, "oracle_slope:naive", {}, data),
                  RunNamed(r, "oracle_naive", {}, data));
  ExpectSameFixes(RunNamed(r, "peeploc:peeploc", {}, data), RunNamed(r, "peeploc", {}, data));
  // With noise and per-AP slopes the slope matters: peeploc and naive differ.
  const EstimatorOutput with = RunNamed(r, "peeploc", {}, data);
  const EstimatorOutput without = RunNamed(r, "naive", {}, data);
  EXPECT_NE(with.fixes[0].x_m, without.fixes[0].x_m);
  // The map is the builder's; its provenance names it and its parameters.
  ASSERT_TRUE(with.map.has_value());
  EXPECT_EQ(with.map->provenance.builder, "peeploc");
  EXPECT_EQ(with.map->provenance.params.at("starts"), "3");
  EXPECT_EQ(with.map->model, RangingModelKind::kRttPerApSlope);
  EXPECT_TRUE(with.map->estimated);
  EXPECT_FALSE(RunNamed(r, "oracle_naive", {}, data).map->estimated);
}

TEST(Composition, ParametersGoToTheirStages) {
  const Registry r = Builtins();
  testing::SyntheticSpec spec;
  spec.noise_ns = 3.0;
  const testing::Synthetic data = testing::MakeSynthetic(spec);
  // margin_m of a pair reaches both stages: the same as map.margin_m +
  // locate.margin_m of the composition, and not the same as either alone.
  const EstimatorOutput both = RunNamed(r, "naive", {{"margin_m", "30"}}, data);
  ExpectSameFixes(both, RunNamed(r, "peeploc:naive",
                                 {{"map.margin_m", "30"}, {"locate.margin_m", "30"}}, data));
  EXPECT_EQ(both.map->provenance.params.at("margin_m"), "30");
  EXPECT_EQ(CreateError(r, "peeploc:naive", {{"margin_m", "3"}}),
            "unknown parameter \"margin_m\" for estimator \"peeploc:naive\"; valid: "
            "map.offset_min_ns, map.offset_max_ns, map.grid_cell_m, map.max_grid_cells, "
            "map.grid_samples, map.starts, map.loss, map.loss_scale_ns, map.min_samples, "
            "map.min_spread_m, map.device_iterations, map.slope_min_ns_per_m, "
            "map.slope_max_ns_per_m, map.margin_m, map.max_iterations, locate.margin_m, "
            "locate.aggregate, locate.client_grid_cells, locate.client_starts, "
            "locate.max_iterations");
  EXPECT_EQ(CreateError(r, "peeploc:naive", {{"locate.aggregate", "max"}}),
            "parameter \"aggregate\" of estimator \"peeploc:naive\": \"max\" is not one of "
            "median, mean");
  EXPECT_EQ(CreateError(r, "peeploc:naive", {{"map.offset_min_ns", "13000"}}),
            "peeploc:naive: offset_min_ns must be <= offset_max_ns");
}

TEST(Composition, ALocatorNeedingAModelTheMapLacksIsAnErrorNamingBoth) {
  const Registry r = Builtins();
  EXPECT_EQ(CreateError(r, "oracle_naive:peeploc", {}),
            "locator \"peeploc\" needs a rtt_per_ap_slope map; map builder \"oracle_naive\" "
            "makes rtt_fixed_slope");
  EXPECT_EQ(CreateError(r, "nope:naive", {}),
            "unknown map builder \"nope\" in \"nope:naive\"; valid: oracle_naive, oracle_slope, "
            "peeploc, peeploc_joint, peeploc_nlos");
  EXPECT_EQ(CreateError(r, "peeploc:nope", {}),
            "unknown locator \"nope\" in \"peeploc:nope\"; valid: naive, peeploc, peeploc_nlos");
  EXPECT_TRUE(r.contains("oracle_slope:naive"));
  EXPECT_FALSE(r.contains("oracle_naive:peeploc"));
  EXPECT_EQ(r.names(), (std::vector<std::string>{"naive", "oracle_naive", "oracle_slope", "peeploc", "peeploc_joint", "peeploc_nlos"}));
  EXPECT_EQ(r.builder_names(), (std::vector<std::string>{"oracle_naive", "oracle_slope", "peeploc", "peeploc_joint", "peeploc_nlos"}));
  EXPECT_EQ(r.locator_names(), (std::vector<std::string>{"naive", "peeploc", "peeploc_nlos"}));
}

TEST(Composition, DataNeedsAreDeclaredNotGuessedFromNames) {
  const Registry r = Builtins();
  EXPECT_EQ(r.needs("peeploc").value(), DataNeeds{kNeedCrowdRtt | kNeedTestRtt});
  EXPECT_EQ(r.needs("oracle_slope:naive").value(),
            DataNeeds{kNeedApTruth | kNeedCrowdRtt | kNeedTestRtt});
  testing::SyntheticSpec spec;
  testing::Synthetic data = testing::MakeSynthetic(spec);
  EXPECT_EQ(UnmetDataNeed(r.needs("oracle_naive").value(), data.obs, nullptr),
            "an oracle needs every AP's true position and offset (/truth)");
  EXPECT_EQ(UnmetDataNeed(r.needs("oracle_naive").value(), data.obs, &data.truth), std::nullopt);
  for (double& t : data.obs.test.rtt_ns) t = std::nan("");
  EXPECT_EQ(UnmetDataNeed(r.needs("peeploc").value(), data.obs, &data.truth),
            "no RTT readings at the test points (/test)");
}

}  // namespace
}  // namespace peeploc::est
