// Estimator entries (eval/configure.h): the -e syntax, labels, the precedence
// of -e over --config over the scenario's section over the registry, and the
// duplicate entry that used to be dropped without a word.
#include "peeploc/eval/configure.h"

#include <gtest/gtest.h>

#include <fstream>
#include <string>
#include <vector>

#include "common/temp_dir.h"
#include "peeploc/analysis/results_h5.h"
#include "peeploc/app/pipeline.h"
#include "peeploc/eval/run.h"
#include "peeploc/sim/scenario_loader.h"

namespace peeploc::eval {
namespace {

using Params = std::map<std::string, std::string>;

const std::string kMinimal = std::string(PEEPLOC_SOURCE_DIR) + "/scenarios/examples/minimal.yaml";

sim::Scenario Minimal() {
  auto s = sim::LoadScenarioFile(kMinimal);
  EXPECT_TRUE(s.ok()) << s.error().ToString();
  return std::move(s).value();
}

EstimatorEntry Entry(const std::string& label, const std::string& name, Params params = {}) {
  EstimatorEntry e;
  e.label = label;
  e.name = name;
  e.params = std::move(params);
  return e;
}

TEST(EstimatorEntries, ParserRespectsParenthesesAndLabels) {
  auto list = ParseEstimatorList("option --estimators",
                                 "peeploc,peeploc_huber=peeploc(loss=huber,starts=5),ablate="
                                 "peeploc:naive(map.loss=huber), naive");
  ASSERT_TRUE(list.ok()) << list.error().ToString();
  ASSERT_EQ(list->size(), 4u);
  const auto& v = list.value();
  EXPECT_EQ(v[0].label, "peeploc");
  EXPECT_EQ(v[0].name, "peeploc");
  EXPECT_TRUE(v[0].params.empty());
  EXPECT_EQ(v[1].label, "peeploc_huber");
  EXPECT_EQ(v[1].name, "peeploc");
  EXPECT_EQ(v[1].params, (Params{{"loss", "huber"}, {"starts", "5"}}));
  EXPECT_EQ(v[2].label, "ablate");
  EXPECT_EQ(v[2].name, "peeploc:naive");
  EXPECT_EQ(v[2].params, (Params{{"map.loss", "huber"}}));
  EXPECT_EQ(v[3].label, "naive");
  // A composition's plain label is its MAP:LOCATOR name.
  auto composed = ParseEstimatorEntry("", "peeploc:naive");
  ASSERT_TRUE(composed.ok());
  EXPECT_EQ(composed->label, "peeploc:naive");
  // EntryText is the canonical -e form and parses back to the same entry.
  EXPECT_EQ(EntryText(v[1]), "peeploc_huber=peeploc(loss=huber,starts=5)");
  EXPECT_EQ(EntryText(v[0]), "peeploc");
  auto back = ParseEstimatorEntry("", EntryText(v[2]));
  ASSERT_TRUE(back.ok());
  EXPECT_EQ(back->label, "ablate");
  EXPECT_EQ(back->params, v[2].params);
}

TEST(EstimatorEntries, ParserErrorsAreExact) {
  auto message = [](const std::string& text) {
    auto r = ParseEstimatorList("option --estimators", text);
    return r.ok() ? std::string("(ok)") : r.error().ToString();
  };
  EXPECT_EQ(message("a.b=peeploc"),
            "option --estimators: estimator label \"a.b\": use only letters, digits, '_', ':' and "
            "'-' (at least one)");
  EXPECT_EQ(message("x,y z=peeploc"),
            "option --estimators: estimator label \"y z\": use only letters, digits, '_', ':' and "
            "'-' (at least one)");
  EXPECT_EQ(message("x=peeploc(loss=huber"),
            "option --estimators: unclosed '(' in 'x=peeploc(loss=huber'");
  EXPECT_EQ(message("peeploc)"), "option --estimators: unbalanced ')' in 'peeploc)'");
  EXPECT_EQ(message("peeploc,,naive"), "option --estimators: empty item in 'peeploc,,naive'");
  EXPECT_EQ(message("x=peeploc(loss)"),
            "option --estimators: expected KEY=VALUE in 'x=peeploc(loss)', got 'loss'");
  EXPECT_EQ(message("x=peeploc(loss=huber,loss=cauchy)"),
            "option --estimators: parameter \"loss\" given twice in "
            "'x=peeploc(loss=huber,loss=cauchy)'");
  EXPECT_EQ(message("x=(loss=huber)"),
            "option --estimators: expected [LABEL=]NAME[(KEY=VALUE,...)], got 'x=(loss=huber)'");
}

TEST(EstimatorEntries, DuplicateLabelIsAnErrorNamingBoth) {
  const auto& registry = app::BuiltinRegistry();
  EstimatorSelection selection;
  selection.entries = {Entry("peeploc", "peeploc"),
                       Entry("peeploc", "peeploc", {{"loss", "huber"}})};
  auto r = ConfigureEstimators(registry, nullptr, selection);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().ToString(),
            "estimators.peeploc: two estimator entries are labelled \"peeploc\": peeploc (on the "
            "command line) and peeploc(loss=huber) (on the command line); give one its own label "
            "(`label:` in YAML, LABEL=NAME(...) with -e)");
  // The old shorthand no longer runs a repeated name once: it is the same error.
  auto named = ConfigureEstimators(registry, nullptr, {"naive", "peeploc", "naive"});
  ASSERT_FALSE(named.ok());
  EXPECT_NE(named.error().message.find("two estimator entries are labelled \"naive\""),
            std::string::npos);
}

TEST(EstimatorEntries, LabelledVariantsAreSeparateEstimators) {
  const auto& registry = app::BuiltinRegistry();
  EstimatorSelection selection;
  selection.entries = {Entry("peeploc", "peeploc"),
                       Entry("peeploc_huber", "peeploc", {{"loss", "huber"}}),
                       Entry("ablate", "peeploc:naive", {{"map.loss", "huber"}})};
  auto r = ConfigureEstimators(registry, nullptr, selection);
  ASSERT_TRUE(r.ok()) << r.error().ToString();
  ASSERT_EQ(r->size(), 3u);
  EXPECT_EQ(r.value()[1].name, "peeploc_huber");
  EXPECT_EQ(r.value()[1].registry_name, "peeploc");
  EXPECT_EQ(r.value()[1].params, (Params{{"loss", "huber"}}));
  EXPECT_EQ(r.value()[2].registry_name, "peeploc:naive");
  // A bad parameter of a labelled command-line entry names the entry.
  selection.entries = {Entry("x", "peeploc", {{"loss", "l1"}})};
  auto bad = ConfigureEstimators(registry, nullptr, selection);
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.error().ToString(),
            "estimators.x: estimator x=peeploc(loss=l1): parameter \"loss\" of estimator "
            "\"peeploc\": \"l1\" is not one of squared, huber, cauchy");
}

TEST(EstimatorEntries, PrecedenceCommandLineConfigScenarioRegistry) {
  const auto& registry = app::BuiltinRegistry();
  sim::Scenario scenario = Minimal();
  scenario.estimators.clear();
  sim::EstimatorSpec section;
  section.name = "peeploc";
  section.params = {{"starts", "3"}};
  section.line = 7;
  section.column = 5;
  scenario.estimators.push_back(section);
  sim::EstimatorSpec naive;
  naive.name = "naive";
  scenario.estimators.push_back(naive);

  auto labels = [&](const EstimatorSelection& s) {
    auto r = ResolveEstimatorEntries(registry, &scenario, s);
    EXPECT_TRUE(r.ok()) << r.error().ToString();
    std::vector<std::string> out;
    if (r.ok())
      for (const auto& e : r.value()) out.push_back(e.label);
    return out;
  };
  // Nothing given: the scenario's section.
  EstimatorSelection selection;
  EXPECT_EQ(labels(selection), (std::vector<std::string>{"peeploc", "naive"}));
  // --config beats the section.
  selection.config = {Entry("cfg", "peeploc", {{"loss", "cauchy"}})};
  EXPECT_EQ(labels(selection), (std::vector<std::string>{"cfg"}));
  // -e beats --config; a plain -e entry keeps the lower levels' parameters of
  // its label and estimator (section, then --config), its own on top.
  selection.config = {Entry("peeploc", "peeploc", {{"loss", "cauchy"}, {"starts", "4"}})};
  selection.entries = {Entry("peeploc", "peeploc", {{"starts", "6"}})};
  auto r = ResolveEstimatorEntries(registry, &scenario, selection);
  ASSERT_TRUE(r.ok()) << r.error().ToString();
  ASSERT_EQ(r->size(), 1u);
  EXPECT_EQ(r.value()[0].params, (Params{{"loss", "cauchy"}, {"starts", "6"}}));
  // A label_params value (a sweep point) beats everything; an unknown label is
  // an error listing the labels.
  selection.label_params["peeploc"]["starts"] = "2";
  r = ResolveEstimatorEntries(registry, &scenario, selection);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r.value()[0].params.at("starts"), "2");
  selection.label_params["nope"]["starts"] = "2";
  r = ResolveEstimatorEntries(registry, &scenario, selection);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().ToString(),
            "estimators.nope: no estimator is labelled \"nope\"; labels: peeploc");
  // No scenario and nothing given: every registered estimator, labelled by name.
  auto all = ResolveEstimatorEntries(registry, nullptr, EstimatorSelection{});
  ASSERT_TRUE(all.ok());
  ASSERT_EQ(all->size(), registry.names().size());
  for (size_t i = 0; i < all->size(); ++i) EXPECT_EQ(all.value()[i].label, registry.names()[i]);
}

class EstimatorConfigFile : public testing::TempDirTest {
 protected:
  std::string Write(const std::string& name, const std::string& text) {
    const std::string path = Path(name);
    std::ofstream(path) << text;
    return path;
  }
};

// The case: two `peeploc` entries in a --config list (default, and
// loss: huber) gave one row, the default's. Now unlabelled they are an error
// naming both places; labelled they are two estimators.
TEST_F(EstimatorConfigFile, DuplicateEntryIsAnErrorAndLabelledEntriesAreTwoRows) {
  const auto& registry = app::BuiltinRegistry();
  const std::string dup = Write("dup.yaml",
                                "estimators:\n"
                                "  - {name: peeploc}\n"
                                "  - {name: peeploc, params: {loss: huber}}\n");
  auto specs = sim::LoadEstimatorsFile(dup);
  ASSERT_TRUE(specs.ok()) << specs.error().ToString();
  EstimatorSelection selection;
  selection.config = EntriesFromSpecs(specs.value(), dup);
  auto r = ConfigureEstimators(registry, nullptr, selection);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().ToString(),
            dup +
                ":3:5: estimators.peeploc: two estimator entries are labelled \"peeploc\": "
                "peeploc (" +
                dup + ":2:5) and peeploc(loss=huber) (" + dup +
                ":3:5); give one its own label (`label:` in YAML, LABEL=NAME(...) with -e)");

  const std::string two =
      Write("two.yaml",
            "estimators:\n"
            "  - {name: peeploc}\n"
            "  - {name: peeploc, label: peeploc_huber, params: {loss: huber}}\n");
  specs = sim::LoadEstimatorsFile(two);
  ASSERT_TRUE(specs.ok()) << specs.error().ToString();
  selection.config = EntriesFromSpecs(specs.value(), two);
  r = ConfigureEstimators(registry, nullptr, selection);
  ASSERT_TRUE(r.ok()) << r.error().ToString();
  ASSERT_EQ(r->size(), 2u);
  EXPECT_EQ(r.value()[0].name, "peeploc");
  EXPECT_TRUE(r.value()[0].params.empty());
  EXPECT_EQ(r.value()[1].name, "peeploc_huber");
  EXPECT_EQ(r.value()[1].params, (Params{{"loss", "huber"}}));

  // A bad label in YAML is located at its entry.
  const std::string bad = Write("bad.yaml", "estimators:\n  - {name: peeploc, label: a.b}\n");
  specs = sim::LoadEstimatorsFile(bad);
  ASSERT_TRUE(specs.ok());
  selection.config = EntriesFromSpecs(specs.value(), bad);
  r = ConfigureEstimators(registry, nullptr, selection);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().ToString(),
            bad +
                ":2:5: estimators.a.b: estimator label \"a.b\": use only letters, digits, '_', "
                "':' and '-' (at least one)");
  // An unknown key of an entry lists the valid ones.
  const std::string odd = Write("odd.yaml", "estimators:\n  - {name: peeploc, labl: x}\n");
  auto odd_specs = sim::LoadEstimatorsFile(odd);
  ASSERT_FALSE(odd_specs.ok());
  EXPECT_EQ(odd_specs.error().ToString(),
            odd + ":2:21: estimators[0].labl: unknown key; valid keys: name, label, params");
  // A whole scenario works as a --config file too (its section).
  auto whole = sim::LoadEstimatorsFile(kMinimal);
  ASSERT_TRUE(whole.ok()) << whole.error().ToString();
}

// results.h5 groups are the labels: a composition's plain label keeps its
// ':' (HDF5 allows it), a labelled variant is its own group with its own map.
TEST_F(EstimatorConfigFile, ResultsFileGroupsAreTheLabels) {
  EstimatorSelection selection;
  selection.entries = ParseEstimatorList("", "peeploc:naive,ablate=peeploc:naive(map.loss=huber)").value();
  auto run = RunScenario(app::BuiltinRegistry(), Minimal(), 1, selection);
  ASSERT_TRUE(run.ok()) << run.error().ToString();
  const std::string path = Path("r.h5");
  ASSERT_TRUE(analysis::WriteResults(path, run->dataset, run->evaluation.outputs).ok());
  auto plain = analysis::ReadResultsMap(path, "peeploc:naive");
  ASSERT_TRUE(plain.ok()) << plain.error().ToString();
  auto ablate = analysis::ReadResultsMap(path, "ablate");
  ASSERT_TRUE(ablate.ok()) << ablate.error().ToString();
  ASSERT_EQ(plain->aps.size(), ablate->aps.size());
  bool differs = false;  // the huber fit moves at least one AP
  for (size_t j = 0; j < plain->aps.size(); ++j)
    differs = differs || plain->aps[j].x_m != ablate->aps[j].x_m;
  EXPECT_TRUE(differs);
  EXPECT_FALSE(analysis::ReadResultsMap(path, "peeploc").ok());
}

}  // namespace
}  // namespace peeploc::eval
