// RayCaster: analytic distances against walls, circles, rotated boxes and polygons; pattern
// reflectance at the hit point; castAll ordering; range limits and boundary conventions.
#include "view_graph_nav/sim/ray_caster.h"

#include <cmath>
#include <vector>

#include <gtest/gtest.h>

namespace vgn {
namespace {

constexpr double kTol = 1e-12;

Surface uniform(double r) {
  Surface s;
  s.reflectance = r;
  return s;
}

Surface stripes(double width, std::vector<double> values) {
  Surface s;
  s.stripe_width_m = width;
  s.stripes = std::move(values);
  return s;
}

// A 3 × 2 m arena (x in [−1.5, 1.5], y in [−1, 1]) whose wall has ten 1 m stripes 0.0, 0.1, …, 0.9,
// so that the stripe index reveals the arc length of the hit (perimeter 10 m).
Arena emptyArena() {
  Arena a;
  a.name = "test";
  a.width_m = 3.0;
  a.height_m = 2.0;
  a.wall_height_m = 0.3;
  a.wall = stripes(1.0, {0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9});
  return a;
}

TEST(RayCaster, WallFromTheCentreAlongTheAxes) {
  const RayCaster caster(emptyArena());
  RayHit hit;
  const Eigen::Vector2d o(0.0, 0.0);
  ASSERT_TRUE(caster.castFirst(o, 0.0, 10.0, &hit));
  EXPECT_NEAR(hit.distance_m, 1.5, kTol);
  EXPECT_EQ(hit.obstacle, -1);
  EXPECT_DOUBLE_EQ(hit.height_m, 0.3);
  ASSERT_TRUE(caster.castFirst(o, kPi / 2, 10.0, &hit));
  EXPECT_NEAR(hit.distance_m, 1.0, kTol);
  ASSERT_TRUE(caster.castFirst(o, kPi, 10.0, &hit));
  EXPECT_NEAR(hit.distance_m, 1.5, kTol);
  ASSERT_TRUE(caster.castFirst(o, -kPi / 2, 10.0, &hit));
  EXPECT_NEAR(hit.distance_m, 1.0, kTol);
}

TEST(RayCaster, WallAtObliqueAnglesMatchesTheSlabDistance) {
  const RayCaster caster(emptyArena());
  RayHit hit;
  // 30°: the right wall (x = 1.5) at 1.5 / cos 30° = 1.732 m, y = 0.866 < 1.
  ASSERT_TRUE(caster.castFirst({0.0, 0.0}, kPi / 6, 10.0, &hit));
  EXPECT_NEAR(hit.distance_m, 1.5 / std::cos(kPi / 6), 1e-12);
  // 60°: the top wall (y = 1) at 1 / sin 60°.
  ASSERT_TRUE(caster.castFirst({0.0, 0.0}, kPi / 3, 10.0, &hit));
  EXPECT_NEAR(hit.distance_m, 1.0 / std::sin(kPi / 3), 1e-12);
  // −135° from (0.5, 0): the bottom wall y = −1 after √2 m, where x = −0.5 is still inside.
  ASSERT_TRUE(caster.castFirst({0.5, 0.0}, -3 * kPi / 4, 10.0, &hit));
  EXPECT_NEAR(hit.distance_m, std::sqrt(2.0), 1e-12);
}

TEST(RayCaster, WallExactlyAtACorner) {
  const RayCaster caster(emptyArena());
  RayHit hit;
  const double diagonal = std::hypot(1.5, 1.0);
  for (const Eigen::Vector2d& corner : {Eigen::Vector2d(1.5, 1.0), Eigen::Vector2d(-1.5, 1.0),
                                       Eigen::Vector2d(-1.5, -1.0), Eigen::Vector2d(1.5, -1.0)}) {
    ASSERT_TRUE(caster.castFirst({0.0, 0.0}, std::atan2(corner.y(), corner.x()), 10.0, &hit));
    EXPECT_NEAR(hit.distance_m, diagonal, 1e-12) << corner.transpose();
    EXPECT_EQ(hit.obstacle, -1);
  }
  // In a square arena the corner ray is the diagonal: √2·(w/2).
  Arena square = emptyArena();
  square.width_m = square.height_m = 2.0;
  const RayCaster square_caster(square);
  ASSERT_TRUE(square_caster.castFirst({0.0, 0.0}, kPi / 4, 10.0, &hit));
  EXPECT_NEAR(hit.distance_m, std::sqrt(2.0), 1e-12);
}

TEST(RayCaster, WallPatternFollowsTheArcLengthFromTheLowerLeftCorner) {
  const RayCaster caster(emptyArena());
  RayHit hit;
  // Right wall at y = 0.25: arc = w + (y + h/2) = 3 + 1.25 → stripe 4.
  ASSERT_TRUE(caster.castFirst({0.0, 0.25}, 0.0, 10.0, &hit));
  EXPECT_DOUBLE_EQ(hit.reflectance, 0.4);
  // Top wall at x = 0.25: arc = w + h + (w/2 − x) = 5 + 1.25 → stripe 6.
  ASSERT_TRUE(caster.castFirst({0.25, 0.0}, kPi / 2, 10.0, &hit));
  EXPECT_DOUBLE_EQ(hit.reflectance, 0.6);
  // Left wall at y = −0.5: arc = 2w + h + (h/2 − y) = 8 + 1.5 → stripe 9.
  ASSERT_TRUE(caster.castFirst({0.0, -0.5}, kPi, 10.0, &hit));
  EXPECT_DOUBLE_EQ(hit.reflectance, 0.9);
  // Bottom wall at x = 0.7: arc = x + w/2 = 2.2 → stripe 2.
  ASSERT_TRUE(caster.castFirst({0.7, 0.0}, -kPi / 2, 10.0, &hit));
  EXPECT_DOUBLE_EQ(hit.reflectance, 0.2);
}

TEST(RayCaster, CircleStraightAhead) {
  Arena a = emptyArena();
  // Eight stripes of a quarter π·r each; stripe k spans the angles [kπ/4, (k+1)π/4) from +x.
  const double r = 0.2;
  a.obstacles.push_back(makeCircleObstacle({1.0, 0.0}, r, 0.12,
                                           stripes(r * kPi / 4, {0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7})));
  const RayCaster caster(a);
  RayHit hit;
  ASSERT_TRUE(caster.castFirst({0.0, 0.0}, 0.0, 10.0, &hit));
  EXPECT_NEAR(hit.distance_m, 0.8, kTol);
  EXPECT_EQ(hit.obstacle, 0);
  EXPECT_DOUBLE_EQ(hit.height_m, 0.12);
  // Off-centre by 0.1: entry at 1 − √(r² − 0.1²), at the angle 150° from the centre → stripe 3.
  ASSERT_TRUE(caster.castFirst({0.0, 0.1}, 0.0, 10.0, &hit));
  EXPECT_NEAR(hit.distance_m, 1.0 - std::sqrt(0.03), kTol);
  EXPECT_DOUBLE_EQ(hit.reflectance, 0.3);
  // From below at 60° the same circle is entered at the angle 240° (stripe 5) on a ray that passes
  // through the centre.
  const Eigen::Vector2d o =
      Eigen::Vector2d(1.0, 0.0) - 0.5 * Eigen::Vector2d(std::cos(kPi / 3), std::sin(kPi / 3));
  ASSERT_TRUE(caster.castFirst(o, kPi / 3, 10.0, &hit));
  EXPECT_NEAR(hit.distance_m, 0.3, 1e-12);
  EXPECT_DOUBLE_EQ(hit.reflectance, 0.5);
}

TEST(RayCaster, CircleTangentHitsAndNearMissMisses) {
  Arena a = emptyArena();
  a.obstacles.push_back(makeCircleObstacle({1.0, 0.5}, 0.5, 0.1, uniform(0.2)));
  const RayCaster caster(a);
  RayHit hit;
  // Exactly tangent: the ray y = 0 touches the circle at (1, 0).
  ASSERT_TRUE(caster.castFirst({0.0, 0.0}, 0.0, 10.0, &hit));
  EXPECT_EQ(hit.obstacle, 0);
  EXPECT_NEAR(hit.distance_m, 1.0, 1e-12);
  // 1 µm further down: the circle is missed and the wall at 1.5 is hit.
  ASSERT_TRUE(caster.castFirst({0.0, -1e-6}, 0.0, 10.0, &hit));
  EXPECT_EQ(hit.obstacle, -1);
  EXPECT_NEAR(hit.distance_m, 1.5, kTol);
  // Pointing away from the circle.
  ASSERT_TRUE(caster.castFirst({0.0, 0.5}, kPi, 10.0, &hit));
  EXPECT_EQ(hit.obstacle, -1);
  EXPECT_NEAR(hit.distance_m, 1.5, kTol);
}

TEST(RayCaster, OriginOnOrInsideAnOutline) {
  Arena a = emptyArena();
  a.obstacles.push_back(makeCircleObstacle({1.0, 0.0}, 0.2, 0.1, uniform(0.2)));
  const RayCaster caster(a);
  RayHit hit;
  // On the outline pointing in: hit at distance 0.
  ASSERT_TRUE(caster.castFirst({0.8, 0.0}, 0.0, 10.0, &hit));
  EXPECT_EQ(hit.obstacle, 0);
  EXPECT_NEAR(hit.distance_m, 0.0, 1e-12);
  // On the outline pointing away: the obstacle is ignored.
  ASSERT_TRUE(caster.castFirst({0.8, 0.0}, kPi, 10.0, &hit));
  EXPECT_EQ(hit.obstacle, -1);
  EXPECT_NEAR(hit.distance_m, 2.3, 1e-12);
  // Inside: the ray leaves the obstacle without reporting it (documented).
  ASSERT_TRUE(caster.castFirst({1.0, 0.0}, 0.0, 10.0, &hit));
  EXPECT_EQ(hit.obstacle, -1);
  EXPECT_NEAR(hit.distance_m, 0.5, 1e-12);
}

TEST(RayCaster, RotatedBox) {
  Arena a = emptyArena();
  // A 0.2 m square turned by 45° is a diamond |x − 1| + |y| <= 0.1·√2 with corners in the order
  // bottom, right, top, left (the first corner is the box frame's (−w/2, −h/2)).
  a.obstacles.push_back(
      makeBoxObstacle({1.0, 0.0}, {0.2, 0.2}, kPi / 4, 0.2, stripes(0.2, {0.1, 0.3, 0.5, 0.7})));
  const RayCaster caster(a);
  RayHit hit;
  const double half_diagonal = 0.1 * std::sqrt(2.0);
  // Straight at the left corner.
  ASSERT_TRUE(caster.castFirst({0.0, 0.0}, 0.0, 10.0, &hit));
  EXPECT_NEAR(hit.distance_m, 1.0 - half_diagonal, 1e-12);
  EXPECT_EQ(hit.obstacle, 0);
  // At y = 0.05 the ray enters the third edge (top → left) where |x − 1| = half_diagonal − 0.05;
  // the arc length is 2 edges (0.4) + the distance from the top corner, so it is stripe 2 (0.5).
  ASSERT_TRUE(caster.castFirst({0.0, 0.05}, 0.0, 10.0, &hit));
  EXPECT_NEAR(hit.distance_m, 1.0 - (half_diagonal - 0.05), 1e-12);
  EXPECT_DOUBLE_EQ(hit.reflectance, 0.5);
  // At y = −0.05 it enters the fourth edge (left → bottom): stripe 3.
  ASSERT_TRUE(caster.castFirst({0.0, -0.05}, 0.0, 10.0, &hit));
  EXPECT_NEAR(hit.distance_m, 1.0 - (half_diagonal - 0.05), 1e-12);
  EXPECT_DOUBLE_EQ(hit.reflectance, 0.7);
  // From above, straight down onto the top corner.
  ASSERT_TRUE(caster.castFirst({1.0, 0.9}, -kPi / 2, 10.0, &hit));
  EXPECT_NEAR(hit.distance_m, 0.9 - half_diagonal, 1e-12);
  // Just passing above the top corner misses.
  ASSERT_TRUE(caster.castFirst({0.0, half_diagonal + 1e-6}, 0.0, 10.0, &hit));
  EXPECT_EQ(hit.obstacle, -1);
}

TEST(RayCaster, PolygonGivenClockwise) {
  Arena a = emptyArena();
  // A pentagon given clockwise; stored counter-clockwise as (1,−.2) (1.3,−.2) (1.4,0) (1.3,.2) (1,.2).
  a.obstacles.push_back(makePolygonObstacle({{1.0, -0.2}, {1.0, 0.2}, {1.3, 0.2}, {1.4, 0.0}, {1.3, -0.2}},
                                            0.25, stripes(0.05, {0.2, 0.8})));
  const RayCaster caster(a);
  RayHit hit;
  // Ray at y = 0.1 enters the last edge (1, .2) → (1, −.2) at distance 1; arc = 0.3 + 2·√0.05 + 0.3 + 0.1.
  ASSERT_TRUE(caster.castFirst({0.0, 0.1}, 0.0, 10.0, &hit));
  EXPECT_NEAR(hit.distance_m, 1.0, kTol);
  EXPECT_DOUBLE_EQ(hit.height_m, 0.25);
  const double arc = 0.7 + 2.0 * std::sqrt(0.05);
  EXPECT_DOUBLE_EQ(hit.reflectance, a.obstacles[0].surface.reflectanceAt(arc));
  // From the right, the slanted edges: at y = 0.1 the edge (1.4, 0) → (1.3, .2) is at x = 1.35.
  ASSERT_TRUE(caster.castFirst({1.45, 0.1}, kPi, 10.0, &hit));
  EXPECT_NEAR(hit.distance_m, 0.1, 1e-12);
  // From below onto the bottom edge: the arc length is the distance from the first vertex, 0.17,
  // which is stripe 3 of width 0.05, cycling to index 1.
  ASSERT_TRUE(caster.castFirst({1.17, -0.9}, kPi / 2, 10.0, &hit));
  EXPECT_NEAR(hit.distance_m, 0.7, 1e-12);
  EXPECT_DOUBLE_EQ(hit.reflectance, 0.8);
}

TEST(RayCaster, CastAllListsEntriesByDistanceWithTheWallLast) {
  Arena a = emptyArena();
  a.obstacles.push_back(makeBoxObstacle({1.0, 0.0}, {0.2, 0.2}, 0.0, 0.25, uniform(0.7)));     // tall, far
  a.obstacles.push_back(makeCircleObstacle({-1.0, 0.0}, 0.1, 0.2, uniform(0.6)));              // behind
  a.obstacles.push_back(makeCircleObstacle({0.5, 0.0}, 0.1, 0.05, uniform(0.3)));              // low, near
  a.obstacles.push_back(makeCircleObstacle({0.7, 0.5}, 0.1, 0.05, uniform(0.3)));              // aside
  const RayCaster caster(a);
  std::vector<RayHit> hits(7);  // not empty: castAll must clear it
  caster.castAll({0.0, 0.0}, 0.0, &hits);
  ASSERT_EQ(hits.size(), 3u);
  EXPECT_EQ(hits[0].obstacle, 2);
  EXPECT_NEAR(hits[0].distance_m, 0.4, kTol);
  EXPECT_DOUBLE_EQ(hits[0].height_m, 0.05);
  EXPECT_EQ(hits[1].obstacle, 0);
  EXPECT_NEAR(hits[1].distance_m, 0.9, kTol);
  EXPECT_DOUBLE_EQ(hits[1].reflectance, 0.7);
  EXPECT_EQ(hits[2].obstacle, -1);
  EXPECT_NEAR(hits[2].distance_m, 1.5, kTol);

  // castFirst agrees with the first entry.
  RayHit first;
  ASSERT_TRUE(caster.castFirst({0.0, 0.0}, 0.0, 10.0, &first));
  EXPECT_EQ(first.obstacle, 2);

  // Inside the box: the box is not listed, the wall still is.
  caster.castAll({1.0, 0.0}, 0.0, &hits);
  ASSERT_EQ(hits.size(), 1u);
  EXPECT_EQ(hits[0].obstacle, -1);
  EXPECT_NEAR(hits[0].distance_m, 0.5, kTol);
}

TEST(RayCaster, CastAllMatchesCastFirstAroundTheCircle) {
  Arena a = emptyArena();
  a.obstacles.push_back(makeBoxObstacle({0.8, 0.3}, {0.3, 0.1}, 0.4, 0.2, uniform(0.7)));
  a.obstacles.push_back(makeCircleObstacle({-0.6, -0.4}, 0.15, 0.1, uniform(0.2)));
  a.obstacles.push_back(
      makePolygonObstacle({{0.0, 0.6}, {0.2, 0.7}, {0.1, 0.85}, {-0.1, 0.8}}, 0.3, uniform(0.5)));
  const RayCaster caster(a);
  std::vector<RayHit> hits;
  int obstacle_hits = 0;
  for (int k = 0; k < 720; ++k) {
    const double angle = k * kTwoPi / 720;
    caster.castAll({0.1, 0.0}, angle, &hits);
    ASSERT_FALSE(hits.empty());
    EXPECT_EQ(hits.back().obstacle, -1);
    for (std::size_t i = 1; i < hits.size(); ++i) EXPECT_LE(hits[i - 1].distance_m, hits[i].distance_m);
    RayHit first;
    ASSERT_TRUE(caster.castFirst({0.1, 0.0}, angle, 100.0, &first));
    EXPECT_EQ(first.obstacle, hits.front().obstacle);
    EXPECT_DOUBLE_EQ(first.distance_m, hits.front().distance_m);
    obstacle_hits += hits.size() > 1;
  }
  EXPECT_GT(obstacle_hits, 50);  // every obstacle subtends more than 10°
}

TEST(RayCaster, MaxRange) {
  Arena a = emptyArena();
  a.obstacles.push_back(makeCircleObstacle({0.5, 0.0}, 0.1, 0.05, uniform(0.3)));
  const RayCaster caster(a);
  RayHit hit;
  EXPECT_FALSE(caster.castFirst({0.0, 0.0}, 0.0, 0.3, &hit));
  EXPECT_TRUE(caster.castFirst({0.0, 0.0}, 0.0, 0.4 + 1e-12, &hit));
  EXPECT_NEAR(hit.distance_m, 0.4, kTol);
  // Nothing but the wall at 1.0 upwards.
  EXPECT_FALSE(caster.castFirst({0.0, 0.0}, kPi / 2, 0.99, &hit));
  EXPECT_TRUE(caster.castFirst({0.0, 0.0}, kPi / 2, 1.0, &hit));
  EXPECT_TRUE(caster.castFirst({0.0, 0.0}, kPi / 2, 1.0, nullptr));
}

TEST(RayCaster, OriginOutsideTheArena) {
  const RayCaster caster(emptyArena());
  std::vector<RayHit> hits;
  caster.castAll({5.0, 0.0}, 0.0, &hits);  // pointing away: no wall
  EXPECT_TRUE(hits.empty());
  caster.castAll({5.0, 0.0}, kPi, &hits);  // crossing: the far side, where the ray leaves the arena
  ASSERT_EQ(hits.size(), 1u);
  EXPECT_NEAR(hits[0].distance_m, 6.5, kTol);
  RayHit hit;
  EXPECT_FALSE(caster.castFirst({5.0, 0.0}, 0.0, 100.0, &hit));
}

}  // namespace
}  // namespace vgn
