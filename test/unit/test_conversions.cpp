// Message conversions of the ROS layer (ros/conversions.h): round trips, REP-103 yaw, covariance
// layout, refusals of non-finite input. No roscore needed.
#include "view_graph_nav/ros/conversions.h"

#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "view_graph_nav/core/errors.h"

namespace vgn {
namespace {

TEST(Conversions, PoseRoundTripsThroughPoseAndPose2D) {
  for (double theta : {0.0, 0.7, -2.9, kPi}) {
    const Pose2 p{0.3, -1.2, theta};
    Pose2 back;
    ASSERT_TRUE(fromPoseMsg(toPoseMsg(p), &back));
    EXPECT_NEAR(back.x, p.x, 1e-12);
    EXPECT_NEAR(back.y, p.y, 1e-12);
    EXPECT_NEAR(std::abs(wrapAngle(back.theta - p.theta)), 0.0, 1e-12);
    ASSERT_TRUE(fromPose2DMsg(toPose2DMsg(p), &back));
    EXPECT_DOUBLE_EQ(back.theta, p.theta);
  }
  // REP-103: a positive yaw is a counter-clockwise turn about +z.
  const geometry_msgs::Pose m = toPoseMsg({0.0, 0.0, kPi / 2});
  EXPECT_NEAR(m.orientation.z, std::sqrt(0.5), 1e-12);
  EXPECT_NEAR(m.orientation.w, std::sqrt(0.5), 1e-12);
}

TEST(Conversions, NonFiniteOrDegenerateMessagesAreRefused) {
  Pose2 p;
  geometry_msgs::Pose m = toPoseMsg({1.0, 2.0, 0.5});
  m.position.x = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(fromPoseMsg(m, &p));
  m = toPoseMsg({1.0, 2.0, 0.5});
  m.orientation.x = m.orientation.y = m.orientation.z = m.orientation.w = 0.0;
  EXPECT_FALSE(fromPoseMsg(m, &p));
  geometry_msgs::Pose2D d;
  d.theta = std::numeric_limits<double>::infinity();
  EXPECT_FALSE(fromPose2DMsg(d, &p));
}

TEST(Conversions, HugeTurnsAreRefusedNotWrapped) {
  // Wrapping 1e308 rad gives a number without meaning; the physical range (|θ| <= kMaxAngleRad) refuses it.
  geometry_msgs::Pose2D d;
  d.theta = 1e308;
  Pose2 p{7.0, 7.0, 7.0};
  std::string why;
  EXPECT_FALSE(fromPose2DMsg(d, &p, &why));
  EXPECT_NE(why.find("1e+308"), std::string::npos) << why;
  EXPECT_EQ(p.x, 7.0);  // untouched
  d.theta = 0.5 - 4.0 * M_PI;  // a few turns: wrapped
  ASSERT_TRUE(fromPose2DMsg(d, &p));
  EXPECT_NEAR(p.theta, 0.5, 1e-12);
  d.theta = 0.0;
  d.x = 1e30;
  try {
    requirePose2DMsg(d, "odometry_pose");
    FAIL() << "a 1e30 m coordinate was accepted";
  } catch (const InvalidArgument& e) {
    EXPECT_EQ(std::string(e.what()).rfind("odometry_pose: ", 0), 0u) << e.what();
  }
}

TEST(Conversions, CovarianceLayoutIsRowMajorWithUnestimatedAxesLarge) {
  Eigen::Matrix3d c;
  c << 1.0, 0.1, 0.2, 0.1, 2.0, 0.3, 0.2, 0.3, 3.0;
  const Covariance6 six = toCovariance6(c);
  EXPECT_DOUBLE_EQ(six[0], 1.0);       // xx
  EXPECT_DOUBLE_EQ(six[1], 0.1);       // xy
  EXPECT_DOUBLE_EQ(six[5], 0.2);       // x yaw
  EXPECT_DOUBLE_EQ(six[35], 3.0);      // yaw yaw
  EXPECT_DOUBLE_EQ(six[14], kUnestimatedVariance);  // zz
  EXPECT_TRUE(fromCovariance6(six).isApprox(c, 0.0));
  EXPECT_TRUE(fromArray9(toArray9(c)).isApprox(c, 0.0));
  EXPECT_DOUBLE_EQ(toArray9(c)[2], 0.2);  // row-major
}

TEST(Conversions, SnapshotRoundTripsInFloatPrecision) {
  Snapshot s;
  for (int i = 0; i < 72; ++i) s.values.push_back(100.0 + 0.5 * i + 0.123);
  const Snapshot back = fromSnapshotMsg(toSnapshotMsg(s));
  ASSERT_EQ(back.size(), 72);
  for (int i = 0; i < 72; ++i) EXPECT_NEAR(back[i], s[i], 1e-4);
}

TEST(Conversions, ViewGraphMessageBecomesTheCoreGraph) {
  view_graph_nav::ViewGraph msg;
  for (int i = 0; i < 3; ++i) {
    view_graph_nav::ViewGraphNode n;
    n.id = i;
    n.pose = toPose2DMsg({0.1 * i, -0.2 * i, 0.3 * i});
    n.snapshot = std::vector<float>(72, 50.0f + static_cast<float>(i));
    if (i == 1) n.dead_end_bearings = {0.5};
    msg.nodes.push_back(n);
  }
  view_graph_nav::ViewGraphEdge e;
  e.a = 0;
  e.b = 1;
  e.kind = view_graph_nav::ViewGraphEdge::TRAVERSABLE;
  e.measurements = 4;
  msg.edges.push_back(e);
  e.a = 1;
  e.b = 2;
  e.kind = view_graph_nav::ViewGraphEdge::NON_TRAVERSABLE;
  e.measurements = 0;
  msg.edges.push_back(e);
  EdgeMeasurementCounts counts;
  const ViewGraph g = fromViewGraphMsg(msg, &counts);
  ASSERT_EQ(g.nodeCount(), 3);
  EXPECT_NEAR(g.node(2).pose.x, 0.2, 1e-12);
  EXPECT_NEAR(g.node(2).pose.theta, 0.6, 1e-12);
  ASSERT_EQ(g.node(1).dead_end_bearings_rad.size(), 1u);
  ASSERT_NE(g.findEdge(1, 2), nullptr);
  EXPECT_EQ(g.findEdge(1, 2)->kind, EdgeKind::kNonTraversable);
  EXPECT_EQ(counts.at({0, 1}), 4);
  // Ids out of order are refused.
  msg.nodes[2].id = 7;
  EXPECT_THROW(fromViewGraphMsg(msg), InvalidArgument);
}

}  // namespace
}  // namespace vgn
