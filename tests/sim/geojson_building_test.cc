// GeoJSON floorplans (`building.file`, sim/geojson_building.h,
// docs/scenarios.md "GeoJSON floorplan"): the generator's walls written out
// and loaded back are the same walls with the same crossings, RSSI and RTT;
// WGS84 positions land at the closed-form local metres; every bad input gives
// its documented file:line:col message.
#include "peeploc/sim/geojson_building.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <numbers>
#include <string>
#include <tuple>
#include <vector>

#include "common/error_text.h"
#include "common/temp_dir.h"
#include "peeploc/core/text.h"
#include "peeploc/sim/aps.h"
#include "peeploc/sim/building.h"
#include "peeploc/sim/radio.h"
#include "peeploc/sim/scenario_loader.h"

namespace peeploc::sim {
namespace {

using peeploc::testing::ErrorText;

class GeoJsonTest : public peeploc::testing::TempDirTest {
 protected:
  void Write(const std::string& name, const std::string& text) const {
    std::ofstream(Path(name), std::ios::binary) << text;
  }
};

// The scenario around a floorplan: fixed APs, so that both sides of a round
// trip place the same devices at the same points.
std::string ScenarioText(const std::string& building, const std::string& far_ap = "{x_m: 15, y_m: 8}") {
  return "name: g\nseed: 3\nbuilding:\n" + building +
         "aps:\n  placement: explicit\n  list:\n"
         "    - {x_m: 5, y_m: 3, model: netgear_r6300v2}\n"
         "    - " + far_ap.substr(0, far_ap.size() - 1) + ", model: asus_rt_ac86u}\n"
         "    - {x_m: 12, y_m: 7, model: netgear_r6300v2}\n";
}

// 1-based column of `token` in `line` (the test's own check that the error
// points at the offending value).
std::string Col(const std::string& line, const std::string& token) {
  const size_t at = line.find(token);
  return at == std::string::npos ? "?" : std::to_string(at + 1);
}

using WallKey = std::tuple<double, double, double, double, std::string, bool>;
std::vector<WallKey> SortedWalls(const Building& b) {
  std::vector<WallKey> out;
  for (const Wall& w : b.walls.walls()) {
    out.emplace_back(w.segment.a.x, w.segment.a.y, w.segment.b.x, w.segment.b.y,
                     b.material_names[static_cast<size_t>(w.material)], w.exterior);
  }
  std::sort(out.begin(), out.end());
  return out;
}

// The corridor_rooms generator's building (4 entrances: two at the corridor's
// ends, two into rooms) written as GeoJSON and loaded back as building.file.
// Doors of 2.4 m: the explicit layout's 1.5 m walking grid keeps 0.4 m from
// every wall, so it passes the default 1 m doors only by luck, and a room
// entrance must reach entrance 0 (building.cc).
TEST_F(GeoJsonTest, GeneratedWallsLoadBackWithTheSameCrossingsRssiAndRtt) {
  const std::string generated =
      "  length_m: 38\n  width_m: 14\n  entrances: 4\n  door_width_m: 2.4\n  apron_m: 20\n";
  const std::string far_ap = "{x_m: 33, y_m: 11}";
  Write("generated.yaml", ScenarioText(generated, far_ap));
  auto a = LoadScenarioFile(Path("generated.yaml"));
  ASSERT_TRUE(a.ok()) << ErrorText(a);
  auto building_a = BuildBuilding(a.value());
  ASSERT_TRUE(building_a.ok()) << ErrorText(building_a);
  Write("plan.geojson", BuildingToGeoJson(a.value(), building_a.value()));
  Write("loaded.yaml", ScenarioText("  file: plan.geojson\n  apron_m: 20\n", far_ap));
  auto b = LoadScenarioFile(Path("loaded.yaml"));
  ASSERT_TRUE(b.ok()) << ErrorText(b);
  EXPECT_EQ(b->building.layout, LayoutKind::kExplicit);
  EXPECT_EQ(b->building.length_m, 38.0);
  EXPECT_EQ(b->building.width_m, 14.0);
  auto building_b = BuildBuilding(b.value());
  ASSERT_TRUE(building_b.ok()) << ErrorText(building_b);

  // The same walls, bit for bit (the file's numbers are the shortest exact
  // decimal forms); only their order differs (the explicit layout lists the
  // interior walls first).
  EXPECT_EQ(SortedWalls(building_a.value()), SortedWalls(building_b.value()));
  EXPECT_EQ(building_a->entrances.size(), building_b->entrances.size());

  auto aps_a = PlaceAps(a.value(), building_a.value(), 3);
  auto aps_b = PlaceAps(b.value(), building_b.value(), 3);
  ASSERT_TRUE(aps_a.ok() && aps_b.ok());
  const RadioModel radio_a(a.value(), building_a->walls, aps_a.value(), 3);
  const RadioModel radio_b(b.value(), building_b->walls, aps_b.value(), 3);
  int paths = 0, through_walls = 0;
  for (double x = 0.7; x < 38.0; x += 2.3) {
    for (double y = 0.4; y < 14.0; y += 1.7) {
      for (int32_t ap = 0; ap < 3; ++ap) {
        const PathGeometry pa = radio_a.Path(ap, {x, y});
        const PathGeometry pb = radio_b.Path(ap, {x, y});
        ++paths;
        through_walls += pa.crossings.count > 0 ? 1 : 0;
        EXPECT_EQ(pa.crossings.count, pb.crossings.count) << x << ", " << y << " AP " << ap;
        // Sums over the same walls in another order: equal up to the
        // round-off of a few additions (< 1e-12 relative), not bit for bit.
        EXPECT_NEAR(pa.crossings.attenuation_db, pb.crossings.attenuation_db, 1e-9);
        EXPECT_NEAR(pa.crossings.multipath_excess, pb.crossings.multipath_excess, 1e-12);
        EXPECT_NEAR(pa.mean_rssi_dbm, pb.mean_rssi_dbm, 1e-9);
        EXPECT_NEAR(radio_a.MeanRttNs(ap, pa, pa.mean_rssi_dbm, 0.0),
                    radio_b.MeanRttNs(ap, pb, pb.mean_rssi_dbm, 0.0), 1e-9);
      }
    }
  }
  EXPECT_GT(through_walls, paths / 2) << "the positions must exercise the walls";

  // The text a dataset records stands alone: reloaded elsewhere, without the
  // file, it gives the same building.
  auto reloaded = LoadScenarioText(b->text, "/meta/scenario_text");
  ASSERT_TRUE(reloaded.ok()) << ErrorText(reloaded) << "\n" << b->text;
  EXPECT_TRUE(reloaded->building.file.empty());
  auto building_c = BuildBuilding(reloaded.value());
  ASSERT_TRUE(building_c.ok()) << ErrorText(building_c);
  EXPECT_EQ(SortedWalls(building_a.value()), SortedWalls(building_c.value()));
}

// The local tangent plane at small offsets (10 m): east = (N + h) cos(lat0)
// dlon, north = M dlat, N and M the WGS84 radii of curvature at lat0; the
// neglected terms are of order d^2 / R ~ 2e-5 m.
TEST(GeoJsonFrame, Wgs84SmallOffsetsMatchTheRadiiOfCurvature) {
  const double a = 6378137.0, f = 1.0 / 298.257223563, e2 = f * (2.0 - f);
  const double lat0 = 47.3769, lon0 = 8.5417;  // degrees
  const double phi = lat0 * std::numbers::pi / 180.0;
  const double w = 1.0 - e2 * std::sin(phi) * std::sin(phi);
  const double n_m = a / std::sqrt(w), m_m = a * (1.0 - e2) / (w * std::sqrt(w));
  const double per_deg = std::numbers::pi / 180.0;
  const double dlon = 10.0 / (n_m * std::cos(phi) * per_deg), dlat = -7.0 / (m_m * per_deg);
  const Vec2 p = Wgs84ToLocalM(lon0 + dlon, lat0 + dlat, lon0, lat0);
  EXPECT_NEAR(p.x, 10.0, 1e-4);
  EXPECT_NEAR(p.y, -7.0, 1e-4);
  const Vec2 o = Wgs84ToLocalM(lon0, lat0, lon0, lat0);
  EXPECT_NEAR(o.x, 0.0, 1e-9);
  EXPECT_NEAR(o.y, 0.0, 1e-9);
}

// A WGS84 file with an origin: positions in the building frame are the local
// metres minus the outline's bounding-rectangle corner (the shift).
TEST(GeoJsonFrame, Wgs84FileLandsInTheBuildingFrame) {
  const double lon0 = 8.5417, lat0 = 47.3769, dlon = 0.0004, dlat = 0.0002;  // ~30 m x 22 m
  auto deg = [](double v) { return FormatNumber(v); };
  const std::string lo = deg(lon0), la = deg(lat0), lo1 = deg(lon0 + dlon), la1 = deg(lat0 + dlat);
  const std::string wall_lon = deg(lon0 + 0.5 * dlon);
  const std::string text =
      "{\"type\": \"FeatureCollection\", \"origin\": [" + lo + ", " + la + "], \"features\": [\n"
      "{\"type\": \"Feature\", \"properties\": {\"material\": \"concrete\"}, \"geometry\": {\"type\": "
      "\"Polygon\", \"coordinates\": [[[" + lo + ", " + la + "], [" + lo1 + ", " + la + "], [" + lo1 +
      ", " + la1 + "], [" + lo + ", " + la1 + "], [" + lo + ", " + la + "]]]}},\n"
      "{\"type\": \"Feature\", \"geometry\": {\"type\": \"Point\", \"coordinates\": [" + lo + ", " +
      deg(lat0 + 0.5 * dlat) + "]}},\n"
      "{\"type\": \"Feature\", \"properties\": {\"material\": \"drywall\"}, \"geometry\": {\"type\": "
      "\"LineString\", \"coordinates\": [[" + wall_lon + ", " + la + "], [" + wall_lon + ", " +
      deg(lat0 + 0.75 * dlat) + "]]}}\n]}\n";
  const Scenario s = DefaultScenario();
  auto plan = ParseGeoJsonPlan(text, "w.geojson", s.materials, "concrete");
  ASSERT_TRUE(plan.ok()) << ErrorText(plan);
  EXPECT_EQ(plan->frame, GeoJsonFrame::kWgs84);
  EXPECT_EQ(plan->origin_lon_deg, lon0);
  // The south-west corner is the origin, so the shift is the tangent plane's
  // drop below its own east line at the far corner (x^2 / 2R, ~0.1 mm).
  EXPECT_NEAR(plan->shift_m.x, 0.0, 1e-9);
  EXPECT_NEAR(plan->shift_m.y, 0.0, 2e-4);
  // The south-east corner is the easternmost (meridians converge northwards).
  const Vec2 corner = Wgs84ToLocalM(lon0 + dlon, lat0, lon0, lat0);
  EXPECT_EQ(plan->length_m, corner.x - plan->shift_m.x);
  ASSERT_EQ(plan->walls.size(), 1u);
  const Vec2 start = Wgs84ToLocalM(lon0 + 0.5 * dlon, lat0, lon0, lat0);
  EXPECT_EQ(plan->walls[0].from.x, start.x - plan->shift_m.x);
  EXPECT_EQ(plan->walls[0].from.y, start.y - plan->shift_m.y);
  EXPECT_EQ(plan->walls[0].material, "drywall");
  EXPECT_NEAR(plan->walls[0].to.y, 0.75 * plan->width_m, 1e-3);
  ASSERT_EQ(plan->entrance_points.size(), 1u);
  EXPECT_NEAR(plan->entrance_points[0].x, 0.0, 1e-9);
}

// An L-shaped outline: the building is its bounding rectangle, and the two
// edges of the inner corner become walls of the outline's material.
TEST(GeoJsonOutline, EdgesOffTheBoundingRectangleBecomeWalls) {
  auto plan_with = [](const std::string& extra) {
    return "{\"type\": \"FeatureCollection\", \"frame\": \"local\", \"features\": [\n"
           "{\"type\": \"Feature\", \"properties\": {\"material\": \"glass\"}, \"geometry\": "
           "{\"type\": \"Polygon\", \"coordinates\": [[[0, 0], [20, 0], [20, 6], [12, 6], [12, 10], [0, 10], [0, 0]]]}},\n"
           "{\"type\": \"Feature\", \"geometry\": {\"type\": \"Point\", \"coordinates\": [0, 5]}}" +
           extra + "\n]}\n";
  };
  const Scenario s = DefaultScenario();
  auto plan = ParseGeoJsonPlan(plan_with(""), "l.geojson", s.materials, "concrete");
  ASSERT_TRUE(plan.ok()) << ErrorText(plan);
  EXPECT_EQ(plan->length_m, 20.0);
  EXPECT_EQ(plan->width_m, 10.0);
  EXPECT_EQ(plan->outline_material, "glass");
  ASSERT_EQ(plan->walls.size(), 2u);
  EXPECT_EQ(plan->walls[0].from, (Vec2{20, 6}));
  EXPECT_EQ(plan->walls[0].to, (Vec2{12, 6}));
  EXPECT_EQ(plan->walls[1].from, (Vec2{12, 6}));
  EXPECT_EQ(plan->walls[1].to, (Vec2{12, 10}));
  EXPECT_EQ(plan->walls[1].material, "glass");
  // The notch is outside the outline; its edges are no place for an entrance.
  const std::string wall = ",\n{\"type\": \"Feature\", \"properties\": {\"material\": \"drywall\"}, "
                           "\"geometry\": {\"type\": \"LineString\", \"coordinates\": [[5, 5], [15, 8]]}}";
  EXPECT_EQ(ErrorText(ParseGeoJsonPlan(plan_with(wall), "l.geojson", s.materials, "concrete")),
            "l.geojson:4:" + Col(wall.substr(2), "[15, 8]") +
                ": features[2].geometry.coordinates[1]: [15, 8] is outside the outline (features[0])");
  const std::string door = ",\n{\"type\": \"Feature\", \"geometry\": {\"type\": \"Point\", \"coordinates\": [16, 6]}}";
  EXPECT_EQ(ErrorText(ParseGeoJsonPlan(plan_with(door), "l.geojson", s.materials, "concrete")),
            "l.geojson:4:" + Col(door.substr(2), "[16, 6]") +
                ": features[2].geometry.coordinates: [16, 6] is on an outline edge inside its bounding "
                "rectangle; entrances open only in the rectangle's sides (20 m x 10 m)");
}

// x_axis_deg: a rectangle drawn 30 degrees off the file's x axis is
// axis-aligned in the building frame (rotated back; round-off ~1e-15 m).
TEST(GeoJsonFrame, XAxisDegreesAlignARotatedBuilding) {
  const double c = std::cos(std::numbers::pi / 6.0), sn = std::sin(std::numbers::pi / 6.0);
  auto at = [&](double x, double y) {  // building frame -> file frame
    // Appended piece by piece: GCC 12 flags `"[" + std::string&&` (-Wrestrict
    // false positive, GCC PR 105329).
    std::string out = "[";
    out += FormatNumber(100.0 + c * x - sn * y);
    out += ", ";
    out += FormatNumber(50.0 + sn * x + c * y);
    return out + "]";
  };
  const std::string text =
      "{\"type\": \"FeatureCollection\", \"frame\": \"local\", \"x_axis_deg\": 30, \"features\": [\n"
      "{\"type\": \"Feature\", \"geometry\": {\"type\": \"Polygon\", \"coordinates\": [[" +
      at(0, 0) + ", " + at(20, 0) + ", " + at(20, 10) + ", " + at(0, 10) + ", " + at(0, 0) + "]]}},\n"
      "{\"type\": \"Feature\", \"geometry\": {\"type\": \"Point\", \"coordinates\": " + at(0, 5) + "}},\n"
      "{\"type\": \"Feature\", \"properties\": {\"material\": \"glass\"}, \"geometry\": {\"type\": "
      "\"LineString\", \"coordinates\": [" + at(8, 0) + ", " + at(8, 6) + "]}}\n]}\n";
  const Scenario s = DefaultScenario();
  auto plan = ParseGeoJsonPlan(text, "r.geojson", s.materials, "concrete");
  ASSERT_TRUE(plan.ok()) << ErrorText(plan);
  EXPECT_EQ(plan->x_axis_deg, 30.0);
  EXPECT_NEAR(plan->length_m, 20.0, 1e-12);
  EXPECT_NEAR(plan->width_m, 10.0, 1e-12);
  ASSERT_EQ(plan->walls.size(), 1u);  // the rectangle's edges are its sides: no extra walls
  EXPECT_NEAR(plan->walls[0].from.x, 8.0, 1e-12);
  EXPECT_NEAR(plan->walls[0].to.y, 6.0, 1e-12);
  ASSERT_EQ(plan->entrance_points.size(), 1u);
  EXPECT_NEAR(plan->entrance_points[0].y, 5.0, 1e-12);
  // Without x_axis_deg the same file's rectangle stands on a corner: its edges
  // are off the bounding rectangle, so the entrance is refused.
  std::string unrotated = text;
  const std::string axis = "\"x_axis_deg\": 30, ";
  unrotated.replace(unrotated.find(axis), axis.size(), "");
  EXPECT_NE(ErrorText(ParseGeoJsonPlan(unrotated, "r.geojson", s.materials, "concrete"))
                .find("entrances open only in the rectangle's sides"),
            std::string::npos);
}

// ---- bad inputs: file:line:col: key: message, as docs/scenarios.md lists them --------

constexpr const char* kOutline =
    "{\"type\": \"Feature\", \"properties\": {}, \"geometry\": {\"type\": \"Polygon\", "
    "\"coordinates\": [[[0, 0], [20, 0], [20, 10], [0, 10], [0, 0]]]}},\n";
constexpr const char* kEntrance =
    "{\"type\": \"Feature\", \"geometry\": {\"type\": \"Point\", \"coordinates\": [0, 5]}}";

std::string Plan(const std::string& third_line) {
  return std::string("{\"type\": \"FeatureCollection\", \"frame\": \"local\", \"features\": [\n") +
         kOutline + kEntrance + (third_line.empty() ? "" : ",\n" + third_line) + "\n]}\n";
}

TEST_F(GeoJsonTest, BadInputsGiveTheDocumentedMessage) {
  Write("s.yaml", ScenarioText("  file: plan.geojson\n"));
  auto load = [&](const std::string& plan) {
    Write("plan.geojson", plan);
    return ErrorText(LoadScenarioFile(Path("s.yaml")));
  };
  const std::string file = Path("plan.geojson");
  const std::string wall =
      "{\"type\": \"Feature\", \"properties\": {\"material\": \"drywall\"}, \"geometry\": {\"type\": "
      "\"LineString\", \"coordinates\": [[10, 0], [10, 8]]}}";
  EXPECT_EQ(load(Plan(wall)), "ok");

  EXPECT_EQ(load("type: FeatureCollection\n"),
            file + ":1:1: not a JSON object: a GeoJSON file starts with '{'");
  EXPECT_EQ(load(""), file + ":1:1: not JSON: the file is empty");
  EXPECT_EQ(load("{\"type\": \"FeatureCollection\", \"features\": [\n"),
            file + ":2:1: not JSON: end of sequence flow not found");

  // The third feature of a valid plan replaced by each case of
  // tests/data/geojson/bad_features.txt: the feature, the text the error must
  // point at, the message after "file:4:<column>: ".
  std::ifstream cases_file(std::string(PEEPLOC_TEST_DATA_DIR) + "/geojson/bad_features.txt");
  ASSERT_TRUE(cases_file) << "tests/data/geojson/bad_features.txt";
  std::vector<std::string> lines;
  for (std::string line; std::getline(cases_file, line);) {
    if (!line.empty() && line[0] != '#') lines.push_back(line);
  }
  ASSERT_EQ(lines.size() % 3, 0u);
  EXPECT_GE(lines.size() / 3, 13u);
  for (size_t i = 0; i + 2 < lines.size(); i += 3) {
    EXPECT_EQ(load(Plan(lines[i])), file + ":4:" + Col(lines[i], lines[i + 1]) + ": " + lines[i + 2])
        << lines[i];
  }
  auto feature = [](const std::string& properties, const std::string& coordinates) {
    return "{\"type\": \"Feature\", \"properties\": {" + properties +
           "}, \"geometry\": {\"type\": \"LineString\", \"coordinates\": " + coordinates + "}}";
  };
  EXPECT_EQ(load(Plan(feature("\"material\": \"drywall\", \"floor\": 0", "[[10, 0], [10, 8]]"))), "ok");

  // WGS84 is GeoJSON's default frame: metres without "frame": "local" are
  // caught as impossible longitudes/latitudes, or as a building thousands of
  // kilometres wide.
  std::string metres = Plan("");
  const std::string local = "\"frame\": \"local\", ";
  metres.replace(metres.find(local), local.size(), "");
  EXPECT_EQ(load(metres), file + ":2:1: features[0]: the outline's bounding rectangle is "
                                 "2.18145e+06 m x 1.10025e+06 m, more than 5000 m (coordinates are "
                                 "WGS84 unless \"frame\": \"local\")");
  const std::string north = "{\"type\": \"Feature\", \"geometry\": {\"type\": \"Point\", \"coordinates\": [0, 95]}}";
  std::string polar = Plan(north);
  polar.replace(polar.find(local), local.size(), "");
  EXPECT_EQ(load(polar), file + ":4:" + Col(north, "[0, 95]") +
                             ": features[2].geometry.coordinates: [0, 95] is not a WGS84 "
                             "[longitude, latitude] (lon in [-180, 180], lat in [-90, 90]); a file in "
                             "metres says \"frame\": \"local\"");
}

TEST_F(GeoJsonTest, ScenarioKeysOfTheFloorplanAreChecked) {
  Write("plan.geojson", Plan(""));
  Write("s.yaml", ScenarioText("  file: plan.geojson\n  length_m: 20\n"));
  EXPECT_EQ(ErrorText(LoadScenarioFile(Path("s.yaml"))),
            Path("s.yaml") + ":5:3: building.length_m: not used with building.file (the floorplan "
                             "gives it)");
  Write("s.yaml", ScenarioText("  file: missing.geojson\n"));
  EXPECT_EQ(ErrorText(LoadScenarioFile(Path("s.yaml"))),
            Path("s.yaml") + ":4:9: building.file: cannot open floorplan " + Path("missing.geojson") +
                ": No such file or directory");
  // The outline's material, or building.exterior_material: not both.
  std::string with_material = Plan("");
  with_material.replace(with_material.find("\"properties\": {}"), 16,
                        "\"properties\": {\"material\": \"glass\"}");
  Write("plan.geojson", with_material);
  Write("s.yaml", ScenarioText("  file: plan.geojson\n"));
  auto s = LoadScenarioFile(Path("s.yaml"));
  ASSERT_TRUE(s.ok()) << ErrorText(s);
  EXPECT_EQ(s->building.exterior_material, "glass");
  Write("s.yaml", ScenarioText("  file: plan.geojson\n  exterior_material: concrete\n"));
  EXPECT_EQ(ErrorText(LoadScenarioFile(Path("s.yaml"))),
            Path("s.yaml") + ":5:3: building.exterior_material: the floorplan's outline names its "
                             "material (\"glass\"): give it in one place");
}

// properties.floor (issue 19): a wall without it stands on every floor, one
// with floor k on floor k only; floors whose walls differ from floor 0's get
// their own layout, the others repeat it. A floor outside the building's count
// is an error at the property. The loaded text reloads without the file.
TEST_F(GeoJsonTest, FloorPropertyGivesEachFloorItsWalls) {
  const std::string floors =
      "  file: plan.geojson\n  floors:\n    count: 3\n    links:\n      - {position: [4, 5]}\n";
  Write("s.yaml", ScenarioText(floors));
  auto wall = [](const std::string& floor, const std::string& coordinates) {
    return "{\"type\": \"Feature\", \"properties\": {\"material\": \"drywall\"" + floor +
           "}, \"geometry\": {\"type\": \"LineString\", \"coordinates\": " + coordinates + "}}";
  };
  const std::string every = wall("", "[[10, 0], [10, 4]]");
  const std::string on2 = wall(", \"floor\": 2", "[[15, 2], [15, 8]]");
  Write("plan.geojson", Plan(every + ",\n" + on2));
  auto s = LoadScenarioFile(Path("s.yaml"));
  ASSERT_TRUE(s.ok()) << s.error().ToString();
  ASSERT_EQ(s->building.walls.size(), 1u);  // floor 0: the untagged wall
  ASSERT_EQ(s->building.floors.layouts.size(), 1u);  // floor 1 repeats floor 0
  EXPECT_EQ(s->building.floors.layouts[0].floor, 2);
  EXPECT_EQ(s->building.floors.layouts[0].walls.size(), 2u);
  auto b = BuildBuilding(s.value());
  ASSERT_TRUE(b.ok()) << b.error().ToString();
  EXPECT_EQ(b->WallsOfFloor(2).CountCrossings({13, 5}, {17, 5}), 1);
  EXPECT_EQ(b->WallsOfFloor(1).CountCrossings({13, 5}, {17, 5}), 0);
  EXPECT_EQ(b->WallsOfFloor(0).CountCrossings({8, 2}, {12, 2}), 1);
  EXPECT_EQ(b->WallsOfFloor(2).CountCrossings({8, 2}, {12, 2}), 1);
  // The recorded text has the per-floor walls written in: it reloads alone.
  auto again = LoadScenarioText(s->text, Path("again.yaml"));
  ASSERT_TRUE(again.ok()) << again.error().ToString();
  ASSERT_EQ(again->building.floors.layouts.size(), 1u);
  EXPECT_EQ(again->building.floors.layouts[0].walls.size(), 2u);

  // A wall tagged 0 is the ground floor's only: floors 1 and 2 differ from it.
  Write("plan.geojson", Plan(wall(", \"floor\": 0", "[[10, 0], [10, 4]]")));
  s = LoadScenarioFile(Path("s.yaml"));
  ASSERT_TRUE(s.ok()) << s.error().ToString();
  EXPECT_EQ(s->building.walls.size(), 1u);
  ASSERT_EQ(s->building.floors.layouts.size(), 2u);
  EXPECT_TRUE(s->building.floors.layouts[0].walls.empty());

  const std::string on3 = wall(", \"floor\": 3", "[[15, 2], [15, 8]]");
  Write("plan.geojson", Plan(on3));
  EXPECT_EQ(ErrorText(LoadScenarioFile(Path("s.yaml"))),
            Path("plan.geojson") + ":4:" + Col(on3, "3}") +
                ": features[2].properties.floor: must be in [0, building.floors.count - 1] = [0, 2], got 3");
  const std::string door =
      "{\"type\": \"Feature\", \"properties\": {\"floor\": 1}, \"geometry\": {\"type\": \"Point\", "
      "\"coordinates\": [20, 5]}}";
  Write("plan.geojson", Plan(door));
  EXPECT_EQ(ErrorText(LoadScenarioFile(Path("s.yaml"))),
            Path("plan.geojson") + ":4:" + Col(door, "1}") +
                ": features[2].properties.floor: entrances are on the ground floor (0), got 1");
  // Tagged walls and the scenario's own layouts: one place only.
  Write("s.yaml", ScenarioText(floors + "    layouts:\n      - {floor: 1}\n"));
  Write("plan.geojson", Plan(on2));
  EXPECT_EQ(ErrorText(LoadScenarioFile(Path("s.yaml"))),
            Path("s.yaml") + ":9:5: building.floors.layouts: the floorplan's walls carry floor properties, "
                             "which give the per-floor layouts: give them in one place");
}

// validate --write-geojson of a building with its own layouts per floor
// (scenarios/multifloor/lobby4.yaml): each floor's walls tagged with their
// floor; loaded back, every floor has the same walls.
TEST_F(GeoJsonTest, PerFloorLayoutsWriteAndLoadBackFloorByFloor) {
  auto lobby = LoadScenarioFile(std::string(PEEPLOC_SOURCE_DIR) + "/scenarios/multifloor/lobby4.yaml");
  ASSERT_TRUE(lobby.ok()) << lobby.error().ToString();
  auto built = BuildBuilding(lobby.value());
  ASSERT_TRUE(built.ok()) << built.error().ToString();
  Write("plan.geojson", BuildingToGeoJson(lobby.value(), built.value()));
  Write("s.yaml", "name: l\nbuilding:\n  file: plan.geojson\n  floors:\n    count: 4\n    height_m: 3.2\n"
                  "    links:\n      - {position: [6, 11], length_m: 7.5}\n"
                  "      - {position: [42, 11], kind: elevator, length_m: 15}\n"
                  "aps:\n  counts: {netgear_r6300v2: 3}\n");
  auto again = LoadScenarioFile(Path("s.yaml"));
  ASSERT_TRUE(again.ok()) << again.error().ToString();
  auto rebuilt = BuildBuilding(again.value());
  ASSERT_TRUE(rebuilt.ok()) << rebuilt.error().ToString();
  auto interior = [](const Building& b, int32_t f) {
    std::vector<WallKey> out;
    for (const Wall& w : b.WallsOfFloor(f).walls()) {
      if (!w.exterior) {
        out.emplace_back(w.segment.a.x, w.segment.a.y, w.segment.b.x, w.segment.b.y,
                         b.material_names[static_cast<size_t>(w.material)], false);
      }
    }
    std::sort(out.begin(), out.end());
    return out;
  };
  for (int32_t f = 0; f < 4; ++f) {
    EXPECT_FALSE(interior(built.value(), f).empty()) << f;
    EXPECT_EQ(interior(rebuilt.value(), f), interior(built.value(), f)) << "floor " << f;
  }
}

}  // namespace
}  // namespace peeploc::sim
