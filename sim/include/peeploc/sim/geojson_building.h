// A building's floorplan as GeoJSON (`building.file: plan.geojson`,
// docs/scenarios.md "GeoJSON floorplan"), read into the explicit layout, and
// the inverse: a built building written out as such a file
// (`peeploc validate --write-geojson FILE`).
//
// The file is a FeatureCollection: walls are LineStrings (or MultiLineStrings)
// with a `material` property from the scenario's materials table, entrances
// are Points on the outline, the outline is one Polygon (the building uses its
// bounding rectangle: exterior walls and entrances lie on it; Polygon edges off
// it become walls of the outline's material), rooms are Polygons with
// `kind: room` (checked, not used by the simulator). Coordinates are metres in
// a local frame (`"frame": "local"`) or WGS84 longitude/latitude (the default,
// RFC 7946), projected onto the local east-north plane at `origin` with
// GeographicLib's LocalCartesian. The building frame is that frame, rotated
// so that its x axis points along `x_axis_deg` (default 0: east), shifted so
// that the outline's bounding rectangle starts at (0, 0).
//
// The file is parsed with yaml-cpp (JSON is YAML's flow style), so every value
// keeps its line and column: errors are `plan.geojson:12:7: features[3].
// properties.material: unknown material "brick"; ...` like the scenario
// loader's.
//
// A scenario loaded with building.file keeps in Scenario::text the floorplan
// written in as the explicit layout, so the text a dataset records reloads
// without the file.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "peeploc/core/geometry.h"
#include "peeploc/core/status.h"
#include "peeploc/sim/building.h"
#include "peeploc/sim/scenario.h"

namespace peeploc::sim {

enum class GeoJsonFrame { kLocal, kWgs84 };

// What a floorplan file holds, in the building frame.
struct GeoJsonPlan {
  GeoJsonFrame frame = GeoJsonFrame::kWgs84;
  double origin_lon_deg = 0.0;  // kWgs84: the tangent point of the local plane
  double origin_lat_deg = 0.0;
  // The building frame's x axis, degrees counter-clockwise from the file's x
  // (east); 0 unless the file's "x_axis_deg" says.
  double x_axis_deg = 0.0;
  // The file's metric frame (local, or east-north metres from the origin),
  // rotated by -x_axis_deg, minus this is the building frame: the outline's
  // bounding rectangle's minimum corner.
  Vec2 shift_m;
  double length_m = 0.0;  // the bounding rectangle's extent along x (east)
  double width_m = 0.0;   // ... and along y (north)
  std::vector<WallConfig> walls;        // interior walls, one per segment
  // Aligned with walls: the wall's properties.floor, -1 without one (every
  // floor; outline edges always); ApplyBuildingFile makes floor k's layout of
  // the walls with -1 or k.
  std::vector<int32_t> wall_floors;
  std::vector<Vec2> entrance_points;    // on the bounding rectangle
  std::string outline_material;         // the outline's `material`; empty: not given
  std::vector<std::vector<Vec2>> rooms; // their rings (closing vertex dropped)
};

// Parses and checks a floorplan. `materials` is the scenario's table (a wall's
// material must be in it); `exterior_material` is what outline edges off the
// bounding rectangle are made of when the outline names no material. Errors
// name `file_name`, the line and column, and the key path in the file (e.g.
// features[2].geometry.coordinates[1][0]). `floor_count` (building.floors.count)
// bounds the features' `floor` property.
Result<GeoJsonPlan> ParseGeoJsonPlan(const std::string& text, const std::string& file_name,
                                     const std::map<std::string, MaterialConfig>& materials,
                                     const std::string& exterior_material, int floor_count = 1);
Result<GeoJsonPlan> LoadGeoJsonPlanFile(const std::string& path,
                                        const std::map<std::string, MaterialConfig>& materials,
                                        const std::string& exterior_material, int floor_count = 1);

// WGS84 longitude/latitude (degrees) to east-north metres on the plane tangent
// at the origin (GeographicLib::LocalCartesian, height 0).
Vec2 Wgs84ToLocalM(double lon_deg, double lat_deg, double origin_lon_deg, double origin_lat_deg);

// The building as a floorplan file in the local frame: the outline (with the
// exterior material), the entrances (their gap centres) and every interior
// wall with its material; loading it as `building.file` (with the scenario's
// entrance_width_m) gives the same walls.
std::string BuildingToGeoJson(const Scenario& scenario, const Building& building);

}  // namespace peeploc::sim
