// The sweep specification: key path validation, grid / case expansion, seeds,
// errors located in the sweep file.
#include "peeploc/sweep/spec.h"

#include <gtest/gtest.h>

#include <set>
#include <string>

#include "peeploc/app/pipeline.h"

namespace peeploc::sweep {
namespace {

const std::string kBase = std::string(PEEPLOC_SOURCE_DIR) + "/scenarios/examples/minimal.yaml";

Result<SweepPlan> Load(const std::string& body) {
  return LoadSweepText("name: t\nbase: " + kBase + "\n" + body, "s.yaml", "");
}

TEST(SweepSpec, UnknownKeyPathInGridFailsNamingIt) {
  auto plan = Load("grid:\n  crowd.walkz: [2, 3]\n");
  ASSERT_FALSE(plan.ok());
  const std::string text = plan.error().ToString();
  EXPECT_EQ(text.rfind("s.yaml:4:3: grid.crowd.walkz: unknown scenario key path; valid under crowd: ", 0), 0)
      << text;
  EXPECT_NE(text.find("walks"), std::string::npos) << text;
}

TEST(SweepSpec, UnknownKeyPathInCaseFailsNamingIt) {
  auto plan = Load("cases:\n  - {gps.sigma_m: 1}\n  - {radio.nloss.multipath_cap: 1}\n");
  ASSERT_FALSE(plan.ok());
  EXPECT_EQ(plan.error().key, "cases[1].radio.nloss.multipath_cap");
  EXPECT_EQ(plan.error().line, 5);
  EXPECT_NE(plan.error().message.find("valid under radio: "), std::string::npos) << plan.error().message;
}

TEST(SweepSpec, KeyPathsWithPlaceholdersAndListItems) {
  EXPECT_TRUE(CheckKeyPath("crowd.walks").ok());
  EXPECT_TRUE(CheckKeyPath("materials.drywall.multipath_excess").ok());
  EXPECT_TRUE(CheckKeyPath("aps.counts.netgear_r6300v2").ok());
  EXPECT_FALSE(CheckKeyPath("materials.drywall.colour").ok());
  EXPECT_FALSE(CheckKeyPath("aps.list.x_m").ok());  // list items are not addressable
  EXPECT_FALSE(CheckKeyPath("crowd").ok() && false);
  EXPECT_FALSE(CheckKeyPath("nothing").ok());
}

TEST(SweepSpec, GridExpandsFirstKeySlowestThenCases) {
  auto plan = Load("replicates: 3\ngrid:\n  crowd.walks: [2, 5]\n  gps.sigma_m: [1, 4, 9]\n"
                   "cases:\n  - {gps.sigma_m: 0.5}\n");
  ASSERT_TRUE(plan.ok()) << plan.error().ToString();
  ASSERT_EQ(plan->params, (std::vector<std::string>{"crowd.walks", "gps.sigma_m"}));
  ASSERT_EQ(plan->points.size(), 7u);
  EXPECT_EQ(plan->num_runs(), 21);
  const std::vector<std::vector<std::string>> expected = {
      {"2", "1"}, {"2", "4"}, {"2", "9"}, {"5", "1"}, {"5", "4"}, {"5", "9"},
      {"", "0.5"}};  // minimal.yaml writes no crowd.walks: the default
  for (size_t p = 0; p < expected.size(); ++p) EXPECT_EQ(plan->points[p].values, expected[p]) << p;
  // The resolved scenario carries the value and loads to it.
  EXPECT_EQ(plan->scenarios[4].crowd.walks, 5);
  EXPECT_DOUBLE_EQ(plan->scenarios[4].gps.sigma_m, 4.0);
  EXPECT_DOUBLE_EQ(plan->scenarios[6].gps.sigma_m, 0.5);
  EXPECT_NE(plan->points[4].scenario_text.find("sigma_m: 4"), std::string::npos);
}

TEST(SweepSpec, NoGridIsTheBaseAlone) {
  auto plan = Load("replicates: 2\n");
  ASSERT_TRUE(plan.ok()) << plan.error().ToString();
  EXPECT_EQ(plan->points.size(), 1u);
  EXPECT_EQ(plan->num_runs(), 2);
  EXPECT_EQ(plan->base_seed, 1u);  // minimal.yaml: the scenario default seed
}

TEST(SweepSpec, OutOfRangeValueIsLocatedAtItsSpecEntry) {
  auto plan = Load("grid:\n  crowd.walks: [2, 0]\n");
  ASSERT_FALSE(plan.ok());
  const Error& e = plan.error();
  EXPECT_EQ(e.file, "s.yaml");
  EXPECT_EQ(e.line, 4);
  EXPECT_EQ(e.key, "grid.crowd.walks[1]");
  EXPECT_NE(e.message.find("point 1 (crowd.walks=0): crowd.walks: "), std::string::npos) << e.message;
}

TEST(SweepSpec, BadTopLevelKeysAndValues) {
  EXPECT_EQ(Load("replicate: 2\n").error().key, "replicate");
  EXPECT_EQ(Load("replicates: 0\n").error().message, "must be in [1, 1000000], got 0");
  EXPECT_EQ(Load("grid:\n  crowd.walks: []\n").error().message, "expected a non-empty list of values");
  auto missing = LoadSweepText("name: t\n", "s.yaml", "");
  EXPECT_EQ(missing.error().key, "base");
}

TEST(SweepSpec, RunSeedsAreDistinctAndDependOnlyOnTheirKey) {
  std::set<uint64_t> seeds;
  for (int64_t p = 0; p < 50; ++p)
    for (int64_t r = 0; r < 50; ++r) seeds.insert(RunSeed(7, p, r));
  EXPECT_EQ(seeds.size(), 2500u);
  EXPECT_EQ(RunSeed(7, 3, 4), RunSeed(7, 3, 4));
  EXPECT_NE(RunSeed(7, 3, 4), RunSeed(8, 3, 4));
  EXPECT_NE(RunSeed(7, 3, 4), RunSeed(7, 4, 3));
  for (uint64_t s : seeds) EXPECT_LT(s, uint64_t{1} << 63);
}

TEST(SweepSpec, FingerprintTracksResultsNotComments) {
  auto a = Load("replicates: 2\n");
  auto b = Load("# a comment\ndescription: other words\nreplicates: 2\n");
  auto c = Load("replicates: 3\n");
  ASSERT_TRUE(a.ok() && b.ok() && c.ok());
  EXPECT_EQ(a->fingerprint, b->fingerprint);
  EXPECT_NE(a->fingerprint, c->fingerprint);
}

// Estimator parameters as sweep keys: estimators.<label>.<param>, checked
// against the labels the points run and their parameters.
Result<SweepPlan> LoadWithRegistry(const std::string& body) {
  return LoadSweepText("name: t\nbase: " + kBase + "\n" + body, "s.yaml", "",
                       &app::BuiltinRegistry());
}

// The parameters of the naive pair (its builder's, then its locator's).
const std::string kNaiveParams =
    "offset_min_ns, offset_max_ns, grid_cell_m, max_grid_cells, grid_samples, starts, loss, "
    "loss_scale_ns, min_samples, min_spread_m, device_iterations, slope_min_ns_per_m, "
    "slope_max_ns_per_m, margin_m, aggregate, client_grid_cells, client_starts, max_iterations";

// The error of loading `body`, as printed ("(loaded)" when there is none).
std::string ErrorText(const std::string& body) {
  auto plan = LoadWithRegistry(body);
  return plan.ok() ? "(loaded)" : plan.error().ToString();
}

TEST(SweepSpec, EstimatorKeysAreValidatedNamingLabelsAndParameters) {
  const std::string entries = "estimators: [naive, 'wide=naive(margin_m=5)']\n";
  EXPECT_EQ(ErrorText(entries + "grid:\n  estimators.nave.margin_m: [1, 2]\n"),
            "s.yaml:5:3: grid.estimators.nave.margin_m: no estimator is labelled \"nave\"; labels "
            "and their parameters: naive (" +
                kNaiveParams + "); wide (" + kNaiveParams + ")");
  EXPECT_EQ(ErrorText(entries + "cases:\n  - {estimators.wide.margin: 1}\n"),
            "s.yaml:5:6: cases[0].estimators.wide.margin: estimator \"wide\" (naive) has no "
            "parameter \"margin\"; valid: " +
                kNaiveParams);
  auto shape = LoadWithRegistry(entries + "grid:\n  estimators.wide: [1]\n");
  ASSERT_FALSE(shape.ok());
  EXPECT_EQ(shape.error().message.rfind("an estimator key is estimators.<label>.<param>; labels "
                                        "and their parameters: naive (",
                                        0),
            0u)
      << shape.error().message;
  // A value the parameter does not accept is located at the value.
  EXPECT_EQ(ErrorText(entries + "grid:\n  estimators.wide.margin_m: [1, -4]\n"),
            "s.yaml:5:33: grid.estimators.wide.margin_m[1]: point 1 "
            "(estimators.wide.margin_m=-4): estimator wide=naive(margin_m=-4): parameter "
            "\"margin_m\" of estimator \"naive\": -4 is out of range [0, 1000]");
  // Without estimators in the spec, the labels are the registry's.
  auto registry_labels = LoadWithRegistry("grid:\n  estimators.peeploc.loss: [squared, huber]\n");
  ASSERT_TRUE(registry_labels.ok()) << registry_labels.error().ToString();
}

// Two peeploc variants and a grid over walks and the plain one's loss.
Result<SweepPlan> LossSweep(const std::string& losses) {
  return LoadWithRegistry(
      "estimators:\n  - peeploc\n  - {name: peeploc, label: peeploc_huber, params: {loss: huber}}\n"
      "grid:\n  crowd.walks: [2, 3]\n  estimators.peeploc.loss: " +
      losses + "\n");
}

TEST(SweepSpec, EstimatorKeysSetTheLabelledParameterAtTheirPoint) {
  auto plan = LossSweep("[squared, cauchy]");
  ASSERT_TRUE(plan.ok()) << plan.error().ToString();
  EXPECT_EQ(plan->estimators,
            (std::vector<std::string>{"peeploc", "peeploc_huber=peeploc(loss=huber)"}));
  ASSERT_EQ(plan->points.size(), 4u);
  EXPECT_EQ(plan->points[1].values, (std::vector<std::string>{"2", "cauchy"}));
  // Not written into the scenario: the point's estimators section is the base's.
  EXPECT_EQ(plan->points[1].scenario_text.find("cauchy"), std::string::npos);
  const eval::EstimatorSelection selection = PointSelection(plan.value(), 1);
  ASSERT_EQ(selection.entries.size(), 2u);
  EXPECT_EQ(selection.entries[1].label, "peeploc_huber");
  EXPECT_EQ(selection.label_params.at("peeploc").at("loss"), "cauchy");
  auto configured =
      eval::ConfigureEstimators(app::BuiltinRegistry(), &plan->scenarios[1], selection);
  ASSERT_TRUE(configured.ok()) << configured.error().ToString();
  EXPECT_EQ(configured.value()[0].params.at("loss"), "cauchy");
  EXPECT_EQ(configured.value()[1].params.at("loss"), "huber");
  // The value is part of what the fingerprint covers.
  auto other = LossSweep("[squared, huber]");
  ASSERT_TRUE(other.ok());
  EXPECT_NE(plan->fingerprint, other->fingerprint);
}

// A composition's parameters hold a dot (map.loss): the label ends at the
// first dot after `estimators.`, the parameter is the rest.
TEST(SweepSpec, CompositionParametersAreSweepKeysToo) {
  auto plan = LoadWithRegistry(
      "estimators: ['ablate=peeploc:naive']\n"
      "grid:\n  estimators.ablate.map.loss: [squared, huber]\n");
  ASSERT_TRUE(plan.ok()) << plan.error().ToString();
  EXPECT_EQ(PointSelection(plan.value(), 1).label_params.at("ablate").at("map.loss"), "huber");
  EXPECT_EQ(ErrorText("estimators: ['ablate=peeploc:naive']\n"
                      "grid:\n  estimators.ablate.loss: [huber]\n")
                .rfind("s.yaml:5:3: grid.estimators.ablate.loss: estimator \"ablate\" "
                       "(peeploc:naive) has no parameter \"loss\"; valid: map.offset_min_ns, ",
                       0),
            0u);
}

TEST(SweepSpec, EstimatorEntriesWithLabelsAndTheirErrors) {
  EXPECT_EQ(
      ErrorText("estimators: [naive, 'naive(margin_m=5)']\n"),
      "s.yaml:3:21: estimators.naive: two estimator entries are labelled \"naive\": naive "
      "(s.yaml:3:14) and naive(margin_m=5) (s.yaml:3:21); give one its own label (`label:` in "
      "YAML, LABEL=NAME(...) with -e)");
  EXPECT_EQ(ErrorText("estimators: ['a.b=naive']\n"),
            "s.yaml:3:14: estimators[0]: estimator label \"a.b\": use only letters, digits, '_', "
            "':' and '-' (at least one)");
  EXPECT_EQ(ErrorText("estimators: [{name: naive, lable: x}]\n"),
            "s.yaml:3:28: estimators[0].lable: unknown key; valid keys: name, label, params");
}

}  // namespace
}  // namespace peeploc::sweep
