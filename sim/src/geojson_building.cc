// GeoJSON floorplans (sim/geojson_building.h, docs/scenarios.md "GeoJSON
// floorplan"): the file read with yaml-cpp so that every value keeps its line
// and column, checked, projected and shifted into the building frame, and the
// scenario loader's `building.file` step that feeds it to the explicit layout
// (building.cc), whose grid the walks route on.
#include "peeploc/sim/geojson_building.h"

#include <GeographicLib/LocalCartesian.hpp>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <numbers>
#include <optional>
#include <set>
#include <sstream>

#include "geojson_plan.h"
#include "peeploc/core/text.h"
#include "scenario_schema.h"

namespace peeploc::sim {
namespace {

using internal::ErrorSink;
using internal::FormatNumber;
using internal::JoinKeys;
using internal::kOnOutlineToleranceM;

// ---- JSON values through yaml-cpp -------------------------------------------------

// A JSON string is a quoted scalar; yaml-cpp gives quoted scalars the
// non-specific tag "!" and plain ones (numbers, true, false, null) "?".
bool IsJsonString(const YAML::Node& node) { return node.IsScalar() && node.Tag() == "!"; }

std::string JsonText(const YAML::Node& node) {
  if (!node.IsDefined()) return "nothing";
  if (node.IsNull()) return "null";
  if (node.IsMap()) return "an object";
  if (node.IsSequence()) {
    return "an array of " + std::to_string(node.size()) + (node.size() == 1 ? " item" : " items");
  }
  return IsJsonString(node) ? QuoteValue(node.Scalar()) : node.Scalar();
}

// A JSON number (a plain scalar that is entirely a finite number); a quoted
// "1" is a string, not a number.
std::optional<double> JsonNumber(const YAML::Node& node) {
  if (!node.IsScalar() || IsJsonString(node)) return std::nullopt;
  const std::string& text = node.Scalar();
  double value = 0.0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (ec != std::errc() || end != text.data() + text.size() || !std::isfinite(value)) {
    return std::nullopt;
  }
  return value;
}

std::string PointText(Vec2 p) {
  std::string text = "[";
  text += FormatNumber(p.x) + ", " + FormatNumber(p.y) + "]";
  return text;
}

// ---- geometry -----------------------------------------------------------------------

double SegmentDistance(Vec2 p, Vec2 a, Vec2 b) {
  const Vec2 d = b - a;
  const double len2 = Dot(d, d);
  const double t = len2 > 0.0 ? std::clamp(Dot(p - a, d) / len2, 0.0, 1.0) : 0.0;
  return Distance(p, a + t * d);
}

double RingDistance(Vec2 p, const std::vector<Vec2>& ring) {
  double best = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < ring.size(); ++i) {
    best = std::min(best, SegmentDistance(p, ring[i], ring[(i + 1) % ring.size()]));
  }
  return best;
}

// Inside the ring (even-odd rule) or within the on-outline tolerance of it.
bool InsideRing(Vec2 p, const std::vector<Vec2>& ring) {
  bool inside = false;
  for (size_t i = 0, j = ring.size() - 1; i < ring.size(); j = i++) {
    const Vec2 a = ring[i], b = ring[j];
    if ((a.y > p.y) != (b.y > p.y) && p.x < (b.x - a.x) * (p.y - a.y) / (b.y - a.y) + a.x) {
      inside = !inside;
    }
  }
  return inside || RingDistance(p, ring) <= kOnOutlineToleranceM;
}

double RingArea(const std::vector<Vec2>& ring) {
  double twice = 0.0;
  for (size_t i = 0; i < ring.size(); ++i) {
    const Vec2 a = ring[i], b = ring[(i + 1) % ring.size()];
    twice += a.x * b.y - b.x * a.y;
  }
  return 0.5 * std::abs(twice);
}

// Which side of the rectangle [0, len] x [0, wid] the point lies on (within
// the tolerance): 0 y = 0, 1 y = wid, 2 x = 0, 3 x = len; -1 none.
int RectSide(Vec2 p, double len, double wid) {
  const double tol = kOnOutlineToleranceM;
  const bool in_x = p.x >= -tol && p.x <= len + tol;
  const bool in_y = p.y >= -tol && p.y <= wid + tol;
  if (in_x && std::abs(p.y) <= tol) return 0;
  if (in_x && std::abs(p.y - wid) <= tol) return 1;
  if (in_y && std::abs(p.x) <= tol) return 2;
  if (in_y && std::abs(p.x - len) <= tol) return 3;
  return -1;
}

// Whether segment a-b runs along one side of the rectangle.
bool OnRectSide(Vec2 a, Vec2 b, double len, double wid) {
  for (int side = 0; side < 4; ++side) {
    auto on = [&](Vec2 p) {
      const double tol = kOnOutlineToleranceM;
      switch (side) {
        case 0: return std::abs(p.y) <= tol;
        case 1: return std::abs(p.y - wid) <= tol;
        case 2: return std::abs(p.x) <= tol;
        default: return std::abs(p.x - len) <= tol;
      }
    };
    if (on(a) && on(b)) return true;
  }
  return false;
}

// ---- the reader -----------------------------------------------------------------------

// A position as written, where it was written, and (after the frame step)
// in the building frame.
struct Position {
  Vec2 raw;
  Vec2 m;
  std::string path;
  YAML::Mark mark;
};

enum class FeatureKind { kWall, kEntrance, kOutline, kRoom };
const std::vector<std::string>& KindNames() {
  static const std::vector<std::string> names = {"wall", "entrance", "outline", "room"};
  return names;
}

struct Line {
  std::vector<Position> points;
  std::string material;
  int32_t floor = -1;  // properties.floor; -1: every floor
};

struct Ring {
  std::vector<Position> points;  // closing position dropped
  std::string path;              // the feature's
  YAML::Mark mark;
  std::string material;          // outline only; empty: not given
};

class PlanReader {
 public:
  PlanReader(const std::string& file, const std::map<std::string, MaterialConfig>& materials,
             int floor_count)
      : errors_(file, nullptr), materials_(materials), floor_count_(floor_count) {}

  ErrorSink& errors() { return errors_; }

  // The members of an object (duplicate and non-string keys are errors); false
  // when `node` is not an object.
  bool Members(const YAML::Node& node, const std::string& path, const char* what,
               std::map<std::string, YAML::Node>* out) {
    if (!node.IsMap()) {
      errors_.At(node.Mark(), path, std::string("expected ") + what + ", got " + JsonText(node));
      return false;
    }
    for (auto it = node.begin(); it != node.end(); ++it) {
      const std::string name = it->first.IsScalar() ? it->first.Scalar() : std::string();
      const std::string full = internal::JoinPath(path, name);
      if (!IsJsonString(it->first)) {
        errors_.At(it->first.Mark(), path, "expected a string key, got " + JsonText(it->first));
      } else if (!out->emplace(name, it->second).second) {
        errors_.At(it->first.Mark(), full, "duplicate key");
      }
    }
    return true;
  }

  std::optional<std::string> String(const YAML::Node& node, const std::string& path) {
    if (!IsJsonString(node)) {
      errors_.At(node.Mark(), path, "expected a string, got " + JsonText(node));
      return std::nullopt;
    }
    return node.Scalar();
  }

  // [x, y] or [x, y, z] (GeoJSON's altitude, ignored: the layout repeats on
  // every floor).
  std::optional<Position> ReadPosition(const YAML::Node& node, const std::string& path) {
    if (!node.IsSequence() || node.size() < 2 || node.size() > 3) {
      errors_.At(node.Mark(), path, "expected a position [x, y], got " + JsonText(node));
      return std::nullopt;
    }
    double xy[2] = {0.0, 0.0};
    bool ok = true;
    for (size_t i = 0; i < node.size(); ++i) {
      const std::string item = path + "[" + std::to_string(i) + "]";
      const std::optional<double> v = JsonNumber(node[i]);
      if (!v) {
        errors_.At(node[i].Mark(), item, "expected a number, got " + JsonText(node[i]));
        ok = false;
      } else if (i < 2) {
        xy[i] = *v;
      }
    }
    if (!ok) return std::nullopt;
    return Position{{xy[0], xy[1]}, {}, path, node.Mark()};
  }

  // An array of at least `min_size` positions.
  std::optional<std::vector<Position>> ReadPositions(const YAML::Node& node, const std::string& path,
                                                     size_t min_size, const char* what) {
    if (!node.IsSequence() || node.size() < min_size) {
      errors_.At(node.Mark(), path, std::string("expected ") + what + ", got " + JsonText(node));
      return std::nullopt;
    }
    std::vector<Position> out;
    bool ok = true;
    for (size_t i = 0; i < node.size(); ++i) {
      auto p = ReadPosition(node[i], path + "[" + std::to_string(i) + "]");
      ok = ok && p.has_value();
      if (p) out.push_back(*p);
    }
    if (!ok) return std::nullopt;
    return out;
  }

  // A Polygon's coordinates: one closed ring (no holes).
  std::optional<std::vector<Position>> ReadRing(const YAML::Node& node, const std::string& path) {
    if (!node.IsSequence() || node.size() == 0) {
      errors_.At(node.Mark(), path, "expected an array of linear rings, got " + JsonText(node));
      return std::nullopt;
    }
    if (node.size() > 1) {
      errors_.At(node[1].Mark(), path + "[1]",
                 "holes are not supported (a Polygon here has exactly one ring)");
      return std::nullopt;
    }
    auto ring = ReadPositions(node[0], path + "[0]", 4, "a closed ring of at least 4 positions");
    if (!ring) return std::nullopt;
    if (!(ring->front().raw == ring->back().raw)) {
      errors_.At(ring->back().mark, ring->back().path,
                 "a ring must be closed: its last position equal to its first " +
                     PointText(ring->front().raw));
      return std::nullopt;
    }
    ring->pop_back();
    return ring;
  }

  void ReadMaterial(const YAML::Node& node, const std::string& path, std::string* out) {
    auto name = String(node, path);
    if (!name) return;
    if (!materials_.contains(*name)) {
      errors_.At(node.Mark(), path, "unknown material " + QuoteValue(*name) +
                                        "; defined materials: " + JoinKeys(materials_));
      return;
    }
    *out = *name;
  }

  void ReadFeature(const YAML::Node& node, const std::string& path) {
    std::map<std::string, YAML::Node> feature;
    if (!Members(node, path, "a Feature object", &feature)) return;
    auto type = feature.find("type");
    if (type == feature.end()) {
      errors_.At(node.Mark(), path + ".type", "missing required key");
      return;
    }
    if (auto t = String(type->second, path + ".type"); !t) {
      return;
    } else if (*t != "Feature") {
      errors_.At(type->second.Mark(), path + ".type",
                 "expected \"Feature\", got " + QuoteValue(*t));
      return;
    }
    auto geometry_it = feature.find("geometry");
    if (geometry_it == feature.end()) {
      errors_.At(node.Mark(), path + ".geometry", "missing required key");
      return;
    }
    const std::string gpath = path + ".geometry";
    std::map<std::string, YAML::Node> geometry;
    if (!Members(geometry_it->second, gpath, "a geometry object", &geometry)) return;
    auto gtype_it = geometry.find("type");
    auto coords_it = geometry.find("coordinates");
    if (gtype_it == geometry.end() || coords_it == geometry.end()) {
      errors_.At(geometry_it->second.Mark(),
                 gpath + (gtype_it == geometry.end() ? ".type" : ".coordinates"),
                 "missing required key");
      return;
    }
    auto gtype = String(gtype_it->second, gpath + ".type");
    if (!gtype) return;
    std::optional<FeatureKind> implied;
    if (*gtype == "LineString" || *gtype == "MultiLineString") implied = FeatureKind::kWall;
    if (*gtype == "Point") implied = FeatureKind::kEntrance;
    if (*gtype == "Polygon") implied = FeatureKind::kOutline;
    if (!implied) {
      errors_.At(gtype_it->second.Mark(), gpath + ".type",
                 "unsupported geometry type " + QuoteValue(*gtype) +
                     "; a floorplan has LineString or MultiLineString (walls), Point (entrances) "
                     "and Polygon (the outline, rooms)");
      return;
    }

    // Properties (unknown ones are ignored: GIS tools add their own).
    FeatureKind kind = *implied;
    int32_t wall_floor = -1;
    std::string material;
    bool has_material = false;
    const std::string ppath = path + ".properties";
    YAML::Mark properties_mark = node.Mark();
    if (auto p = feature.find("properties"); p != feature.end() && !p->second.IsNull()) {
      std::map<std::string, YAML::Node> properties;
      if (!Members(p->second, ppath, "an object or null", &properties)) return;
      properties_mark = p->second.Mark();
      if (auto k = properties.find("kind"); k != properties.end()) {
        auto name = String(k->second, ppath + ".kind");
        if (!name) return;
        const auto& names = KindNames();
        const auto at = std::find(names.begin(), names.end(), *name);
        if (at == names.end()) {
          errors_.At(k->second.Mark(), ppath + ".kind",
                     "unknown value " + QuoteValue(*name) + "; valid values: " + internal::Join(names));
          return;
        }
        kind = static_cast<FeatureKind>(at - names.begin());
        const bool fits = kind == *implied || (kind == FeatureKind::kRoom && *implied == FeatureKind::kOutline);
        if (!fits) {
          static const char* const kGeometryOf[] = {"LineString or MultiLineString", "Point",
                                                    "Polygon", "Polygon"};
          errors_.At(gtype_it->second.Mark(), gpath + ".type",
                     "a feature of kind " + QuoteValue(*name) + " is a " +
                         kGeometryOf[static_cast<int>(kind)] + ", got " + QuoteValue(*gtype));
          return;
        }
      }
      if (auto f = properties.find("floor"); f != properties.end()) {
        // A wall on floor k only (building.floors.layouts, ApplyBuildingFile);
        // entrances are the ground floor's, the outline every floor's.
        const std::optional<double> floor = JsonNumber(f->second);
        if (!floor || *floor != std::floor(*floor)) {
          errors_.At(f->second.Mark(), ppath + ".floor", "expected an integer, got " + JsonText(f->second));
          return;
        }
        if (*floor < 0.0 || *floor >= static_cast<double>(floor_count_)) {
          errors_.At(f->second.Mark(), ppath + ".floor",
                     "must be in [0, building.floors.count - 1] = [0, " + std::to_string(floor_count_ - 1) +
                         "], got " + JsonText(f->second));
          return;
        }
        if (kind == FeatureKind::kEntrance && *floor != 0.0) {
          errors_.At(f->second.Mark(), ppath + ".floor",
                     "entrances are on the ground floor (0), got " + JsonText(f->second));
          return;
        }
        if (kind == FeatureKind::kOutline) {
          errors_.At(f->second.Mark(), ppath + ".floor",
                     "the outline is every floor's: leave floor out, got " + JsonText(f->second));
          return;
        }
        wall_floor = static_cast<int32_t>(*floor);
      }
      if (auto m = properties.find("material"); m != properties.end()) {
        has_material = true;
        ReadMaterial(m->second, ppath + ".material", &material);
        if (material.empty()) return;
      }
    }

    const YAML::Node coords = coords_it->second;
    const std::string cpath = gpath + ".coordinates";
    switch (kind) {
      case FeatureKind::kWall: {
        if (!has_material) {
          errors_.At(properties_mark, ppath + ".material",
                     "missing required key (a wall's material; defined materials: " +
                         JoinKeys(materials_) + ")");
          return;
        }
        if (*gtype == "LineString") {
          auto points = ReadPositions(coords, cpath, 2, "a LineString of at least 2 positions");
          if (points) walls_.push_back({std::move(*points), material, wall_floor});
        } else if (!coords.IsSequence()) {
          errors_.At(coords.Mark(), cpath, "expected an array of LineStrings, got " + JsonText(coords));
        } else {
          for (size_t i = 0; i < coords.size(); ++i) {
            auto points = ReadPositions(coords[i], cpath + "[" + std::to_string(i) + "]", 2,
                                        "a LineString of at least 2 positions");
            if (points) walls_.push_back({std::move(*points), material, wall_floor});
          }
        }
        break;
      }
      case FeatureKind::kEntrance:
        if (has_material) {
          errors_.At(properties_mark, ppath + ".material", "an entrance has no material");
        } else if (auto p = ReadPosition(coords, cpath)) {
          entrances_.push_back(*p);
        }
        break;
      case FeatureKind::kOutline:
      case FeatureKind::kRoom: {
        if (kind == FeatureKind::kRoom && has_material) {
          errors_.At(properties_mark, ppath + ".material", "a room has no material (its walls do)");
          return;
        }
        auto ring = ReadRing(coords, cpath);
        if (!ring) return;
        Ring r{std::move(*ring), path, node.Mark(), material};
        if (kind == FeatureKind::kRoom) {
          rooms_.push_back(std::move(r));
        } else if (outline_) {
          errors_.At(node.Mark(), path,
                     "a second outline (the first is " + outline_->path +
                         "); give rooms \"kind\": \"room\"");
        } else {
          outline_ = std::move(r);
        }
        break;
      }
    }
  }

  // The whole file; false when an error was recorded.
  bool ReadRoot(const YAML::Node& root) {
    std::map<std::string, YAML::Node> top;
    if (!Members(root, "", "a GeoJSON FeatureCollection object", &top)) return false;
    auto type = top.find("type");
    if (type == top.end()) {
      errors_.At(root.Mark(), "type", "missing required key");
    } else if (auto t = String(type->second, "type"); t && *t != "FeatureCollection") {
      errors_.At(type->second.Mark(), "type", "expected \"FeatureCollection\", got " + QuoteValue(*t));
    }
    if (auto f = top.find("frame"); f != top.end()) {
      if (auto name = String(f->second, "frame")) {
        if (*name == "local") {
          frame_ = GeoJsonFrame::kLocal;
        } else if (*name != "wgs84") {
          errors_.At(f->second.Mark(), "frame",
                     "unknown value " + QuoteValue(*name) + "; valid values: local, wgs84");
        }
      }
    }
    if (auto o = top.find("origin"); o != top.end()) {
      if (frame_ == GeoJsonFrame::kLocal) {
        errors_.At(o->second.Mark(), "origin", "only used with \"frame\": \"wgs84\"");
      } else if (auto p = ReadPosition(o->second, "origin")) {
        origin_ = *p;
        CheckLonLat(*p);
      }
    }
    if (auto a = top.find("x_axis_deg"); a != top.end()) {
      const std::optional<double> angle = JsonNumber(a->second);
      if (!angle || std::abs(*angle) > 360.0) {
        errors_.At(a->second.Mark(), "x_axis_deg",
                   "expected a number of degrees in [-360, 360], got " + JsonText(a->second));
      } else {
        x_axis_deg_ = *angle;
      }
    }
    auto features = top.find("features");
    if (features == top.end()) {
      errors_.At(root.Mark(), "features", "missing required key");
      return false;
    }
    if (!features->second.IsSequence()) {
      errors_.At(features->second.Mark(), "features",
                 "expected an array of features, got " + JsonText(features->second));
      return false;
    }
    for (size_t i = 0; i < features->second.size(); ++i) {
      ReadFeature(features->second[i], "features[" + std::to_string(i) + "]");
    }
    if (errors_.empty() && !outline_) {
      errors_.At(features->second.Mark(), "features",
                 "no outline: give the building's outline as one Polygon feature");
    }
    return errors_.empty();
  }

  void CheckLonLat(const Position& p) {
    if (std::abs(p.raw.x) > 180.0 || std::abs(p.raw.y) > 90.0) {
      errors_.At(p.mark, p.path,
                 PointText(p.raw) + " is not a WGS84 [longitude, latitude] (lon in [-180, 180], "
                 "lat in [-90, 90]); a file in metres says \"frame\": \"local\"");
    }
  }

  // Every position into the building frame, then the checks that need it.
  std::optional<GeoJsonPlan> Finish(const std::string& exterior_material) {
    GeoJsonPlan plan;
    plan.frame = frame_;
    std::vector<Position*> all;
    for (Position& p : outline_->points) all.push_back(&p);
    for (Line& line : walls_) {
      for (Position& p : line.points) all.push_back(&p);
    }
    for (Position& p : entrances_) all.push_back(&p);
    for (Ring& room : rooms_) {
      for (Position& p : room.points) all.push_back(&p);
    }
    if (frame_ == GeoJsonFrame::kWgs84) {
      for (const Position* p : all) CheckLonLat(*p);
      if (!errors_.empty()) return std::nullopt;
      // Default origin: the outline's south-west corner in longitude/latitude.
      Vec2 origin = outline_->points.front().raw;
      for (const Position& p : outline_->points) {
        origin = {std::min(origin.x, p.raw.x), std::min(origin.y, p.raw.y)};
      }
      if (origin_) origin = origin_->raw;
      plan.origin_lon_deg = origin.x;
      plan.origin_lat_deg = origin.y;
      const GeographicLib::LocalCartesian plane(origin.y, origin.x, 0.0);
      for (Position* p : all) {
        double x = 0.0, y = 0.0, z = 0.0;
        plane.Forward(p->raw.y, p->raw.x, 0.0, x, y, z);
        p->m = {x, y};
      }
    } else {
      for (Position* p : all) p->m = p->raw;
    }
    // x_axis_deg: the building frame's x axis, counter-clockwise from the
    // file's x (east), so that a building not aligned with north is
    // axis-aligned in its own frame (a rotation by -x_axis_deg).
    plan.x_axis_deg = x_axis_deg_;
    if (x_axis_deg_ != 0.0) {
      const double theta = x_axis_deg_ * std::numbers::pi / 180.0;
      const double c = std::cos(theta), s = std::sin(theta);
      for (Position* p : all) p->m = {c * p->m.x + s * p->m.y, c * p->m.y - s * p->m.x};
    }
    Vec2 lo = outline_->points.front().m, hi = lo;
    for (const Position& p : outline_->points) {
      lo = {std::min(lo.x, p.m.x), std::min(lo.y, p.m.y)};
      hi = {std::max(hi.x, p.m.x), std::max(hi.y, p.m.y)};
    }
    plan.shift_m = lo;
    for (Position* p : all) p->m = p->m - lo;
    plan.length_m = hi.x - lo.x;
    plan.width_m = hi.y - lo.y;

    std::vector<Vec2> outline;
    for (const Position& p : outline_->points) outline.push_back(p.m);
    const double len = plan.length_m, wid = plan.width_m;
    const std::string extent = internal::FormatG(len) + " m x " + internal::FormatG(wid) + " m";
    if (!(RingArea(outline) > 0.0)) {
      errors_.At(outline_->mark, outline_->path, "the outline has zero area");
      return std::nullopt;
    }
    if (len > 5000.0 || wid > 5000.0) {  // building.length_m's and width_m's range
      errors_.At(outline_->mark, outline_->path,
                 "the outline's bounding rectangle is " + extent +
                     ", more than 5000 m" +
                     (frame_ == GeoJsonFrame::kWgs84
                          ? std::string(" (coordinates are WGS84 unless \"frame\": \"local\")")
                          : std::string()));
      return std::nullopt;
    }
    plan.outline_material = outline_->material;
    const std::string edge_material =
        outline_->material.empty() ? exterior_material : outline_->material;
    auto clamp = [&](Vec2 p) { return Vec2{std::clamp(p.x, 0.0, len), std::clamp(p.y, 0.0, wid)}; };
    // Outline edges off the bounding rectangle: walls of the outline's
    // material (the rectangle's own sides are the explicit layout's exterior).
    for (size_t i = 0; i < outline.size(); ++i) {
      const Vec2 a = outline[i], b = outline[(i + 1) % outline.size()];
      if (!OnRectSide(a, b, len, wid) && Distance(a, b) > 0.0) {
        plan.walls.push_back({clamp(a), clamp(b), edge_material});
        plan.wall_floors.push_back(-1);
      }
    }
    const std::string outline_name = " (" + outline_->path + ")";
    for (const Line& line : walls_) {
      for (size_t k = 0; k < line.points.size(); ++k) {
        const Position& p = line.points[k];
        if (!InsideRing(p.m, outline)) {
          errors_.At(p.mark, p.path, PointText(p.raw) + " is outside the outline" + outline_name);
        } else if (k > 0 && Distance(p.m, line.points[k - 1].m) <= 0.0) {
          errors_.At(p.mark, p.path, "repeats the previous position (a wall of zero length)");
        } else if (k > 0) {
          plan.walls.push_back({clamp(line.points[k - 1].m), clamp(p.m), line.material});
          plan.wall_floors.push_back(line.floor);
        }
      }
    }
    for (const Position& p : entrances_) {
      const double off_m = RingDistance(p.m, outline);
      if (off_m > kOnOutlineToleranceM) {
        errors_.At(p.mark, p.path, "an entrance lies on the outline" + outline_name + ", " +
                                       PointText(p.raw) + " is " + FormatNumber(off_m) +
                                       " m from it");
      } else if (RectSide(p.m, len, wid) < 0) {
        errors_.At(p.mark, p.path,
                   PointText(p.raw) + " is on an outline edge inside its bounding rectangle; "
                   "entrances open only in the rectangle's sides (" + extent + ")");
      } else {
        plan.entrance_points.push_back(clamp(p.m));
      }
    }
    for (const Ring& room : rooms_) {
      std::vector<Vec2> ring;
      for (const Position& p : room.points) {
        if (!InsideRing(p.m, outline)) {
          errors_.At(p.mark, p.path, PointText(p.raw) + " is outside the outline" + outline_name);
        }
        ring.push_back(p.m);
      }
      plan.rooms.push_back(std::move(ring));
    }
    if (errors_.empty() && plan.entrance_points.empty()) {
      errors_.At(outline_->mark, "features",
                 "no entrance: give at least one Point feature on the outline");
    }
    if (!errors_.empty()) return std::nullopt;
    return plan;
  }

 private:
  ErrorSink errors_;
  const std::map<std::string, MaterialConfig>& materials_;
  int floor_count_ = 1;  // building.floors.count: properties.floor's range
  GeoJsonFrame frame_ = GeoJsonFrame::kWgs84;
  double x_axis_deg_ = 0.0;
  std::optional<Position> origin_;
  std::optional<Ring> outline_;
  std::vector<Line> walls_;
  std::vector<Position> entrances_;
  std::vector<Ring> rooms_;
};

// Line and column (1-based) of text[offset].
internal::Location LocationOf(const std::string& text, size_t offset) {
  internal::Location where{1, 1};
  for (size_t i = 0; i < offset && i < text.size(); ++i) {
    if (text[i] == '\n') {
      ++where.line;
      where.column = 1;
    } else {
      ++where.column;
    }
  }
  return where;
}

Result<GeoJsonPlan> ParseImpl(const std::string& text, const std::string& file_name,
                              const std::map<std::string, MaterialConfig>& materials,
                              const std::string& exterior_material, int floor_count) {
  // JSON, not any YAML: the text is one object (YAML's flow style), its keys
  // and strings quoted (checked per value by the reader).
  size_t start = text.compare(0, 3, "\xEF\xBB\xBF") == 0 ? 3 : 0;  // a UTF-8 byte order mark
  while (start < text.size() && std::isspace(static_cast<unsigned char>(text[start]))) ++start;
  if (start >= text.size() || text[start] != '{') {
    const internal::Location where = LocationOf(text, start);
    return Error{file_name, where.line, where.column, "",
                 start >= text.size() ? "not JSON: the file is empty"
                                      : "not a JSON object: a GeoJSON file starts with '{'"};
  }
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::ParserException& e) {
    const internal::Location where = internal::ToLocation(e.mark);
    return Error{file_name, where.line, where.column, "", "not JSON: " + e.msg};
  }
  PlanReader reader(file_name, materials, floor_count);
  if (!reader.ReadRoot(root)) return reader.errors().First();
  std::optional<GeoJsonPlan> plan = reader.Finish(exterior_material);
  if (!plan) return reader.errors().First();
  return *plan;
}

}  // namespace

Result<GeoJsonPlan> ParseGeoJsonPlan(const std::string& text, const std::string& file_name,
                                     const std::map<std::string, MaterialConfig>& materials,
                                     const std::string& exterior_material, int floor_count) {
  try {
    return ParseImpl(text, file_name, materials, exterior_material, floor_count);
  } catch (const YAML::Exception& e) {  // not expected: every access is type-checked first
    const internal::Location where = internal::ToLocation(e.mark);
    return Error{file_name, where.line, where.column, "", e.msg};
  }
}

Result<GeoJsonPlan> LoadGeoJsonPlanFile(const std::string& path,
                                        const std::map<std::string, MaterialConfig>& materials,
                                        const std::string& exterior_material, int floor_count) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return Error{path, 0, 0, "", std::string("cannot open file: ") + std::strerror(errno)};
  std::ostringstream buffer;
  buffer << in.rdbuf();
  if (in.bad()) return Error{path, 0, 0, "", "cannot read file"};
  return ParseGeoJsonPlan(buffer.str(), path, materials, exterior_material, floor_count);
}

Vec2 Wgs84ToLocalM(double lon_deg, double lat_deg, double origin_lon_deg, double origin_lat_deg) {
  const GeographicLib::LocalCartesian plane(origin_lat_deg, origin_lon_deg, 0.0);
  double x = 0.0, y = 0.0, z = 0.0;
  plane.Forward(lat_deg, lon_deg, 0.0, x, y, z);
  return {x, y};
}

std::string BuildingToGeoJson(const Scenario& scenario, const Building& building) {
  // Numbers in their shortest exact form (core/text.h), so the file reads back
  // to the same doubles.
  auto position = [](Vec2 p) { return "[" + FormatNumber(p.x) + ", " + FormatNumber(p.y) + "]"; };
  auto feature = [](const std::string& properties, const std::string& type,
                    const std::string& coordinates) {
    return "    {\"type\": \"Feature\", \"properties\": {" + properties +
           "}, \"geometry\": {\"type\": \"" + type + "\", \"coordinates\": " + coordinates + "}}";
  };
  const Rect& o = building.outline;
  std::vector<std::string> features;
  features.push_back(feature(
      "\"kind\": \"outline\", \"material\": " + QuoteValue(scenario.building.exterior_material),
      "Polygon",
      "[[" + position(o.min) + ", " + position({o.max.x, o.min.y}) + ", " + position(o.max) + ", " +
          position({o.min.x, o.max.y}) + ", " + position(o.min) + "]]"));
  for (const Entrance& e : building.entrances) {
    features.push_back(feature("\"kind\": \"entrance\"", "Point", position(e.gap)));
  }
  // building.floors.layouts: every floor's walls tagged with their floor
  // (properties.floor; a floor repeating floor 0's written again under its own
  // number), so that loading the file gives each floor the same walls.
  const bool per_floor = building.has_floor_layouts();
  for (int32_t f = 0; f < (per_floor ? building.floor_count : 1); ++f) {
    const std::string tag = per_floor ? ", \"floor\": " + std::to_string(f) : std::string();
    for (const Wall& w : building.WallsOfFloor(f).walls()) {
      if (w.exterior) continue;  // the outline with its entrance gaps
      const std::string& material = building.material_names[static_cast<size_t>(w.material)];
      features.push_back(feature("\"kind\": \"wall\", \"material\": " + QuoteValue(material) + tag,
                                 "LineString",
                                 "[" + position(w.segment.a) + ", " + position(w.segment.b) + "]"));
    }
  }
  std::string out = "{\n  \"type\": \"FeatureCollection\",\n  \"name\": " + QuoteValue(scenario.name) +
                    ",\n  \"frame\": \"local\",\n  \"features\": [\n";
  for (size_t i = 0; i < features.size(); ++i) {
    out += features[i] + (i + 1 < features.size() ? ",\n" : "\n");
  }
  return out + "  ]\n}\n";
}

// ---- the scenario loader's step -------------------------------------------------------

namespace {

// The scenario's text with the floorplan written in as the explicit layout
// (building.file replaced by layout, length_m, width_m, walls and
// entrance_points; numbers in their shortest exact form), so that the text a
// dataset's /meta records reloads to the same scenario without the file (run
// --data and the CRLB reload it from there).
Status StandAloneText(Scenario& scenario, const std::string& plan_path) {
  YAML::Node root = YAML::Load(scenario.text);
  YAML::Node building = root["building"];
  building.remove("file");
  const BuildingConfig& b = scenario.building;
  auto number = [](double v) { return YAML::Node(FormatNumber(v)); };
  auto point = [&](Vec2 p) {
    YAML::Node xy(YAML::NodeType::Sequence);
    xy.push_back(number(p.x));
    xy.push_back(number(p.y));
    xy.SetStyle(YAML::EmitterStyle::Flow);
    return xy;
  };
  building["layout"] = "explicit";
  building["length_m"] = number(b.length_m);
  building["width_m"] = number(b.width_m);
  building["exterior_material"] = b.exterior_material;
  const auto wall_list = [&](const std::vector<WallConfig>& list) {
    YAML::Node out_walls(YAML::NodeType::Sequence);
    for (const WallConfig& w : list) {
      YAML::Node wall;
      wall["from"] = point(w.from);
      wall["to"] = point(w.to);
      wall["material"] = w.material;
      wall.SetStyle(YAML::EmitterStyle::Flow);
      out_walls.push_back(wall);
    }
    return out_walls;
  };
  building["walls"] = wall_list(b.walls);
  YAML::Node entrances(YAML::NodeType::Sequence);
  for (Vec2 p : b.entrance_points) entrances.push_back(point(p));
  building["entrance_points"] = entrances;
  if (!b.floors.layouts.empty()) {  // the floorplan's per-floor walls, or the scenario's own layouts
    YAML::Node layouts(YAML::NodeType::Sequence);
    for (const FloorLayoutConfig& l : b.floors.layouts) {
      YAML::Node layout;
      layout["floor"] = l.floor;
      layout["layout"] = l.layout == LayoutKind::kExplicit ? "explicit" : "corridor_rooms";
      layout["corridor_width_m"] = number(l.corridor_width_m);
      layout["room_width_m"] = number(l.room_width_m);
      layout["door_width_m"] = number(l.door_width_m);
      layout["interior_material"] = l.interior_material;
      if (!l.walls.empty()) layout["walls"] = wall_list(l.walls);
      layouts.push_back(layout);
    }
    building["floors"]["layouts"] = layouts;
  }
  YAML::Emitter out;
  out << YAML::Comment("building.file " + plan_path + " written in as the explicit layout")
      << YAML::Newline << root;
  if (!out.good()) {
    return Error{scenario.source_file, 0, 0, "building.file",
                 "cannot write the floorplan into the scenario text: " + out.GetLastError()};
  }
  scenario.text = std::string(out.c_str()) + "\n";
  return Status::Ok();
}

}  // namespace

Status internal::ApplyBuildingFile(Scenario& scenario, const Locations& locations,
                                   const std::string& scenario_file) {
  if (!locations.key.contains("building.file")) return Status::Ok();
  ErrorSink errors(scenario_file, &locations);
  for (const char* key : {"building.length_m", "building.width_m", "building.layout",
                          "building.walls", "building.entrance_points"}) {
    if (locations.key.contains(key)) {
      errors.Key(key, "not used with building.file (the floorplan gives it)", /*at_key=*/true);
    }
  }
  const std::string& file = scenario.building.file;
  if (file.empty()) errors.Key("building.file", "must name a GeoJSON file");
  if (!errors.empty()) return errors.First();
  namespace fs = std::filesystem;
  const fs::path written(file);
  const std::string path = written.is_absolute()
                               ? file
                               : (fs::path(scenario_file).parent_path() / written).string();
  if (std::ifstream probe(path); !probe || fs::is_directory(path)) {
    const std::string why = probe ? "it is a directory" : std::strerror(errno);
    errors.Key("building.file", "cannot open floorplan " + path + ": " + why);
    return errors.First();
  }
  auto plan = LoadGeoJsonPlanFile(path, scenario.materials, scenario.building.exterior_material,
                                  std::max(1, scenario.building.floors.count));
  if (!plan.ok()) return plan.error();
  const bool tagged = std::any_of(plan->wall_floors.begin(), plan->wall_floors.end(),
                                  [](int32_t f) { return f >= 0; });
  if (tagged && locations.key.contains("building.floors.layouts")) {
    errors.Key("building.floors.layouts",
               "the floorplan's walls carry floor properties, which give the per-floor layouts: "
               "give them in one place",
               /*at_key=*/true);
    return errors.First();
  }
  if (!plan->outline_material.empty() && locations.key.contains("building.exterior_material")) {
    errors.Key("building.exterior_material",
               "the floorplan's outline names its material (" +
                   QuoteValue(plan->outline_material) + "): give it in one place",
               /*at_key=*/true);
    return errors.First();
  }
  BuildingConfig& b = scenario.building;
  b.layout = LayoutKind::kExplicit;
  b.length_m = plan->length_m;
  b.width_m = plan->width_m;
  // properties.floor (docs/scenarios.md "GeoJSON floorplan"): a wall without
  // it stands on every floor, one with floor k on floor k only. Floor 0 is the
  // building's own layout; a floor whose walls differ from floor 0's (walls
  // tagged with it, or with 0) gets its own explicit layout.
  const auto walls_of = [&](int32_t floor) {
    std::vector<WallConfig> walls;
    for (size_t i = 0; i < plan->walls.size(); ++i) {
      if (plan->wall_floors[i] < 0 || plan->wall_floors[i] == floor) walls.push_back(plan->walls[i]);
    }
    return walls;
  };
  b.walls = walls_of(0);
  b.entrance_points = plan->entrance_points;
  if (tagged) {
    const auto has = [&](int32_t floor) {
      return std::find(plan->wall_floors.begin(), plan->wall_floors.end(), floor) != plan->wall_floors.end();
    };
    for (int32_t f = 1; f < b.floors.count; ++f) {
      if (!has(f) && !has(0)) continue;  // the same walls as floor 0: repeated
      FloorLayoutConfig layout;
      layout.floor = f;
      layout.layout = LayoutKind::kExplicit;
      layout.walls = walls_of(f);
      b.floors.layouts.push_back(std::move(layout));
    }
  }
  if (!plan->outline_material.empty()) b.exterior_material = plan->outline_material;
  return StandAloneText(scenario, path);
}

}  // namespace peeploc::sim
