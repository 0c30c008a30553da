#include "view_graph_nav/exploration/route_follower.h"

#include <cmath>

#include <gtest/gtest.h>

#include "view_graph_nav/core/errors.h"

#include "mapper_going_down.h"

namespace vgn {
namespace {

Snapshot view(int kind) {
  Snapshot s;
  for (int i = 0; i < 72; ++i) {
    s.values.push_back(128.0 + 60.0 * std::sin(kTwoPi * (kind + 1) * i / 72.0) + 40.0 * std::cos(0.9 * i * (kind + 2)));
  }
  return s;
}

// A corridor of five skeleton nodes 0.25 m apart along x (node i shows view(i)), and a square detour
// 0 - 5 - 6 - 2 above it.
class Follower : public ::testing::Test {
 protected:
  void SetUp() override {
    const std::vector<Eigen::Vector2d> p{{0, 0}, {0.25, 0}, {0.5, 0}, {0.75, 0}, {1.0, 0}, {0, 0.4}, {0.5, 0.4}};
    for (std::size_t i = 0; i < p.size(); ++i) {
      graph_mapper.addNode(view(static_cast<int>(i)), Pose2{p[i].x(), p[i].y(), 0.0}, 1e-6 * Eigen::Matrix3d::Identity());
    }
    for (NodeId i = 0; i < 4; ++i) graph_mapper.markEdge(i, i + 1, EdgeKind::kTraversable);
    graph_mapper.markEdge(0, 5, EdgeKind::kTraversable);
    graph_mapper.markEdge(5, 6, EdgeKind::kTraversable);
    graph_mapper.markEdge(6, 2, EdgeKind::kTraversable);
    for (NodeId i : {0, 2, 4, 6}) graph_mapper.addDeadEnd(i, -1.5);
    graph_mapper.setReference(0);
  }

  // Answers the follower's requests: the homing trial succeeds and the robot stands at the node,
  // except for the trials listed in `fail` (by target node, once each).
  std::vector<NodeId> drive(RouteFollower* f, std::set<NodeId> fail = {}, std::set<NodeId> avoid = {}) {
    std::vector<NodeId> homed;
    for (int guard = 0; guard < 100; ++guard) {
      const ExplorationRequest r = f->next(t, view(99));
      if (r.type == ExplorationRequest::Type::kFinished) return homed;
      EXPECT_EQ(r.type, ExplorationRequest::Type::kHome);
      EXPECT_TRUE(r.metric_goal_odom.has_value());
      homed.push_back(r.node);
      HomeResult result;
      if (fail.erase(r.node) != 0) {
        result.reason = "repeated_avoidance";
      } else {
        result.success = true;
        result.avoidance_episodes = avoid.erase(r.node) != 0 ? 1 : 0;
        odom = graph_mapper.graph().node(r.node).pose;
        f->onOdometry(t, odom, Eigen::Matrix3d::Zero());
      }
      t += 10.0;
      f->onHomeFinished(t, result, view(r.node));
    }
    ADD_FAILURE() << "the follower did not finish";
    return homed;
  }

  GraphMapper graph_mapper;
  InProcessMapper mapper{&graph_mapper};
  double t = 0.0;
  Pose2 odom;
};

TEST_F(Follower, FollowsThePlannedLegsAndRecalibratesAtEveryNode) {
  RouteFollower f(RoutePlannerOptions{}, &mapper);
  f.start(t, {4, std::nullopt}, 0, odom);
  EXPECT_EQ(drive(&f), (std::vector<NodeId>{1, 2, 3, 4}));
  EXPECT_TRUE(f.status().success);
  EXPECT_EQ(f.status().end_reason, "arrived");
  EXPECT_EQ(f.status().planned_route, (std::vector<NodeId>{0, 1, 2, 3, 4}));
  EXPECT_EQ(f.status().visited, (std::vector<NodeId>{0, 1, 2, 3, 4}));
  EXPECT_EQ(f.status().replans, 0);
  EXPECT_EQ(graph_mapper.reference(), 4);  // recalibrated at the last node
}

TEST_F(Follower, FailedLegRelocalisesAndReplansAroundTheBlockedLink) {
  RoutePlannerOptions nearest;
  nearest.shortcut_links = "nearest";  // no shortcuts in this one cluster: the detour over learned edges
  RouteFollower f(nearest, &mapper);
  f.start(t, {3, std::nullopt}, 0, odom);
  // The leg 1 -> 2 fails; the robot is still near 1 (odometry unchanged), re-localises there (d_corr of
  // view(99) is low, so the nearest node by the estimate), and replans 1 -> 0 -> 5 -> 6 -> 2 -> 3.
  const std::vector<NodeId> homed = drive(&f, {2});
  EXPECT_TRUE(f.status().success) << f.status().end_reason;
  EXPECT_EQ(f.status().failed_legs, 1);
  EXPECT_EQ(f.status().replans, 1);
  ASSERT_EQ(f.status().replanned_routes.size(), 1u);
  EXPECT_EQ(f.status().replanned_routes[0], (std::vector<NodeId>{1, 0, 5, 6, 2, 3}));
  EXPECT_EQ(homed, (std::vector<NodeId>{1, 2, 1, 0, 5, 6, 2, 3}));
  // With every pair within the shortcut distance linked (the default) the replan may take shortcuts, but
  // not 1 -> 3 (in the failed leg's direction, failed_leg_sector_rad), and after one failed leg they
  // cost twice their weight: 1 -> 0 (learned), 0 -> 2 (the one shortcut), 2 -> 3 (learned) wins over
  // 1 -> 6 -> 3 (two shortcuts) and the learned detour.
  RouteFollower g(RoutePlannerOptions{}, &mapper);
  odom = Pose2();
  g.start(t, {3, std::nullopt}, 0, odom);
  EXPECT_EQ(drive(&g, {2}).back(), 3);
  ASSERT_EQ(g.status().replanned_routes.size(), 1u);
  EXPECT_EQ(g.status().replanned_routes[0], (std::vector<NodeId>{1, 0, 2, 3}));
}

TEST_F(Follower, AvoidanceOnALegThatArrivesReplansFromTheNode) {
  RouteFollower f(RoutePlannerOptions{}, &mapper);
  f.start(t, {4, std::nullopt}, 0, odom);
  drive(&f, {}, {2});
  EXPECT_TRUE(f.status().success);
  EXPECT_EQ(f.status().avoidance_legs, 1);
  EXPECT_EQ(f.status().replans, 1);
  EXPECT_EQ(f.status().replanned_routes[0], (std::vector<NodeId>{2, 3, 4}));
}

TEST_F(Follower, GivesUpAfterTheReplanLimit) {
  RoutePlannerOptions o;
  o.max_replans = 0;
  RouteFollower f(o, &mapper);
  f.start(t, {4, std::nullopt}, 0, odom);
  drive(&f, {3});
  EXPECT_FALSE(f.status().success);
  EXPECT_EQ(f.status().end_reason.rfind("replan_limit", 0), 0u) << f.status().end_reason;
}

TEST_F(Follower, EndsLostWhenNoLocalisationTrialSucceeds) {
  RoutePlannerOptions o;
  o.max_localize_attempts = 2;
  RouteFollower f(o, &mapper);
  f.start(t, {4, std::nullopt}, 0, odom);
  drive(&f, {1, 0, 2, 5});
  EXPECT_FALSE(f.status().success);
  EXPECT_EQ(f.status().end_reason.rfind("lost", 0), 0u) << f.status().end_reason;
}

TEST_F(Follower, UnknownStartLocalisesFirst) {
  RouteFollower f(RoutePlannerOptions{}, &mapper);
  odom = Pose2{0.74, 0.02, 0.0};
  f.start(t, {-1, Eigen::Vector2d(1.0, 0.05)}, -1, odom);
  EXPECT_EQ(f.status().target_node, 4);
  EXPECT_EQ(drive(&f), (std::vector<NodeId>{3, 4}));
  EXPECT_TRUE(f.status().success);
}

// Re-localisation among look-alikes: node 7, 5 cm from the robot, shows almost the view of node 3,
// 18 cm away; `nearest` (the default) homes to node 7, `similarity` to the more alike node 3.
TEST_F(Follower, RelocalisesToTheNearestOfTheAlikeCandidates) {
  Snapshot near = view(3);
  for (std::size_t i = 0; i < near.values.size(); i += 9) near.values[i] += 6.0;
  graph_mapper.addNode(near, Pose2{0.55, 0.12, 0.0}, 1e-6 * Eigen::Matrix3d::Identity());
  graph_mapper.markEdge(7, 2, EdgeKind::kTraversable);
  for (const std::string choice : {"nearest", "similarity"}) {
    RoutePlannerOptions o;
    o.localize_choice = choice;
    RouteFollower f(o, &mapper);
    odom = Pose2{0.6, 0.1, 0.0};
    f.start(t, {4, std::nullopt}, -1, odom);
    const ExplorationRequest r = f.next(t, view(3));
    ASSERT_EQ(r.type, ExplorationRequest::Type::kHome) << choice;
    EXPECT_EQ(r.node, choice == "nearest" ? 7 : 3) << choice << ": " << r.description;
  }
  RoutePlannerOptions bad;
  bad.localize_choice = "closest";
  EXPECT_THROW(bad.validate(), InvalidArgument);
}

TEST_F(Follower, RefusedGoalsFinishAtOnceWithTheReason) {
  RouteFollower f(RoutePlannerOptions{}, &mapper);
  f.start(t, {-1, Eigen::Vector2d(5.0, 5.0)}, 0, odom);
  const ExplorationRequest r = f.next(t, view(0));
  EXPECT_EQ(r.type, ExplorationRequest::Type::kFinished);
  EXPECT_EQ(r.end_reason.rfind("off_map", 0), 0u) << r.end_reason;
  EXPECT_FALSE(f.status().success);
  // A node in no cluster within the shortcut distance: node 7 far away.
  graph_mapper.addNode(view(7), Pose2{3.0, 3.0, 0.0}, Eigen::Matrix3d::Zero());
  f.start(t, {7, std::nullopt}, 0, odom);
  EXPECT_EQ(f.next(t, view(0)).end_reason.rfind("unreachable", 0), 0u);
  // The follower serves the next goal as usual.
  f.start(t, {2, std::nullopt}, 0, odom);
  EXPECT_EQ(drive(&f), (std::vector<NodeId>{1, 2}));
  EXPECT_TRUE(f.status().success);
  EXPECT_THROW(RouteFollower(RoutePlannerOptions{}, nullptr), InvalidArgument);
}

using mapper_test::MapperGoingDown;

TEST_F(Follower, AFailedLegWhileTheMapperIsDownWaitsAndThenGoesOnAroundTheLink) {
  MapperGoingDown flaky{&graph_mapper};
  RoutePlannerOptions nearest;
  nearest.shortcut_links = "nearest";
  RouteFollower f(nearest, &flaky);
  f.start(t, {3, std::nullopt}, 0, odom);
  ExplorationRequest r = f.next(t, view(99));
  ASSERT_EQ(r.node, 1);
  odom = graph_mapper.graph().node(1).pose;
  f.onOdometry(t, odom, Eigen::Matrix3d::Zero());
  f.onHomeFinished(t += 10.0, HomeResult{true, 0.0, ""}, view(1));
  r = f.next(t, view(99));
  ASSERT_EQ(r.node, 2);
  flaky.down = true;
  HomeResult failed;
  failed.reason = "repeated_avoidance";
  EXPECT_NO_THROW(f.onHomeFinished(t += 10.0, failed, view(99)));
  EXPECT_NE(f.status().last_error.find("did not answer"), std::string::npos) << f.status().last_error;
  EXPECT_EQ(f.next(t, view(99)).type, ExplorationRequest::Type::kWait);
  flaky.down = false;
  drive(&f);
  EXPECT_TRUE(f.status().success) << f.status().end_reason;
  ASSERT_EQ(f.status().replanned_routes.size(), 1u);
  EXPECT_EQ(f.status().replanned_routes[0], (std::vector<NodeId>{1, 0, 5, 6, 2, 3})) << "1 - 2 stays blocked";
}

}  // namespace
}  // namespace vgn
