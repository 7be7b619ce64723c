// WallIndex: the grid traversal must give exactly the brute-force answer.
#include "peeploc/core/walls.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>
#include <vector>

#include "peeploc/core/random.h"
#include "peeploc/core/units.h"

namespace peeploc {
namespace {

std::vector<Material> TestMaterials() {
  return {{"drywall", 3.0, 0.5, 0.02}, {"concrete", 12.0, 2.0, 0.10}, {"glass", 2.0, 0.2, 0.01}};
}

// A 60 m x 40 m building: outline, a grid of rooms on 4 m (= cell size) lines so
// that many walls lie exactly on grid lines, plus random diagonal walls.
std::vector<Wall> RandomBuilding(RandomStream& rng, int diagonal_walls) {
  std::vector<Wall> walls;
  const double w = 60.0;
  const double h = 40.0;
  walls.push_back({{{0, 0}, {w, 0}}, 1, true});
  walls.push_back({{{w, 0}, {w, h}}, 1, true});
  walls.push_back({{{w, h}, {0, h}}, 1, true});
  walls.push_back({{{0, h}, {0, 0}}, 1, true});
  for (double x = 8.0; x < w; x += 8.0) walls.push_back({{{x, 0}, {x, 16}}, 0, false});
  for (double x = 4.0; x < w; x += 8.0) walls.push_back({{{x, 24}, {x, h}}, 2, false});
  walls.push_back({{{0, 16}, {w, 16}}, 1, false});
  walls.push_back({{{0, 24}, {w, 24}}, 1, false});
  for (int i = 0; i < diagonal_walls; ++i) {
    const Vec2 a{rng.Uniform(0, w), rng.Uniform(0, h)};
    const double len = rng.Uniform(0.5, 10.0);
    const double ang = rng.Uniform(0, 2 * kPi);
    walls.push_back({{a, {a.x + len * std::cos(ang), a.y + len * std::sin(ang)}},
                     static_cast<int32_t>(rng.UniformInt(3)), false});
  }
  return walls;
}

void ExpectSame(const WallIndex& index, Vec2 p, Vec2 q) {
  const Crossings grid = index.Cross(p, q);
  const Crossings brute = index.CrossBruteForce(p, q);
  ASSERT_EQ(grid.count, brute.count) << "ray (" << p.x << "," << p.y << ")-(" << q.x << "," << q.y << ")";
  EXPECT_EQ(index.CountCrossings(p, q), brute.count);
  // Sums are taken in a different order: equal up to rounding.
  EXPECT_NEAR(grid.attenuation_db, brute.attenuation_db, 1e-9);
  EXPECT_NEAR(grid.excess_delay_ns, brute.excess_delay_ns, 1e-9);
  EXPECT_NEAR(grid.multipath_excess, brute.multipath_excess, 1e-12);
}

class WallIndexTest : public ::testing::Test {
 protected:
  WallIndexTest()
      : rng_(7, EntityKind::kWorld, 0, Purpose::kBuilding),
        index_(RandomBuilding(rng_, 400), TestMaterials(), {{0, 0}, {60, 40}}, 4.0) {}
  RandomStream rng_;
  WallIndex index_;
};

TEST_F(WallIndexTest, RandomRaysMatchBruteForce) {
  RandomStream rng(11, EntityKind::kWorld, 0, Purpose::kTestPoint);
  int crossed = 0;
  for (int i = 0; i < 5000; ++i) {
    const Vec2 p{rng.Uniform(0, 60), rng.Uniform(0, 40)};
    const Vec2 q{rng.Uniform(0, 60), rng.Uniform(0, 40)};
    ExpectSame(index_, p, q);
    crossed += index_.CountCrossings(p, q) > 0;
  }
  EXPECT_GT(crossed, 4000);  // the building is dense: the test exercises hits
}

TEST_F(WallIndexTest, RaysOnGridLinesAndCellBoundaries) {
  RandomStream rng(12, EntityKind::kWorld, 0, Purpose::kTestPoint);
  for (int i = 0; i < 3000; ++i) {
    // Endpoints on 4 m / 2 m lattice points: starting and ending on cell
    // boundaries and grid vertices, running along grid lines (and along the
    // walls that lie on them), and through wall endpoints.
    const Vec2 p{2.0 * static_cast<double>(rng.UniformInt(31)), 2.0 * static_cast<double>(rng.UniformInt(21))};
    Vec2 q{2.0 * static_cast<double>(rng.UniformInt(31)), 2.0 * static_cast<double>(rng.UniformInt(21))};
    if (i % 3 == 0) q.y = p.y;  // horizontal, on a grid line half of the time
    if (i % 3 == 1) q.x = p.x;  // vertical
    ExpectSame(index_, p, q);
  }
}

TEST_F(WallIndexTest, ZeroLengthRayCrossesNothing) {
  EXPECT_EQ(index_.Cross({8, 8}, {8, 8}).count, 0);  // on a wall
  EXPECT_EQ(index_.CountCrossings({3, 3}, {3, 3}), 0);
  ExpectSame(index_, {8, 8}, {8, 8});
}

TEST_F(WallIndexTest, PointsOutsideBoundsMatchBruteForce) {
  RandomStream rng(13, EntityKind::kWorld, 0, Purpose::kTestPoint);
  for (int i = 0; i < 3000; ++i) {
    const Vec2 p{rng.Uniform(-30, 90), rng.Uniform(-20, 60)};
    const Vec2 q{rng.Uniform(-30, 90), rng.Uniform(-20, 60)};
    ExpectSame(index_, p, q);
  }
  // Entirely outside, passing the outline's extension.
  ExpectSame(index_, {-5, -5}, {-5, 50});
  ExpectSame(index_, {-1, 20}, {61, 20});
}

TEST(WallIndex, WallsOutsideBoundsStillFound) {
  // Bounds cover only part of the walls: walls outside must still be counted.
  std::vector<Wall> walls = {{{{5, -10}, {5, 10}}, 0, false}, {{{30, 0}, {30, 5}}, 1, false},
                             {{{-3, -3}, {-3, 3}}, 0, false}};
  const WallIndex index(walls, TestMaterials(), {{0, 0}, {10, 10}}, 2.0);
  EXPECT_EQ(index.Cross({0, 1}, {40, 1}).count, 2);
  EXPECT_EQ(index.Cross({4, -5}, {6, -5}).count, 1);
  EXPECT_EQ(index.Cross({-5, 0}, {0, 0}).count, 1);
  const Crossings c = index.Cross({0, 1}, {40, 1});
  EXPECT_DOUBLE_EQ(c.attenuation_db, 3.0 + 12.0);
  EXPECT_DOUBLE_EQ(c.excess_delay_ns, 0.5 + 2.0);
  EXPECT_DOUBLE_EQ(c.multipath_excess, 0.02 + 0.10);
}

TEST(WallIndex, ClosedRoomCountsEachWallOnce) {
  // A 4 m room spanning 4 cells of 2 m: a wall stored in several cells must be
  // counted once.
  std::vector<Wall> walls = {{{{2, 2}, {6, 2}}, 1, false}, {{{6, 2}, {6, 6}}, 1, false},
                             {{{6, 6}, {2, 6}}, 1, false}, {{{2, 6}, {2, 2}}, 1, false}};
  const WallIndex index(walls, TestMaterials(), {{0, 0}, {10, 10}}, 2.0);
  EXPECT_EQ(index.Cross({4, 4}, {9, 4}).count, 1);
  EXPECT_EQ(index.Cross({0, 4}, {9, 4}).count, 2);
  EXPECT_EQ(index.Cross({4, 4}, {5, 5}).count, 0);
  // Through the corner (6,6): both walls meeting there are touched.
  EXPECT_EQ(index.Cross({4, 4}, {8, 8}).count, 2);
  // Along the wall y = 2 (collinear): the collinear wall does not count, the
  // two perpendicular walls it passes through the ends of do.
  EXPECT_EQ(index.Cross({0, 2}, {9, 2}).count, 2);
  EXPECT_DOUBLE_EQ(index.Cross({0, 4}, {9, 4}).attenuation_db, 24.0);
}

TEST(WallIndex, DefaultConstructedIsEmpty) {
  const WallIndex index;
  EXPECT_EQ(index.Cross({0, 0}, {1, 1}).count, 0);
}

TEST(WallIndex, CellSizeDoesNotChangeAnswers) {
  RandomStream build(21, EntityKind::kWorld, 0, Purpose::kBuilding);
  const std::vector<Wall> walls = RandomBuilding(build, 200);
  const WallIndex coarse(walls, TestMaterials(), {{0, 0}, {60, 40}}, 17.0);
  const WallIndex fine(walls, TestMaterials(), {{0, 0}, {60, 40}}, 0.5);
  RandomStream rng(22, EntityKind::kWorld, 0, Purpose::kTestPoint);
  for (int i = 0; i < 1000; ++i) {
    const Vec2 p{rng.Uniform(0, 60), rng.Uniform(0, 40)};
    const Vec2 q{rng.Uniform(0, 60), rng.Uniform(0, 40)};
    ASSERT_EQ(coarse.CountCrossings(p, q), fine.CountCrossings(p, q));
    ExpectSame(fine, p, q);
  }
}

// ---- WallFan: the per-origin angular index must be WallIndex::Cross exactly ----

// Bit-identical: same count and the same sums (both add the crossed walls'
// materials in ascending wall order).
void ExpectIdentical(const Crossings& a, const Crossings& b, Vec2 o, Vec2 q) {
  ASSERT_EQ(a.count, b.count) << "ray (" << o.x << "," << o.y << ")-(" << q.x << "," << q.y << ")";
  EXPECT_EQ(a.attenuation_db, b.attenuation_db);
  EXPECT_EQ(a.excess_delay_ns, b.excess_delay_ns);
  EXPECT_EQ(a.multipath_excess, b.multipath_excess);
}

// Rays from each origin to random points, to points exactly on walls, to wall
// endpoints (junctions), to points on the 1 m lattice (on the axis-aligned
// walls), and to points within 2 cm of the origin (the delegated case); origins
// in rooms, on a wall, at a wall endpoint, at the outline's corner and outside.
TEST(WallFan, MatchesBruteForceExactlyIncludingDegenerateRays) {
  RandomStream build(31, EntityKind::kWorld, 0, Purpose::kBuilding);
  std::vector<Wall> walls = RandomBuilding(build, 300);
  walls.push_back({{{30, 30}, {30, 30}}, 0, false});  // a zero-length wall
  const WallIndex index(walls, TestMaterials(), {{0, 0}, {60, 40}}, 4.0);
  std::vector<Vec2> origins = {{10, 10}, {8, 8}, {8, 5}, {0, 0}, {4, 24}, {32, 20}, {-5, -5}, {70, 20}};
  origins.push_back(walls[40].segment.a);
  origins.push_back(0.5 * (walls[41].segment.a + walls[41].segment.b));
  RandomStream rng(32, EntityKind::kWorld, 0, Purpose::kTestPoint);
  for (int i = 0; i < 6; ++i) origins.push_back({rng.Uniform(0, 60), rng.Uniform(0, 40)});
  int64_t hits = 0;
  for (const Vec2 o : origins) {
    const WallFan fan(index, o);
    EXPECT_GT(fan.entries(), 0u);
    for (int k = 0; k < 4000; ++k) {
      Vec2 q;
      const Wall& w = walls[rng.UniformInt(walls.size())];
      switch (k % 5) {
        case 0: q = {rng.Uniform(-10, 70), rng.Uniform(-10, 50)}; break;
        case 1: q = {std::round(rng.Uniform(0, 60)), std::round(rng.Uniform(0, 40))}; break;
        case 2: q = w.segment.a + rng.Uniform() * (w.segment.b - w.segment.a); break;
        case 3: q = rng.Bernoulli(0.5) ? w.segment.a : w.segment.b; break;
        default: q = {o.x + rng.Uniform(-0.02, 0.02), o.y + rng.Uniform(-0.02, 0.02)}; break;
      }
      const Crossings fast = fan.Cross(q);
      const Crossings brute = o == q ? Crossings{} : index.CrossBruteForce(o, q);
      ExpectIdentical(fast, brute, o, q);
      ExpectIdentical(index.Cross(o, q), brute, o, q);
      hits += fast.count;
    }
  }
  EXPECT_GT(hits, 100000);  // dense building: the rays do cross walls
}

TEST(WallFan, BinCountDoesNotChangeAnswers) {
  RandomStream build(33, EntityKind::kWorld, 0, Purpose::kBuilding);
  const WallIndex index(RandomBuilding(build, 100), TestMaterials(), {{0, 0}, {60, 40}}, 4.0);
  const Vec2 o{21.5, 11.25};
  const WallFan coarse(index, o, 8);
  const WallFan fine(index, o, 4096);
  EXPECT_LT(coarse.entries(), fine.entries());
  RandomStream rng(34, EntityKind::kWorld, 0, Purpose::kTestPoint);
  for (int i = 0; i < 5000; ++i) {
    const Vec2 q{rng.Uniform(0, 60), rng.Uniform(0, 40)};
    ExpectIdentical(coarse.Cross(q), fine.Cross(q), o, q);
  }
}

TEST(WallFan, DefaultConstructedIsEmpty) {
  const WallFan fan;
  EXPECT_EQ(fan.Cross({1, 1}).count, 0);
}

// ---- Reuse certificates: Clearance and SameCrossings ----------------------------

double BruteDistanceToWalls(const std::vector<Wall>& walls, Vec2 p) {
  double best = std::numeric_limits<double>::infinity();
  for (const Wall& w : walls) {
    const Vec2 d = w.segment.b - w.segment.a;
    const double len2 = Dot(d, d);
    const double t = len2 > 0.0 ? std::clamp(Dot(p - w.segment.a, d) / len2, 0.0, 1.0) : 0.0;
    best = std::min(best, Distance(p, w.segment.a + t * d));
  }
  return best;
}

// A lower bound on the distance to every wall (inside and outside the bounds),
// capped, and tight to far better than a micrometre.
TEST(WallIndex, ClearanceIsATightLowerBoundOnTheDistanceToWalls) {
  RandomStream build(41, EntityKind::kWorld, 0, Purpose::kBuilding);
  std::vector<Wall> walls = RandomBuilding(build, 150);
  walls.push_back({{{-20, -5}, {-2, 45}}, 0, false});  // outside the bounds
  walls.push_back({{{55, 38}, {75, 45}}, 1, false});   // crossing the bounds
  const WallIndex index(walls, TestMaterials(), {{0, 0}, {60, 40}}, 4.0);
  RandomStream rng(42, EntityKind::kWorld, 0, Purpose::kTestPoint);
  int64_t capped = 0;
  int64_t zero = 0;
  for (int k = 0; k < 20000; ++k) {
    Vec2 p{rng.Uniform(-10, 70), rng.Uniform(-10, 50)};
    if (k % 4 == 1) {  // on a wall
      const Wall& w = walls[rng.UniformInt(walls.size())];
      p = w.segment.a + rng.Uniform() * (w.segment.b - w.segment.a);
    }
    const double max_m = k % 3 == 0 ? 0.5 : 2.0;
    const double r = index.Clearance(p, max_m);
    const double brute = BruteDistanceToWalls(walls, p);
    ASSERT_LE(r, max_m);
    ASSERT_LE(r, brute) << p.x << "," << p.y;
    ASSERT_GE(r, std::min(brute, max_m) - 1e-6) << p.x << "," << p.y;
    capped += r > max_m * 0.99;
    zero += r == 0.0;
  }
  EXPECT_GT(capped, 1000);  // open space: the cap matters
  EXPECT_GT(zero, 4000);    // points on walls: no disk
  EXPECT_EQ(index.Clearance({10, 10}, 0.0), 0.0);
}

// Whenever the certificate holds (q1 in q0's clearance disk and
// SameCrossings), the crossings are bit-identical; it must hold often on
// short steps, and the wedge test must matter (steps inside one wall-free
// disk that do change the crossings, by sweeping past a wall endpoint).
TEST(WallFan, SameCrossingsCertifiesOnlyUnchangedCrossings) {
  RandomStream build(43, EntityKind::kWorld, 0, Purpose::kBuilding);
  const std::vector<Wall> walls = RandomBuilding(build, 120);
  const WallIndex index(walls, TestMaterials(), {{0, 0}, {60, 40}}, 4.0);
  RandomStream rng(44, EntityKind::kWorld, 0, Purpose::kTestPoint);
  int64_t certified = 0;
  int64_t changed_in_disk = 0;
  const double steps_m[] = {0.001, 0.006, 0.05, 0.3, 1.5};
  for (int o = 0; o < 8; ++o) {
    const Vec2 origin{rng.Uniform(1, 59), rng.Uniform(1, 39)};
    const WallFan fan(index, origin);
    for (int k = 0; k < 5000; ++k) {
      const Vec2 q0{rng.Uniform(-5, 65), rng.Uniform(-5, 45)};
      const double step = steps_m[k % 5];
      const double angle = rng.Uniform(0, 2 * kPi);
      Vec2 q1{q0.x + step * std::cos(angle), q0.y + step * std::sin(angle)};
      if (k % 7 == 3) {  // sweep towards a wall endpoint
        const Wall& w = walls[rng.UniformInt(walls.size())];
        q1 = q0 + (step / std::max(1e-9, Distance(q0, w.segment.a))) * (w.segment.a - q0);
      }
      const double r = index.Clearance(q0, 2.0);
      if (!(Dot(q1 - q0, q1 - q0) <= r * r)) continue;  // the caller's part
      const Crossings c0 = fan.Cross(q0);
      const Crossings c1 = fan.Cross(q1);
      const bool same = c0.count == c1.count && c0.attenuation_db == c1.attenuation_db &&
                        c0.excess_delay_ns == c1.excess_delay_ns &&
                        c0.multipath_excess == c1.multipath_excess;
      changed_in_disk += !same;
      if (fan.SameCrossings(q0, q1)) {
        ++certified;
        ExpectIdentical(c1, c0, origin, q1);
        EXPECT_TRUE(fan.SameCrossings(q1, q0));  // symmetric
      }
    }
  }
  EXPECT_GT(certified, 10000);
  EXPECT_GT(changed_in_disk, 20);
  // A wall through (next to) the origin: never certified, except q0 == q1.
  const WallFan on_wall(index, 0.5 * (walls[41].segment.a + walls[41].segment.b));
  EXPECT_FALSE(on_wall.SameCrossings({30.0, 20.0}, {30.001, 20.0}));
  EXPECT_TRUE(on_wall.SameCrossings({30.0, 20.0}, {30.0, 20.0}));
  EXPECT_TRUE(WallFan().SameCrossings({1, 1}, {2, 2}));  // empty: always no walls
}

// WallFan::Chain's free gap (walls.h) is a shortcut, never a different
// answer: along random walks from several origins, every chained answer and
// every handed-on angle must be the plain SameCrossings' (a fresh, NaN angle),
// bit for bit. Every fifth step lands exactly on a wall endpoint, so q1's angle
// equals an endpoint angle: a gap that reached an endpoint (no margin) would
// answer true there where the search finds the endpoint in the wedge. The gap
// must also carry most steps (the point of it).
TEST(WallFan, ChainGapAnswersAsTheSearch) {
  RandomStream build(45, EntityKind::kWorld, 0, Purpose::kBuilding);
  const std::vector<Wall> walls = RandomBuilding(build, 40);
  const WallIndex index(walls, TestMaterials(), {{0, 0}, {60, 40}}, 4.0);
  RandomStream rng(46, EntityKind::kWorld, 0, Purpose::kTestPoint);
  int64_t in_gap = 0;       // steps that started with q0's angle in the gap
  int64_t on_endpoint = 0;  // endpoint steps that started in a gap
  int64_t steps = 0;
  for (int o = 0; o < 6; ++o) {
    const WallFan fan(index, {rng.Uniform(1, 59), rng.Uniform(1, 39)});
    WallFan::Chain chain;
    Vec2 q0{rng.Uniform(0, 60), rng.Uniform(0, 40)};
    for (int k = 0; k < 3000; ++k) {
      const double len = std::exp(rng.Uniform(std::log(1e-3), std::log(0.6)));
      const double dir = rng.Uniform(0, 2 * kPi);
      Vec2 q1{q0.x + len * std::cos(dir), q0.y + len * std::sin(dir)};
      const bool endpoint = k % 5 == 4;
      if (endpoint) {
        const Wall& w = walls[rng.UniformInt(walls.size())];
        q1 = k % 10 == 4 ? w.segment.a : w.segment.b;
      }
      const bool started_in_gap = chain.angle >= chain.gap_lo && chain.angle <= chain.gap_hi;
      in_gap += started_in_gap;
      on_endpoint += started_in_gap && endpoint;
      double fresh = std::numeric_limits<double>::quiet_NaN();
      const bool plain = fan.SameCrossings(q0, q1, &fresh);
      ASSERT_EQ(fan.SameCrossings(q0, q1, &chain), plain) << o << " " << k;
      ASSERT_EQ(std::bit_cast<uint64_t>(chain.angle), std::bit_cast<uint64_t>(fresh)) << o << " " << k;
      ++steps;
      // A long jump now and then, so walks visit the whole building.
      q0 = k % 200 == 199 ? Vec2{rng.Uniform(0, 60), rng.Uniform(0, 40)} : q1;
      if (k % 200 == 199) chain.angle = std::numeric_limits<double>::quiet_NaN();
    }
  }
  EXPECT_GT(in_gap, steps / 2);
  EXPECT_GT(on_endpoint, 100);
}

}  // namespace
}  // namespace peeploc
