// Walls, materials and the spatial index that counts the walls a ray crosses.
//
// The radio model (sim/radio.h) needs, for every simulated frame, the walls
// between the phone and the AP and their materials (paper Section 1, Fig. 3:
// NLOS paths are attenuated and delayed). A building has hundreds of walls and a
// simulation millions of frames, so crossing counts come from a uniform grid
// (cell size about a room) walked with a DDA traversal: the cost grows with the
// number of cells the ray visits, not with the number of walls.
#pragma once

#include <cstdint>
#include <limits>
#include <span>
#include <string>
#include <vector>

#include "peeploc/core/geometry.h"

namespace peeploc {

// A wall material: its effect on a frame that crosses it once.
struct Material {
  std::string name;
  double attenuation_db = 0.0;   // extra path loss per crossing
  double excess_delay_ns = 0.0;  // extra group delay per crossing (see docs/parameters.md)
  double multipath_excess = 0.0; // fractional excess path length per crossing (NLOS model)
};

struct Wall {
  Segment segment;
  int32_t material = 0;  // index into the building's material table
  bool exterior = false; // part of the outline
};

// What a ray from p to q crosses.
struct Crossings {
  int32_t count = 0;             // walls crossed
  double attenuation_db = 0.0;   // sum of material attenuation
  double excess_delay_ns = 0.0;  // sum of material excess delay
  double multipath_excess = 0.0; // sum of per-material multipath fractions
};

// Uniform-grid index over walls. Immutable after construction; thread-safe for
// concurrent queries. Query cost: O(cells visited + walls in them).
class WallIndex {
 public:
  WallIndex() = default;
  // `bounds` should cover every wall and every queried point (points outside are
  // clamped to the grid; walls outside the bounds are still found).
  WallIndex(std::vector<Wall> walls, std::vector<Material> materials, Rect bounds,
            double cell_size_m = 4.0);

  // Walls crossed by the segment p-q, each counted once.
  Crossings Cross(Vec2 p, Vec2 q) const;
  // Same, but only the count (cheaper: no material lookups).
  int32_t CountCrossings(Vec2 p, Vec2 q) const;
  // Reference implementation: tests every wall (used by tests and benchmarks).
  Crossings CrossBruteForce(Vec2 p, Vec2 q) const;

  const std::vector<Wall>& walls() const { return walls_; }
  const std::vector<Material>& materials() const { return materials_; }

  // A radius r in [0, max_m] such that no wall comes within r of p: every
  // segment between two points of the closed disk (p, r) is then wall-free.
  // A lower bound (shrunk far beyond rounding), 0 when p is on or next to a
  // wall. Looks only at the grid cells within max_m of p (plus the walls
  // outside the bounds), so keep max_m about a cell.
  double Clearance(Vec2 p, double max_m) const;

 private:
  template <typename Visit>
  void ForEachCandidate(Vec2 p, Vec2 q, Visit&& visit) const;

  std::vector<Wall> walls_;
  std::vector<Material> materials_;
  Rect bounds_{};
  double cell_size_m_ = 4.0;
  int32_t nx_ = 0;
  int32_t ny_ = 0;
  std::vector<int32_t> cell_start_;  // CSR layout: cell c holds cell_walls_[cell_start_[c] .. cell_start_[c+1])
  std::vector<int32_t> cell_walls_;
  std::vector<int32_t> outside_walls_;  // walls not entirely inside bounds_, tested when a query leaves them
};

// The walls as seen from one fixed point (an AP): an angular index for rays
// that all start at `origin`. Cross(q) == index.Cross(origin, q) exactly (same
// predicate, same count, bit-identical sums: every query sums the materials of
// the crossed walls in ascending wall order), typically several times faster:
// a ray only tests the walls whose angular extent, seen from the origin, covers
// the ray's direction and that are no farther than the ray's end. Most of those
// span the ray's whole angular bin, so their two endpoints are provably on
// opposite sides of the ray and one orientation sign (the ray's end against the
// wall's line) decides the crossing; only walls with an endpoint in the bin get
// the full SegmentsIntersect test. See walls.cc for the rounding argument.
// Immutable after construction; thread-safe for concurrent queries. `index`
// must outlive the fan (rays too close to the origin are delegated to it).
class WallFan {
 public:
  WallFan() = default;
  // bins = 0: chosen from the number of walls.
  WallFan(const WallIndex& index, Vec2 origin, int32_t bins = 0);

  Crossings Cross(Vec2 q) const;
  // True only if Cross(q1) == Cross(q0) exactly (the same walls, so the same
  // sums), PROVIDED the closed segment q0-q1 meets no wall (the caller's part,
  // e.g. both points in one WallIndex::Clearance disk). The fan's part: no
  // wall passes near the origin and no wall endpoint lies in the wedge, seen
  // from the origin, between the directions of q0 and q1 (a sorted list of
  // endpoint pseudo-angles, widened by a margin far beyond rounding). Then no
  // endpoint is in the triangle (origin, q0, q1) and no wall meets its edge
  // q0-q1, so a wall meets the triangle either not at all or in a chord from
  // side (origin, q0) to side (origin, q1), which every ray origin -> q(t) on
  // the way crosses: the crossed set does not change (walls.cc).
  bool SameCrossings(Vec2 q0, Vec2 q1) const;
  // The same answer, for chains of calls q0 -> q1 -> q2 ...: *angle holds q0's
  // pseudo-angle seen from the origin as the previous call left it, or NaN if
  // unknown; on return q1's, or NaN. A known angle is the one this function
  // would compute (the same expression of the same point), so passing it back
  // with q1 as the next q0 saves one of the two pseudo-angles exactly.
  bool SameCrossings(Vec2 q0, Vec2 q1, double* angle) const;
  // The state of such a chain with its free gap (docs/benchmarks.md "Round 5"):
  // `angle` as above (NaN: unknown) and an interval [gap_lo, gap_hi] of
  // pseudo-angles, under 1 wide, that lies between two consecutive endpoint
  // angles with twice the margin to spare on each side. While q0's and q1's
  // angles are both in it, no endpoint lies in the wedge between them, so the
  // answer is true without the search: one pseudo-angle and two compares.
  // The gap is meaningful only while `angle` is in it (a fresh Chain: NaN).
  struct Chain {
    double angle = std::numeric_limits<double>::quiet_NaN();
    double gap_lo = 1.0;  // empty until a search sets it
    double gap_hi = 0.0;
  };
  // SameCrossings(q0, q1, &chain->angle) exactly (the same answer, the same
  // angle handed on), with the gap kept in *chain. Inline: the fast path runs
  // for most frames and beacons of a walk (sim/src/protocol.cc).
  bool SameCrossings(Vec2 q0, Vec2 q1, Chain* chain) const {
    const double p0 = chain->angle;
    if (p0 >= chain->gap_lo && p0 <= chain->gap_hi) [[likely]] {  // false for NaN
      // A gap is set only when index_ is non-null and always_ empty, and
      // p0 passed the near test: SameCrossings' early answers do not apply.
      const double x1 = q1.x - origin_.x;
      const double y1 = q1.y - origin_.y;
      if (x1 * x1 + y1 * y1 >= near_m_ * near_m_) {
        const double p1 = PseudoAngleOf(x1, y1);
        if (p1 >= chain->gap_lo && p1 <= chain->gap_hi) {
          chain->angle = p1;
          return true;
        }
      }
    }
    return SameCrossingsAndGap(q0, q1, chain);
  }
  Vec2 origin() const { return origin_; }
  // The fan's pseudo-angle of a direction (x, y) != 0, in [0, 4): y / (x + y)
  // in the first quadrant, one unit per quadrant, monotone in the angle (a
  // division-only stand-in for atan2, walls.cc).
  static double PseudoAngleOf(double x, double y) {
    if (y >= 0.0) return x >= 0.0 ? y / (x + y) : 1.0 - x / (y - x);
    return x < 0.0 ? 2.0 - y / (-x - y) : 3.0 + x / (x - y);
  }
  // Index entries over all bins (for benchmarks and memory accounting).
  size_t entries() const { return span_.size() + part_.size(); }

 private:
  // SameCrossings(q0, q1, &chain->angle), then chain's gap around q1's angle.
  bool SameCrossingsAndGap(Vec2 q0, Vec2 q1, Chain* chain) const;
  struct WallLine {  // per-wall constants, seen from the origin
    Vec2 a;          // wall.segment.a
    double wx = 0.0, wy = 0.0;  // wall.segment.b - a
    int32_t side = 0;           // exact sign of orient(a, b, origin): +1 or -1
  };
  const WallIndex* index_ = nullptr;
  Vec2 origin_{};
  double near_m_ = 0.0;  // rays shorter than this go to the grid index
  int32_t bins_ = 0;
  std::vector<WallLine> lines_;          // by wall id
  std::vector<int32_t> always_;          // walls tested by every query (touching the origin's neighbourhood)
  std::vector<double> endpoint_angles_;  // pseudo-angles of all wall endpoints, ascending (SameCrossings)
  std::vector<int32_t> endpoint_start_;  // per bin: first endpoint_angles_ index in a bin >= it
  // Per bin (CSR), sorted by lo2, so a query stops at the first wall beyond
  // its end. Span entries: over the bin the ray meets the wall's line at a
  // distance r in [sqrt(lo2), sqrt(hi2)] (bounds widened far beyond rounding),
  // so a ray of squared length l2 > hi2 crosses it and one with l2 < lo2 does
  // not; only in between is the orientation sign evaluated. Part entries: lo2
  // bounds the squared distance to the wall, hi2 is unused.
  struct Entry {
    double lo2 = 0.0;
    double hi2 = 0.0;
    int32_t id = 0;
  };
  std::vector<int32_t> span_start_;  // walls covering the whole bin
  std::vector<Entry> span_;
  std::vector<int32_t> part_start_;  // walls with an endpoint in the bin
  std::vector<Entry> part_;
};

// Material sums of the walls `ids` (sorted in place, ascending) in that order:
// the one summation every query path uses, so their sums are bit-identical.
Crossings SumCrossings(const std::vector<Wall>& walls, const std::vector<Material>& materials,
                       int32_t* ids, size_t count);

}  // namespace peeploc
