// Scenario loader: the paper scenarios carry Table 2's numbers, defaults merge,
// and every kind of bad input gets its exact `file:line:col: key: message`.
#include "peeploc/sim/scenario_loader.h"

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>
#include <string>

namespace peeploc::sim {
namespace {

const std::string kSourceDir = PEEPLOC_SOURCE_DIR;

// The error of loading `yaml` as bad.yaml, or "ok".
std::string LoadError(const std::string& yaml) {
  Result<Scenario> result = LoadScenarioText(yaml, "bad.yaml");
  return result.ok() ? "ok" : result.error().ToString();
}

// A valid scenario to which the bad cases append or change one thing.
const char* kBase =
    "name: base\n"                    // 1
    "building:\n"                     // 2
    "  length_m: 40\n"                // 3
    "  width_m: 20\n"                 // 4
    "aps:\n"                          // 5
    "  counts:\n"                     // 6
    "    netgear_r6300v2: 4\n";       // 7

// ---- paper and example scenarios ---------------------------------------------

struct Table2Row {
  const char* name;
  double length_m;
  double width_m;
  int trajectories;
  int test_points;
  int netgear;
  int asus;
};

TEST(ScenarioLoader, PaperScenariosCarryTable2) {
  // paper.tex Table 2 (tab:floorplans).
  const Table2Row rows[] = {
      {"A", 94.17, 37.40, 10, 11, 5, 4},  {"B", 37.69, 74.78, 9, 10, 8, 0},
      {"C", 26.12, 50.49, 9, 6, 8, 0},    {"D1", 30.24, 78.45, 11, 10, 9, 0},
      {"D2", 30.24, 78.45, 14, 15, 4, 3},
  };
  std::set<uint64_t> seeds;
  for (const Table2Row& row : rows) {
    SCOPED_TRACE(row.name);
    const std::string path = kSourceDir + "/scenarios/paper/" + row.name + ".yaml";
    Result<Scenario> result = LoadScenarioFile(path);
    ASSERT_TRUE(result.ok()) << result.error().ToString();
    const Scenario& s = result.value();
    EXPECT_EQ(s.name, row.name);
    EXPECT_EQ(s.source_file, path);
    EXPECT_FALSE(s.text.empty());
    EXPECT_EQ(s.building.length_m, row.length_m);
    EXPECT_EQ(s.building.width_m, row.width_m);
    EXPECT_EQ(s.building.layout, LayoutKind::kCorridorRooms);
    EXPECT_EQ(s.crowd.walks, row.trajectories);
    EXPECT_EQ(s.test_points.count, row.test_points);
    EXPECT_EQ(s.aps.placement, ApPlacementKind::kGenerated);
    std::map<std::string, int> expected_counts;
    if (row.netgear > 0) expected_counts["netgear_r6300v2"] = row.netgear;
    if (row.asus > 0) expected_counts["asus_rt_ac86u"] = row.asus;
    EXPECT_EQ(s.aps.counts, expected_counts);
    // Everything else is the default: the scenario only says what Table 2 says
    // plus the helmet height of the paper's sensors.
    EXPECT_EQ(s.materials.size(), DefaultScenario().materials.size());
    EXPECT_EQ(s.client.crowd_devices, std::vector<std::string>{"esp32s3_pair"});
    seeds.insert(s.seed);
  }
  EXPECT_EQ(seeds.size(), 5u) << "each floorplan has its own seed";
}

TEST(ScenarioLoader, MinimalExampleTakesDefaults) {
  Result<Scenario> result = LoadScenarioFile(kSourceDir + "/scenarios/examples/minimal.yaml");
  ASSERT_TRUE(result.ok()) << result.error().ToString();
  const Scenario& s = result.value();
  const Scenario d = DefaultScenario();
  EXPECT_EQ(s.seed, d.seed);
  EXPECT_EQ(s.radio.noise.sigma_ns, d.radio.noise.sigma_ns);
  EXPECT_EQ(s.radio.beacon.cutoff_dbm, -60.0);
  EXPECT_EQ(s.aps.counts, (std::map<std::string, int>{{"netgear_r6300v2", 4}}));
}

TEST(ScenarioLoader, ExplicitExampleReadsWallsApsAndEntrances) {
  Result<Scenario> result = LoadScenarioFile(kSourceDir + "/scenarios/examples/explicit_walls.yaml");
  ASSERT_TRUE(result.ok()) << result.error().ToString();
  const Scenario& s = result.value();
  EXPECT_EQ(s.building.layout, LayoutKind::kExplicit);
  ASSERT_EQ(s.building.walls.size(), 12u);
  EXPECT_EQ(s.building.walls[0].from, (Vec2{0, 6.5}));
  EXPECT_EQ(s.building.walls[0].to, (Vec2{4.5, 6.5}));
  EXPECT_EQ(s.building.walls[0].material, "drywall");  // interior_material default
  EXPECT_EQ(s.building.walls[6].material, "glass");
  EXPECT_EQ(s.building.walls[8].material, "concrete");
  ASSERT_EQ(s.building.entrance_points.size(), 2u);
  EXPECT_EQ(s.building.entrance_points[1], (Vec2{30, 8}));
  EXPECT_EQ(s.materials.at("brick").attenuation_db, 5.0);
  EXPECT_EQ(s.materials.at("brick").excess_delay_ns,
            DefaultScenario().materials.at("brick").excess_delay_ns);
  ASSERT_EQ(s.aps.list.size(), 4u);
  EXPECT_EQ(s.aps.list[1].position, (Vec2{25, 3}));
  EXPECT_EQ(s.aps.list[1].model, "asus_rt_ac86u");
  EXPECT_EQ(s.aps.list[0].z_m, 2.7);  // aps.height_m, given after nothing in the item
  EXPECT_EQ(s.aps.list[2].z_m, 1.0);  // given
  ASSERT_EQ(s.estimators.size(), 2u);
  EXPECT_EQ(s.estimators[0].name, "peeploc");
  EXPECT_EQ(s.estimators[0].params, (std::map<std::string, std::string>{{"starts", "5"}}));
}

// ---- defaults ------------------------------------------------------------------

TEST(DefaultScenario, HasPaperDevicesAndPublishedMaterials) {
  const Scenario d = DefaultScenario();
  for (const char* material : {"drywall", "concrete", "glass", "brick"}) {
    EXPECT_TRUE(d.materials.contains(material)) << material;
  }
  // Wilson 2002, 2.4 GHz: 102 mm concrete 12 dB, 6 mm glass 0.8 dB.
  EXPECT_EQ(d.materials.at("concrete").attenuation_db, 12.0);
  EXPECT_EQ(d.materials.at("glass").attenuation_db, 0.8);
  for (const char* model : {"netgear_r6300v2", "asus_rt_ac86u"}) {
    const ApModelConfig& m = d.ap_models.at(model);
    EXPECT_GE(m.proc_mean_ns, 8000.0) << model;  // paper: c in [8, 12] us
    EXPECT_LE(m.proc_mean_ns, 12000.0) << model;
    EXPECT_GE(m.proc_min_ns, 8000.0) << model;
    EXPECT_LE(m.proc_max_ns, 12000.0) << model;
  }
  EXPECT_NE(d.ap_models.at("netgear_r6300v2").proc_mean_ns, d.ap_models.at("asus_rt_ac86u").proc_mean_ns);
  EXPECT_EQ(d.client_models.at("esp32s3_pair").offset_ns, 0.0);
  EXPECT_EQ(d.client.crowd_devices, std::vector<std::string>{"esp32s3_pair"});
  EXPECT_EQ(d.client.test_devices, std::vector<std::string>{"esp32s3_pair"});
  EXPECT_TRUE(d.aps.counts.empty());
  EXPECT_EQ(d.radio.beacon.interval_ms, 102.4);
  EXPECT_EQ(d.radio.beacon.cutoff_dbm, -60.0);
  EXPECT_EQ(d.radio.ranging.max_rate_hz, 30.0);
  EXPECT_EQ(d.crowd.pdr_limit_m, 70.0);
  // 20 log10(4 pi f / c) at f = 2.40 GHz and 1 m.
  EXPECT_NEAR(d.radio.path_loss.reference_loss_db, 20.0 * std::log10(4.0 * M_PI * 2.4e9 / 299792458.0), 0.01);
}

TEST(ScenarioLoader, UserTablesMergeOverDefaults) {
  const std::string yaml = std::string(kBase) +
                           "materials:\n"
                           "  drywall: {attenuation_db: 5}\n"
                           "  plaster: {attenuation_db: 2, excess_delay_ns: 0.1}\n"
                           "ap_models:\n"
                           "  netgear_r6300v2: {tx_power_dbm: 17}\n"
                           "  cheap_ap: {proc_mean_ns: 11000}\n"
                           "client_models:\n"
                           "  pixel: {offset_ns: 120}\n"
                           "client:\n"
                           "  crowd_devices: [esp32s3_pair, pixel]\n";
  Result<Scenario> result = LoadScenarioText(yaml, "merge.yaml");
  ASSERT_TRUE(result.ok()) << result.error().ToString();
  const Scenario& s = result.value();
  const Scenario d = DefaultScenario();
  EXPECT_EQ(s.materials.at("drywall").attenuation_db, 5.0);
  EXPECT_EQ(s.materials.at("drywall").excess_delay_ns, d.materials.at("drywall").excess_delay_ns);
  EXPECT_EQ(s.materials.at("drywall").multipath_excess, d.materials.at("drywall").multipath_excess);
  EXPECT_EQ(s.materials.at("plaster").attenuation_db, 2.0);
  EXPECT_EQ(s.materials.at("plaster").excess_delay_ns, 0.1);
  EXPECT_EQ(s.materials.at("plaster").multipath_excess, 0.0);
  EXPECT_EQ(s.materials.at("concrete").attenuation_db, d.materials.at("concrete").attenuation_db);
  EXPECT_EQ(s.ap_models.at("netgear_r6300v2").tx_power_dbm, 17.0);
  EXPECT_EQ(s.ap_models.at("netgear_r6300v2").proc_mean_ns, d.ap_models.at("netgear_r6300v2").proc_mean_ns);
  EXPECT_EQ(s.ap_models.at("cheap_ap").proc_mean_ns, 11000.0);
  EXPECT_EQ(s.ap_models.at("cheap_ap").proc_min_ns, ApModelConfig{}.proc_min_ns);
  EXPECT_EQ(s.client_models.at("pixel").offset_ns, 120.0);
  EXPECT_EQ(s.client.crowd_devices, (std::vector<std::string>{"esp32s3_pair", "pixel"}));
  EXPECT_EQ(s.client.test_devices, std::vector<std::string>{"esp32s3_pair"});
}

// Each YAML name of a typed enum gives its own enumerator (the table's order
// is the enumerators'), and the defaults are the documented ones.
TEST(ScenarioLoader, EnumNamesGiveTheirEnumerators) {
  Result<Scenario> defaults = LoadScenarioText(kBase, "base.yaml");
  ASSERT_TRUE(defaults.ok()) << defaults.error().ToString();
  EXPECT_EQ(defaults->aps.placement, ApPlacementKind::kGenerated);
  EXPECT_EQ(defaults->radio.nlos.model, NlosModelKind::kPhysical);
  EXPECT_EQ(defaults->fingerprints.training, FingerprintTraining::kSurvey);
  EXPECT_EQ(defaults->building.layout, LayoutKind::kCorridorRooms);
  EXPECT_TRUE(defaults->ftm.enabled);

  const struct {
    const char* yaml;
    NlosModelKind nlos;
    FingerprintTraining training;
  } cases[] = {
      {"radio: {nlos: {model: none}}\nfingerprints: {training: crowd}\n", NlosModelKind::kNone,
       FingerprintTraining::kCrowd},
      {"radio: {nlos: {model: physical}}\nfingerprints: {training: none}\n",
       NlosModelKind::kPhysical, FingerprintTraining::kNone},
      {"fingerprints: {training: survey}\n", NlosModelKind::kPhysical, FingerprintTraining::kSurvey},
  };
  for (const auto& c : cases) {
    Result<Scenario> s = LoadScenarioText(std::string(kBase) + c.yaml, "enum.yaml");
    ASSERT_TRUE(s.ok()) << c.yaml << s.error().ToString();
    EXPECT_EQ(s->radio.nlos.model, c.nlos) << c.yaml;
    EXPECT_EQ(s->fingerprints.training, c.training) << c.yaml;
  }
  Result<Scenario> listed = LoadScenarioText(
      "name: e\nbuilding: {length_m: 40, width_m: 20}\n"
      "aps: {placement: explicit, list: [{x_m: 5, y_m: 5, model: asus_rt_ac86u}]}\n"
      "test_points: {min_aps: 1}\n",
      "explicit.yaml");
  ASSERT_TRUE(listed.ok()) << listed.error().ToString();
  EXPECT_EQ(listed->aps.placement, ApPlacementKind::kExplicit);
}

// ftm.enabled is a bool written as 0/1 (as the scenarios always have) or
// false/true; anything else names the key and the accepted spellings.
TEST(ScenarioLoader, FtmEnabledIsABool) {
  for (const char* off : {"0", "false"}) {
    Result<Scenario> s = LoadScenarioText(std::string(kBase) + "ftm: {enabled: " + off + "}\n", "f.yaml");
    ASSERT_TRUE(s.ok()) << off;
    EXPECT_FALSE(s->ftm.enabled) << off;
  }
  for (const char* on : {"1", "true"}) {
    Result<Scenario> s = LoadScenarioText(std::string(kBase) + "ftm: {enabled: " + on + "}\n", "f.yaml");
    ASSERT_TRUE(s.ok()) << on;
    EXPECT_TRUE(s->ftm.enabled) << on;
  }
  EXPECT_EQ(LoadError(std::string(kBase) + "ftm: {enabled: 2}\n"),
            "bad.yaml:8:16: ftm.enabled: expected 0, 1, false or true, got \"2\"");
}

// A scenario built in code can hold an enumerator without a YAML name; the
// validation names the key rather than simulating something undefined.
TEST(ScenarioLoader, ValidationRejectsAnEnumeratorWithoutAName) {
  Scenario s = DefaultScenario();
  s.name = "in code";
  s.building.length_m = 40.0;
  s.building.width_m = 20.0;
  s.aps.counts["netgear_r6300v2"] = 4;
  ASSERT_TRUE(ValidateScenario(s).ok()) << ValidateScenario(s).error().ToString();
  s.radio.nlos.model = static_cast<NlosModelKind>(7);
  EXPECT_EQ(ValidateScenario(s).error().ToString(),
            "radio.nlos.model: unknown value 7; valid values: none, physical");
}

TEST(ScenarioLoader, EstimatorsAreHandedOnRawWithTheirPosition) {
  const std::string yaml = std::string(kBase) +
                           "estimators:\n"                                  // 8
                           "  - name: peeploc\n"                            // 9
                           "    params: {starts: 5, loss: huber, scale: 1.5e-3}\n"
                           "  - name: no_such_estimator\n";                 // 11
  Result<Scenario> result = LoadScenarioText(yaml, "est.yaml");
  ASSERT_TRUE(result.ok()) << result.error().ToString();
  const auto& estimators = result.value().estimators;
  ASSERT_EQ(estimators.size(), 2u);
  EXPECT_EQ(estimators[0].name, "peeploc");
  EXPECT_EQ(estimators[0].params,
            (std::map<std::string, std::string>{{"starts", "5"}, {"loss", "huber"}, {"scale", "1.5e-3"}}));
  EXPECT_EQ(estimators[0].line, 9);
  EXPECT_EQ(estimators[0].column, 5);
  // Names are the registry's business, not the loader's.
  EXPECT_EQ(estimators[1].name, "no_such_estimator");
  EXPECT_TRUE(estimators[1].params.empty());
  EXPECT_EQ(estimators[1].line, 11);
}

TEST(ScenarioLoader, KeyOrderDoesNotMatterForDerivedDefaults) {
  // aps.height_m after the list still applies to items without z_m.
  const char* yaml =
      "name: x\n"
      "building: {length_m: 20, width_m: 10, layout: explicit, entrance_points: [[0, 5]],\n"
      "           walls: [{from: [10, 0], to: [10, 4]}], interior_material: glass}\n"
      "aps:\n"
      "  placement: explicit\n"
      "  list: [{x_m: 5, y_m: 5, model: asus_rt_ac86u}, {x_m: 15, y_m: 5, model: asus_rt_ac86u},\n"
      "         {x_m: 10, y_m: 8, model: asus_rt_ac86u}]\n"
      "  height_m: 3.1\n";
  Result<Scenario> result = LoadScenarioText(yaml, "order.yaml");
  ASSERT_TRUE(result.ok()) << result.error().ToString();
  EXPECT_EQ(result.value().aps.list[0].z_m, 3.1);
  EXPECT_EQ(result.value().building.walls[0].material, "glass");
}

// ---- bad input: exact messages --------------------------------------------------

TEST(ScenarioLoaderErrors, UnknownTopLevelKeyListsValidKeys) {
  EXPECT_EQ(LoadError(std::string(kBase) + "radoi: {}\n"),
            "bad.yaml:8:1: radoi: unknown key; valid keys: ap_models, aps, barometer, building, client, "
            "client_models, crowd, description, estimators, fingerprints, ftm, gps, materials, name, "
            "openlocate, pdr, radio, seed, "
            "test_points, tracking");
}

TEST(ScenarioLoaderErrors, UnknownNestedKeyListsValidKeysAtThatLevel) {
  EXPECT_EQ(LoadError(std::string(kBase) + "radio:\n  noise:\n    sigma: 3\n"),
            "bad.yaml:10:5: radio.noise.sigma: unknown key; valid keys: outlier_fraction, "
            "outlier_scale_ns, sigma_ns");
  // A key indented under the wrong parent.
  EXPECT_EQ(LoadError(std::string(kBase) + "  interior_material: plaster\n"),
            "bad.yaml:8:3: aps.interior_material: unknown key; valid keys: changes, counts, height_m, "
            "list, min_spacing_m, placement, wall_clearance_m");
}

TEST(ScenarioLoaderErrors, WrongTypeNamesWhatWasFound) {
  EXPECT_EQ(LoadError(std::string(kBase) + "radio:\n  noise:\n    sigma_ns: abc\n"),
            "bad.yaml:10:15: radio.noise.sigma_ns: expected a number, got \"abc\"");
  EXPECT_EQ(LoadError(std::string(kBase) + "crowd: {walks: 2.5}\n"),
            "bad.yaml:8:16: crowd.walks: expected an integer, got \"2.5\"");
  EXPECT_EQ(LoadError(std::string(kBase) + "seed: -1\n"),
            "bad.yaml:8:7: seed: expected a non-negative integer, got \"-1\"");
  EXPECT_EQ(LoadError(std::string(kBase) + "radio: 5\n"),
            "bad.yaml:8:8: radio: expected a mapping, got \"5\"");
  EXPECT_EQ(LoadError(std::string(kBase) + "gps:\n  sigma_m:\n"),
            "bad.yaml:9:3: gps.sigma_m: expected a number, got null");
  EXPECT_EQ(LoadError(std::string(kBase) + "client: {test_devices: esp32s3_pair}\n"),
            "bad.yaml:8:24: client.test_devices: expected a list of strings, got \"esp32s3_pair\"");
}

TEST(ScenarioLoaderErrors, OutOfRangeNamesTheBoundAndTheValue) {
  EXPECT_EQ(LoadError(std::string(kBase) + "radio:\n  noise:\n    sigma_ns: -3\n"),
            "bad.yaml:10:15: radio.noise.sigma_ns: must be >= 0, got -3");
  EXPECT_EQ(LoadError(std::string(kBase) + "radio: {noise: {outlier_fraction: 1.5}}\n"),
            "bad.yaml:8:35: radio.noise.outlier_fraction: must be <= 1, got 1.5");
  EXPECT_EQ(LoadError(std::string(kBase) + "radio: {beacon: {interval_ms: 0}}\n"),
            "bad.yaml:8:31: radio.beacon.interval_ms: must be > 0, got 0");
  EXPECT_EQ(LoadError(std::string(kBase) + "crowd: {pdr_limit_m: 1e+05}\n"),
            "bad.yaml:8:22: crowd.pdr_limit_m: must be <= 10000, got 100000");
  EXPECT_EQ(LoadError(std::string(kBase) + "materials: {glass: {attenuation_db: -0.25}}\n"),
            "bad.yaml:8:37: materials.glass.attenuation_db: must be >= 0, got -0.25");
  EXPECT_EQ(LoadError(std::string(kBase) + "radio: {nlos: {scale: -0.5}}\n"),
            "bad.yaml:8:23: radio.nlos.scale: must be >= 0, got -0.5");
}

TEST(ScenarioLoader, NlosScaleDefaultsToOneAndIsRead) {
  EXPECT_EQ(DefaultScenario().radio.nlos.scale, 1.0);
  const auto s = LoadScenarioText(std::string(kBase) + "radio: {nlos: {scale: 2.5}}\n", "s.yaml");
  ASSERT_TRUE(s.ok()) << s.error().ToString();
  EXPECT_EQ(s->radio.nlos.scale, 2.5);
}

TEST(ScenarioLoaderErrors, MissingRequiredKeyPointsAtTheParentMapping) {
  EXPECT_EQ(LoadError("name: x\nbuilding:\n  length_m: 40\naps: {counts: {netgear_r6300v2: 1}}\n"),
            "bad.yaml:3:3: building.width_m: missing required key");
  EXPECT_EQ(LoadError("building: {length_m: 40, width_m: 20}\n"),
            "bad.yaml:1:1: name: missing required key");
  EXPECT_EQ(LoadError("name: x\n"), "bad.yaml:1:1: building: missing required key");
  EXPECT_EQ(LoadError(std::string(kBase) + "estimators:\n  - params: {a: 1}\n"),
            "bad.yaml:9:5: estimators[0].name: missing required key");
}

TEST(ScenarioLoaderErrors, BadEnumValueListsValidValues) {
  EXPECT_EQ(LoadError("name: x\nbuilding: {length_m: 40, width_m: 20, layout: corridors}\n"
                      "aps: {counts: {netgear_r6300v2: 1}}\n"),
            "bad.yaml:2:47: building.layout: unknown value \"corridors\"; valid values: "
            "corridor_rooms, explicit");
  EXPECT_EQ(LoadError(std::string(kBase) + "radio: {nlos: {model: magic}}\n"),
            "bad.yaml:8:23: radio.nlos.model: unknown value \"magic\"; valid values: none, physical");
}

TEST(ScenarioLoaderErrors, YamlSyntaxErrorCarriesParserPosition) {
  EXPECT_EQ(LoadError("name: x\nbuilding: {length_m: [1, 2\n"),
            "bad.yaml:3:1: end of sequence flow not found");
  EXPECT_EQ(LoadError("name: x\n\tbuilding: {}\n"),
            "bad.yaml:2:1: illegal tab when looking for indentation");
}

TEST(ScenarioLoaderErrors, UndefinedReferencesAreCrossChecked) {
  EXPECT_EQ(LoadError("name: x\nbuilding: {length_m: 40, width_m: 20, interior_material: plaster}\n"
                      "aps: {counts: {netgear_r6300v2: 1}}\n"),
            "bad.yaml:2:58: building.interior_material: unknown material \"plaster\"; defined "
            "materials: brick, concrete, drywall, glass");
  EXPECT_EQ(LoadError("name: x\nbuilding: {length_m: 40, width_m: 20}\n"
                      "aps: {counts: {netgear_r6300v2: 1, linksys: 2}}\n"),
            "bad.yaml:3:36: aps.counts.linksys: unknown AP model \"linksys\"; defined models: "
            "asus_rt_ac86u, netgear_r6300v2");
  EXPECT_EQ(LoadError(std::string(kBase) + "client: {test_devices: [esp32s3_pair, pixel]}\n"),
            "bad.yaml:8:39: client.test_devices[1]: unknown client model \"pixel\"; defined models: "
            "esp32s3_pair");
}

TEST(ScenarioLoaderErrors, DuplicateKeyIsReported) {
  EXPECT_EQ(LoadError(std::string(kBase) + "crowd: {walks: 3, walks: 4}\n"),
            "bad.yaml:8:19: crowd.walks: duplicate key");
  EXPECT_EQ(LoadError(std::string(kBase) + "building:\n  layout: explicit\n"),
            "bad.yaml:8:1: building: duplicate key");
}

TEST(ScenarioLoaderErrors, BuildingTooSmallForCorridorLayout) {
  EXPECT_EQ(LoadError("name: x\nbuilding:\n  length_m: 40\n  width_m: 6.5\n"
                      "aps: {counts: {netgear_r6300v2: 3}}\n"),
            "bad.yaml:3:3: building: too small for the corridor_rooms layout: the shorter side is "
            "6.5 m, it needs corridor_width_m + 2 x 2 m of rooms = 7 m");
  EXPECT_EQ(LoadError("name: x\nbuilding: {length_m: 40, width_m: 20, door_width_m: 6}\n"
                      "aps: {counts: {netgear_r6300v2: 3}}\n"),
            "bad.yaml:2:53: building.door_width_m: must be < building.room_width_m (6), got 6");
}

TEST(ScenarioLoaderErrors, EmptyOrNonMappingDocument) {
  EXPECT_EQ(LoadError(""), "bad.yaml: empty scenario: expected a mapping with at least name and building");
  EXPECT_EQ(LoadError("# only a comment\n"),
            "bad.yaml: empty scenario: expected a mapping with at least name and building");
  EXPECT_EQ(LoadError("- a\n- b\n"),
            "bad.yaml:1:1: expected a mapping at the top level, got a sequence of 2 items");
}

TEST(ScenarioLoaderErrors, ExplicitLayoutGeometryIsChecked) {
  const std::string head =
      "name: x\n"
      "building:\n"
      "  length_m: 20\n"
      "  width_m: 10\n"
      "  layout: explicit\n";
  const std::string aps = "aps: {placement: explicit, list: [{x_m: 5, y_m: 5, model: asus_rt_ac86u}]}\n";
  EXPECT_EQ(LoadError(head + "  entrance_points: [[0, 5]]\n  walls:\n    - {from: [1], to: [3, 3]}\n" + aps),
            "bad.yaml:8:14: building.walls[0].from: expected [x, y], got a sequence of 1 item");
  EXPECT_EQ(LoadError(head + "  entrance_points: [[0, 5]]\n  walls:\n    - {from: [1, 1], to: [25, 3]}\n" + aps),
            "bad.yaml:8:26: building.walls[0].to: (25, 3) is outside the outline [0, 20] x [0, 10]");
  EXPECT_EQ(LoadError(head + "  entrance_points: [[0, 5], [5, 5]]\n" + aps),
            "bad.yaml:6:29: building.entrance_points[1]: must lie on the outline, (5, 5) is 5 m from it");
  EXPECT_EQ(LoadError(head + aps),
            "bad.yaml:3:3: building.entrance_points: the explicit layout needs at least one entrance "
            "point");
  EXPECT_EQ(LoadError(head + "  entrance_points: [[0, 5]]\n" +
                      "aps: {placement: explicit, list: [{x_m: 5, y_m: 5}]}\n"),
            "bad.yaml:7:35: aps.list[0].model: missing required key");
}

TEST(ScenarioLoaderErrors, ApModelDelayBoundsAreConsistent) {
  EXPECT_EQ(LoadError(std::string(kBase) + "ap_models:\n  netgear_r6300v2:\n    proc_mean_ns: 13000\n"),
            "bad.yaml:10:19: ap_models.netgear_r6300v2.proc_mean_ns: must be in [proc_min_ns, "
            "proc_max_ns] = [8000, 12000], got 13000");
}

TEST(ScenarioLoaderErrors, EstimatorEntriesHaveTheirShape) {
  EXPECT_EQ(LoadError(std::string(kBase) + "estimators:\n  - name: peeploc\n    opts: {}\n"),
            "bad.yaml:10:5: estimators[0].opts: unknown key; valid keys: name, label, params");
  EXPECT_EQ(LoadError(std::string(kBase) + "estimators:\n  - name: peeploc\n    label: a.b\n"),
            "bad.yaml:10:12: estimators[0].label: use only letters, digits, '_', ':' and '-', got "
            "\"a.b\"");
  EXPECT_EQ(LoadError(std::string(kBase) + "estimators:\n  - name: peeploc\n    params: {starts: [1, 2]}\n"),
            "bad.yaml:10:22: estimators[0].params.starts: expected a scalar, got a sequence of 2 items");
  EXPECT_EQ(LoadError(std::string(kBase) + "estimators: {peeploc: {}}\n"),
            "bad.yaml:8:13: estimators: expected a list of estimators, got a mapping");
}

TEST(ScenarioLoaderErrors, FirstErrorInDocumentOrderIsReturned) {
  // Two type errors: the earlier line wins whatever order the schema lists them.
  EXPECT_EQ(LoadError(std::string(kBase) + "test_points: {count: x}\ncrowd: {walks: y}\n"),
            "bad.yaml:8:22: test_points.count: expected an integer, got \"x\"");
  // A range error and a cross-check error: document order again.
  EXPECT_EQ(LoadError(std::string(kBase) + "client: {test_devices: [nope]}\npdr: {step_scale_sigma: 2}\n"),
            "bad.yaml:8:25: client.test_devices[0]: unknown client model \"nope\"; defined models: "
            "esp32s3_pair");
}

TEST(ScenarioLoaderErrors, FixtureFileReportsItsPath) {
  const std::string path = kSourceDir + "/tests/sim/data/bad_noise.yaml";
  Result<Scenario> result = LoadScenarioFile(path);
  ASSERT_FALSE(result.ok());
  EXPECT_EQ(result.error().ToString(), path + ":14:15: radio.noise.sigma_ns: must be >= 0, got -3");
  EXPECT_EQ(result.error().file, path);
  EXPECT_EQ(result.error().line, 14);
  EXPECT_EQ(result.error().column, 15);
  EXPECT_EQ(result.error().key, "radio.noise.sigma_ns");
}

TEST(ScenarioLoaderErrors, FixtureWithUnknownMaterialInWallList) {
  const std::string path = kSourceDir + "/tests/sim/data/bad_wall_material.yaml";
  Result<Scenario> result = LoadScenarioFile(path);
  ASSERT_FALSE(result.ok());
  EXPECT_EQ(result.error().ToString(),
            path + ":13:47: building.walls[1].material: unknown material \"adamantium\"; defined "
                   "materials: brick, concrete, drywall, glass, plaster");
}

TEST(ScenarioLoaderErrors, MissingFile) {
  Result<Scenario> result = LoadScenarioFile("/nonexistent/x.yaml");
  ASSERT_FALSE(result.ok());
  EXPECT_EQ(result.error().ToString(), "/nonexistent/x.yaml: cannot open file: No such file or directory");
}

TEST(ScenarioLoaderErrors, PathologicalInputIsAnErrorNotAnException) {
  const char* inputs[] = {
      "name: *undefined_alias\n",
      "{{{{",
      "? [a, b]\n: c\n",
      "name: x\nbuilding: &b {length_m: 40, width_m: 20}\naps: *b\n",
      "\xff\xfe\x00garbage",
      "name: x\nbuilding: {length_m: 40, width_m: 20}\nestimators: [[1], 2]\n",
      "name: x\nbuilding: {length_m: 40, width_m: 20}\nmaterials: {glass: 3}\n",
  };
  for (const char* input : inputs) {
    SCOPED_TRACE(input);
    Result<Scenario> result = LoadScenarioText(input, "p.yaml");
    ASSERT_FALSE(result.ok());
    EXPECT_FALSE(result.error().message.empty());
    EXPECT_EQ(result.error().file, "p.yaml");
  }
  // An alias to a valid mapping is fine.
  EXPECT_EQ(LoadError("defaults: &n {sigma_ns: 5}\n"), "bad.yaml:1:1: defaults: unknown key; valid keys: ap_models, aps, barometer, building, client, client_models, crowd, description, estimators, fingerprints, ftm, gps, materials, name, openlocate, pdr, radio, seed, test_points, tracking");
  Result<Scenario> aliased = LoadScenarioText(std::string(kBase) + "radio: {noise: &n {sigma_ns: 5}}\n", "a.yaml");
  ASSERT_TRUE(aliased.ok()) << aliased.error().ToString();
  EXPECT_EQ(aliased.value().radio.noise.sigma_ns, 5.0);
}

TEST(ValidateScenario, ChecksTypedScenariosWithoutLocations) {
  Scenario s = DefaultScenario();
  EXPECT_EQ(ValidateScenario(s).error().ToString(), "name: must not be empty");
  s.name = "code";
  EXPECT_EQ(ValidateScenario(s).error().ToString(), "building.length_m: must be > 0, got 0");
  s.building.length_m = 50;
  s.building.width_m = 20;
  EXPECT_EQ(ValidateScenario(s).error().ToString(),
            "aps.counts: generated placement needs at least one AP");
  s.aps.counts["netgear_r6300v2"] = 2;
  EXPECT_EQ(ValidateScenario(s).error().ToString(), "test_points.min_aps: must be <= the number of APs (2), got 3");
  s.aps.counts["asus_rt_ac86u"] = 1;
  EXPECT_TRUE(ValidateScenario(s).ok());
  s.radio.noise.sigma_ns = std::nan("");
  EXPECT_EQ(ValidateScenario(s).error().ToString(), "radio.noise.sigma_ns: must be a finite number, got nan");
}

// ---- documentation ---------------------------------------------------------------

TEST(ScenarioLoader, NumbersPrintLikePercentGButRoundTrip) {
  EXPECT_EQ(LoadError(std::string(kBase) + "radio: {noise: {sigma_ns: -0.1}}\n"),
            "bad.yaml:8:27: radio.noise.sigma_ns: must be >= 0, got -0.1");
  EXPECT_EQ(LoadError(std::string(kBase) + "radio: {noise: {sigma_ns: -1234567.125}}\n"),
            "bad.yaml:8:27: radio.noise.sigma_ns: must be >= 0, got -1234567.125");
  EXPECT_EQ(LoadError(std::string(kBase) + "radio: {noise: {sigma_ns: 2e9}}\n"),
            "bad.yaml:8:27: radio.noise.sigma_ns: must be <= 100000, got 2e+09");
}

TEST(ScenarioKeys, EveryKeyIsDocumented) {
  std::ifstream in(kSourceDir + "/docs/scenarios.md");
  ASSERT_TRUE(in) << "docs/scenarios.md";
  std::stringstream text;
  text << in.rdbuf();
  const std::string doc = text.str();
  const auto keys = ScenarioKeys();
  EXPECT_GT(keys.size(), 80u);
  for (const ScenarioKeyInfo& key : keys) {
    EXPECT_NE(doc.find("`" + key.path + "`"), std::string::npos) << key.path << " is not in docs/scenarios.md";
  }
}

}  // namespace
}  // namespace peeploc::sim
