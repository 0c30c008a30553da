// rostest checker for the simulated robot (sim.test): commands move the robot; snapshots arrive at
// the configured rate and size; odometry stays within sigma_bound·σ of the truth along a driven
// square; a cmd_vel with NaN is ignored with a warning and the robot keeps working.
#include <cmath>
#include <cstdio>
#include <mutex>
#include <vector>

#include <geometry_msgs/Twist.h>
#include <gtest/gtest.h>
#include <nav_msgs/Odometry.h>
#include <ros/ros.h>
#include <rosgraph_msgs/Log.h>
#include <std_srvs/Trigger.h>

#include "view_graph_nav/IrReadings.h"
#include "view_graph_nav/Snapshot.h"
#include "view_graph_nav/ros/conversions.h"

namespace vgn {
namespace {

struct Latest {
  std::mutex mutex;
  nav_msgs::Odometry odom;
  nav_msgs::Odometry truth;
  bool have_odom = false;
  bool have_truth = false;
  std::vector<view_graph_nav::Snapshot> snapshots;
  std::vector<view_graph_nav::IrReadings> ir;
  std::vector<rosgraph_msgs::Log> warnings;
};

Latest g_latest;

void onOdom(const nav_msgs::Odometry& m) {
  std::lock_guard<std::mutex> lock(g_latest.mutex);
  g_latest.odom = m;
  g_latest.have_odom = true;
}
void onTruth(const nav_msgs::Odometry& m) {
  std::lock_guard<std::mutex> lock(g_latest.mutex);
  g_latest.truth = m;
  g_latest.have_truth = true;
}
void onSnapshot(const view_graph_nav::Snapshot& m) {
  std::lock_guard<std::mutex> lock(g_latest.mutex);
  g_latest.snapshots.push_back(m);
}
void onIr(const view_graph_nav::IrReadings& m) {
  std::lock_guard<std::mutex> lock(g_latest.mutex);
  g_latest.ir.push_back(m);
}
void onLog(const rosgraph_msgs::Log& m) {
  if (m.level < rosgraph_msgs::Log::WARN) return;
  std::lock_guard<std::mutex> lock(g_latest.mutex);
  g_latest.warnings.push_back(m);
}

Pose2 poseOf(const nav_msgs::Odometry& m) {
  Pose2 p;
  fromPoseMsg(m.pose.pose, &p);
  return p;
}

class SimTest : public ::testing::Test {
 protected:
  void SetUp() override {
    cmd_ = nh_.advertise<geometry_msgs::Twist>("cmd_vel", 1);
    ASSERT_TRUE(ros::service::waitForService("arena_sim/reset", ros::Duration(60.0)));
    ASSERT_TRUE(ros::service::waitForService("odometry/reset", ros::Duration(60.0)));
    ASSERT_TRUE(waitFor([] { return g_latest.have_odom && g_latest.have_truth; }, 30.0));
    for (int i = 0; i < 50 && cmd_.getNumSubscribers() == 0; ++i) ros::WallDuration(0.1).sleep();
    ASSERT_GT(cmd_.getNumSubscribers(), 0u);
    resetBoth();
  }

  void TearDown() override { stop(); }

  // Waits (wall time) until pred() holds, with the data lock held while evaluating it.
  template <typename Pred>
  bool waitFor(Pred pred, double timeout_wall_s) {
    const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(timeout_wall_s);
    while (ros::WallTime::now() < end && ros::ok()) {
      {
        std::lock_guard<std::mutex> lock(g_latest.mutex);
        if (pred()) return true;
      }
      ros::WallDuration(0.005).sleep();
    }
    return false;
  }

  void sleepSim(double seconds) { ros::Duration(seconds).sleep(); }

  void resetBoth() {
    stop();
    sleepSim(0.3);
    std_srvs::Trigger trigger;
    ASSERT_TRUE(ros::service::call("arena_sim/reset", trigger));
    ASSERT_TRUE(trigger.response.success) << trigger.response.message;
    sleepSim(0.2);
    ASSERT_TRUE(ros::service::call("odometry/reset", trigger));
    sleepSim(0.2);
    std::lock_guard<std::mutex> lock(g_latest.mutex);
    origin_ = poseOf(g_latest.truth);
  }

  void send(double v, double w) {
    geometry_msgs::Twist t;
    t.linear.x = v;
    t.angular.z = w;
    cmd_.publish(t);
  }
  void stop() {
    for (int i = 0; i < 3; ++i) {
      send(0.0, 0.0);
      ros::WallDuration(0.01).sleep();
    }
  }
  Pose2 odomPose() {
    std::lock_guard<std::mutex> lock(g_latest.mutex);
    return poseOf(g_latest.odom);
  }
  // Truth expressed in the odom frame (odom's origin = the true pose at the last reset).
  Pose2 truthInOdom() {
    std::lock_guard<std::mutex> lock(g_latest.mutex);
    return between(origin_, poseOf(g_latest.truth));
  }

  ros::NodeHandle nh_;
  ros::NodeHandle pnh_{"~"};
  ros::Publisher cmd_;
  Pose2 origin_;
};

TEST_F(SimTest, SnapshotsArriveAtTheConfiguredRateAndSize) {
  const int pixels = pnh_.param("expected_pixels", 72);
  const double rate = pnh_.param("expected_snapshot_rate_hz", 10.0);
  {
    std::lock_guard<std::mutex> lock(g_latest.mutex);
    g_latest.snapshots.clear();
  }
  const ros::Time start = ros::Time::now();
  sleepSim(5.0);
  const ros::Time end = ros::Time::now();
  std::lock_guard<std::mutex> lock(g_latest.mutex);
  std::size_t in_window = 0;
  for (const auto& s : g_latest.snapshots) {
    EXPECT_EQ(static_cast<int>(s.intensities.size()), pixels);
    for (float v : s.intensities) {
      EXPECT_GE(v, 0.0f);
      EXPECT_LE(v, 255.0f);
    }
    EXPECT_EQ(s.header.frame_id, "base_link");
    if (s.header.stamp >= start && s.header.stamp <= end) ++in_window;
  }
  // Under CPU load a node may drop a message (ROS queues are bounded), so allow 10 % fewer snapshots than
  // the rate gives, but never more, and every gap must be a whole number of periods (sim time).
  const double expected = rate * (end - start).toSec();
  EXPECT_LE(static_cast<double>(in_window), expected + 1.5) << "window " << (end - start).toSec() << " s";
  EXPECT_GE(static_cast<double>(in_window), 0.9 * expected - 1.5) << "window " << (end - start).toSec() << " s";
  int one_period = 0;
  for (std::size_t i = 1; i < g_latest.snapshots.size(); ++i) {
    const double periods =
        (g_latest.snapshots[i].header.stamp - g_latest.snapshots[i - 1].header.stamp).toSec() * rate;
    EXPECT_GE(periods, 0.79);
    EXPECT_NEAR(periods, std::round(periods), 0.21);
    one_period += std::round(periods) == 1.0 ? 1 : 0;
  }
  EXPECT_GE(one_period, static_cast<int>(0.9 * static_cast<double>(g_latest.snapshots.size() - 1)));
  // IR readings arrive too, one value per sensor.
  ASSERT_FALSE(g_latest.ir.empty());
  EXPECT_EQ(g_latest.ir.back().values.size(), 8u);
}

TEST_F(SimTest, CmdVelMovesTheRobot) {
  const Pose2 before = truthInOdom();
  const ros::Time start = ros::Time::now();
  while ((ros::Time::now() - start).toSec() < 2.0) {
    send(0.05, 0.0);
    sleepSim(0.05);
  }
  stop();
  sleepSim(0.3);
  const Pose2 after = truthInOdom();
  EXPECT_NEAR(after.x - before.x, 0.1, 0.02);  // 0.05 m/s for 2 s (acceleration and message delays)
  EXPECT_NEAR(after.y - before.y, 0.0, 0.005);
  // Odometry saw the motion too.
  EXPECT_NEAR(odomPose().x, after.x, 0.01);
}

TEST_F(SimTest, OdometryStaysWithinSigmaBoundAlongASquare) {
  const double side = pnh_.param("square_side_m", 0.3);
  const double speed = pnh_.param("speed_m_per_s", 0.05);
  const double bound = pnh_.param("sigma_bound", 3.0);
  for (int corner = 0; corner < 4; ++corner) {
    // Straight, closed loop on odometry.
    const Pose2 side_start = odomPose();
    while (ros::ok()) {
      const Pose2 p = odomPose();
      const double along = std::hypot(p.x - side_start.x, p.y - side_start.y);
      if (along >= side) break;
      const double heading_error = wrapAngle(side_start.theta - p.theta);
      send(std::min(speed, 0.02 + (side - along)), 2.0 * heading_error);
      sleepSim(0.02);
    }
    stop();
    // Turn left by 90° on odometry.
    const double target = wrapAngle(side_start.theta + kPi / 2);
    while (ros::ok()) {
      const double e = wrapAngle(target - odomPose().theta);
      if (std::abs(e) < degToRad(0.5)) break;
      send(0.0, std::clamp(3.0 * e, -0.8, 0.8));
      sleepSim(0.02);
    }
    stop();
    sleepSim(0.3);

    nav_msgs::Odometry odom;
    {
      std::lock_guard<std::mutex> lock(g_latest.mutex);
      odom = g_latest.odom;
    }
    const Pose2 estimate = poseOf(odom);
    const Pose2 truth = truthInOdom();
    const Eigen::Matrix3d c = fromCovariance6(odom.pose.covariance);
    const double ex = estimate.x - truth.x;
    const double ey = estimate.y - truth.y;
    const double et = wrapAngle(estimate.theta - truth.theta);
    SCOPED_TRACE("corner " + std::to_string(corner));
    std::printf("square corner %d: error/sigma x %.2f, y %.2f, heading %.2f (sigma %.2f mm, %.2f mm, %.2f deg)\n",
                corner, std::abs(ex) / std::sqrt(c(0, 0)), std::abs(ey) / std::sqrt(c(1, 1)),
                std::abs(et) / std::sqrt(c(2, 2)), 1e3 * std::sqrt(c(0, 0)), 1e3 * std::sqrt(c(1, 1)),
                radToDeg(std::sqrt(c(2, 2))));
    ASSERT_GT(c(0, 0), 0.0);
    ASSERT_GT(c(1, 1), 0.0);
    ASSERT_GT(c(2, 2), 0.0);
    EXPECT_LT(std::abs(ex), bound * std::sqrt(c(0, 0))) << "x error " << ex << " sigma " << std::sqrt(c(0, 0));
    EXPECT_LT(std::abs(ey), bound * std::sqrt(c(1, 1))) << "y error " << ey << " sigma " << std::sqrt(c(1, 1));
    EXPECT_LT(std::abs(et), bound * std::sqrt(c(2, 2))) << "heading error " << et << " sigma " << std::sqrt(c(2, 2));
    // The covariance published is symmetric and the robot really drove the square.
    EXPECT_NEAR(c(0, 1), c(1, 0), 1e-12);
    EXPECT_GT(std::hypot(truth.x, truth.y) + (corner == 3 ? side : 0.0), 0.5 * side);
  }
}

TEST_F(SimTest, NanCommandIsIgnoredWithAWarningAndTheRobotKeepsWorking) {
  {
    std::lock_guard<std::mutex> lock(g_latest.mutex);
    g_latest.warnings.clear();
  }
  geometry_msgs::Twist bad;
  bad.linear.x = std::nan("");
  bad.angular.z = 0.1;
  for (int i = 0; i < 5; ++i) {
    cmd_.publish(bad);
    sleepSim(0.05);
  }
  ASSERT_TRUE(waitFor(
      [] {
        for (const auto& w : g_latest.warnings) {
          if (w.name == "/arena_sim" && w.msg.find("non-finite") != std::string::npos) return true;
        }
        return false;
      },
      10.0));
  const Pose2 still = truthInOdom();
  EXPECT_TRUE(std::isfinite(still.x) && std::isfinite(still.y) && std::isfinite(still.theta));
  EXPECT_NEAR(still.x, 0.0, 1e-3);  // did not move on the bad command
  const ros::Time start = ros::Time::now();
  while ((ros::Time::now() - start).toSec() < 1.0) {
    send(0.05, 0.0);
    sleepSim(0.05);
  }
  stop();
  sleepSim(0.2);
  EXPECT_GT(truthInOdom().x, 0.03);
}

}  // namespace
}  // namespace vgn

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "sim_checker");
  ros::NodeHandle nh;
  ros::Subscriber a = nh.subscribe("odom", 50, vgn::onOdom);
  ros::Subscriber b = nh.subscribe("base_pose_ground_truth", 50, vgn::onTruth);
  ros::Subscriber c = nh.subscribe("snapshot", 50, vgn::onSnapshot);
  ros::Subscriber d = nh.subscribe("ir", 50, vgn::onIr);
  ros::Subscriber e = nh.subscribe("/rosout", 100, vgn::onLog);
  ros::AsyncSpinner spinner(2);
  spinner.start();
  const int result = RUN_ALL_TESTS();
  spinner.stop();
  return result;
}
