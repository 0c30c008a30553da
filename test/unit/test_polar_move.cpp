#include "view_graph_nav/motion/polar_move.h"

#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include <gtest/gtest.h>

#include "view_graph_nav/core/errors.h"
#include "view_graph_nav/motion/diff_drive.h"
#include "view_graph_nav/motion/wheel_odometry.h"
#include "view_graph_nav/robot/robot_description.h"
#include "view_graph_nav/sim/simulation.h"

namespace vgn {
namespace {

constexpr double kDt = 0.05;  // 20 Hz control
const IrSectors kSectors(IrOptions::defaultKheperaLayout());
const IrReadings kClear(8, 0);

struct MoveRun {
  Pose2 pose;
  double t = 0.0;
  int ticks = 0;
  bool drove_forward_while_blocked = false;
};

// Ideal odometry: the commands are integrated exactly (a unicycle), and odometry = truth.
// `ir_at(pose, progress)` gives the readings.
template <typename IrAt>
MoveRun execute(PolarMove* move, const Pose2& start, const PolarMotion& motion, IrAt ir_at,
                int max_ticks = 4000, bool reverse = false) {
  MoveRun run;
  run.pose = start;
  move->start(0.0, start, motion, reverse);
  for (; run.ticks < max_ticks && move->running(); ++run.ticks) {
    run.t = run.ticks * kDt;
    const IrReadings ir = ir_at(run.pose, move->progress_m());
    const VelocityCommand c = move->update(run.t, run.pose, ir);
    if (c.v_m_per_s > 0.0 && kSectors.obstacleAhead(ir, move->options().obstacle_threshold)) {
      run.drove_forward_while_blocked = true;
    }
    run.pose = integrateArc(run.pose, {c.v_m_per_s * kDt, c.omega_rad_per_s * kDt});
  }
  return run;
}

auto clear = [](const Pose2&, double) { return kClear; };

// Readings of 400 on `sensors` once the move has driven more than `from_m` along its line.
auto seenFrom(std::vector<int> sensors, double from_m) {
  return [sensors, from_m](const Pose2&, double progress) {
    IrReadings ir = kClear;
    if (progress > from_m) {
      for (int i : sensors) ir[i] = 400;
    }
    return ir;
  };
}

TEST(PolarMoveOptions, ValidateNamesTheField) {
  PolarMoveOptions o;
  EXPECT_NO_THROW(o.validate());
  o.min_turn_speed_rad_per_s = o.max_turn_speed_rad_per_s * 2;
  try {
    o.validate();
    FAIL();
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("min_turn_speed_rad_per_s"), std::string::npos);
  }
  o = PolarMoveOptions{};
  o.distance_tolerance_m = 0.0;
  EXPECT_THROW(o.validate(), InvalidArgument);
  o = PolarMoveOptions{};
  o.drive_speed_m_per_s = std::numeric_limits<double>::infinity();
  EXPECT_THROW(PolarMove(kSectors, o), InvalidArgument);
}

TEST(PolarMove, TurnsThenDrivesTheCommandedVector) {
  PolarMove move(kSectors, {});
  const double tol_heading = move.options().heading_tolerance_rad;
  const double tol_distance = move.options().distance_tolerance_m;
  const Pose2 start{0.3, -0.2, 0.4};
  for (const PolarMotion& p : {PolarMotion{kPi / 2, 0.10}, PolarMotion{-2.5, 0.05}, PolarMotion{0.0, 0.2},
                               PolarMotion{3.0, 0.0}, PolarMotion{0.01, 0.003}, PolarMotion{-kPi, 0.07}}) {
    const MoveRun run = execute(&move, start, p, clear);
    ASSERT_EQ(move.status(), PolarMoveStatus::kDone) << p.turn_rad << " " << p.distance_m;
    const Pose2 goal = applyMotion(start, p);  // eq. 3
    // Heading: within the turn tolerance plus what the carrot steering leaves.
    EXPECT_NEAR(wrapAngle(run.pose.theta - goal.theta), 0.0, tol_heading + 0.01) << p.turn_rad;
    // Distance along the line: the tolerance plus one tick of the slowest approach speed.
    const Eigen::Vector2d u(std::cos(goal.theta), std::sin(goal.theta));
    const Eigen::Vector2d d = run.pose.position() - start.position();
    EXPECT_NEAR(d.dot(u), p.distance_m, tol_distance + move.options().min_drive_speed_m_per_s * kDt + 1e-9);
    // Lateral: the turn tolerance times the distance.
    EXPECT_LT(std::abs(u.x() * d.y() - u.y() * d.x()), tol_heading * p.distance_m + 1e-4);
    EXPECT_EQ(move.update(run.t + kDt, run.pose, kClear).v_m_per_s, 0.0);  // finished: zero
  }
}

// reverse: turn to θ + turn as before, then back the distance along the line behind the robot; the
// rear sensors stop it, the front ones do not.
TEST(PolarMove, BacksUpTheDistanceWhenReversed) {
  PolarMove move(kSectors, {});
  const double tol_distance = move.options().distance_tolerance_m + move.options().min_drive_speed_m_per_s * kDt;
  const Pose2 start{0.3, -0.2, 0.4};
  for (const PolarMotion& p : {PolarMotion{0.5, 0.08}, PolarMotion{-1.2, 0.03}, PolarMotion{0.0, 0.2}}) {
    double min_v = 0.0, max_v = 0.0;
    const MoveRun run = execute(&move, start, p, [&](const Pose2&, double) { return kClear; }, 4000, true);
    ASSERT_EQ(move.status(), PolarMoveStatus::kDone) << p.turn_rad;
    EXPECT_TRUE(move.reverse());
    const double heading = wrapAngle(start.theta + p.turn_rad);
    EXPECT_NEAR(wrapAngle(run.pose.theta - heading), 0.0, move.options().heading_tolerance_rad + 0.01);
    const Eigen::Vector2d u(std::cos(heading), std::sin(heading));
    const Eigen::Vector2d d = run.pose.position() - start.position();
    EXPECT_NEAR(d.dot(u), -p.distance_m, tol_distance + 1e-9) << "behind the turned robot";
    EXPECT_LT(std::abs(u.x() * d.y() - u.y() * d.x()), 0.02 * p.distance_m + 1e-4);
    EXPECT_NEAR((move.target().position() - (start.position() - p.distance_m * u)).norm(), 0.0, 1e-12);
    EXPECT_NEAR(move.progress_m(), p.distance_m, tol_distance + 1e-9);
    // The commands: in place, then backwards.
    PolarMove again(kSectors, {});
    again.start(0.0, start, p, true);
    Pose2 pose = start;
    for (int i = 0; i < 4000 && again.running(); ++i) {
      const VelocityCommand c = again.update(i * kDt, pose, kClear);
      min_v = std::min(min_v, c.v_m_per_s);
      max_v = std::max(max_v, c.v_m_per_s);
      pose = integrateArc(pose, {c.v_m_per_s * kDt, c.omega_rad_per_s * kDt});
    }
    EXPECT_LT(min_v, -0.5 * move.options().drive_speed_m_per_s);
    EXPECT_EQ(max_v, 0.0);
  }
  // Something in front does not stop a reverse move; something behind does, after 3 cm.
  IrReadings front = kClear;
  front[2] = front[3] = 900;
  execute(&move, start, {0.0, 0.06}, [&](const Pose2&, double) { return front; }, 4000, true);
  EXPECT_EQ(move.status(), PolarMoveStatus::kDone);
  execute(&move, start, {0.0, 0.06}, seenFrom({6}, 0.03), 4000, true);
  EXPECT_EQ(move.status(), PolarMoveStatus::kBlocked);
  EXPECT_GT(move.progress_m(), 0.03);
  EXPECT_LT(move.progress_m(), 0.03 + 2 * move.options().drive_speed_m_per_s * kDt + 1e-9);
  // The next forward start is a forward move again, and the rear sensors do not stop it.
  execute(&move, start, {0.0, 0.06}, seenFrom({6, 7}, 0.0));
  EXPECT_FALSE(move.reverse());
  EXPECT_EQ(move.status(), PolarMoveStatus::kDone);
}

TEST(PolarMove, TurnsTheShortWayInPlace) {
  PolarMove move(kSectors, {});
  const Pose2 start{0.0, 0.0, 3.0};
  move.start(0.0, start, {1.5 * kPi, 0.05});  // = −π/2: turn clockwise
  const VelocityCommand c = move.update(0.0, start, kClear);
  EXPECT_EQ(move.status(), PolarMoveStatus::kTurning);
  EXPECT_EQ(c.v_m_per_s, 0.0);
  EXPECT_LT(c.omega_rad_per_s, 0.0);
  EXPECT_NEAR(move.target().theta, wrapAngle(3.0 - kPi / 2), 1e-12);
}

TEST(PolarMove, StopsEarlyOnAnObstacleAhead) {
  PolarMove move(kSectors, {});
  // The obstacle appears on the front-right sensor once 4 cm are driven.
  // (The readings are taken before each update, from the previous tick's progress, so the robot may
  // cover two ticks at cruising speed beyond 4 cm.)
  const MoveRun run = execute(&move, {0.0, 0.0, 0.0}, {0.3, 0.10}, seenFrom({3}, 0.04));
  EXPECT_EQ(move.status(), PolarMoveStatus::kBlocked);
  EXPECT_GT(move.progress_m(), 0.04);
  EXPECT_LT(move.progress_m(), 0.04 + 2 * move.options().drive_speed_m_per_s * kDt + 1e-9);
  EXPECT_LT(move.remaining_m(), 0.06);
  EXPECT_FALSE(run.drove_forward_while_blocked);
  EXPECT_EQ(move.update(run.t + kDt, run.pose, kClear).v_m_per_s, 0.0);  // stays stopped
  EXPECT_STREQ(toString(move.status()), "blocked");
}

TEST(PolarMove, ObstacleInFrontDoesNotStopTheTurnButTheDrive) {
  PolarMove move(kSectors, {});
  IrReadings ir = kClear;
  ir[2] = 900;  // something right in front for the whole move
  const MoveRun run = execute(&move, {0.0, 0.0, 0.0}, {1.0, 0.1}, [&](const Pose2&, double) { return ir; });
  EXPECT_EQ(move.status(), PolarMoveStatus::kBlocked);
  EXPECT_NEAR(run.pose.theta, 1.0, move.options().heading_tolerance_rad + 1e-9);  // turned
  EXPECT_LT(move.progress_m(), 1e-9);                                             // never drove
  EXPECT_FALSE(run.drove_forward_while_blocked);
  // Side and rear sensors do not block.
  PolarMove other(kSectors, {});
  IrReadings side = kClear;
  side[0] = side[5] = side[6] = 900;
  execute(&other, {0.0, 0.0, 0.0}, {0.0, 0.05}, [&](const Pose2&, double) { return side; });
  EXPECT_EQ(other.status(), PolarMoveStatus::kDone);
}

// max_deflection_m: something seen by one front flank only (the ±45° sensors 1 and 4) shifts the line
// away from it at the drive speed, up to the budget; the sensors looking ahead, both flanks at once or
// the budget spent block as before, and with the default (0) any front reading blocks (the paper).
TEST(PolarMove, AnObstacleOnOneFlankShiftsTheLineAsideUpToTheBudget) {
  PolarMoveOptions o;
  o.max_deflection_m = 0.04;
  // A corner on the left between 3 and 8 cm ahead, reaching to 1.5 cm left of the line: the left flank
  // sees it while the robot is less than 1.5 cm right of the line. The line moves at the drive speed and
  // the robot follows it with the steering's lag, so it needs more line than the 1.5 cm it moves aside.
  for (const int side : {1, -1}) {
    PolarMoveOptions wide = o;
    wide.max_deflection_m = 0.1;
    PolarMove move(kSectors, wide);
    auto corner = [&](const Pose2& pose, double progress) {
      IrReadings ir = kClear;
      if (progress > 0.03 && progress < 0.08 && side * pose.y > -0.015) ir[side > 0 ? 1 : 4] = 400;
      return ir;
    };
    const MoveRun run = execute(&move, {0.0, 0.0, 0.0}, {0.0, 0.15}, corner);
    EXPECT_EQ(move.status(), PolarMoveStatus::kDone) << side;
    EXPECT_GT(move.deflected_m(), 0.01) << side;
    EXPECT_LT(move.deflected_m(), wide.max_deflection_m) << side;
    EXPECT_LT(side * run.pose.y, -0.01) << "passed on the side away from the corner";
    EXPECT_NEAR(run.pose.x, 0.15, 0.01);
  }
  // Seen all along from 3 cm on: the line moves by the budget, then the move is blocked.
  PolarMove wall(kSectors, o);
  const auto left_wall = seenFrom({1}, 0.03);
  const MoveRun slid = execute(&wall, {0.0, 0.0, 0.0}, {0.0, 0.3}, left_wall);
  EXPECT_EQ(wall.status(), PolarMoveStatus::kBlocked);
  EXPECT_NEAR(wall.deflected_m(), o.max_deflection_m, 1e-12);
  EXPECT_LT(slid.pose.y, 0.0);
  EXPECT_LT(wall.progress_m(), 0.3);
  // Straight ahead, or both flanks: blocked at once, not moved aside.
  for (const std::vector<int>& sensors : {std::vector<int>{2}, std::vector<int>{3}, std::vector<int>{1, 4}}) {
    PolarMove move(kSectors, o);
    execute(&move, {0.0, 0.0, 0.0}, {0.0, 0.15}, seenFrom(sensors, 0.03));
    EXPECT_EQ(move.status(), PolarMoveStatus::kBlocked) << sensors.size();
    EXPECT_EQ(move.deflected_m(), 0.0) << sensors.size();
  }
  // The line moves at the drive speed from the first tick of the drive, not by the time the turn took.
  PolarMove turned(kSectors, o);
  IrReadings flank = kClear;
  flank[1] = 400;
  Pose2 pose{0.0, 0.0, 0.0};
  turned.start(0.0, pose, {kPi / 2, 0.2});
  int tick = 0;
  for (; tick < 400 && turned.status() != PolarMoveStatus::kDriving; ++tick) {
    const VelocityCommand c = turned.update(tick * kDt, pose, flank);
    pose = integrateArc(pose, {c.v_m_per_s * kDt, c.omega_rad_per_s * kDt});
  }
  ASSERT_EQ(turned.status(), PolarMoveStatus::kDriving);
  ASSERT_GT(tick, 10) << "the test needs a turn of several ticks";
  EXPECT_GT(turned.deflected_m(), 0.0);
  EXPECT_LE(turned.deflected_m(), o.drive_speed_m_per_s * kDt + 1e-12);
  // The default: a flank reading blocks.
  PolarMove paper(kSectors, {});
  const MoveRun stopped = execute(&paper, {0.0, 0.0, 0.0}, {0.0, 0.15}, left_wall);
  EXPECT_EQ(paper.status(), PolarMoveStatus::kBlocked);
  EXPECT_EQ(paper.deflected_m(), 0.0);
  EXPECT_FALSE(stopped.drove_forward_while_blocked);
  o.max_deflection_m = -0.01;
  try {
    o.validate();
    FAIL() << "a negative max_deflection_m accepted";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("max_deflection_m"), std::string::npos) << e.what();
  }
}

TEST(PolarMove, TimesOutWhenOdometryDoesNotMove) {
  PolarMove move(kSectors, {});
  const Pose2 stuck{0.0, 0.0, 0.0};
  move.start(0.0, stuck, {0.0, 0.05});
  const double timeout = move.timeout_s();
  EXPECT_NEAR(timeout, 2.5 * (0.05 / 0.04) + 3.0, 1e-12);
  int ticks = 0;
  while (move.running() && ticks < 10000) move.update(++ticks * kDt, stuck, kClear);
  EXPECT_EQ(move.status(), PolarMoveStatus::kTimedOut);
  EXPECT_NEAR(ticks * kDt, timeout, kDt + 1e-9);
}

// Where a move's time went (the homing node's warning when one times out): control steps, the longest
// gap between them, and how long the turn took.
TEST(PolarMove, CountsItsStepsTheLongestGapAndTheTurnsDuration) {
  PolarMove move(kSectors, {});
  const Pose2 start{0.0, 0.0, 0.0};
  const MoveRun run = execute(&move, start, {kPi / 2, 0.05}, clear);
  ASSERT_EQ(move.status(), PolarMoveStatus::kDone);
  EXPECT_EQ(move.updates(), run.ticks);
  EXPECT_NEAR(move.longest_update_gap_s(), kDt, 1e-12);  // the first step at t = 0 has no gap
  // The turn of 90° at up to 1.5 rad/s, slower near the end: longer than at full speed, and done
  // before the drive's 1.25 s at the cruising speed.
  EXPECT_GT(move.turn_duration_s(), (kPi / 2) / move.options().max_turn_speed_rad_per_s);
  EXPECT_LT(move.turn_duration_s(), run.t - 0.05 / move.options().drive_speed_m_per_s);

  // A controller that was not scheduled for 3 s: the gap is reported, and the turn's time includes it.
  move.start(0.0, start, {1.0, 0.05});
  move.update(0.0, start, kClear);
  move.update(3.0, start, kClear);
  EXPECT_EQ(move.status(), PolarMoveStatus::kTurning);
  EXPECT_EQ(move.updates(), 2);
  EXPECT_NEAR(move.longest_update_gap_s(), 3.0, 1e-12);
  EXPECT_NEAR(move.turn_duration_s(), 3.0, 1e-12);
  // A new move starts its own counts.
  move.start(5.0, start, {0.0, 0.05});
  EXPECT_EQ(move.updates(), 0);
  EXPECT_EQ(move.longest_update_gap_s(), 0.0);
  EXPECT_EQ(move.turn_duration_s(), 0.0);
}

TEST(PolarMove, StartTowardsAGoal) {
  PolarMove move(kSectors, {});
  const Pose2 start{1.0, 1.0, -0.5};
  const Eigen::Vector2d goal(0.9, 1.15);
  move.startTowards(0.0, start, goal);
  EXPECT_NEAR(move.motion().distance_m, std::hypot(0.1, 0.15), 1e-12);
  EXPECT_NEAR(move.target().x, goal.x(), 1e-12);
  EXPECT_NEAR(move.target().y, goal.y(), 1e-12);
  const MoveRun run = execute(&move, start, move.motion(), clear);
  EXPECT_EQ(move.status(), PolarMoveStatus::kDone);
  EXPECT_LT((run.pose.position() - goal).norm(), 0.004);
  // A goal at the start position: a zero move, done at once.
  move.startTowards(0.0, start, start.position());
  EXPECT_EQ(move.motion().distance_m, 0.0);
  EXPECT_EQ(move.motion().turn_rad, 0.0);
  move.update(0.0, start, kClear);
  EXPECT_EQ(move.status(), PolarMoveStatus::kDone);
}

TEST(PolarMove, CancelAndBadInput) {
  PolarMove move(kSectors, {});
  EXPECT_EQ(move.status(), PolarMoveStatus::kIdle);
  EXPECT_EQ(move.update(0.0, {}, kClear).omega_rad_per_s, 0.0);
  EXPECT_THROW(move.start(0.0, {}, {0.0, -0.1}), InvalidArgument);
  EXPECT_THROW(move.start(0.0, {}, {std::nan(""), 0.1}), InvalidArgument);
  EXPECT_THROW(move.start(0.0, {std::nan(""), 0.0, 0.0}, {0.0, 0.1}), InvalidArgument);
  EXPECT_EQ(move.status(), PolarMoveStatus::kIdle);
  move.start(0.0, {}, {1.0, 0.1});
  EXPECT_TRUE(move.running());
  EXPECT_THROW(move.update(0.0, {}, IrReadings(5, 0)), InvalidArgument);
  move.cancel();
  EXPECT_FALSE(move.running());
  EXPECT_EQ(move.update(0.05, {}, kClear).omega_rad_per_s, 0.0);
}

// The primitive on the simulated robot: Box2D physics with acceleration limits, quantised encoders,
// wheel odometry at 50 Hz, control at 20 Hz. The encoders' random error is switched off (with it the
// true heading after this move scatters by σ ≈ 2.6°: 1.1° from the turn, 2.4° from the 25 cm drive,
// config/odometry.yaml), so that the true motion must match p.
TEST(PolarMove, OnTheSimulatedRobot) {
  RobotDescription robot = loadRobotDescription(std::string(VGN_SOURCE_DIR) + "/config/robot.yaml");
  robot.encoders.random_variance_per_m = 0.0;
  Arena arena;
  arena.name = "empty";
  arena.width_m = arena.height_m = 1.0;
  arena.wall.reflectance = 0.9;
  Simulation sim(arena, robot, SimulationOptions{});
  const Pose2 start{-0.1, -0.1, 0.2};
  std::string why;
  ASSERT_TRUE(sim.setPose(start, &why)) << why;
  WheelOdometry odometry(robot.drive, PathIntegratorOptions{});
  PolarMove move(IrSectors(robot.ir.sensors), {});
  const PolarMotion p{degToRad(-120.0), 0.25};
  move.start(0.0, odometry.pose(), p);
  IrReadings ir(8, 0);
  SimulationStep out;
  while (move.running() && sim.time_s() < 30.0) {
    sim.step(&out);
    if (out.encoders_due) {
      ASSERT_TRUE(odometry.addTicks(out.ticks.left, out.ticks.right, 0.02, &why)) << why;
    }
    if (out.ir_due) ir = out.ir;
    if (sim.steps() % 5 == 0) {
      const VelocityCommand c = move.update(sim.time_s(), odometry.pose(), ir);
      sim.setCommand(c.v_m_per_s, c.omega_rad_per_s);
    }
  }
  for (int i = 0; i < 20; ++i) sim.step(&out);  // come to rest
  ASSERT_EQ(move.status(), PolarMoveStatus::kDone);
  const Pose2 goal = applyMotion(start, p);
  // The controller reaches p on odometry within its tolerances ...
  const Pose2 odometry_goal = applyMotion(Pose2{}, p);
  EXPECT_LT((odometry.pose().position() - odometry_goal.position()).norm(), 0.003);
  EXPECT_LT(std::abs(wrapAngle(odometry.pose().theta - odometry_goal.theta)), degToRad(1.0) + 0.01);
  // ... and so does the robot: tick quantisation (1/12 mm) and the braking at the wheel acceleration
  // limit (v²/2a ≈ 0.03 mm from the final approach speed) add well under a millimetre.
  EXPECT_LT((sim.pose().position() - goal.position()).norm(), 0.004);
  EXPECT_LT(std::abs(wrapAngle(sim.pose().theta - goal.theta)), degToRad(1.0) + 0.012);
  EXPECT_LT(sim.time_s(), 2.5 * (std::abs(p.turn_rad) / 1.5 + p.distance_m / 0.04));
}

// The move goal's request type, fuzzed: every goal is refused with a reason, or accepted with a finite
// wrapped turn and a finite timeout (turn 1e308 "succeeded" before, issue 11).
TEST(PolarMove, SeededFuzzOfMoveGoals) {
  const double inf = std::numeric_limits<double>::infinity();
  const double values[] = {0.0, 0.5, -3.0, 7.0, 999.0, 1e3 + 1, 1e308, -1e308, inf, -inf, std::nan(""), 1e-300, 2e5};
  std::uint64_t state = 3;
  auto pick = [&] {
    state = state * 6364136223846793005ULL + 1442695040888963407ULL;
    return values[(state >> 33) % (sizeof(values) / sizeof(values[0]))];
  };
  int accepted = 0;
  for (int round = 0; round < 500; ++round) {
    const PolarMotion goal{pick(), std::abs(pick()) * (round % 3 == 0 ? -1.0 : 1.0)};
    const std::string why = polarMotionProblem(goal);
    PolarMove move(kSectors, {});
    if (!why.empty()) {
      EXPECT_THROW(move.start(0.0, {0, 0, 0}, goal), InvalidArgument) << why;
      continue;
    }
    ++accepted;
    move.start(0.0, {0, 0, 0}, goal);
    EXPECT_TRUE(std::isfinite(move.timeout_s())) << goal.turn_rad;
    EXPECT_LE(move.timeout_s(), 1e7) << goal.turn_rad << " " << goal.distance_m;
  }
  EXPECT_GT(accepted, 0);
  EXPECT_NE(polarMotionProblem({1e308, 0.1}), "");
  EXPECT_EQ(polarMotionProblem({7.0, 0.1}), "");  // wrapped
}

}  // namespace
}  // namespace vgn
