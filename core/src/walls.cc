// Uniform-grid wall index walked with an Amanatides-Woo DDA.
//
//   cell(x, y) = (clamp(floor((x - min.x) / s), 0, nx - 1),
//                 clamp(floor((y - min.y) / s), 0, ny - 1))      s = cell size
//
// A wall is stored in every cell whose rectangle, grown by kMarginM, meets the
// part of the wall inside `bounds` (exact column-by-column rasterisation, so a
// long diagonal wall is not smeared over its bounding box). A query clips p-q
// to `bounds` and walks the cells it passes through (Amanatides & Woo 1987, "A
// fast voxel traversal algorithm for ray tracing"), testing each stored wall
// with SegmentsIntersect. Every point of the ray is therefore inside a visited
// cell up to rounding, and every wall meeting the ray there is stored in that
// cell thanks to the margin: the candidate set contains every crossed wall,
// including rays along grid lines and through grid vertices.
//
// Walls not entirely inside `bounds` are also kept in a short side list that is
// tested whenever a query leaves the bounds, so points and walls outside the
// bounds give the brute-force answer too (only slower).
//
// A wall stored in several visited cells is counted once: hits (not
// candidates) are deduplicated against a small on-stack list, which spills into
// a heap vector only for rays crossing more than kInlineHits walls. No state is
// shared between queries, so concurrent queries are safe.
#include "peeploc/core/walls.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <limits>
#include <utility>

namespace peeploc {
namespace {

// Grows each cell when storing walls: far above the rounding error of the
// traversal (~1e-14 m in a building of 1e2 m) and far below any wall spacing.
constexpr double kMarginM = 1e-6;
constexpr size_t kInlineHits = 64;
constexpr int32_t kMaxCellsPerAxis = 1 << 14;

// Parameter range [t0, t1] of p + t (q - p) inside the rectangle (Liang-Barsky).
// Returns false when the segment misses it.
bool ClipToRect(Vec2 p, Vec2 q, const Rect& r, double& t0, double& t1) {
  t0 = 0.0;
  t1 = 1.0;
  const double d[2] = {q.x - p.x, q.y - p.y};
  const double lo[2] = {r.min.x - p.x, r.min.y - p.y};
  const double hi[2] = {r.max.x - p.x, r.max.y - p.y};
  for (int axis = 0; axis < 2; ++axis) {
    if (d[axis] == 0.0) {
      if (lo[axis] > 0.0 || hi[axis] < 0.0) return false;
      continue;
    }
    double ta = lo[axis] / d[axis];
    double tb = hi[axis] / d[axis];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
    if (t0 > t1) return false;
  }
  return true;
}

// Adds the material of wall `id` to the sums in *out (nothing for a wall whose
// material index is out of range); the caller counts the crossing.
inline void AddMaterial(const std::vector<Wall>& walls, const std::vector<Material>& materials, size_t id,
                        Crossings* out) {
  const int32_t material = walls[id].material;
  if (material >= 0 && static_cast<size_t>(material) < materials.size()) {
    const Material& m = materials[static_cast<size_t>(material)];
    out->attenuation_db += m.attenuation_db;
    out->excess_delay_ns += m.excess_delay_ns;
    out->multipath_excess += m.multipath_excess;
  }
}

// Collects distinct wall ids that were hit.
class HitSet {
 public:
  // True when `id` was not yet recorded (and records it).
  bool Insert(int32_t id) {
    for (size_t i = 0; i < inline_count_; ++i) {
      if (inline_[i] == id) return false;
    }
    if (inline_count_ < kInlineHits) {
      inline_[inline_count_++] = id;
      return true;
    }
    if (std::find(overflow_.begin(), overflow_.end(), id) != overflow_.end()) return false;
    overflow_.push_back(id);
    return true;
  }
  // The material sums of the recorded walls, in ascending wall order.
  Crossings Sum(const std::vector<Wall>& walls, const std::vector<Material>& materials) {
    if (overflow_.empty()) return SumCrossings(walls, materials, inline_.data(), inline_count_);
    overflow_.insert(overflow_.end(), inline_.begin(), inline_.begin() + static_cast<std::ptrdiff_t>(inline_count_));
    return SumCrossings(walls, materials, overflow_.data(), overflow_.size());
  }

 private:
  std::array<int32_t, kInlineHits> inline_;
  size_t inline_count_ = 0;
  std::vector<int32_t> overflow_;
};

// Sign of orient(a, b, c) when the floating-point filter proves it (Shewchuk's
// ccwerrboundA, the same filter as SegmentsIntersect's exact predicate), else 0.
inline int FilteredSign(double abx, double aby, Vec2 a, Vec2 c) {
  const double left = abx * (c.y - a.y);
  const double right = aby * (c.x - a.x);
  const double det = left - right;
  constexpr double kEpsilon = 1.1102230246251565e-16;
  constexpr double kBound = (3.0 + 16.0 * kEpsilon) * kEpsilon;
  const double bound = kBound * (std::fabs(left) + std::fabs(right));
  return (det > bound) - (-det > bound);
}

// SegmentsIntersect(ray, wall) with the four orientation signs evaluated inline
// and almost branch-free; only when a sign is not proven by the filter (a point
// within rounding of a line: touching, collinear, degenerate) does it call the
// exact predicate. A proven sign is the exact sign, so the answer is always
// SegmentsIntersect's.
class RayFilter {
 public:
  explicit RayFilter(const Segment& ray)
      : ray_(ray), dx_(ray.b.x - ray.a.x), dy_(ray.b.y - ray.a.y) {}

  bool Intersects(const Segment& wall) const {
    const int o1 = FilteredSign(dx_, dy_, ray_.a, wall.a);
    const int o2 = FilteredSign(dx_, dy_, ray_.a, wall.b);
    const double wx = wall.b.x - wall.a.x;
    const double wy = wall.b.y - wall.a.y;
    const int o3 = FilteredSign(wx, wy, wall.a, ray_.a);
    const int o4 = FilteredSign(wx, wy, wall.a, ray_.b);
    // Proven strictly on one side: no intersection, whatever the others say.
    if (o1 * o2 > 0 || o3 * o4 > 0) return false;
    // All four proven non-zero with opposite pairs: a proper crossing.
    if ((o1 & o2 & o3 & o4) != 0) return true;  // each is +1 or -1 here
    return SegmentsIntersect(ray_, wall);
  }

 private:
  Segment ray_;
  double dx_;
  double dy_;
};

}  // namespace

WallIndex::WallIndex(std::vector<Wall> walls, std::vector<Material> materials, Rect bounds,
                     double cell_size_m)
    : walls_(std::move(walls)), materials_(std::move(materials)), bounds_(bounds) {
  if (!(bounds_.max.x >= bounds_.min.x)) bounds_.max.x = bounds_.min.x;
  if (!(bounds_.max.y >= bounds_.min.y)) bounds_.max.y = bounds_.min.y;
  cell_size_m_ = (cell_size_m > 0.0 && std::isfinite(cell_size_m)) ? cell_size_m : 4.0;
  const auto cells_along = [&](double extent_m) {
    const double n = std::ceil(extent_m / cell_size_m_);
    if (!(n >= 1.0)) return int32_t{1};
    return static_cast<int32_t>(std::min(n, static_cast<double>(kMaxCellsPerAxis)));
  };
  nx_ = cells_along(bounds_.width_m());
  ny_ = cells_along(bounds_.height_m());
  // Keep the cells square-ish but covering the bounds if we hit the axis cap.
  cell_size_m_ = std::max({cell_size_m_, bounds_.width_m() / nx_, bounds_.height_m() / ny_});

  const auto col = [&](double x) {
    const double c = std::floor((x - bounds_.min.x) / cell_size_m_);
    return static_cast<int32_t>(std::clamp(c, 0.0, static_cast<double>(nx_ - 1)));
  };
  const auto row = [&](double y) {
    const double c = std::floor((y - bounds_.min.y) / cell_size_m_);
    return static_cast<int32_t>(std::clamp(c, 0.0, static_cast<double>(ny_ - 1)));
  };

  // (cell, wall) pairs from rasterising the in-bounds part of every wall.
  std::vector<std::pair<int32_t, int32_t>> pairs;
  pairs.reserve(walls_.size() * 4);
  for (size_t w = 0; w < walls_.size(); ++w) {
    const Segment& s = walls_[w].segment;
    const auto id = static_cast<int32_t>(w);
    if (!bounds_.Contains(s.a) || !bounds_.Contains(s.b)) outside_walls_.push_back(id);
    double t0 = 0.0;
    double t1 = 1.0;
    if (!ClipToRect(s.a, s.b, bounds_.Expanded(kMarginM), t0, t1)) continue;
    const Vec2 d = s.b - s.a;
    const Vec2 a = s.a + t0 * d;
    const Vec2 b = s.a + t1 * d;
    const double x_lo = std::min(a.x, b.x) - kMarginM;
    const double x_hi = std::max(a.x, b.x) + kMarginM;
    for (int32_t i = col(x_lo); i <= col(x_hi); ++i) {
      // The wall's y range over this column's x range (grown by the margin).
      const double cx0 = std::max(x_lo, bounds_.min.x + i * cell_size_m_ - kMarginM);
      const double cx1 = std::min(x_hi, bounds_.min.x + (i + 1) * cell_size_m_ + kMarginM);
      double y0 = std::min(a.y, b.y);
      double y1 = std::max(a.y, b.y);
      if (b.x != a.x) {
        const double slope = (b.y - a.y) / (b.x - a.x);
        const double ya = a.y + slope * (std::clamp(cx0, std::min(a.x, b.x), std::max(a.x, b.x)) - a.x);
        const double yb = a.y + slope * (std::clamp(cx1, std::min(a.x, b.x), std::max(a.x, b.x)) - a.x);
        y0 = std::max(y0, std::min(ya, yb));
        y1 = std::min(y1, std::max(ya, yb));
      }
      for (int32_t j = row(y0 - kMarginM); j <= row(y1 + kMarginM); ++j) {
        pairs.emplace_back(j * nx_ + i, id);
      }
    }
  }
  std::sort(pairs.begin(), pairs.end());
  pairs.erase(std::unique(pairs.begin(), pairs.end()), pairs.end());
  const auto cells = static_cast<size_t>(nx_) * static_cast<size_t>(ny_);
  cell_start_.assign(cells + 1, 0);
  for (const auto& [cell, wall] : pairs) ++cell_start_[static_cast<size_t>(cell) + 1];
  for (size_t c = 0; c < cells; ++c) cell_start_[c + 1] += cell_start_[c];
  cell_walls_.reserve(pairs.size());
  for (const auto& [cell, wall] : pairs) cell_walls_.push_back(wall);
}

template <typename Visit>
void WallIndex::ForEachCandidate(Vec2 p, Vec2 q, Visit&& visit) const {
  if (nx_ == 0) {  // default-constructed: no grid, test every wall
    for (size_t w = 0; w < walls_.size(); ++w) visit(static_cast<int32_t>(w));
    return;
  }
  const bool inside = bounds_.Contains(p) && bounds_.Contains(q);
  if (!inside) {
    for (int32_t w : outside_walls_) visit(w);
  }
  double t0 = 0.0;
  double t1 = 1.0;
  if (!inside && !ClipToRect(p, q, bounds_.Expanded(kMarginM), t0, t1)) return;
  const Vec2 d = q - p;
  const Vec2 a = inside ? p : p + t0 * d;
  const Vec2 b = inside ? q : p + t1 * d;

  const double gx = (a.x - bounds_.min.x) / cell_size_m_;
  const double gy = (a.y - bounds_.min.y) / cell_size_m_;
  int32_t i = static_cast<int32_t>(std::clamp(std::floor(gx), 0.0, static_cast<double>(nx_ - 1)));
  int32_t j = static_cast<int32_t>(std::clamp(std::floor(gy), 0.0, static_cast<double>(ny_ - 1)));
  const double dx = (b.x - a.x) / cell_size_m_;  // in cells per unit parameter
  const double dy = (b.y - a.y) / cell_size_m_;
  constexpr double kInf = std::numeric_limits<double>::infinity();
  const int32_t step_i = dx > 0.0 ? 1 : -1;
  const int32_t step_j = dy > 0.0 ? 1 : -1;
  // Parameter (0 at a, 1 at b) where the ray crosses the next column / row line.
  double t_max_x = kInf;
  double t_max_y = kInf;
  double t_delta_x = kInf;
  double t_delta_y = kInf;
  if (dx != 0.0) {
    const double next = dx > 0.0 ? i + 1.0 : static_cast<double>(i);
    t_max_x = (next - gx) / dx;
    t_delta_x = 1.0 / std::fabs(dx);
  }
  if (dy != 0.0) {
    const double next = dy > 0.0 ? j + 1.0 : static_cast<double>(j);
    t_max_y = (next - gy) / dy;
    t_delta_y = 1.0 / std::fabs(dy);
  }
  // A step to the next cell along one axis; false, and that axis done, when it
  // would leave the grid: the rest of the ray then runs within the margin of
  // the bounds' edge, i.e. inside the clamped edge column/row, so the walk goes
  // on along the other axis only.
  const auto step = [](int32_t& cell, int32_t step_cell, int32_t cells, double& t_max, double t_delta) {
    if (cell + step_cell < 0 || cell + step_cell >= cells) {
      t_max = kInf;
      return false;
    }
    cell += step_cell;
    t_max += t_delta;
    return true;
  };
  const int32_t max_steps = nx_ + ny_ + 2;
  bool moved = true;
  for (int32_t steps = 0; steps <= 2 * max_steps; ++steps) {
    if (moved) {
      const auto cell = static_cast<size_t>(j) * static_cast<size_t>(nx_) + static_cast<size_t>(i);
      for (int32_t k = cell_start_[cell]; k < cell_start_[cell + 1]; ++k) visit(cell_walls_[k]);
    }
    if (t_max_x > 1.0 && t_max_y > 1.0) break;
    // One step along the axis whose next cell boundary is nearer.
    moved = t_max_x < t_max_y ? step(i, step_i, nx_, t_max_x, t_delta_x)
                              : step(j, step_j, ny_, t_max_y, t_delta_y);
  }
}

Crossings SumCrossings(const std::vector<Wall>& walls, const std::vector<Material>& materials,
                       int32_t* ids, size_t count) {
  // Insertion sort: a ray crosses a handful of walls.
  for (size_t i = 1; i < count; ++i) {
    const int32_t id = ids[i];
    size_t k = i;
    for (; k > 0 && ids[k - 1] > id; --k) ids[k] = ids[k - 1];
    ids[k] = id;
  }
  Crossings out;
  out.count = static_cast<int32_t>(count);
  for (size_t i = 0; i < count; ++i) AddMaterial(walls, materials, static_cast<size_t>(ids[i]), &out);
  return out;
}

Crossings WallIndex::Cross(Vec2 p, Vec2 q) const {
  if (p == q) return {};
  HitSet hits;
  const RayFilter ray(Segment{p, q});
  ForEachCandidate(p, q, [&](int32_t w) {
    if (ray.Intersects(walls_[static_cast<size_t>(w)].segment)) hits.Insert(w);
  });
  return hits.Sum(walls_, materials_);
}

int32_t WallIndex::CountCrossings(Vec2 p, Vec2 q) const {
  if (p == q) return 0;
  int32_t count = 0;
  HitSet hits;
  const RayFilter ray(Segment{p, q});
  ForEachCandidate(p, q, [&](int32_t w) {
    if (ray.Intersects(walls_[static_cast<size_t>(w)].segment) && hits.Insert(w)) ++count;
  });
  return count;
}

Crossings WallIndex::CrossBruteForce(Vec2 p, Vec2 q) const {
  Crossings out;
  const Segment ray{p, q};
  for (const Wall& wall : walls_) {
    if (!SegmentsIntersect(ray, wall.segment)) continue;
    ++out.count;
    if (wall.material >= 0 && static_cast<size_t>(wall.material) < materials_.size()) {
      const Material& m = materials_[static_cast<size_t>(wall.material)];
      out.attenuation_db += m.attenuation_db;
      out.excess_delay_ns += m.excess_delay_ns;
      out.multipath_excess += m.multipath_excess;
    }
  }
  return out;
}

// ---- WallFan ------------------------------------------------------------------
//
// Directions from the origin are binned by the pseudo-angle
//
//   P(x, y) in [0, 4): y/(x+y) | 1 + x'/(x'+y) | 2 + ... (one quadrant per unit),
//
// a monotone, division-only stand-in for atan2 (P(-v) = P(v) + 2 mod 4). A wall
// a-b not through the origin subtends an arc of less than pi, [P_lo, P_hi]
// (ordered by the exact side of the origin against the wall). It is stored in
// every bin its arc, widened by kFanMargin, meets:
//   * "span" when the bin, shrunk by kFanMargin at both ends, lies inside the
//     arc: for a query in that bin the direction of q is then strictly inside
//     the wall's true arc, i.e. the wall's endpoints are strictly on opposite
//     sides of the ray's line, so SegmentsIntersect reduces to
//     orient(a, b, origin) * orient(a, b, q) <= 0 with the first sign stored
//     (exact) and the second one filtered (exact when proven; the exact
//     predicate decides the rare unproven case);
//   * "part" otherwise: the full filtered SegmentsIntersect.
// Rounding: every point used is at least near_m_ (>= 1 cm, and >= 1e-6 of the
// coordinates' magnitude) from the origin, so the computed pseudo-angles are
// within ~1e-12 of the true ones, far inside kFanMargin = 1e-7 (a bin is
// 4 / bins >= 1e-3 wide). Walls passing within near_m_ of the origin, or whose
// side cannot be proven by the filter, are tested by every query; queries
// shorter than near_m_ go to the grid index. A wall is in at most one list of
// a bin, so no hit is counted twice.
namespace {

constexpr double kFanMargin = 1e-7;

// The one expression (walls.h), so the chain's inline fast path and the
// searches here compute the same bits.
inline double PseudoAngle(double x, double y) { return WallFan::PseudoAngleOf(x, y); }

// Distinct wall ids, summed in ascending order (the SumCrossings order).
class HitBuffer {
 public:
  static constexpr size_t kBitWords = 4;  // bit set for buildings of <= 256 walls
  explicit HitBuffer(size_t walls) : use_bits_(walls <= 64 * kBitWords) {}
  void Add(int32_t id) {
    if (use_bits_) {
      bits_[static_cast<size_t>(id) >> 6] |= uint64_t{1} << (id & 63);
    } else {
      list_.Insert(id);
    }
  }
  Crossings Sum(const std::vector<Wall>& walls, const std::vector<Material>& materials) {
    if (!use_bits_) return list_.Sum(walls, materials);
    Crossings out;
    for (size_t w = 0; w < kBitWords; ++w) {
      for (uint64_t word = bits_[w]; word != 0; word &= word - 1) {
        const auto id = static_cast<size_t>(64 * w) + static_cast<size_t>(__builtin_ctzll(word));
        ++out.count;
        AddMaterial(walls, materials, id, &out);
      }
    }
    return out;
  }

 private:
  bool use_bits_;
  uint64_t bits_[kBitWords] = {0, 0, 0, 0};
  HitSet list_;
};

// A direction (not normalised) whose pseudo-angle is p, 0 <= p <= 4.
Vec2 DirectionOf(double p) {
  p = p - 4.0 * std::floor(p / 4.0);
  const auto quadrant = static_cast<int>(std::floor(p));
  const double t = p - quadrant;
  switch (quadrant & 3) {
    case 0: return {1.0 - t, t};
    case 1: return {-t, 1.0 - t};
    case 2: return {-(1.0 - t), -t};
    default: return {t, -(1.0 - t)};
  }
}

double DistanceToSegment(Vec2 p, const Segment& s) {
  const Vec2 d = s.b - s.a;
  const double len2 = Dot(d, d);
  double t = len2 > 0.0 ? Dot(p - s.a, d) / len2 : 0.0;
  t = std::clamp(t, 0.0, 1.0);
  return Distance(p, s.a + t * d);
}

}  // namespace

WallFan::WallFan(const WallIndex& index, Vec2 origin, int32_t bins)
    : index_(&index), origin_(origin) {
  const std::vector<Wall>& walls = index.walls();
  if (bins <= 0) {
    bins = 256;
    while (bins < 4096 && static_cast<size_t>(bins) < 4 * walls.size()) bins *= 2;
  }
  bins_ = bins;
  double scale = std::max(std::fabs(origin.x), std::fabs(origin.y));
  for (const Wall& w : walls) {
    scale = std::max({scale, std::fabs(w.segment.a.x), std::fabs(w.segment.a.y),
                      std::fabs(w.segment.b.x), std::fabs(w.segment.b.y)});
  }
  near_m_ = std::max(1e-2, 1e-6 * scale);
  const double per_unit = bins_ / 4.0;  // bins per pseudo-angle unit

  struct Item {
    int32_t bin;
    double lo2;
    double hi2;
    int32_t id;
  };
  std::vector<Item> spans;
  std::vector<Item> parts;
  // The directions of the bin edges k / per_unit and their norms, each
  // computed once per fan instead of once per (wall, bin): the same
  // expressions, so the same bits. A wall's bins run over k in [k0, k1] with
  // -1 <= k0 and k1 <= 6 per_unit (lo < 4, width < 2), edges k and k + 1.
  struct Edge {
    Vec2 d;
    double norm;
  };
  const int64_t edge_k0 = -1;
  const auto edge_k1 = static_cast<int64_t>(6.0 * per_unit) + 2;
  std::vector<Edge> edges(static_cast<size_t>(edge_k1 - edge_k0 + 1));
  for (int64_t k = edge_k0; k <= edge_k1; ++k) {
    const Vec2 d = DirectionOf(static_cast<double>(k) / per_unit);
    edges[static_cast<size_t>(k - edge_k0)] = {d, Norm(d)};
  }
  const auto edge = [&](int64_t k) -> Edge {
    if (k >= edge_k0 && k <= edge_k1) return edges[static_cast<size_t>(k - edge_k0)];
    const Vec2 d = DirectionOf(static_cast<double>(k) / per_unit);
    return {d, Norm(d)};
  };
  // Capacity up front, so the item lists are never regrown and copied (for
  // floorplan A 1 M of the nine fans' 6.7 M instructions were memcpy): a wall has
  // parts in the at most four bins around its endpoints, spans in the bins its
  // arc [lo, lo + width] covers (the same lo, width and bin range as below;
  // walls refused below only make the bound larger).
  size_t span_bound = 0;
  for (const Wall& wall : walls) {
    const Segment& seg = wall.segment;
    if (seg.a == seg.b) continue;
    const int32_t side = FilteredSign(seg.b.x - seg.a.x, seg.b.y - seg.a.y, seg.a, origin);
    const double pa = PseudoAngle(seg.a.x - origin.x, seg.a.y - origin.y);
    const double pb = PseudoAngle(seg.b.x - origin.x, seg.b.y - origin.y);
    const double lo = side > 0 ? pa : pb;
    double width = (side > 0 ? pb : pa) - lo;
    if (width < 0.0) width += 4.0;
    if (!(width < 2.0)) continue;  // refused below (always_): no entries
    const double k0 = std::floor((lo - kFanMargin) * per_unit);
    const double k1 = std::floor((lo + width + kFanMargin) * per_unit);
    if (k1 - k0 < 1e6) span_bound += static_cast<size_t>(k1 - k0) + 1;
  }
  spans.reserve(span_bound);
  parts.reserve(4 * walls.size());
  lines_.resize(walls.size());
  for (size_t w = 0; w < walls.size(); ++w) {
    const Segment& seg = walls[w].segment;
    const auto id = static_cast<int32_t>(w);
    WallLine& line = lines_[w];
    line.a = seg.a;
    line.wx = seg.b.x - seg.a.x;
    line.wy = seg.b.y - seg.a.y;
    if (seg.a == seg.b) continue;  // a point crosses nothing
    const double dmin = DistanceToSegment(origin, seg);
    line.side = FilteredSign(line.wx, line.wy, seg.a, origin);
    if (!(dmin >= near_m_) || line.side == 0) {
      always_.push_back(id);
      continue;
    }
    // orient(origin, a, b) = orient(a, b, origin): > 0 means b is
    // counter-clockwise of a as seen from the origin.
    const double pa = PseudoAngle(seg.a.x - origin.x, seg.a.y - origin.y);
    const double pb = PseudoAngle(seg.b.x - origin.x, seg.b.y - origin.y);
    const double lo = line.side > 0 ? pa : pb;
    double width = (line.side > 0 ? pb : pa) - lo;
    if (width < 0.0) width += 4.0;
    if (!(width < 2.0 - 4.0 * kFanMargin)) {  // rounding of a (nearly) radial wall
      always_.push_back(id);
      continue;
    }
    const double shrunk = std::max(0.0, dmin * (1.0 - 1e-9) - 1e-9);
    const double d2 = shrunk * shrunk;
    // Distance along direction d (not normalised) from the origin to the
    // wall's line: r = |d| cross(a - origin, w) / cross(d, w).
    const Vec2 rel = seg.a - origin;
    const double num = rel.x * line.wy - rel.y * line.wx;
    const double wlen = std::hypot(line.wx, line.wy);
    const double h = std::fabs(num) / wlen;  // distance to the line
    // Bounds over bin k, between the edges k / per_unit and (k + 1) / per_unit.
    const auto range_bounds = [&](int64_t k, double& lo2, double& hi2) {
      const Edge e0 = edge(k);
      const Edge e1 = edge(k + 1);
      const Vec2 d0 = e0.d;
      const Vec2 d1 = e1.d;
      const double c0 = d0.x * line.wy - d0.y * line.wx;
      const double c1 = d1.x * line.wy - d1.y * line.wx;
      // A wall almost parallel to the bin's rays: no bounds (sign test only).
      if (!(std::fabs(c0) > 1e-8 * e0.norm * wlen) || !(std::fabs(c1) > 1e-8 * e1.norm * wlen)) {
        lo2 = d2;
        hi2 = std::numeric_limits<double>::infinity();
        return;
      }
      const double r0 = e0.norm * num / c0;
      const double r1 = e1.norm * num / c1;
      // r = h / cos(angle from the normal) is convex over the bin: the largest
      // value at an end, the smallest at an end or at the normal's direction.
      const Vec2 foot{-line.wy, line.wx};  // a normal; pointing to the line when
      const double toward = (rel.x * foot.x + rel.y * foot.y) >= 0.0 ? 1.0 : -1.0;
      const Vec2 n{toward * foot.x, toward * foot.y};
      const bool normal_inside = (d0.x * n.y - d0.y * n.x) >= 0.0 && (n.x * d1.y - n.y * d1.x) >= 0.0;
      double r_lo = normal_inside ? h : std::min(r0, r1);
      r_lo = std::max(r_lo, dmin);
      const double hi = std::max(r0, r1);
      const double lo_shrunk = std::max(0.0, r_lo * (1.0 - 1e-6) - 1e-9);
      const double hi_grown = hi * (1.0 + 1e-6) + 1e-9;
      lo2 = lo_shrunk * lo_shrunk;
      hi2 = hi_grown * hi_grown;
    };
    const auto k0 = static_cast<int64_t>(std::floor((lo - kFanMargin) * per_unit));
    const auto k1 = static_cast<int64_t>(std::floor((lo + width + kFanMargin) * per_unit));
    for (int64_t k = k0; k <= k1; ++k) {
      const double bin_lo = static_cast<double>(k) / per_unit;
      const double bin_hi = static_cast<double>(k + 1) / per_unit;
      const auto bin = static_cast<int32_t>(((k % bins_) + bins_) % bins_);
      const bool span = bin_lo >= lo + kFanMargin && bin_hi <= lo + width - kFanMargin;
      if (span) {
        double lo2 = 0.0;
        double hi2 = 0.0;
        range_bounds(k, lo2, hi2);
        spans.push_back({bin, lo2, hi2, id});
      } else {
        parts.push_back({bin, d2, std::numeric_limits<double>::infinity(), id});
      }
    }
  }
  // Entries in (bin, lo2, id) order: a counting sort by bin (stable), then
  // each bin's few entries sorted by (lo2, id). The order is total (a wall has
  // at most one entry per bin), so it is the one a full sort of the items gives.
  const auto build = [&](const std::vector<Item>& items, std::vector<int32_t>& start,
                         std::vector<Entry>& entries) {
    start.assign(static_cast<size_t>(bins_) + 1, 0);
    for (const Item& it : items) ++start[static_cast<size_t>(it.bin) + 1];
    for (int32_t b = 0; b < bins_; ++b) start[b + 1] += start[b];
    entries.resize(items.size());
    std::vector<int32_t> fill(start.begin(), start.end() - 1);
    for (const Item& it : items) {
      entries[static_cast<size_t>(fill[static_cast<size_t>(it.bin)]++)] = {it.lo2, it.hi2, it.id};
    }
    for (int32_t b = 0; b < bins_; ++b) {
      std::sort(entries.begin() + start[static_cast<size_t>(b)],
                entries.begin() + start[static_cast<size_t>(b) + 1],
                [](const Entry& x, const Entry& y) {
                  return x.lo2 != y.lo2 ? x.lo2 < y.lo2 : x.id < y.id;
                });
    }
  };
  build(spans, span_start_, span_);
  build(parts, part_start_, part_);
  // Endpoints of walls that can be crossed (a point wall never is). A wall in
  // always_ makes SameCrossings refuse, so its angles need not be reliable.
  endpoint_angles_.reserve(2 * walls.size());
  // An endpoint at the origin has no angle (PseudoAngle(0, 0) is 0/0): its wall
  // is in always_ already (width NaN above), so it needs none, and a NaN would
  // break the sort's ordering and the bin cast below (UB that clang's UBSan,
  // float-cast-overflow, reports in WallFan.MatchesBruteForce...DegenerateRays).
  const auto push_angle = [&](Vec2 p) {
    const double angle = PseudoAngle(p.x - origin.x, p.y - origin.y);
    if (!std::isnan(angle)) endpoint_angles_.push_back(angle);
  };
  for (const Wall& w : walls) {
    if (w.segment.a == w.segment.b) continue;
    push_angle(w.segment.a);
    push_angle(w.segment.b);
  }
  std::sort(endpoint_angles_.begin(), endpoint_angles_.end());
  // Bucket start per bin (the bin of an angle as in Cross): a look-up replaces
  // the binary search.
  endpoint_start_.assign(static_cast<size_t>(bins_) + 1, static_cast<int32_t>(endpoint_angles_.size()));
  for (size_t i = endpoint_angles_.size(); i-- > 0;) {
    const auto bin = static_cast<size_t>(
        std::clamp(static_cast<int32_t>(endpoint_angles_[i] * per_unit), 0, bins_ - 1));
    endpoint_start_[bin] = static_cast<int32_t>(i);  // ends at the bin's first
  }
  for (int32_t k = bins_ - 1; k >= 0; --k) {
    endpoint_start_[static_cast<size_t>(k)] =
        std::min(endpoint_start_[static_cast<size_t>(k)], endpoint_start_[static_cast<size_t>(k) + 1]);
  }
}

Crossings WallFan::Cross(Vec2 q) const {
  if (index_ == nullptr) return {};
  const double dx = q.x - origin_.x;
  const double dy = q.y - origin_.y;
  const double l2 = dx * dx + dy * dy;
  if (!(l2 >= near_m_ * near_m_)) return index_->Cross(origin_, q);  // also NaN
  const std::vector<Wall>& walls = index_->walls();
  const double per_unit = bins_ / 4.0;
  const auto bin = static_cast<size_t>(
      std::min(static_cast<int32_t>(PseudoAngle(dx, dy) * per_unit), bins_ - 1));
  const Segment ray{origin_, q};
  // At most one entry per wall in a bin, so hits need no de-duplication; they
  // are summed in ascending wall order like SumCrossings, from a bit set when
  // the building is small enough (no sort), else from a sorted list.
  HitBuffer hits(walls.size());
  for (int32_t k = span_start_[bin], end = span_start_[bin + 1]; k < end; ++k) {
    const Entry& e = span_[static_cast<size_t>(k)];
    if (e.lo2 > l2) break;
    if (e.hi2 < l2) {  // beyond the wall's line over the whole bin
      hits.Add(e.id);
      continue;
    }
    const WallLine& line = lines_[static_cast<size_t>(e.id)];
    const int s = FilteredSign(line.wx, line.wy, line.a, q);
    if (s == line.side) continue;  // q on the origin's side of the wall's line
    if (s == 0 && !SegmentsIntersect(ray, walls[static_cast<size_t>(e.id)].segment)) continue;
    hits.Add(e.id);
  }
  const RayFilter filter(ray);
  for (int32_t k = part_start_[bin], end = part_start_[bin + 1]; k < end; ++k) {
    const Entry& e = part_[static_cast<size_t>(k)];
    if (e.lo2 > l2) break;
    if (filter.Intersects(walls[static_cast<size_t>(e.id)].segment)) hits.Add(e.id);
  }
  for (int32_t id : always_) {
    if (filter.Intersects(walls[static_cast<size_t>(id)].segment)) hits.Add(id);
  }
  return hits.Sum(walls, index_->materials());
}

// ---- Reuse certificates ----------------------------------------------------------

double WallIndex::Clearance(Vec2 p, double max_m) const {
  if (!(max_m > 0.0) || !std::isfinite(p.x) || !std::isfinite(p.y)) return 0.0;
  double r = max_m;
  const auto visit = [&](int32_t w) {
    r = std::min(r, DistanceToSegment(p, walls_[static_cast<size_t>(w)].segment));
  };
  if (nx_ == 0) {
    for (size_t w = 0; w < walls_.size(); ++w) visit(static_cast<int32_t>(w));
  } else {
    // A wall entirely inside the bounds within max_m of p has its closest
    // point in a cell of the square p +- max_m (stored there, cells grown by
    // kMarginM; col/row are monotone, clamping included); the others are in
    // outside_walls_.
    for (int32_t w : outside_walls_) visit(w);
    const auto index_of = [&](double v, double lo, int32_t n) {
      const double c = std::floor((v - lo) / cell_size_m_);
      return static_cast<int32_t>(std::clamp(c, 0.0, static_cast<double>(n - 1)));
    };
    const int32_t i0 = index_of(p.x - max_m, bounds_.min.x, nx_);
    const int32_t i1 = index_of(p.x + max_m, bounds_.min.x, nx_);
    const int32_t j0 = index_of(p.y - max_m, bounds_.min.y, ny_);
    const int32_t j1 = index_of(p.y + max_m, bounds_.min.y, ny_);
    for (int32_t j = j0; j <= j1; ++j) {
      for (int32_t i = i0; i <= i1; ++i) {
        const auto cell = static_cast<size_t>(j) * static_cast<size_t>(nx_) + static_cast<size_t>(i);
        for (int32_t k = cell_start_[cell]; k < cell_start_[cell + 1]; ++k) visit(cell_walls_[k]);
      }
    }
  }
  // The computed distances are within ~1e-13 m of the exact ones (coordinates
  // of 1e2 m); the shrink is far beyond that.
  return std::max(0.0, r * (1.0 - 1e-9) - 1e-9);
}

bool WallFan::SameCrossings(Vec2 q0, Vec2 q1) const {
  double angle = std::numeric_limits<double>::quiet_NaN();
  return SameCrossings(q0, q1, &angle);
}

bool WallFan::SameCrossings(Vec2 q0, Vec2 q1, double* angle) const {
  const double known_p0 = *angle;
  *angle = std::numeric_limits<double>::quiet_NaN();
  if (index_ == nullptr) return true;  // Cross() is always empty
  if (q0 == q1) return true;
  if (!always_.empty()) return false;
  const double x1 = q1.x - origin_.x;
  const double y1 = q1.y - origin_.y;
  const double near2 = near_m_ * near_m_;
  // Both rays answered by the fan (and pseudo-angles accurate); also NaN.
  if (!(x1 * x1 + y1 * y1 >= near2)) return false;
  const double p1 = PseudoAngle(x1, y1);
  *angle = p1;  // handed out only for a point that passed the test above
  double p0 = known_p0;
  if (!(p0 == p0)) {
    // Unknown: computed as the previous call computed p1. A known p0 came from
    // such a call with this q0 as its q1, after the same near test passed.
    const double x0 = q0.x - origin_.x;
    const double y0 = q0.y - origin_.y;
    if (!(x0 * x0 + y0 * y0 >= near2)) return false;
    p0 = PseudoAngle(x0, y0);
  }
  double diff = p1 - p0;
  if (diff < 0.0) diff += 4.0;
  double lo = p0;
  double width = diff;
  if (diff > 2.0) {  // the shorter arc runs from q1 to q0
    lo = p1;
    width = 4.0 - diff;
  }
  if (!(width <= 1.0)) return false;  // keep the wedge well under pi
  const double a = lo - kFanMargin;
  const double b = lo + width + kFanMargin;
  // Whether an endpoint angle lies in [from, to], 0 <= from <= to <= 4. The
  // angles before endpoint_start_[bin(from)] are in earlier bins, so < from
  // (the bin is monotone in the angle); the few in from's bin below it are
  // skipped.
  const double per_unit = bins_ / 4.0;
  const auto n = endpoint_angles_.size();
  const auto any_in = [&](double from, double to) {
    const auto bin = static_cast<size_t>(std::clamp(static_cast<int32_t>(from * per_unit), 0, bins_ - 1));
    auto i = static_cast<size_t>(endpoint_start_[bin]);
    while (i < n && endpoint_angles_[i] < from) ++i;
    return i < n && endpoint_angles_[i] <= to;
  };
  bool endpoint_inside = false;
  if (a < 0.0) {
    endpoint_inside = any_in(0.0, b) || any_in(a + 4.0, 4.0);
  } else if (b >= 4.0) {
    endpoint_inside = any_in(a, 4.0) || any_in(0.0, b - 4.0);
  } else {
    endpoint_inside = any_in(a, b);
  }
  return !endpoint_inside;
}

// The chain's slow path (walls.h, WallFan::Chain): the plain answer, then the
// free gap around q1's angle p1 when one was handed out. With consecutive
// endpoint angles e_prev < p1 <= e_next (not wrapping past 0 or 4), the gap is
// [max(e_prev + 2 m, p1 - 0.49), min(e_next - 2 m, p1 + 0.49)], m = kFanMargin.
// Two angles p0, p1 in it make SameCrossings' wedge [lo - m, lo + width + m]
// (lo = min, width = |p1 - p0| <= 1 up to an ulp of 4) lie strictly between
// e_prev and e_next, so no endpoint is in it and the answer is true: the fast
// path answers exactly as the search would. A p1 within 2 m of an endpoint
// leaves an empty or p1-free gap, so the next call searches again.
bool WallFan::SameCrossingsAndGap(Vec2 q0, Vec2 q1, Chain* chain) const {
  const bool same = SameCrossings(q0, q1, &chain->angle);
  chain->gap_lo = 1.0;
  chain->gap_hi = 0.0;
  const double p1 = chain->angle;
  if (!(p1 == p1)) return same;  // no angle handed out: no gap either
  const double per_unit = bins_ / 4.0;
  const auto n = endpoint_angles_.size();
  const auto bin = static_cast<size_t>(std::clamp(static_cast<int32_t>(p1 * per_unit), 0, bins_ - 1));
  auto i = static_cast<size_t>(endpoint_start_[bin]);
  while (i < n && endpoint_angles_[i] < p1) ++i;
  if (i == 0 || i == n) return same;  // the gap wraps past 0 / 4: always search
  chain->gap_lo = std::max(endpoint_angles_[i - 1] + 2.0 * kFanMargin, p1 - 0.49);
  chain->gap_hi = std::min(endpoint_angles_[i] - 2.0 * kFanMargin, p1 + 0.49);
  return same;
}

}  // namespace peeploc
