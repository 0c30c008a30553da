#include "view_graph_nav/motion/obstacle_avoidance.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>

#include <gtest/gtest.h>

#include "view_graph_nav/core/errors.h"
#include "view_graph_nav/robot/robot_description.h"
#include "view_graph_nav/sim/simulation.h"

namespace vgn {
namespace {

// Khepera layout (notes §7): 0 left 90°, 1 front-left 45°, 2 front 0° (y > 0), 3 front 0° (y < 0),
// 4 front-right −45°, 5 right −90°, 6 and 7 rear 180°.
const std::vector<IrSensorPlacement> kLayout = IrOptions::defaultKheperaLayout();
constexpr double kDt = 0.05;  // a 20 Hz control loop

IrReadings readings(std::initializer_list<std::pair<int, int>> values) {
  IrReadings ir(8, 0);
  for (const auto& [index, value] : values)
    ir[static_cast<std::size_t>(index)] = static_cast<std::uint16_t>(value);
  return ir;
}

ObstacleAvoidanceOptions fixedDurations() {
  ObstacleAvoidanceOptions o;
  o.extra_turn_min_s = o.extra_turn_max_s = 0.2;
  return o;
}

// Runs an episode to its end with readings from `ir_at(t)`; returns the commands and the duration.
template <typename IrAt>
std::vector<VelocityCommand> runEpisode(ObstacleAvoidance* avoidance, IrAt ir_at, double* duration_s) {
  std::vector<VelocityCommand> commands;
  avoidance->begin(0.0, ir_at(0.0));
  for (int i = 0; avoidance->active() && i < 1200; ++i) {
    const double t = i * kDt;  // no accumulated rounding: tick 8 is exactly 0.4 s
    commands.push_back(avoidance->update(t, ir_at(t)));
  }
  *duration_s = avoidance->lastEpisodeDuration_s();
  return commands;
}

TEST(IrSectors, KheperaLayoutSectors) {
  const IrSectors sectors(kLayout);
  ASSERT_EQ(sectors.size(), 8u);
  EXPECT_EQ(sectors.sectorOf(0), IrSector::kLeft);
  EXPECT_EQ(sectors.sectorOf(1), IrSector::kFrontLeft);
  EXPECT_EQ(sectors.sectorOf(2), IrSector::kFrontLeft);   // 0° bearing, mounted left of the axis
  EXPECT_EQ(sectors.sectorOf(3), IrSector::kFrontRight);  // 0° bearing, mounted right of the axis
  EXPECT_EQ(sectors.sectorOf(4), IrSector::kFrontRight);
  EXPECT_EQ(sectors.sectorOf(5), IrSector::kRight);
  EXPECT_EQ(sectors.sectorOf(6), IrSector::kRear);
  EXPECT_EQ(sectors.sectorOf(7), IrSector::kRear);
  const IrReadings ir = readings({{0, 10}, {1, 20}, {2, 30}, {3, 40}, {4, 50}, {5, 60}, {6, 70}, {7, 80}});
  EXPECT_EQ(sectors.maxIn(ir, IrSector::kFrontLeft), 30.0);
  EXPECT_EQ(sectors.maxFront(ir), 50.0);
  EXPECT_EQ(sectors.maxIn(ir, IrSector::kRear), 80.0);
  EXPECT_EQ(sectors.sideSum(ir, true), 60.0);
  EXPECT_EQ(sectors.sideSum(ir, false), 150.0);
  EXPECT_TRUE(sectors.obstacleAhead(ir, 49.0));
  EXPECT_FALSE(sectors.obstacleAhead(ir, 50.0));  // strictly above the threshold
  EXPECT_TRUE(sectors.obstacleBehind(ir, 79.0));
}

TEST(IrSectors, RefusesBadInput) {
  EXPECT_THROW(IrSectors({}), InvalidArgument);
  EXPECT_THROW(IrSectors(kLayout, degToRad(100.0), degToRad(90.0)), InvalidArgument);
  EXPECT_THROW(IrSectors(kLayout, 0.0), InvalidArgument);
  std::vector<IrSensorPlacement> bad = kLayout;
  bad[3].bearing_rad = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(IrSectors{bad}, InvalidArgument);
  const IrSectors sectors(kLayout);
  EXPECT_THROW(sectors.maxFront(IrReadings(7, 0)), InvalidArgument);
}

TEST(ObstacleAvoidanceOptions, ValidateNamesTheField) {
  ObstacleAvoidanceOptions o;
  EXPECT_NO_THROW(o.validate());
  o.clear_threshold = o.trigger_threshold + 1.0;
  try {
    o.validate();
    FAIL() << "expected InvalidArgument";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("clear_threshold"), std::string::npos);
  }
  o = ObstacleAvoidanceOptions{};
  o.extra_turn_max_s = o.extra_turn_min_s - 0.01;
  EXPECT_THROW(o.validate(), InvalidArgument);
  o = ObstacleAvoidanceOptions{};
  o.turn_speed_rad_per_s = 0.0;
  EXPECT_THROW(o.validate(), InvalidArgument);
  o = ObstacleAvoidanceOptions{};
  o.back_off_s = -1.0;
  EXPECT_THROW(o.validate(), InvalidArgument);
  EXPECT_THROW(ObstacleAvoidance(kLayout, o, 1), InvalidArgument);
}

TEST(ObstacleAvoidance, LookupTurnsAwayFromTheActiveSide) {
  const ObstacleAvoidance a(kLayout, {}, 1);
  EXPECT_EQ(a.lookup(readings({})), AvoidanceResponse::kNone);
  EXPECT_EQ(a.lookup(readings({{0, 900}})), AvoidanceResponse::kNone);  // side alone does not trigger
  EXPECT_EQ(a.lookup(readings({{5, 900}, {6, 900}})), AvoidanceResponse::kNone);
  EXPECT_EQ(a.lookup(readings({{1, 400}})), AvoidanceResponse::kTurnRight);
  EXPECT_EQ(a.lookup(readings({{2, 400}})), AvoidanceResponse::kTurnRight);
  EXPECT_EQ(a.lookup(readings({{3, 400}})), AvoidanceResponse::kTurnLeft);
  EXPECT_EQ(a.lookup(readings({{4, 400}, {5, 300}})), AvoidanceResponse::kTurnLeft);
  EXPECT_EQ(a.lookup(readings({{2, 400}, {3, 400}})), AvoidanceResponse::kTurnAway);
  EXPECT_EQ(a.lookup(readings({{1, 400}, {4, 400}, {0, 300}})), AvoidanceResponse::kTurnRight);
  EXPECT_EQ(a.lookup(readings({{1, 400}, {4, 400}, {5, 300}})), AvoidanceResponse::kTurnLeft);
  // Exactly at the trigger threshold is not "above" it.
  EXPECT_EQ(a.lookup(readings({{1, 150}})), AvoidanceResponse::kNone);
  EXPECT_STREQ(toString(AvoidanceResponse::kTurnAway), "turn_away");
}

TEST(ObstacleAvoidance, HeadOnTurnsAwayFromTheHigherSum) {
  ObstacleAvoidance a(kLayout, {}, 1);
  a.begin(0.0, readings({{2, 600}, {3, 300}}));  // more on the left
  EXPECT_EQ(a.turnSign(), -1);
  a.abort();
  a.begin(0.0, readings({{2, 300}, {3, 600}}));
  EXPECT_EQ(a.turnSign(), 1);
  EXPECT_EQ(a.episodes(), 2);
}

TEST(ObstacleAvoidance, TiesAreDrawnAtRandomBothWays) {
  std::set<int> signs;
  for (std::uint64_t seed = 1; seed <= 64; ++seed) {
    ObstacleAvoidance a(kLayout, {}, seed);
    a.begin(0.0, readings({{2, 500}, {3, 500}}));
    signs.insert(a.turnSign());
  }
  // 64 fair draws all on one side has probability 2·2⁻⁶⁴.
  EXPECT_EQ(signs.size(), 2u);
}

TEST(ObstacleAvoidance, EpisodeBacksOffThenTurnsUntilOpenThenExtra) {
  ObstacleAvoidance a(kLayout, fixedDurations(), 3);
  const ObstacleAvoidanceOptions& o = a.options();
  // Obstacle front-left until t = 1.0 s, then open space.
  auto ir_at = [](double t) { return t < 1.0 - 1e-9 ? readings({{1, 500}, {2, 400}}) : readings({}); };
  double duration = 0.0;
  const std::vector<VelocityCommand> c = runEpisode(&a, ir_at, &duration);
  ASSERT_FALSE(c.empty());
  // Back-off: straight backwards for back_off_s.
  const int back_ticks = static_cast<int>(std::lround(o.back_off_s / kDt));
  for (int i = 0; i < back_ticks; ++i) {
    EXPECT_LT(c[i].v_m_per_s, 0.0) << i;
    EXPECT_EQ(c[i].omega_rad_per_s, 0.0) << i;
  }
  // Then an in-place turn clockwise (away from the left); the tick that ends the episode says stop.
  for (std::size_t i = back_ticks; i + 1 < c.size(); ++i) {
    EXPECT_EQ(c[i].v_m_per_s, 0.0) << i;
    EXPECT_DOUBLE_EQ(c[i].omega_rad_per_s, -o.turn_speed_rad_per_s) << i;
  }
  EXPECT_EQ(c.back().v_m_per_s, 0.0);
  EXPECT_EQ(c.back().omega_rad_per_s, 0.0);
  // Open from t = 1.0; plus the 0.2 s extra turn.
  EXPECT_NEAR(duration, 1.0 + 0.2, kDt + 1e-9);
  EXPECT_FALSE(a.active());
  EXPECT_EQ(a.update(5.0, readings({})).omega_rad_per_s, 0.0);  // idle: zero
  EXPECT_EQ(a.episodes(), 1);
}

TEST(ObstacleAvoidance, NeverBacksIntoARearObstacle) {
  ObstacleAvoidance a(kLayout, fixedDurations(), 3);
  auto ir_at = [](double t) {
    // Front blocked throughout the first 0.6 s, rear blocked from the start.
    IrReadings ir = readings({{6, 600}, {7, 600}});
    if (t < 0.6) ir[3] = ir[4] = 500;
    return ir;
  };
  double duration = 0.0;
  for (const VelocityCommand& c : runEpisode(&a, ir_at, &duration)) EXPECT_GE(c.v_m_per_s, 0.0);
}

TEST(ObstacleAvoidance, NoCommandEverDrivesForward) {
  // Random readings for many episodes: the avoidance only backs off or turns.
  Random rng(5);
  for (std::uint64_t seed = 0; seed < 50; ++seed) {
    ObstacleAvoidance a(kLayout, {}, seed);
    auto ir_at = [&](double) {
      IrReadings ir(8);
      for (auto& v : ir) v = static_cast<std::uint16_t>(rng.uniformInt(0, 1023));
      return ir;
    };
    double duration = 0.0;
    for (const VelocityCommand& c : runEpisode(&a, ir_at, &duration)) {
      EXPECT_LE(c.v_m_per_s, 0.0);
      if (c.v_m_per_s < 0.0) {
        EXPECT_EQ(c.omega_rad_per_s, 0.0);
      }
    }
  }
}

TEST(ObstacleAvoidance, SideIsKeptForTheWholeEpisode) {
  // A corner: the readings flip from left-heavy to right-heavy during the turn; the robot must not
  // oscillate (deadlock) but keep turning the way it started.
  ObstacleAvoidance a(kLayout, fixedDurations(), 4);
  auto ir_at = [](double t) {
    if (t < 0.8) return readings({{1, 700}, {2, 600}, {3, 200}});
    if (t < 1.6) return readings({{2, 200}, {3, 600}, {4, 700}});
    return readings({});
  };
  double duration = 0.0;
  for (const VelocityCommand& c : runEpisode(&a, ir_at, &duration)) EXPECT_LE(c.omega_rad_per_s, 0.0);
  EXPECT_EQ(a.turnSign(), -1);
}

TEST(ObstacleAvoidance, DurationIsRandomisedButBounded) {
  // The obstacle never clears: every episode turns for max_turn_s, then the random extra turn.
  const ObstacleAvoidanceOptions o;
  auto ir_at = [](double) { return readings({{2, 500}, {3, 400}}); };
  std::vector<double> extra;
  for (std::uint64_t seed = 0; seed < 200; ++seed) {
    ObstacleAvoidance a(kLayout, o, seed);
    double duration = 0.0;
    runEpisode(&a, ir_at, &duration);
    // Tick quantisation: each of the three phases may end up to one tick late.
    EXPECT_GE(duration, o.back_off_s + o.max_turn_s + o.extra_turn_min_s - 1e-9);
    EXPECT_LE(duration, o.back_off_s + o.max_turn_s + o.extra_turn_max_s + 3 * kDt + 1e-9);
    extra.push_back(duration - o.back_off_s - o.max_turn_s);
  }
  // The extra turn is uniform on [0.1, 0.5] s, seen on a 50 ms grid: 200 draws spread over (nearly)
  // the whole range, and not one value only.
  const auto [lo, hi] = std::minmax_element(extra.begin(), extra.end());
  EXPECT_GT(*hi - *lo, 0.7 * (o.extra_turn_max_s - o.extra_turn_min_s));
  std::set<long> distinct;
  for (double e : extra) distinct.insert(std::lround(e / kDt));
  EXPECT_GE(distinct.size(), 5u);
  // Same seed, same episode.
  ObstacleAvoidance a(kLayout, o, 77), b(kLayout, o, 77);
  double da = 0.0, db = 0.0;
  runEpisode(&a, ir_at, &da);
  runEpisode(&b, ir_at, &db);
  EXPECT_EQ(da, db);
}

TEST(ObstacleAvoidance, SubsumeSuppressesOnlyCollidingCommands) {
  ObstacleAvoidance a(kLayout, fixedDurations(), 1);
  const VelocityCommand forward{0.04, 0.1};
  const VelocityCommand spin{0.0, 1.0};
  const VelocityCommand backward{-0.03, 0.0};
  // Open space: pass-through.
  VelocityCommand c = a.subsume(0.0, readings({}), forward);
  EXPECT_EQ(c.v_m_per_s, forward.v_m_per_s);
  EXPECT_EQ(c.omega_rad_per_s, forward.omega_rad_per_s);
  // A front obstacle does not stop a turn in place, nor backing up.
  c = a.subsume(0.05, readings({{2, 800}}), spin);
  EXPECT_EQ(c.omega_rad_per_s, 1.0);
  c = a.subsume(0.1, readings({{2, 800}}), backward);
  EXPECT_EQ(c.v_m_per_s, backward.v_m_per_s);
  EXPECT_EQ(a.episodes(), 0);
  // ... but suppresses driving forward into it.
  EXPECT_TRUE(a.wouldCollide(readings({{2, 800}}), forward));
  c = a.subsume(0.15, readings({{2, 800}}), forward);
  EXPECT_TRUE(a.active());
  EXPECT_EQ(a.episodes(), 1);
  EXPECT_LE(c.v_m_per_s, 0.0);
  // A rear obstacle stops backing up.
  ObstacleAvoidance b(kLayout, fixedDurations(), 1);
  EXPECT_TRUE(b.wouldCollide(readings({{7, 800}}), backward));
  EXPECT_FALSE(b.wouldCollide(readings({{7, 800}}), forward));
  EXPECT_FALSE(b.wouldCollide(readings({{7, 800}, {2, 800}}), spin));
}

TEST(ObstacleAvoidance, RefusesWrongReadingCount) {
  ObstacleAvoidance a(kLayout, {}, 1);
  EXPECT_THROW(a.lookup(IrReadings(9, 0)), InvalidArgument);
  EXPECT_THROW(a.begin(0.0, IrReadings(3, 0)), InvalidArgument);
  EXPECT_THROW(a.update(0.0, IrReadings{}), InvalidArgument);
  EXPECT_EQ(a.episodes(), 0);
}

// Closed loop in the simulator: a Braitenberg wanderer (always "drive forward", avoidance on top) in
// a small cluttered box never touches anything, and every episode ends facing open space close to
// where it started.
TEST(ObstacleAvoidance, WandererInSimulationNeverTouches) {
  const RobotDescription robot = loadRobotDescription(std::string(VGN_SOURCE_DIR) + "/config/robot.yaml");
  Arena arena;
  arena.name = "box";
  arena.width_m = arena.height_m = 0.8;
  arena.wall.reflectance = 0.9;
  arena.obstacles.push_back(
      makeBoxObstacle({0.15, 0.1}, {0.1, 0.2}, 0.4, 0.1, Surface{0.1, 0.0, {}}));  // dark
  arena.obstacles.push_back(makeCircleObstacle({-0.2, -0.15}, 0.06, 0.1, Surface{0.5, 0.0, {}}));
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    Simulation sim(arena, robot, SimulationOptions{});
    std::string why;
    ASSERT_TRUE(sim.setPose({0.0, 0.0, 0.3 + seed}, &why)) << why;
    ObstacleAvoidance avoidance(robot.ir.sensors, {}, seed);
    IrReadings ir(robot.ir.sensors.size(), 0);
    SimulationStep out;
    int contacts = 0;
    Pose2 episode_start;
    bool was_active = false;
    double max_episode_displacement = 0.0;
    while (sim.time_s() < 60.0) {
      sim.step(&out);
      if (out.ir_due) ir = out.ir;
      contacts += sim.world().inContact() ? 1 : 0;
      if (sim.steps() % 5 == 0) {
        const VelocityCommand c = avoidance.subsume(sim.time_s(), ir, {0.04, 0.0});
        if (avoidance.active() && !was_active) episode_start = sim.pose();
        if (!avoidance.active() && was_active) {
          max_episode_displacement =
              std::max(max_episode_displacement, (sim.pose().position() - episode_start.position()).norm());
          EXPECT_LT(avoidance.sectors().maxFront(ir), avoidance.options().trigger_threshold);
        }
        was_active = avoidance.active();
        sim.setCommand(c.v_m_per_s, c.omega_rad_per_s);
      }
    }
    EXPECT_EQ(contacts, 0) << "seed " << seed;
    EXPECT_GT(avoidance.episodes(), 5) << "seed " << seed;  // 60 s at 4 cm/s in a 80 cm box
    // Back-off 0.4 s at 3 cm/s = 1.2 cm, then turning in place.
    EXPECT_LT(max_episode_displacement, 0.02) << "seed " << seed;
  }
}

}  // namespace
}  // namespace vgn
