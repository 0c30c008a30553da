// Tests of the Box2D arena world: differential-drive kinematics, limits, collisions, teleporting,
// wheel travel and determinism.
#include "view_graph_nav/sim/world.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "view_graph_nav/core/errors.h"
#include "view_graph_nav/core/random.h"

namespace vgn {
namespace {

// Box2D stores positions as float (about 1e-7 m at 1.5 m from the origin in our scaling), so free
// motion matches the analytic answer to a few micrometres after hundreds of steps.
constexpr double kFloatTol_m = 2e-5;
// Penetration allowed in the collision tests. The collision disc is 1 mm larger than the robot and
// one step at top speed is 1.5 mm, so the true disc can sink into a circle by at most 0.5 mm
// before Box2D's contact stops it; walls and polygons add Box2D's own 1 mm skin.
constexpr double kPenetrationTol_m = 0.5e-3;

Surface grey(double r) {
  Surface s;
  s.reflectance = r;
  return s;
}

Arena emptyArena(double width = 1.0, double height = 1.0) {
  Arena a;
  a.name = "test";
  a.width_m = width;
  a.height_m = height;
  a.wall = grey(0.9);
  return a;
}

// Accelerations so large that the commanded wheel speeds are reached in one step.
DiffDriveGeometry instantGeometry() {
  DiffDriveGeometry g;
  g.max_wheel_accel_m_per_s2 = 1e6;
  return g;
}

void run(ArenaWorld* w, int steps) {
  for (int i = 0; i < steps; ++i) w->step();
}

// Signed distance from p to a convex counter-clockwise polygon (negative inside).
double polygonDistance(const std::vector<Eigen::Vector2d>& poly, const Eigen::Vector2d& p) {
  bool inside = true;
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < poly.size(); ++i) {
    const Eigen::Vector2d a = poly[i];
    const Eigen::Vector2d b = poly[(i + 1) % poly.size()];
    const Eigen::Vector2d e = b - a;
    const double cross = e.x() * (p - a).y() - e.y() * (p - a).x();
    if (cross < 0.0) inside = false;
    const double t = std::clamp((p - a).dot(e) / e.squaredNorm(), 0.0, 1.0);
    best = std::min(best, (a + t * e - p).norm());
  }
  return inside ? -best : best;
}

TEST(ArenaWorld, StartsAtTheArenaStartAtRest) {
  Arena a = emptyArena();
  a.start = Pose2{0.1, -0.2, 0.7};
  ArenaWorld w(a, DiffDriveGeometry(), 0.01);
  EXPECT_NEAR(w.pose().x, 0.1, 1e-6);
  EXPECT_NEAR(w.pose().y, -0.2, 1e-6);
  EXPECT_NEAR(w.pose().theta, 0.7, 1e-6);
  EXPECT_DOUBLE_EQ(w.time_s(), 0.0);
  EXPECT_DOUBLE_EQ(w.step_s(), 0.01);
  run(&w, 10);
  EXPECT_NEAR(w.pose().x, 0.1, 1e-7);
  EXPECT_NEAR(w.pose().y, -0.2, 1e-7);
  EXPECT_NEAR(w.time_s(), 0.1, 1e-12);
  EXPECT_FALSE(w.inContact());
}

TEST(ArenaWorld, ConstructorRefusesBadArguments) {
  const Arena a = emptyArena();
  EXPECT_THROW(ArenaWorld(a, DiffDriveGeometry(), 0.0), InvalidArgument);
  EXPECT_THROW(ArenaWorld(a, DiffDriveGeometry(), -0.01), InvalidArgument);
  EXPECT_THROW(ArenaWorld(a, DiffDriveGeometry(), std::nan("")), InvalidArgument);
  EXPECT_THROW(ArenaWorld(a, DiffDriveGeometry(), 1.0), InvalidArgument);  // beyond Box2D's per-step clamps
  EXPECT_NO_THROW(ArenaWorld(a, DiffDriveGeometry(), 0.05));
  DiffDriveGeometry g;
  g.wheel_base_m = 0.0;
  EXPECT_THROW(ArenaWorld(a, g, 0.01), InvalidArgument);
  Arena blocked = emptyArena();
  blocked.obstacles.push_back(makeCircleObstacle({0.02, 0.0}, 0.05, 0.1, grey(0.5)));
  EXPECT_THROW(ArenaWorld(blocked, DiffDriveGeometry(), 0.01), InvalidArgument);
  Arena at_wall = emptyArena();
  at_wall.start = Pose2{0.49, 0.0, 0.0};
  EXPECT_THROW(ArenaWorld(at_wall, DiffDriveGeometry(), 0.01), InvalidArgument);
}

TEST(ArenaWorld, DrivingStraightCoversVTimesT) {
  Arena a = emptyArena(2.0, 2.0);
  a.start = Pose2{-0.5, 0.1, degToRad(30.0)};
  ArenaWorld w(a, instantGeometry(), 0.01);
  const double v = 0.04;
  w.setCommand(v, 0.0);
  run(&w, 1000);  // 10 s
  const double d = v * 10.0;
  EXPECT_NEAR(w.pose().x, -0.5 + d * std::cos(degToRad(30.0)), kFloatTol_m);
  EXPECT_NEAR(w.pose().y, 0.1 + d * std::sin(degToRad(30.0)), kFloatTol_m);
  EXPECT_NEAR(w.pose().theta, degToRad(30.0), 1e-6);
  EXPECT_NEAR(w.wheelSpeeds().left_m_per_s, v, 1e-12);
  EXPECT_NEAR(w.wheelSpeeds().right_m_per_s, v, 1e-12);
  EXPECT_FALSE(w.inContact());
}

TEST(ArenaWorld, DrivingBackwardsCoversVTimesT) {
  Arena a = emptyArena(2.0, 2.0);
  ArenaWorld w(a, instantGeometry(), 0.01);
  w.setCommand(-0.05, 0.0);
  run(&w, 400);
  EXPECT_NEAR(w.pose().x, -0.2, kFloatTol_m);
  EXPECT_NEAR(w.pose().y, 0.0, kFloatTol_m);
  EXPECT_NEAR(w.lastWheelTravel().left_m, -0.0005, 1e-7);
}

TEST(ArenaWorld, TurningInPlaceRotatesOmegaTimesT) {
  ArenaWorld w(emptyArena(), instantGeometry(), 0.01);
  w.setCommand(0.0, 1.0);
  run(&w, 200);  // 2 s
  EXPECT_NEAR(w.pose().theta, 2.0, 1e-5);
  EXPECT_NEAR(w.pose().x, 0.0, 1e-7);
  EXPECT_NEAR(w.pose().y, 0.0, 1e-7);
  // Wheels turn in opposite directions at omega · b / 2.
  EXPECT_NEAR(w.wheelSpeeds().right_m_per_s, 0.053 / 2, 1e-12);
  EXPECT_NEAR(w.wheelSpeeds().left_m_per_s, -0.053 / 2, 1e-12);
  // A full turn and more: the heading stays wrapped and keeps turning at the same rate.
  run(&w, 1000);  // 10 s more, 12 rad in all
  EXPECT_NEAR(w.pose().theta, wrapAngle(12.0), 1e-4);
  EXPECT_LE(std::abs(w.pose().theta), kPi);
  w.setCommand(0.0, -0.5);
  run(&w, 100);
  EXPECT_NEAR(w.pose().theta, wrapAngle(11.5), 1e-4);
}

TEST(ArenaWorld, ArcFollowsTheCircle) {
  Arena a = emptyArena(2.0, 2.0);
  ArenaWorld w(a, instantGeometry(), 0.01);
  const double v = 0.05, omega = 0.5;  // radius 0.1 m
  w.setCommand(v, omega);
  run(&w, 300);  // 3 s: 1.5 rad
  const double r = v / omega, phi = omega * 3.0;
  EXPECT_NEAR(w.pose().x, r * std::sin(phi), kFloatTol_m);
  EXPECT_NEAR(w.pose().y, r * (1.0 - std::cos(phi)), kFloatTol_m);
  EXPECT_NEAR(w.pose().theta, phi, 1e-5);
}

TEST(ArenaWorld, AccelerationIsLimited) {
  DiffDriveGeometry g;  // 1 m/s²: 0.01 m/s per step
  ArenaWorld w(emptyArena(2.0, 2.0), g, 0.01);
  w.setCommand(0.1, 0.0);
  double expected_x = 0.0;
  for (int k = 1; k <= 30; ++k) {
    w.step();
    const double speed = std::min(0.01 * k, 0.1);
    EXPECT_NEAR(w.wheelSpeeds().left_m_per_s, speed, 1e-12) << "step " << k;
    EXPECT_NEAR(w.wheelSpeeds().right_m_per_s, speed, 1e-12) << "step " << k;
    expected_x += speed * 0.01;
    EXPECT_NEAR(w.pose().x, expected_x, 1e-6) << "step " << k;
  }
  // Braking is limited too.
  w.setCommand(0.0, 0.0);
  w.step();
  EXPECT_NEAR(w.wheelSpeeds().left_m_per_s, 0.09, 1e-12);
  run(&w, 9);
  EXPECT_NEAR(w.wheelSpeeds().left_m_per_s, 0.0, 1e-12);
  const double stopped_x = w.pose().x;
  run(&w, 10);
  EXPECT_NEAR(w.pose().x, stopped_x, 1e-9);
}

TEST(ArenaWorld, AccelerationLimitKeepsTheCurvature) {
  ArenaWorld w(emptyArena(2.0, 2.0), DiffDriveGeometry(), 0.01);
  w.setCommand(0.1, 1.0);  // wheels 0.0735 and 0.1265 m/s
  w.step();
  const WheelSpeeds s = w.wheelSpeeds();
  EXPECT_NEAR(s.right_m_per_s, 0.01, 1e-12);  // the faster wheel uses the full acceleration
  EXPECT_NEAR(s.left_m_per_s / s.right_m_per_s, (0.1 - 0.0265) / (0.1 + 0.0265), 1e-12);
}

TEST(ArenaWorld, CommandedSpeedIsSaturated) {
  ArenaWorld w(emptyArena(3.0, 3.0), instantGeometry(), 0.01);
  w.setCommand(1.0, 0.0);
  run(&w, 100);
  EXPECT_NEAR(w.wheelSpeeds().left_m_per_s, 0.15, 1e-12);
  EXPECT_NEAR(w.wheelSpeeds().right_m_per_s, 0.15, 1e-12);
  EXPECT_NEAR(w.pose().x, 0.15, kFloatTol_m);
  // A turn is saturated with its curvature kept: omega / v stays 10 rad/m.
  w.setCommand(0.5, 5.0);
  w.step();
  const WheelSpeeds s = w.wheelSpeeds();
  EXPECT_NEAR(std::max(std::abs(s.left_m_per_s), std::abs(s.right_m_per_s)), 0.15, 1e-12);
  const double v = 0.5 * (s.left_m_per_s + s.right_m_per_s);
  const double omega = (s.right_m_per_s - s.left_m_per_s) / 0.053;
  EXPECT_NEAR(omega / v, 10.0, 1e-9);
}

TEST(ArenaWorld, NonFiniteCommandIsRefusedAndTheRobotKeepsWorking) {
  ArenaWorld w(emptyArena(2.0, 2.0), instantGeometry(), 0.01);
  w.setCommand(0.05, 0.0);
  run(&w, 10);
  EXPECT_THROW(w.setCommand(std::nan(""), 0.0), InvalidArgument);
  EXPECT_THROW(w.setCommand(0.0, std::numeric_limits<double>::infinity()), InvalidArgument);
  EXPECT_THROW(w.setCommand(-std::numeric_limits<double>::infinity(), 0.1), InvalidArgument);
  run(&w, 90);
  // The previous command stayed in force: 1 s at 0.05 m/s.
  EXPECT_NEAR(w.pose().x, 0.05, kFloatTol_m);
  EXPECT_NEAR(w.wheelSpeeds().left_m_per_s, 0.05, 1e-12);
  w.setCommand(0.0, 0.5);
  run(&w, 100);
  EXPECT_NEAR(w.pose().theta, 0.5, 1e-5);
  EXPECT_TRUE(std::isfinite(w.pose().x) && std::isfinite(w.pose().y));
}

// Drives at top speed for `steps` steps, checking `clearance(pose)` >= -kPenetrationTol_m after each.
template <typename Clearance>
double minimumClearance(ArenaWorld* w, int steps, Clearance clearance, int* contact_steps) {
  double lowest = std::numeric_limits<double>::infinity();
  *contact_steps = 0;
  for (int i = 0; i < steps; ++i) {
    w->step();
    lowest = std::min(lowest, clearance(w->pose()));
    if (w->inContact()) ++*contact_steps;
  }
  return lowest;
}

TEST(ArenaWorld, DrivingIntoAWallStopsAtTheWall) {
  ArenaWorld w(emptyArena(), instantGeometry(), 0.01);
  const double r = w.geometry().body_radius_m;
  w.setCommand(1.0, 0.0);  // saturated to 0.15 m/s
  int contact = 0;
  // 5 s: the wall is 0.47 m away, reached after about 3.1 s; then 2 s pushing.
  const double lowest = minimumClearance(&w, 500, [&](const Pose2& p) { return 0.5 - p.x - r; }, &contact);
  EXPECT_GE(lowest, -kPenetrationTol_m);
  EXPECT_GT(contact, 150);
  EXPECT_TRUE(w.inContact());
  EXPECT_NEAR(w.pose().x, 0.5 - r, 3e-3);  // resting against it
  EXPECT_NEAR(w.pose().y, 0.0, 1e-6);
  // Pushing against the wall moves nothing, so the wheels report (almost) no travel.
  EXPECT_NEAR(w.lastWheelTravel().left_m, 0.0, 1e-5);
  EXPECT_NEAR(w.lastWheelTravel().right_m, 0.0, 1e-5);
  // It can back away again.
  w.setCommand(-0.1, 0.0);
  run(&w, 50);
  EXPECT_FALSE(w.inContact());
  EXPECT_LT(w.pose().x, 0.5 - r - 0.04);
}

TEST(ArenaWorld, DrivingIntoACornerStopsInTheCorner) {
  Arena a = emptyArena();
  a.start = Pose2{0.0, 0.0, kPi / 4};
  ArenaWorld w(a, instantGeometry(), 0.01);
  const double r = w.geometry().body_radius_m;
  w.setCommand(0.15, 0.0);
  int contact = 0;
  const double lowest = minimumClearance(
      &w, 1000, [&](const Pose2& p) { return std::min(0.5 - p.x, 0.5 - p.y) - r; }, &contact);
  EXPECT_GE(lowest, -kPenetrationTol_m);
  EXPECT_NEAR(w.pose().x, 0.5 - r, 3e-3);
  EXPECT_NEAR(w.pose().y, 0.5 - r, 3e-3);
}

TEST(ArenaWorld, ObliqueWallContactSlidesAndTheWheelsSeeOnlyTheForwardPart) {
  Arena a = emptyArena();
  a.start = Pose2{0.3, -0.3, degToRad(30.0)};
  ArenaWorld w(a, instantGeometry(), 0.01);
  const double r = w.geometry().body_radius_m;
  w.setCommand(0.1, 0.0);
  int contact = 0;
  const double lowest = minimumClearance(&w, 300, [&](const Pose2& p) { return 0.5 - p.x - r; }, &contact);
  EXPECT_GE(lowest, -kPenetrationTol_m);
  ASSERT_TRUE(w.inContact());
  // Sliding along the wall (+y) at v · sin 30°; the wheels measure the displacement's forward
  // component v·h·sin²30° (the wall cancels the normal part).
  const Pose2 before = w.pose();
  w.step();
  const Pose2 after = w.pose();
  EXPECT_NEAR(after.y - before.y, 0.1 * 0.01 * 0.5, 5e-6);
  EXPECT_NEAR(after.x - before.x, 0.0, 5e-6);
  EXPECT_NEAR(w.lastWheelTravel().left_m, 0.1 * 0.01 * 0.25, 5e-6);
  EXPECT_NEAR(w.lastWheelTravel().right_m, 0.1 * 0.01 * 0.25, 5e-6);
  EXPECT_NEAR(w.pose().theta, degToRad(30.0), 1e-6);
}

TEST(ArenaWorld, HeadOnIntoACircleNeverPassesThrough) {
  for (double offset : {0.0, 0.01, 0.04, 0.07}) {
    Arena a = emptyArena(2.0, 2.0);
    a.start = Pose2{-0.5, offset, 0.0};
    const Eigen::Vector2d c(0.0, 0.0);
    const double rc = 0.05;
    a.obstacles.push_back(makeCircleObstacle(c, rc, 0.1, grey(0.5)));
    ArenaWorld w(a, instantGeometry(), 0.01);
    const double r = w.geometry().body_radius_m;
    w.setCommand(0.15, 0.0);
    int contact = 0;
    const double lowest = minimumClearance(
        &w, 800, [&](const Pose2& p) { return (p.position() - c).norm() - rc - r; }, &contact);
    EXPECT_GE(lowest, -kPenetrationTol_m) << "offset " << offset;
    EXPECT_GT(contact, 0) << "offset " << offset;
    // Head-on it stays in front of the circle; off-centre it slides around it on its own side.
    if (offset == 0.0) {
      EXPECT_NEAR(w.pose().x, -(rc + r), 3e-3);
      EXPECT_NEAR(w.pose().y, 0.0, 1e-6);
    } else {
      EXPECT_GT(w.pose().x, 0.5);
      EXPECT_GE(w.pose().y, rc + r - kPenetrationTol_m);
    }
  }
}

TEST(ArenaWorld, IntoABoxCornerNeverPassesThrough) {
  for (double offset : {0.0, 0.003, -0.02}) {
    Arena a = emptyArena(2.0, 2.0);
    a.start = Pose2{-0.5, offset, 0.0};
    // A box turned by 45°: its corner points at the robot.
    const Obstacle box = makeBoxObstacle({0.0, 0.0}, {0.1, 0.1}, kPi / 4, 0.1, grey(0.5));
    a.obstacles.push_back(box);
    ArenaWorld w(a, instantGeometry(), 0.01);
    const double r = w.geometry().body_radius_m;
    w.setCommand(0.15, 0.0);
    int contact = 0;
    const double lowest = minimumClearance(
        &w, 800, [&](const Pose2& p) { return polygonDistance(box.vertices_m, p.position()) - r; }, &contact);
    EXPECT_GE(lowest, -kPenetrationTol_m) << "offset " << offset;
    EXPECT_GT(contact, 0) << "offset " << offset;
    if (offset == 0.0) {
      EXPECT_LT(w.pose().x, -0.05 * std::sqrt(2.0) - r + 3e-3);  // held at the corner
    } else {  // deflected to its own side
      EXPECT_GT(w.pose().y * offset, 0.0) << "offset " << offset;
      EXPECT_GT(std::abs(w.pose().y), std::abs(offset)) << "offset " << offset;
    }
  }
}

TEST(ArenaWorld, IntoAPolygonNeverPassesThrough) {
  Arena a = emptyArena(2.0, 2.0);
  a.start = Pose2{-0.5, 0.0, 0.0};
  const Obstacle tri = makePolygonObstacle({{0.0, 0.0}, {0.1, -0.08}, {0.1, 0.08}}, 0.1, grey(0.5));
  a.obstacles.push_back(tri);
  ArenaWorld w(a, instantGeometry(), 0.01);
  const double r = w.geometry().body_radius_m;
  w.setCommand(0.15, 0.0);
  int contact = 0;
  const double lowest = minimumClearance(
      &w, 800, [&](const Pose2& p) { return polygonDistance(tri.vertices_m, p.position()) - r; }, &contact);
  EXPECT_GE(lowest, -kPenetrationTol_m);
  EXPECT_GT(contact, 0);
}

TEST(ArenaWorld, LongStepsDoNotTunnelThroughAThinObstacle) {
  // 0.1 s steps at top speed move 15 mm per step, three times the 5 mm thickness of the plate:
  // only Box2D's continuous collision keeps the robot in front of it.
  Arena a = emptyArena(2.0, 2.0);
  a.start = Pose2{-0.5, 0.0, 0.0};
  const Obstacle plate = makeBoxObstacle({0.0, 0.0}, {0.005, 0.4}, 0.0, 0.1, grey(0.5));
  a.obstacles.push_back(plate);
  a.obstacles.push_back(makeCircleObstacle({-0.5, 0.5}, 0.01, 0.1, grey(0.5)));  // a thin post
  ArenaWorld w(a, instantGeometry(), 0.1);
  const double r = w.geometry().body_radius_m;
  w.setCommand(0.15, 0.0);
  int contact = 0;
  const double lowest = minimumClearance(
      &w, 100, [&](const Pose2& p) { return polygonDistance(plate.vertices_m, p.position()) - r; }, &contact);
  EXPECT_GE(lowest, -kPenetrationTol_m);
  EXPECT_LT(w.pose().x, -0.0025 - r + 3e-3);
  EXPECT_GT(contact, 0);
  // The same for the post, approached from below.
  std::string why;
  ASSERT_TRUE(w.setPose(Pose2{-0.5, 0.0, kPi / 2}, &why)) << why;
  w.setCommand(0.15, 0.0);
  const double lowest_post = minimumClearance(
      &w, 100, [&](const Pose2& p) { return (p.position() - Eigen::Vector2d(-0.5, 0.5)).norm() - 0.01 - r; },
      &contact);
  EXPECT_GE(lowest_post, -kPenetrationTol_m);
  EXPECT_LT(w.pose().y, 0.5);
}

Arena clutteredArena() {
  return loadArena(std::string(VGN_SOURCE_DIR) + "/config/arenas/cluttered_300x300.yaml");
}

TEST(ArenaWorld, RandomDrivingInTheClutteredArenaNeverEndsInsideAnObstacle) {
  const Arena arena = clutteredArena();
  ASSERT_GE(arena.obstacles.size(), 10u);
  ArenaWorld w(arena, DiffDriveGeometry(), 0.01);
  const double r = w.geometry().body_radius_m;
  Random rng(20240611);
  int contact_steps = 0;
  int bad_steps = 0;
  // 20 simulated minutes with a new random command every 0.5 s, biased forward so that the robot
  // roams and hits things; at most 0.15 m/s.
  for (int i = 0; i < 120000; ++i) {
    if (i % 50 == 0) w.setCommand(rng.uniform(-0.05, 0.15), rng.uniform(-3.0, 3.0));
    w.step();
    if (w.inContact()) ++contact_steps;
    if (!arena.discIsFree(w.pose().position(), r - kPenetrationTol_m)) ++bad_steps;
  }
  EXPECT_EQ(bad_steps, 0);
  EXPECT_DOUBLE_EQ(w.time_s(), 1200.0);
  EXPECT_GT(contact_steps, 100);  // the run did exercise collisions
}

TEST(ArenaWorld, SetPoseRefusesOverlapsAndTheRobotStays) {
  Arena a = emptyArena();
  a.obstacles.push_back(makeCircleObstacle({0.3, 0.3}, 0.05, 0.1, grey(0.5)));
  ArenaWorld w(a, instantGeometry(), 0.01);
  w.setCommand(0.05, 0.0);
  run(&w, 20);
  const Pose2 before = w.pose();
  const std::vector<Pose2> refused = {
      {0.3, 0.3, 0.0},             // on the obstacle's centre
      {0.3 - 0.07, 0.3, 0.0},      // overlapping its rim by 7.5 mm
      {0.49, 0.0, 0.0},            // through the wall
      {0.6, 0.0, 0.0},             // outside the arena
      {std::nan(""), 0.0, 0.0},    // not a pose
      {0.0, 0.0, std::numeric_limits<double>::infinity()},
  };
  for (const Pose2& p : refused) {
    std::string why;
    EXPECT_FALSE(w.setPose(p, &why)) << p.x << " " << p.y;
    EXPECT_FALSE(why.empty());
    EXPECT_FALSE(w.setPose(p, nullptr));
    EXPECT_EQ(w.pose().x, before.x);
    EXPECT_EQ(w.pose().y, before.y);
    EXPECT_EQ(w.pose().theta, before.theta);
  }
}

TEST(ArenaWorld, RefusedSetPoseLeavesTheRobotMoving) {
  Arena a = emptyArena();
  a.obstacles.push_back(makeCircleObstacle({0.3, 0.3}, 0.05, 0.1, grey(0.5)));
  ArenaWorld w(a, instantGeometry(), 0.01);
  w.setCommand(0.05, 0.0);
  run(&w, 20);
  const Pose2 before = w.pose();
  std::string why;
  ASSERT_FALSE(w.setPose(Pose2{0.3, 0.3, 0.0}, &why));
  EXPECT_NE(why.find("overlap"), std::string::npos);
  EXPECT_EQ(w.pose().x, before.x);
  EXPECT_EQ(w.pose().y, before.y);
  EXPECT_EQ(w.pose().theta, before.theta);
  run(&w, 20);
  EXPECT_NEAR(w.pose().x, before.x + 0.01, kFloatTol_m);  // still driving at 0.05 m/s
}

TEST(ArenaWorld, SetPoseTeleportsAndZeroesVelocities) {
  Arena a = emptyArena();
  a.obstacles.push_back(makeCircleObstacle({0.3, 0.3}, 0.05, 0.1, grey(0.5)));
  ArenaWorld w(a, DiffDriveGeometry(), 0.01);
  w.setCommand(0.1, 0.5);
  run(&w, 50);
  std::string why = "stale";
  // Just clear of the circle: 0.05 + 0.0275 + 0.5 mm from its centre.
  const Pose2 target{0.3 - 0.0780, 0.3, -2.0};
  ASSERT_TRUE(w.setPose(target, &why)) << why;
  EXPECT_TRUE(why.empty());
  EXPECT_NEAR(w.pose().x, target.x, 1e-6);
  EXPECT_NEAR(w.pose().y, target.y, 1e-6);
  EXPECT_NEAR(w.pose().theta, target.theta, 1e-6);
  EXPECT_DOUBLE_EQ(w.wheelSpeeds().left_m_per_s, 0.0);
  EXPECT_DOUBLE_EQ(w.wheelSpeeds().right_m_per_s, 0.0);
  EXPECT_DOUBLE_EQ(w.lastWheelTravel().left_m, 0.0);
  w.step();
  EXPECT_NEAR(w.pose().theta, target.theta, 1e-6);
  // Box2D may nudge the robot out of the enlarged collision disc's overlap, by < 1 mm.
  EXPECT_NEAR(w.pose().x, target.x, 1e-3);
  EXPECT_NEAR(w.pose().y, target.y, 1e-6);
  // Teleporting with a null reason pointer works too.
  EXPECT_TRUE(w.setPose(Pose2{-0.2, -0.2, 0.0}, nullptr));
  EXPECT_FALSE(w.setPose(Pose2{0.3, 0.3, 0.0}, nullptr));
  EXPECT_NEAR(w.pose().x, -0.2, 1e-6);
}

TEST(ArenaWorld, WheelTravelMatchesThePoseChange) {
  ArenaWorld w(emptyArena(3.0, 3.0), DiffDriveGeometry(), 0.01);
  Random rng(7);
  double max_error = 0.0, max_turn_error = 0.0;
  for (int i = 0; i < 3000; ++i) {
    if (i % 40 == 0) w.setCommand(rng.uniform(-0.1, 0.1), rng.uniform(-2.0, 2.0));
    const Pose2 before = w.pose();
    w.step();
    const WheelTravel t = w.lastWheelTravel();
    // Exact arc integration of the wheel travel reproduces the body's motion.
    const Pose2 predicted =
        integrateArc(before, bodyIncrementFromWheels(t.left_m, t.right_m, w.geometry().wheel_base_m));
    max_error = std::max(max_error, (predicted.position() - w.pose().position()).norm());
    max_turn_error = std::max(max_turn_error, std::abs(wrapAngle(predicted.theta - w.pose().theta)));
    // and the travel is that of the (acceleration-limited) wheel speeds.
    ASSERT_NEAR(t.left_m, w.wheelSpeeds().left_m_per_s * 0.01, 1e-6) << "step " << i;
    ASSERT_NEAR(t.right_m, w.wheelSpeeds().right_m_per_s * 0.01, 1e-6) << "step " << i;
  }
  EXPECT_FALSE(w.inContact());
  EXPECT_LT(max_error, 1e-6);
  EXPECT_LT(max_turn_error, 1e-6);
}

TEST(ArenaWorld, SameInputsGiveTheSameTrajectory) {
  const Arena arena = clutteredArena();
  ArenaWorld a(arena, DiffDriveGeometry(), 0.01);
  ArenaWorld b(arena, DiffDriveGeometry(), 0.01);
  Random ra(99), rb(99);
  for (int i = 0; i < 20000; ++i) {
    if (i % 37 == 0) {
      a.setCommand(ra.uniform(-0.05, 0.15), ra.uniform(-3.0, 3.0));
      b.setCommand(rb.uniform(-0.05, 0.15), rb.uniform(-3.0, 3.0));
    }
    a.step();
    b.step();
    ASSERT_EQ(a.pose().x, b.pose().x) << "step " << i;
    ASSERT_EQ(a.pose().y, b.pose().y) << "step " << i;
    ASSERT_EQ(a.pose().theta, b.pose().theta) << "step " << i;
    ASSERT_EQ(a.lastWheelTravel().left_m, b.lastWheelTravel().left_m) << "step " << i;
    ASSERT_EQ(a.inContact(), b.inContact()) << "step " << i;
  }
}

}  // namespace
}  // namespace vgn
