#include "view_graph_nav/sim/simulation.h"

#include <cmath>

#include <gtest/gtest.h>

#include "view_graph_nav/core/errors.h"
#include "view_graph_nav/motion/wheel_odometry.h"
#include "view_graph_nav/sim/consumer_pacing.h"

namespace vgn {
namespace {

const std::string kConfig = std::string(VGN_SOURCE_DIR) + "/config";

struct DriveRecord {
  std::vector<Pose2> poses;
  std::vector<EncoderTicks> ticks;
  std::vector<std::vector<std::uint16_t>> ir;
};

DriveRecord drive(std::uint64_t seed, int steps) {
  const Arena arena = loadArena(kConfig + "/arenas/cluttered_300x300.yaml");
  const RobotDescription robot = loadRobotDescription(kConfig + "/robot.yaml");
  SimulationOptions options;
  options.seed = seed;
  Simulation sim(arena, robot, options);
  DriveRecord run;
  SimulationStep out;
  for (int i = 0; i < steps; ++i) {
    sim.setCommand(0.05, 0.4 * std::sin(0.01 * i));
    sim.step(&out);
    run.poses.push_back(sim.pose());
    if (out.encoders_due) run.ticks.push_back(out.ticks);
    if (out.ir_due) run.ir.push_back(out.ir);
  }
  return run;
}

TEST(Simulation, SameSeedSameRunBitForBit) {
  const DriveRecord a = drive(7, 600);
  const DriveRecord b = drive(7, 600);
  ASSERT_EQ(a.poses.size(), b.poses.size());
  for (std::size_t i = 0; i < a.poses.size(); ++i) {
    ASSERT_EQ(a.poses[i].x, b.poses[i].x);
    ASSERT_EQ(a.poses[i].theta, b.poses[i].theta);
  }
  ASSERT_EQ(a.ticks.size(), b.ticks.size());
  for (std::size_t i = 0; i < a.ticks.size(); ++i) {
    ASSERT_EQ(a.ticks[i].left, b.ticks[i].left);
    ASSERT_EQ(a.ticks[i].right, b.ticks[i].right);
  }
  EXPECT_EQ(a.ir, b.ir);
  // Another seed changes the sensor noise but not the (noise-free) physics.
  const DriveRecord c = drive(8, 600);
  EXPECT_EQ(a.poses.back().x, c.poses.back().x);
  bool ticks_differ = false;
  for (std::size_t i = 0; i < a.ticks.size(); ++i) ticks_differ |= a.ticks[i].left != c.ticks[i].left;
  EXPECT_TRUE(ticks_differ);
}

TEST(Simulation, SensorsAreDueAtTheirRates) {
  const DriveRecord run = drive(1, 1000);  // 10 s at 100 Hz
  EXPECT_EQ(run.ticks.size(), 500u);  // 50 Hz
  EXPECT_EQ(run.ir.size(), 200u);     // 20 Hz
  for (const auto& r : run.ir) EXPECT_EQ(r.size(), 8u);
}

TEST(Simulation, EncoderTicksIntegrateToTheTrueMotion) {
  const Arena arena = loadArena(kConfig + "/arenas/cluttered_300x300.yaml");
  RobotDescription robot = loadRobotDescription(kConfig + "/robot.yaml");
  robot.encoders.random_variance_per_m = 0.0;  // only quantisation left
  Simulation sim(arena, robot, SimulationOptions{});
  WheelOdometry odo(robot.drive, PathIntegratorOptions{});
  SimulationStep out;
  std::string why;
  for (int i = 0; i < 1500; ++i) {
    sim.setCommand(0.04, 0.3);
    sim.step(&out);
    if (out.encoders_due) {
      ASSERT_TRUE(odo.addTicks(out.ticks.left, out.ticks.right, 0.02, &why)) << why;
    }
  }
  const Pose2 truth = between(arena.start, sim.pose());
  EXPECT_NEAR(odo.pose().x, truth.x, 2e-3);
  EXPECT_NEAR(odo.pose().y, truth.y, 2e-3);
  EXPECT_NEAR(wrapAngle(odo.pose().theta - truth.theta), 0.0, 2e-2);
}

TEST(Simulation, InvalidOptionsAreRefused) {
  const Arena arena = loadArena(kConfig + "/arenas/cluttered_300x300.yaml");
  const RobotDescription robot = loadRobotDescription(kConfig + "/robot.yaml");
  SimulationOptions o;
  o.step_s = 0.0;
  EXPECT_THROW(Simulation(arena, robot, o), InvalidArgument);
  o = SimulationOptions{};
  o.encoder_rate_hz = 1000.0;  // more than one reading per step
  EXPECT_THROW(Simulation(arena, robot, o), InvalidArgument);
  Simulation sim(arena, robot, SimulationOptions{});
  EXPECT_THROW(sim.setCommand(std::nan(""), 0.0), InvalidArgument);
}

TEST(ConsumerPacer, HoldsTheClockOnlyForADrivingControllerOrALaggingStream) {
  ConsumerPacer pacer({true, 0.15, 0.3}, {"snapshot", "odom"});
  EXPECT_EQ(pacer.waitingFor(10.0), "");  // nobody reported yet: never wait for a node that is not there
  pacer.onCommand(10.0, true);
  EXPECT_EQ(pacer.waitingFor(10.1), "");
  EXPECT_EQ(pacer.waitingFor(10.2), "cmd_vel");  // the controller is 4 periods late
  pacer.onCommand(10.2, true);
  EXPECT_EQ(pacer.waitingFor(10.2), "");
  pacer.onCommand(10.25, false);  // it stopped the robot: no more commands expected
  EXPECT_EQ(pacer.waitingFor(20.0), "");
  pacer.onStamp(0, 20.0);
  EXPECT_EQ(pacer.waitingFor(20.2), "");
  EXPECT_EQ(pacer.waitingFor(20.4), "snapshot");
  EXPECT_EQ(pacer.giveUp(20.4), "snapshot");  // the renderer died: not waited for until it reports
  EXPECT_EQ(pacer.waitingFor(30.0), "");
  pacer.onStamp(0, 30.0);
  EXPECT_EQ(pacer.waitingFor(30.5), "snapshot");
  pacer.reset();
  EXPECT_EQ(pacer.waitingFor(40.0), "");
  ConsumerPacer off({false, 0.15, 0.3}, {"snapshot"});
  off.onCommand(0.0, true);
  EXPECT_EQ(off.waitingFor(100.0), "");
}

}  // namespace
}  // namespace vgn
