#include "view_graph_nav/exploration/exploration_planner.h"

#include <cmath>
#include <limits>
#include <memory>

#include <gtest/gtest.h>

#include "view_graph_nav/core/errors.h"
#include "view_graph_nav/robot/robot_description.h"
#include "view_graph_nav/vision/snapshot_ops.h"

#include "mapper_going_down.h"

namespace vgn {
namespace {

// A view with its own pattern: views with different `kind` are dissimilar (d_corr well below 0.9).
Snapshot view(int kind) {
  Snapshot s;
  for (int i = 0; i < 72; ++i) {
    s.values.push_back(128.0 + 60.0 * std::sin(kTwoPi * (kind + 1) * i / 72.0) + 40.0 * std::cos(0.9 * i * (kind + 2)));
  }
  return s;
}

ExplorationOptions testOptions() {
  ExplorationOptions o;
  o.relative_integrator.model.alpha1 = 0.01;
  o.relative_integrator.model.alpha3 = 0.01;
  return o;
}

// Drives the planner's odometry in a straight line from `from` along its heading.
Pose2 driveStraight(ExplorationPlanner* p, double* t, const Pose2& from, double distance, int steps = 20) {
  Pose2 pose = from;
  for (int i = 1; i <= steps; ++i) {
    pose = applyMotion(from, {0.0, distance * i / steps});
    *t += 0.1;
    p->onOdometry(*t, pose, 1e-4 * Eigen::Matrix3d::Identity());
  }
  return pose;
}

Pose2 turnInPlace(ExplorationPlanner* p, double* t, const Pose2& from, double turn) {
  const Pose2 to{from.x, from.y, wrapAngle(from.theta + turn)};
  *t += 0.5;
  p->onOdometry(*t, to, 1e-4 * Eigen::Matrix3d::Identity());
  return to;
}

// The end of a homing trial to `node` as the odometry sees it: the robot stands at `at`, turned so that
// its view is rotated by `upsilon` against the node's snapshot, with its estimate `drift` off that (what
// the recalibration corrects). Returns the robot's map heading before the recalibration.
double faceAtNode(ExplorationPlanner* p, const GraphMapper& g, double t, Pose2 at, NodeId node, double upsilon,
                  double drift = 0.05) {
  at.theta = wrapAngle(g.graph().node(node).pose.theta + upsilon + drift - g.mapFromOdom().theta);
  p->onOdometry(t, at, 1e-4 * Eigen::Matrix3d::Identity());
  return p->mapPose().theta;
}

// After the leg of node 0 (towards 0 rad) ended blocked for good: one dead end at node 0 along the leg,
// and the next request the unwatched move back along the leg (returned).
ExplorationRequest deadEndAtNodeZeroAndBack(ExplorationPlanner* p, const GraphMapper& g, double t) {
  EXPECT_EQ(g.graph().node(0).dead_end_bearings_rad.size(), 1u);
  if (!g.graph().node(0).dead_end_bearings_rad.empty()) {
    EXPECT_NEAR(g.graph().node(0).dead_end_bearings_rad[0], 0.0, 1e-12);
  }
  const ExplorationRequest back = p->next(t, view(3));
  EXPECT_EQ(back.type, ExplorationRequest::Type::kMove);
  EXPECT_FALSE(back.watch);
  EXPECT_EQ(back.step, ExplorationStep::kReturn);
  return back;
}

class Planner : public ::testing::Test {
 protected:
  GraphMapper graph_mapper;
  InProcessMapper mapper{&graph_mapper};
};

TEST(ExplorationOptions, InconsistentValuesAreRefusedNamingTheField) {
  ExplorationOptions o = testOptions();
  o.min_node_distance_m = 0.4;
  try {
    o.validate();
    FAIL() << "d_min > d_max accepted";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("max_node_distance_m"), std::string::npos) << e.what();
  }
  o = testOptions();
  o.p_extend = 0.5;  // sum 1.1
  EXPECT_THROW(o.validate(), InvalidArgument);
  o = testOptions();
  o.max_nodes = -1;
  EXPECT_THROW(o.validate(), InvalidArgument);
  o = testOptions();
  o.max_time_s = -5.0;
  EXPECT_THROW(o.validate(), InvalidArgument);
  for (double step : {0.0, -0.05, 0.31}) {
    o = testOptions();
    o.bypass_step_m = step;
    try {
      o.validate();
      FAIL() << "bypass_step_m " << step << " accepted";
    } catch (const InvalidArgument& e) {
      EXPECT_NE(std::string(e.what()).find("bypass_step_m"), std::string::npos) << e.what();
    }
  }
  o = testOptions();
  o.max_bypass_steps = -1;
  EXPECT_THROW(o.validate(), InvalidArgument);
  EXPECT_NO_THROW(testOptions().validate());
}

TEST(ExplorationOptions, ParserReadsDegreesAndRefusesUnknownKeys) {
  YAML::Node n = YAML::Load("{turn_after_node_deg: 90, max_nodes: 12, p_close_loop: 0.25, p_extend: 0.45}");
  const ExplorationOptions o = parseExplorationOptions(YamlReader(n, "test.yaml"));
  EXPECT_NEAR(o.turn_after_node_rad, kPi / 2, 1e-12);
  EXPECT_EQ(o.max_nodes, 12);
  YAML::Node options = YAML::Load("{recalibration: fused, escape_turn_deg: 180, localize_choice: similarity}");
  const ExplorationOptions fused = parseExplorationOptions(YamlReader(options, "test.yaml"));
  EXPECT_EQ(fused.recalibration, "fused");
  EXPECT_NEAR(fused.escape_turn_rad, kPi, 1e-12);
  EXPECT_EQ(fused.localize_choice, "similarity");
  EXPECT_EQ(parseExplorationOptions(YamlReader(YAML::Load("{}"), "test.yaml")).recalibration, "reset");
  EXPECT_EQ(parseExplorationOptions(YamlReader(YAML::Load("{}"), "test.yaml")).max_failed_extensions, 0);
  EXPECT_EQ(parseExplorationOptions(YamlReader(YAML::Load("{max_failed_extensions: 2}"), "test.yaml")).max_failed_extensions, 2);
  const ExplorationOptions bypass =
      parseExplorationOptions(YamlReader(YAML::Load("{max_bypass_steps: 3, bypass_step_m: 0.05}"), "test.yaml"));
  EXPECT_EQ(bypass.max_bypass_steps, 3);
  EXPECT_DOUBLE_EQ(bypass.bypass_step_m, 0.05);
  EXPECT_FALSE(parseExplorationOptions(YamlReader(YAML::Load("{}"), "test.yaml")).retry_failed_edges);
  EXPECT_TRUE(parseExplorationOptions(YamlReader(YAML::Load("{retry_failed_edges: true}"), "test.yaml")).retry_failed_edges);
  EXPECT_DOUBLE_EQ(parseExplorationOptions(YamlReader(YAML::Load("{}"), "test.yaml")).max_extension_heading_stddev_rad, 0.0);
  EXPECT_NEAR(parseExplorationOptions(YamlReader(YAML::Load("{max_extension_heading_stddev_deg: 3}"), "test.yaml"))
                  .max_extension_heading_stddev_rad,
              degToRad(3.0), 1e-12);
  EXPECT_DOUBLE_EQ(parseExplorationOptions(YamlReader(YAML::Load("{}"), "test.yaml")).odometry_return_m, 0.0);
  EXPECT_DOUBLE_EQ(parseExplorationOptions(YamlReader(YAML::Load("{odometry_return_m: 0.06}"), "test.yaml"))
                       .odometry_return_m,
                   0.06);
  EXPECT_DOUBLE_EQ(parseExplorationOptions(YamlReader(YAML::Load("{}"), "test.yaml")).recalibration_gate_sigma, 0.0);
  EXPECT_DOUBLE_EQ(parseExplorationOptions(YamlReader(YAML::Load("{}"), "test.yaml")).straight_on_after_blocked_turn_m,
                   0.0);
  EXPECT_DOUBLE_EQ(
      parseExplorationOptions(YamlReader(YAML::Load("{straight_on_after_blocked_turn_m: 0.06}"), "test.yaml"))
          .straight_on_after_blocked_turn_m,
      0.06);
  EXPECT_DOUBLE_EQ(parseExplorationOptions(YamlReader(YAML::Load("{recalibration_gate_sigma: 3}"), "test.yaml"))
                       .recalibration_gate_sigma,
                   3.0);
  for (const char* refused : {"{recalibration: filter}", "{escape_turn_deg: 270}", "{localize_choice: best}",
                              "{max_failed_extensions: -1}", "{max_extension_heading_stddev_deg: -1}",
                              "{recalibration_gate_sigma: -2}", "{odometry_return_m: -0.01}",
                              "{straight_on_after_blocked_turn_m: -0.01}"}) {
    try {
      parseExplorationOptions(YamlReader(YAML::Load(refused), "test.yaml"));
      FAIL() << refused;
    } catch (const ConfigError& e) {
      const std::string what = e.what();
      EXPECT_EQ(what.find('\n'), std::string::npos) << what;
      EXPECT_TRUE(what.find("recalibration") != std::string::npos || what.find("escape_turn") != std::string::npos ||
                  what.find("localize_choice") != std::string::npos ||
                  what.find("max_failed_extensions") != std::string::npos ||
                  what.find("max_extension_heading_stddev") != std::string::npos ||
                  what.find("odometry_return_m") != std::string::npos ||
                  what.find("straight_on_after_blocked_turn_m") != std::string::npos)
          << what;
    }
  }
  YAML::Node bad = YAML::Load("{max_node_distance: 0.3}");
  EXPECT_THROW(parseExplorationOptions(YamlReader(bad, "test.yaml")), ConfigError);
  YAML::Node inconsistent = YAML::Load("{min_node_distance_m: 0.5}");
  try {
    parseExplorationOptions(YamlReader(inconsistent, "test.yaml"));
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("test.yaml"), std::string::npos);
  }
}

TEST_F(Planner, FirstRequestRecordsTheStartNodeAndExtendsIt) {
  ExplorationPlanner p(testOptions(), &mapper, 1);
  p.start(0.0, {}, Eigen::Matrix3d::Zero());
  const ExplorationRequest r = p.next(0.0, view(0));
  EXPECT_EQ(graph_mapper.graph().nodeCount(), 1);
  ASSERT_EQ(r.type, ExplorationRequest::Type::kMove);
  EXPECT_TRUE(r.watch);
  EXPECT_EQ(r.step, ExplorationStep::kExtend);
  EXPECT_DOUBLE_EQ(r.move.distance_m, testOptions().max_node_distance_m);
  EXPECT_NEAR(r.move.turn_rad, 0.0, 1e-12);  // a lone node is open towards its own heading
  EXPECT_EQ(p.status().current_node, 0);
}

TEST_F(Planner, RouteLearningRecordsDissimilarViewsBeyondDminAndTurnsByBeta) {
  const ExplorationOptions o = testOptions();
  ExplorationPlanner p(o, &mapper, 1);
  double t = 0.0;
  p.start(t, {}, Eigen::Matrix3d::Zero());
  p.next(t, view(0));
  Pose2 pose = driveStraight(&p, &t, {}, 0.08);
  EXPECT_FALSE(p.onView(t, view(1))) << "dissimilar, but closer than d_min";
  EXPECT_FALSE(p.onView(t, view(0)));
  pose = driveStraight(&p, &t, pose, 0.06);
  EXPECT_FALSE(p.onView(t, view(0))) << "beyond d_min but similar to the start node";
  EXPECT_TRUE(p.onView(t, view(1)));
  p.onMoveFinished(t, MoveResult::kStopped, view(1));
  ASSERT_EQ(graph_mapper.graph().nodeCount(), 2);
  ASSERT_EQ(graph_mapper.graph().poseRelations().size(), 1u);
  const PoseRelation& rel = graph_mapper.graph().poseRelations()[0];
  EXPECT_EQ(rel.from, 0);
  EXPECT_EQ(rel.to, 1);
  EXPECT_NEAR(rel.delta.x, 0.14, 1e-9);
  EXPECT_NEAR(rel.delta.y, 0.0, 1e-9);
  EXPECT_EQ(graph_mapper.graph().headings().size(), 1u);
  EXPECT_EQ(p.status().current_node, 1);
  // Next leg: β = 85° counter-clockwise from the direction of the last one.
  const ExplorationRequest r = p.next(t, view(1));
  ASSERT_EQ(r.type, ExplorationRequest::Type::kMove);
  EXPECT_NEAR(r.move.turn_rad, o.turn_after_node_rad, 1e-6);
  // The second leg gives the triplet (0, 1, 2).
  pose = turnInPlace(&p, &t, pose, r.move.turn_rad);
  driveStraight(&p, &t, pose, o.max_node_distance_m);
  p.onMoveFinished(t, MoveResult::kReached, view(2));
  ASSERT_EQ(graph_mapper.graph().triplets().size(), 1u);
  const TripletMeasurement& tr = graph_mapper.graph().triplets()[0];
  EXPECT_EQ(tr.i, 0);
  EXPECT_EQ(tr.j, 1);
  EXPECT_EQ(tr.k, 2);
  EXPECT_NEAR(tr.x_k.x(), 0.14 + o.max_node_distance_m * std::cos(o.turn_after_node_rad), 1e-6);
  EXPECT_NEAR(tr.x_k.y(), o.max_node_distance_m * std::sin(o.turn_after_node_rad), 1e-6);
}

TEST_F(Planner, ObstacleBeforeTheNextNodeIsADeadEndAndTheRobotReturns) {
  ExplorationPlanner p(testOptions(), &mapper, 1);
  double t = 0.0;
  p.start(t, {}, Eigen::Matrix3d::Zero());
  p.next(t, view(0));
  const Pose2 hit = driveStraight(&p, &t, {}, 0.10);
  p.onMoveFinished(t, MoveResult::kBlocked, view(3));
  // Back along the leg first (unwatched: turn round, drive what is left of it beyond the recognition
  // distance), then home to the node.
  const ExplorationRequest back = deadEndAtNodeZeroAndBack(&p, graph_mapper, t);
  EXPECT_NEAR(std::abs(back.move.turn_rad), kPi, 1e-9);
  EXPECT_NEAR(back.move.distance_m, 0.10 - testOptions().min_recognition_distance_m, 1e-9);
  const Pose2 turned = turnInPlace(&p, &t, hit, back.move.turn_rad);
  const Pose2 returned = driveStraight(&p, &t, turned, back.move.distance_m);
  p.onMoveFinished(t, MoveResult::kReached, view(0));
  const ExplorationRequest r = p.next(t, view(3));
  ASSERT_EQ(r.type, ExplorationRequest::Type::kHome);
  EXPECT_EQ(r.node, 0);
  EXPECT_EQ(r.step, ExplorationStep::kReturn);
  ASSERT_TRUE(r.metric_goal_odom.has_value());
  EXPECT_NEAR(r.metric_goal_odom->norm(), 0.0, 1e-12);
  // Back at node 0 (turned by 0.2 rad against its snapshot): recalibrated there, extends elsewhere.
  faceAtNode(&p, graph_mapper, t, returned, 0, 0.2);
  p.onHomeFinished(t, {true, 0.2, ""}, view(0));
  EXPECT_EQ(p.status().current_node, 0);
  EXPECT_EQ(graph_mapper.reference(), 0);
  const ExplorationRequest again = p.next(t, view(0));
  ASSERT_EQ(again.type, ExplorationRequest::Type::kMove);
  EXPECT_GT(std::abs(wrapAngle(again.move.turn_rad + p.mapPose().theta)), degToRad(90.0))
      << "the dead end closes the old direction";
}

ExplorationOptions odometryReturnOptions() {
  ExplorationOptions o = testOptions();
  o.odometry_return_m = 0.06;
  return o;
}

// A planner with a mapper of its own and a clock at 0, beside the fixture's: for a test case that needs
// a second, independent run.
struct FreshPlanner {
  GraphMapper graph;
  InProcessMapper mapper{&graph};
  ExplorationPlanner p;
  double t = 0.0;
  explicit FreshPlanner(const ExplorationOptions& o) : p(o, &mapper, 1) {}
};

// The first leg of node 0 (towards 0 rad) is blocked `out` along it, where the robot sees `there`.
// Returns the pose where it was blocked.
Pose2 blockFirstLeg(ExplorationPlanner* p, double* t, double out, const Snapshot& there) {
  p->start(*t, {}, Eigen::Matrix3d::Zero());
  p->next(*t, view(0));
  const Pose2 hit = driveStraight(p, t, {}, out);
  p->onMoveFinished(*t, MoveResult::kBlocked, there);
  return hit;
}

// odometry_return_m: the leg of node 0 is blocked `out` along it. Returns the request after the dead end
// (the move back) and the pose where the leg was blocked.
ExplorationRequest blockedOut(ExplorationPlanner* p, const GraphMapper& g, double* t, double out, Pose2* hit) {
  *hit = blockFirstLeg(p, t, out, view(3));
  return deadEndAtNodeZeroAndBack(p, g, *t);
}

// odometry_return_m: a leg blocked within that distance of its node goes all the way back by odometry,
// and the robot stands at the node again without a homing trial; the view there against the node's
// snapshot gives υ (eq. 15), which re-anchors the heading as a trial's end would.
TEST_F(Planner, ALegBlockedNearItsNodeGoesBackByOdometryAndItsViewReanchorsTheHeading) {
  ExplorationPlanner p(odometryReturnOptions(), &mapper, 1);
  double t = 0.0;
  Pose2 hit;
  const ExplorationRequest back = blockedOut(&p, graph_mapper, &t, 0.04, &hit);
  EXPECT_NEAR(std::abs(back.move.turn_rad), kPi, 1e-9);
  EXPECT_NEAR(back.move.distance_m, 0.04, 1e-9) << "the whole way, not what is beyond the recognition distance";
  // The encoders count 0.05 rad more than the robot turned; the view at the node is the snapshot turned
  // round (υ = π).
  const Pose2 turned = turnInPlace(&p, &t, hit, back.move.turn_rad + 0.05);
  driveStraight(&p, &t, turned, back.move.distance_m);
  EXPECT_NEAR(wrapAngle(p.mapPose().theta - kPi), 0.05, 1e-9);
  p.onMoveFinished(t, MoveResult::kReached, rotated(view(0), kPi));
  EXPECT_EQ(p.status().current_node, 0);
  EXPECT_EQ(p.status().homing_trials, 0);
  EXPECT_NEAR(wrapAngle(p.mapPose().theta - kPi), 0.0, 1e-6) << "re-anchored by the view";
  EXPECT_NEAR(p.legPose().position().norm(), 0.0, 1e-12) << "a new leg from the node";
  const ExplorationRequest again = p.next(t, view(0));
  ASSERT_EQ(again.type, ExplorationRequest::Type::kMove) << "no homing trial";
  EXPECT_TRUE(again.watch);
  EXPECT_EQ(again.step, ExplorationStep::kExtend);
}

// A view that would turn the heading by more than max_recalibration_turn: the integrator's heading
// stands and its leg runs on, so the next leg is measured from where the first one started.
TEST_F(Planner, AnOdometryReturnWhoseViewDisagreesKeepsTheIntegratorsLeg) {
  const ExplorationOptions o = odometryReturnOptions();
  ExplorationPlanner p(o, &mapper, 1);
  double t = 0.0;
  Pose2 hit;
  const ExplorationRequest back = blockedOut(&p, graph_mapper, &t, 0.04, &hit);
  const Pose2 turned = turnInPlace(&p, &t, hit, back.move.turn_rad);
  const Pose2 returned = driveStraight(&p, &t, turned, 0.03);  // the odometry says 1 cm short of the node
  p.onMoveFinished(t, MoveResult::kReached, view(0));  // υ = 0 while the robot faces back: a 180° turn
  EXPECT_EQ(p.status().current_node, 0);
  EXPECT_NEAR(p.legPose().x, 0.01, 1e-9) << "the leg's integrator was not reset";
  const ExplorationRequest again = p.next(t, view(0));
  ASSERT_EQ(again.type, ExplorationRequest::Type::kMove) << "no homing trial";
  EXPECT_EQ(again.step, ExplorationStep::kExtend);
  // The next leg records node 1; its relation starts at node 0's place, not where the robot turned.
  const Pose2 facing = turnInPlace(&p, &t, returned, again.move.turn_rad);
  driveStraight(&p, &t, facing, o.max_node_distance_m);
  p.onMoveFinished(t, MoveResult::kReached, view(1));
  ASSERT_EQ(graph_mapper.graph().poseRelations().size(), 1u);
  const PoseRelation& rel = graph_mapper.graph().poseRelations()[0];
  const Pose2 node1 = applyMotion(facing, {0.0, o.max_node_distance_m});
  EXPECT_NEAR(rel.delta.x, node1.x, 1e-9);
  EXPECT_NEAR(rel.delta.y, node1.y, 1e-9);
  EXPECT_NEAR(std::abs(node1.x), o.max_node_distance_m - 0.01, 0.005) << "the extension left along the gap";
}

using mapper_test::MapperGoingDown;

class PlannerMapperDown : public ::testing::Test {
 protected:
  GraphMapper g;
  MapperGoingDown mapper{&g};
};

TEST_F(PlannerMapperDown, AnOdometryReturnWhoseRecalibrationDoesNotAnswerLeavesTheIntegratorsHeading) {
  ExplorationPlanner p(odometryReturnOptions(), &mapper, 1);
  double t = 0.0;
  Pose2 hit;
  const ExplorationRequest back = blockedOut(&p, g, &t, 0.04, &hit);
  driveStraight(&p, &t, turnInPlace(&p, &t, hit, back.move.turn_rad + 0.05), back.move.distance_m);
  mapper.down = true;
  EXPECT_NO_THROW(p.onMoveFinished(t, MoveResult::kReached, rotated(view(0), kPi)));
  EXPECT_EQ(p.status().current_node, 0);
  EXPECT_NE(p.status().last_error.find("did not answer"), std::string::npos) << p.status().last_error;
  mapper.down = false;
  EXPECT_NEAR(wrapAngle(p.mapPose().theta - kPi), 0.05, 1e-9) << "not re-anchored";
  EXPECT_NEAR(wrapAngle(p.legPose().theta - kPi), 0.05, 1e-9) << "the leg runs on";
}

// The move back along a blocked leg ends while the mapper is down: no metric goal for the return trial,
// so the planner re-localises once the mapper answers again, and waits until then.
TEST_F(PlannerMapperDown, TheMoveBackEndingWhileTheMapperIsDownWaitsAndReLocalises) {
  ExplorationPlanner p(testOptions(), &mapper, 1);
  double t = 0.0;
  Pose2 hit;
  const ExplorationRequest back = blockedOut(&p, g, &t, 0.10, &hit);
  driveStraight(&p, &t, turnInPlace(&p, &t, hit, back.move.turn_rad), back.move.distance_m);
  mapper.down = true;
  EXPECT_NO_THROW(p.onMoveFinished(t, MoveResult::kReached, view(0)));
  EXPECT_EQ(p.status().current_node, -1);
  EXPECT_NE(p.status().last_error.find("did not answer"), std::string::npos) << p.status().last_error;
  EXPECT_EQ(p.next(t, view(0)).type, ExplorationRequest::Type::kWait);
  mapper.down = false;
  const ExplorationRequest r = p.next(t, view(0));
  ASSERT_EQ(r.type, ExplorationRequest::Type::kHome);
  EXPECT_EQ(r.node, 0);
  EXPECT_EQ(r.step, ExplorationStep::kRelocalize);
}

// A view that would record a node while the mapper is down: the leg drives on instead of throwing.
TEST_F(PlannerMapperDown, ADissimilarViewWhileTheMapperIsDownDoesNotStopTheLeg) {
  ExplorationPlanner p(testOptions(), &mapper, 1);
  double t = 0.0;
  p.start(t, {}, Eigen::Matrix3d::Zero());
  p.next(t, view(0));
  driveStraight(&p, &t, {}, 0.14);
  mapper.down = true;
  bool stop = true;
  EXPECT_NO_THROW(stop = p.onView(t, view(1)));
  EXPECT_FALSE(stop);
  EXPECT_NE(p.status().last_error.find("did not answer"), std::string::npos) << p.status().last_error;
  mapper.down = false;
  EXPECT_TRUE(p.onView(t, view(1))) << "with the mapper back, the same view records the node";
}

TEST_F(Planner, ALegBlockedAtItsNodeStaysThereAndABlockedOdometryReturnFallsBackToHoming) {
  const ExplorationOptions o = odometryReturnOptions();
  {
    ExplorationPlanner p(o, &mapper, 1);
    double t = 0.0;
    blockFirstLeg(&p, &t, 0.002, view(0));  // blocked at once
    EXPECT_EQ(p.status().current_node, 0);
    const ExplorationRequest r = p.next(t, view(0));
    ASSERT_EQ(r.type, ExplorationRequest::Type::kMove);
    EXPECT_TRUE(r.watch) << "the next extension, no move back and no trial";
    EXPECT_EQ(r.step, ExplorationStep::kExtend);
  }
  FreshPlanner run(o);
  Pose2 hit;
  const ExplorationRequest back = blockedOut(&run.p, run.graph, &run.t, 0.05, &hit);
  driveStraight(&run.p, &run.t, turnInPlace(&run.p, &run.t, hit, back.move.turn_rad), 0.01);
  run.p.onMoveFinished(run.t, MoveResult::kBlocked, view(3));
  EXPECT_EQ(run.p.status().current_node, -1);
  const ExplorationRequest r = run.p.next(run.t, view(3));
  ASSERT_EQ(r.type, ExplorationRequest::Type::kHome);
  EXPECT_EQ(r.node, 0);
  EXPECT_EQ(r.step, ExplorationStep::kReturn);
}

TEST_F(Planner, WithoutOdometryReturnALegBlockedNearItsNodeIsAHomingTrial) {
  ExplorationPlanner p(testOptions(), &mapper, 1);  // odometry_return_m 0: the paper
  double t = 0.0;
  p.start(t, {}, Eigen::Matrix3d::Zero());
  p.next(t, view(0));
  driveStraight(&p, &t, {}, 0.04);
  p.onMoveFinished(t, MoveResult::kBlocked, view(3));
  EXPECT_EQ(p.status().current_node, -1);
  const ExplorationRequest r = p.next(t, view(3));
  ASSERT_EQ(r.type, ExplorationRequest::Type::kHome);
  EXPECT_EQ(r.node, 0);
  EXPECT_EQ(r.step, ExplorationStep::kReturn);
}

// straight_on_after_blocked_turn_m: node 1 recorded 0.30 m along the leg of node 0 (towards 0 rad), then
// its β-turned leg driven `out` and blocked. Returns the request that follows; `at` is where the robot is.
ExplorationRequest betaLegBlocked(ExplorationPlanner* p, const ExplorationOptions& o, double* t, double out, Pose2* at) {
  p->start(*t, {}, Eigen::Matrix3d::Zero());
  p->next(*t, view(0));
  Pose2 pose = driveStraight(p, t, {}, o.max_node_distance_m);
  p->onMoveFinished(*t, MoveResult::kReached, view(1));
  const ExplorationRequest beta = p->next(*t, view(1));
  EXPECT_EQ(beta.type, ExplorationRequest::Type::kMove);
  EXPECT_NEAR(beta.move.turn_rad, o.turn_after_node_rad, 1e-9);
  pose = turnInPlace(p, t, pose, beta.move.turn_rad);
  *at = driveStraight(p, t, pose, out);
  p->onMoveFinished(*t, MoveResult::kBlocked, view(3));
  return p->next(*t, view(3));
}

ExplorationOptions straightOnOptions() {
  ExplorationOptions o = testOptions();
  o.straight_on_after_blocked_turn_m = 0.06;
  return o;
}

// A node recorded in a narrow passage: the turn by β faces the passage's side and is blocked at once;
// the robot drives on the way it came, as the same leg from the node, and the turn is a dead end.
TEST_F(Planner, ABetaTurnBlockedAtOnceDrivesOnTheWayTheRobotCameAsTheSameLeg) {
  const ExplorationOptions o = straightOnOptions();
  ExplorationPlanner p(o, &mapper, 1);
  double t = 0.0;
  Pose2 at;
  const ExplorationRequest on = betaLegBlocked(&p, o, &t, 0.02, &at);
  ASSERT_EQ(on.type, ExplorationRequest::Type::kMove);
  EXPECT_TRUE(on.watch);
  EXPECT_EQ(on.step, ExplorationStep::kExtend);
  EXPECT_NEAR(on.move.turn_rad, -o.turn_after_node_rad, 1e-9) << "back to the direction of the leg of node 0";
  EXPECT_DOUBLE_EQ(on.move.distance_m, o.max_node_distance_m);
  EXPECT_EQ(p.status().homing_trials, 0);
  const ViewNode& n1 = graph_mapper.graph().node(1);
  ASSERT_EQ(n1.dead_end_bearings_rad.size(), 1u);
  EXPECT_NEAR(n1.dead_end_bearings_rad[0], o.turn_after_node_rad, 1e-9);
  EXPECT_NEAR(p.legPose().position().norm(), 0.02, 1e-9) << "the leg's integrator runs on";
  // Driven on to d_max: node 2, measured from node 1 with the excursion into the turn included.
  const Pose2 turned = turnInPlace(&p, &t, at, on.move.turn_rad);
  driveStraight(&p, &t, turned, on.move.distance_m);
  p.onMoveFinished(t, MoveResult::kReached, view(2));
  ASSERT_EQ(graph_mapper.graph().nodeCount(), 3);
  const PoseRelation& rel = graph_mapper.graph().poseRelations().back();
  EXPECT_EQ(rel.from, 1);
  EXPECT_EQ(rel.to, 2);
  EXPECT_NEAR(rel.delta.x, o.max_node_distance_m + 0.02 * std::cos(o.turn_after_node_rad), 1e-6);
  EXPECT_NEAR(rel.delta.y, 0.02 * std::sin(o.turn_after_node_rad), 1e-6);
  // Node 2 was recorded by the leg that drove on: its β-turned leg turns from that leg's direction.
  const ExplorationRequest beta = p.next(t, view(2));
  EXPECT_NEAR(beta.move.turn_rad, o.turn_after_node_rad, 1e-6);
}

TEST_F(Planner, OnlyABetaTurnBlockedWithinTheDistanceDrivesOnAndTheStraightLegBlockedIsADeadEnd) {
  const ExplorationOptions o = straightOnOptions();
  {
    ExplorationPlanner p(o, &mapper, 1);
    double t = 0.0;
    Pose2 at;
    const ExplorationRequest back = betaLegBlocked(&p, o, &t, 0.10, &at);
    EXPECT_EQ(back.type, ExplorationRequest::Type::kMove);
    EXPECT_FALSE(back.watch) << "blocked beyond the distance: back along the leg";
    EXPECT_EQ(back.step, ExplorationStep::kReturn);
  }
  {
    FreshPlanner run(testOptions());  // 0: the paper
    Pose2 at;
    const ExplorationRequest r = betaLegBlocked(&run.p, testOptions(), &run.t, 0.02, &at);
    ASSERT_EQ(r.type, ExplorationRequest::Type::kHome);
    EXPECT_EQ(r.node, 1);
    EXPECT_EQ(r.step, ExplorationStep::kReturn);
  }
  {
    // The leg that drives on is blocked itself: a dead end along it too, and back to node 1.
    FreshPlanner run(o);
    Pose2 at;
    const ExplorationRequest on = betaLegBlocked(&run.p, o, &run.t, 0.02, &at);
    const Pose2 turned = turnInPlace(&run.p, &run.t, at, on.move.turn_rad);
    driveStraight(&run.p, &run.t, turned, 0.01);
    run.p.onMoveFinished(run.t, MoveResult::kBlocked, view(3));
    EXPECT_EQ(run.graph.graph().node(1).dead_end_bearings_rad.size(), 2u);
    const ExplorationRequest r = run.p.next(run.t, view(3));
    ASSERT_EQ(r.type, ExplorationRequest::Type::kHome);
    EXPECT_EQ(r.node, 1);
  }
  {
    // Not a β-turned leg: the first leg of the start node blocked at once goes back as before.
    FreshPlanner run(o);
    blockFirstLeg(&run.p, &run.t, 0.02, view(3));
    const ExplorationRequest r = run.p.next(run.t, view(3));
    ASSERT_EQ(r.type, ExplorationRequest::Type::kHome);
    EXPECT_EQ(r.node, 0);
  }
}

// Bypass (max_bypass_steps): the leg of node 0 (towards 0 rad) is blocked 10 cm out. Returns the pose
// after the first step aside, and that step's request.
Pose2 blockedThenStepAside(ExplorationPlanner* p, double* t, ExplorationRequest* aside) {
  p->start(*t, {}, Eigen::Matrix3d::Zero());
  p->next(*t, view(0));
  const Pose2 hit = driveStraight(p, t, {}, 0.10);
  p->onMoveFinished(*t, MoveResult::kBlocked, view(3));
  *aside = p->next(*t, view(3));
  const Pose2 turned = turnInPlace(p, t, hit, aside->move.turn_rad);
  return driveStraight(p, t, turned, aside->move.distance_m);
}

TEST_F(Planner, ABlockedLegStepsAsideAndDrivesOnUpToItsLimitThenIsADeadEnd) {
  ExplorationOptions o = testOptions();
  o.max_bypass_steps = 2;
  o.bypass_step_m = 0.08;
  ExplorationPlanner p(o, &mapper, 1);
  double t = 0.0;
  ExplorationRequest aside;
  Pose2 pose = blockedThenStepAside(&p, &t, &aside);
  EXPECT_TRUE(graph_mapper.graph().node(0).dead_end_bearings_rad.empty()) << "not a dead end yet";
  ASSERT_EQ(aside.type, ExplorationRequest::Type::kMove);
  EXPECT_TRUE(aside.watch);
  EXPECT_EQ(aside.step, ExplorationStep::kExtend);
  EXPECT_NEAR(std::abs(aside.move.turn_rad), kPi / 2, 1e-9) << "at right angles to the leg";
  EXPECT_DOUBLE_EQ(aside.move.distance_m, 0.08);
  const double side = aside.move.turn_rad > 0.0 ? 1.0 : -1.0;
  for (int k = 1; k <= 2; ++k) {
    p.onMoveFinished(t, MoveResult::kReached, view(3));
    // On along the leg's direction, for what is left of d_max from node 0.
    const ExplorationRequest on = p.next(t, view(3));
    ASSERT_EQ(on.type, ExplorationRequest::Type::kMove);
    EXPECT_TRUE(on.watch);
    EXPECT_NEAR(wrapAngle(on.move.turn_rad + p.mapPose().theta), 0.0, 1e-9);
    EXPECT_NEAR(on.move.distance_m, o.max_node_distance_m - p.legPose().position().norm(), 1e-9);
    pose = turnInPlace(&p, &t, pose, on.move.turn_rad);
    p.onMoveFinished(t, MoveResult::kBlocked, view(3));  // the obstacle is still in front
    if (k == 2) break;
    const ExplorationRequest again = p.next(t, view(3));
    ASSERT_EQ(again.type, ExplorationRequest::Type::kMove);
    EXPECT_NEAR(wrapAngle(again.move.turn_rad + p.mapPose().theta), side * kPi / 2, 1e-9) << "the same side";
    pose = driveStraight(&p, &t, turnInPlace(&p, &t, pose, again.move.turn_rad), again.move.distance_m);
  }
  EXPECT_NEAR(p.legPose().y, side * 0.16, 1e-9);
  // Two steps aside used up: now a dead end at node 0 (the leg's bearing), and back.
  const ExplorationRequest back = deadEndAtNodeZeroAndBack(&p, graph_mapper, t);
  EXPECT_NEAR(back.move.distance_m, std::hypot(0.10, 0.16) - o.min_recognition_distance_m, 1e-9);
}

TEST_F(Planner, AStepAsidePastTheObstacleRecordsTheNodeBeyondIt) {
  ExplorationOptions o = testOptions();
  o.max_bypass_steps = 1;
  ExplorationPlanner p(o, &mapper, 1);
  double t = 0.0;
  ExplorationRequest aside;
  Pose2 pose = blockedThenStepAside(&p, &t, &aside);
  p.onMoveFinished(t, MoveResult::kReached, view(3));
  const ExplorationRequest on = p.next(t, view(3));
  pose = driveStraight(&p, &t, turnInPlace(&p, &t, pose, on.move.turn_rad), on.move.distance_m);
  p.onMoveFinished(t, MoveResult::kReached, view(4));  // at its end: a node, as at d_max
  ASSERT_EQ(graph_mapper.graph().nodeCount(), 2);
  EXPECT_TRUE(graph_mapper.graph().node(0).dead_end_bearings_rad.empty());
  const PoseRelation& rel = graph_mapper.graph().poseRelations().at(0);
  const double side = aside.move.turn_rad > 0.0 ? 1.0 : -1.0;
  EXPECT_NEAR(rel.delta.x, 0.10 + on.move.distance_m, 1e-9);
  EXPECT_NEAR(rel.delta.y, side * o.bypass_step_m, 1e-9);
  EXPECT_EQ(p.status().current_node, 1);
  // Without steps aside (the default, the paper's) the same block is a dead end at once.
  EXPECT_EQ(ExplorationOptions{}.max_bypass_steps, 0);
}

TEST_F(Planner, NodeStatesTellExtendableNodesFromDeadEnds) {
  // With extensions left the start node is extendable (its open angle is the full circle). With one
  // extension per node, issuing it closes the node, and its leg ending at an obstacle makes it a dead end
  // (what rviz colours it by).
  {
    GraphMapper other_graph;
    InProcessMapper other{&other_graph};
    ExplorationPlanner p(testOptions(), &other, 1);
    p.start(0.0, {}, Eigen::Matrix3d::Zero());
    p.next(0.0, view(0));
    ASSERT_EQ(p.nodeStates().size(), 1u);
    EXPECT_EQ(p.nodeStates()[0], ExplorationPlanner::NodeState::kExtendable);
  }
  ExplorationOptions o = testOptions();
  o.max_extensions_per_node = 1;
  ExplorationPlanner p(o, &mapper, 1);
  double t = 0.0;
  p.start(t, {}, Eigen::Matrix3d::Zero());
  EXPECT_TRUE(p.nodeStates().empty());
  p.next(t, view(0));
  ASSERT_EQ(p.nodeStates().size(), 1u);
  EXPECT_EQ(p.nodeStates()[0], ExplorationPlanner::NodeState::kClosed);
  driveStraight(&p, &t, {}, 0.10);
  p.onMoveFinished(t, MoveResult::kBlocked, view(3));
  ASSERT_EQ(graph_mapper.graph().node(0).dead_end_bearings_rad.size(), 1u);
  EXPECT_EQ(p.nodeStates()[0], ExplorationPlanner::NodeState::kDeadEnd);
}

// Starts at node 0 and records node 1 a leg of d_max straight ahead; returns the robot's odometry pose.
Pose2 recordNodeOne(ExplorationPlanner* p, double* t, const ExplorationOptions& o) {
  p->start(*t, {}, Eigen::Matrix3d::Zero());
  p->next(*t, view(0));
  const Pose2 pose = driveStraight(p, t, {}, o.max_node_distance_m);
  p->onMoveFinished(*t, MoveResult::kReached, view(1));
  return pose;
}

// Records nodes 1 and 2 from node 0 (legs of d_max, turning as the planner asks) and drives 10 cm on.
Pose2 recordTwoNodes(ExplorationPlanner* p, double* t, const ExplorationOptions& o) {
  Pose2 pose = recordNodeOne(p, t, o);
  ExplorationRequest r = p->next(*t, view(1));
  pose = turnInPlace(p, t, pose, r.move.turn_rad);
  pose = driveStraight(p, t, pose, o.max_node_distance_m);
  p->onMoveFinished(*t, MoveResult::kReached, view(2));
  r = p->next(*t, view(2));
  pose = turnInPlace(p, t, pose, r.move.turn_rad);
  return driveStraight(p, t, pose, 0.10);
}

// From `pose`, faces node 0 (at the origin) and drives to 5 cm from it.
Pose2 headForNodeZero(ExplorationPlanner* p, double* t, const Pose2& pose) {
  Pose2 back = pose;
  const Eigen::Vector2d to0 = -pose.position();
  back.theta = std::atan2(to0.y(), to0.x());
  p->onOdometry(*t, back, Eigen::Matrix3d::Zero());
  return driveStraight(p, t, back, to0.norm() - 0.05);
}

TEST_F(Planner, SimilarViewInTheFocusRegionClosesALoopAndRecalibrates) {
  ExplorationOptions o = testOptions();
  ExplorationPlanner p(o, &mapper, 1);
  double t = 0.0;
  Pose2 pose = recordTwoNodes(&p, &t, o);
  // Heading back towards node 0 …: its view shows up within the focus region.
  EXPECT_FALSE(p.onView(t, view(1))) << "node 1 is outside the focus region (and a different view)";
  pose = headForNodeZero(&p, &t, pose);
  EXPECT_TRUE(p.onView(t, view(0)));
  p.onMoveFinished(t, MoveResult::kStopped, view(0));
  ExplorationRequest r = p.next(t, view(0));
  ASSERT_EQ(r.type, ExplorationRequest::Type::kHome);
  EXPECT_EQ(r.node, 0);
  EXPECT_EQ(p.status().target_node, 0);
  faceAtNode(&p, graph_mapper, t, pose, 0, 0.1);
  p.onHomeFinished(t, {true, 0.1, ""}, view(0));
  EXPECT_EQ(p.status().loop_closures, 1);
  EXPECT_NE(graph_mapper.graph().findEdge(0, 2), nullptr);
  EXPECT_EQ(graph_mapper.reference(), 0);
  // Recalibrated at node 0 with υ = 0.1: the robot's map heading is the node's heading + υ.
  EXPECT_NEAR(wrapAngle(p.mapPose().theta - graph_mapper.graph().node(0).pose.theta), 0.1, 1e-9);
  EXPECT_EQ(p.status().homing_trials, 1);
  EXPECT_EQ(p.status().homing_successes, 1);
}

// Nodes 0 → 1 → 2 recorded, a loop closed by homing to node 0, then legs from node 0 recording 3 and 4.
void recordTwoCloseTheLoopAndExtend(const ExplorationOptions& o, GraphMapper* graph_mapper) {
  InProcessMapper mapper{graph_mapper};
  ExplorationPlanner p(o, &mapper, 1);
  double t = 0.0;
  Pose2 pose = headForNodeZero(&p, &t, recordTwoNodes(&p, &t, o));
  ASSERT_TRUE(p.onView(t, view(0)));
  p.onMoveFinished(t, MoveResult::kStopped, view(0));
  ExplorationRequest r = p.next(t, view(0));
  ASSERT_EQ(r.type, ExplorationRequest::Type::kHome);
  pose.theta = faceAtNode(&p, *graph_mapper, t, pose, 0, 0.1);
  p.onHomeFinished(t, {true, 0.1, ""}, view(0));
  // From here the map differs with the modelled variance, and with it the turns the planner asks for:
  // the test drives the same turns whatever it asks, so both runs integrate the same odometry.
  r = p.next(t, view(0));
  ASSERT_EQ(r.type, ExplorationRequest::Type::kMove) << r.description;
  pose = turnInPlace(&p, &t, pose, 2.0);
  pose = driveStraight(&p, &t, pose, o.max_node_distance_m);
  p.onMoveFinished(t, MoveResult::kReached, view(3));
  r = p.next(t, view(3));  // on to node 4: the triplet (0, 3, 4) starts at the homed node
  ASSERT_EQ(r.type, ExplorationRequest::Type::kMove) << r.description;
  pose = turnInPlace(&p, &t, pose, o.turn_after_node_rad);
  driveStraight(&p, &t, pose, o.max_node_distance_m);
  p.onMoveFinished(t, MoveResult::kReached, view(4));
  ASSERT_EQ(graph_mapper->graph().nodeCount(), 5);
}

// A leg measures from and to the robot's place: at a node reached by homing that is within the homing's
// precision of the node's recording place, so each homed end adds its variance; recorded ends add none.
TEST(PlannerMeasurements, HomedEndsAddTheHomingsPositionVarianceAndRecordedEndsNone) {
  ExplorationOptions modelled = testOptions(), unmodelled = testOptions();
  modelled.homing_position_stddev_m = 0.02;
  unmodelled.homing_position_stddev_m = 0.0;
  GraphMapper with, without;
  recordTwoCloseTheLoopAndExtend(modelled, &with);
  recordTwoCloseTheLoopAndExtend(unmodelled, &without);
  const double v = 0.02 * 0.02;
  const ViewGraph& a = with.graph();
  const ViewGraph& b = without.graph();
  ASSERT_EQ(a.poseRelations().size(), b.poseRelations().size());
  int homed_ends_seen = 0;
  for (std::size_t n = 0; n < a.poseRelations().size(); ++n) {
    const PoseRelation& ra = a.poseRelations()[n];
    const PoseRelation& rb = b.poseRelations()[n];
    ASSERT_EQ(ra.from, rb.from);
    ASSERT_EQ(ra.to, rb.to);
    // Node 0 is reached by homing once: it ends the loop 2 → 0 and starts the leg 0 → 3.
    const int homed = (ra.from == 2 && ra.to == 0) || (ra.from == 0 && ra.to == 3) ? 1 : 0;  // 1 → 2, 3 → 4: none
    homed_ends_seen += homed;
    const Eigen::Matrix3d d = ra.covariance - rb.covariance;
    EXPECT_NEAR(d(0, 0), homed * v, 1e-15) << ra.from << " -> " << ra.to;
    EXPECT_NEAR(d(1, 1), homed * v, 1e-15) << ra.from << " -> " << ra.to;
    EXPECT_NEAR(d(0, 1), 0.0, 1e-15);
    EXPECT_NEAR(d(2, 2), 0.0, 1e-15) << "the heading is not the homing's position";
  }
  EXPECT_EQ(homed_ends_seen, 2);
  ASSERT_EQ(a.triplets().size(), b.triplets().size());
  int checked = 0;
  for (std::size_t n = 0; n < a.triplets().size(); ++n) {
    const TripletMeasurement& ta = a.triplets()[n];
    ASSERT_EQ(ta.i, b.triplets()[n].i);
    ASSERT_EQ(ta.k, b.triplets()[n].k);
    const Eigen::Matrix4d d = ta.covariance - b.triplets()[n].covariance;
    // (1, 2, 0): k = 0 homed, only x_k; (2, 0, 3): j = 0 homed, only x_j; (0, 3, 4): i = 0 homed, x_j
    // and x_k alike and together.
    const bool after_homing = ta.k >= 3;  // (0, 1, 2) starts at node 0 as recorded, not as homed to
    const double vi = ta.i == 0 && after_homing ? v : 0.0, vj = ta.j == 0 ? v : 0.0, vk = ta.k == 0 ? v : 0.0;
    EXPECT_NEAR(d(0, 0), vi + vj, 1e-15) << ta.i << " " << ta.j << " " << ta.k;
    EXPECT_NEAR(d(1, 1), vi + vj, 1e-15);
    EXPECT_NEAR(d(2, 2), vi + vk, 1e-15);
    EXPECT_NEAR(d(3, 3), vi + vk, 1e-15);
    EXPECT_NEAR(d(0, 2), vi, 1e-15);
    EXPECT_NEAR(d(2, 0), vi, 1e-15);
    EXPECT_NEAR(d(0, 1), 0.0, 1e-15);
    checked += vi + vj + vk > 0.0 ? 1 : 0;
  }
  EXPECT_EQ(checked, 3);
  ExplorationOptions bad = testOptions();
  bad.homing_position_stddev_m = -0.01;
  EXPECT_THROW(bad.validate(), InvalidArgument);
}

TEST_F(Planner, FailedTrialMarksTheEdgeAndALostRobotEndsWithAReason) {
  ExplorationOptions o = testOptions();
  ExplorationPlanner p(o, &mapper, 1);
  double t = 0.0;
  recordNodeOne(&p, &t, o);
  // Node 1's leg hits an obstacle; the trial home to node 1 fails.
  p.next(t, view(1));
  p.onMoveFinished(t, MoveResult::kBlocked, view(4));
  ExplorationRequest r = p.next(t, view(4));
  ASSERT_EQ(r.type, ExplorationRequest::Type::kHome);
  p.onHomeFinished(t, {false, 0.0, "too_many_iterations"}, view(4));
  EXPECT_EQ(p.status().current_node, -1);
  // No stored view resembles the current one: the nearest node by the estimate, one trial per attempt
  // (the region widening each time), and `lost` once max_localize_attempts trials have failed.
  int trials = 0;
  for (;;) {
    r = p.next(t, view(5));
    if (r.type != ExplorationRequest::Type::kHome) break;
    EXPECT_EQ(r.step, ExplorationStep::kRelocalize);
    ++trials;
    p.onHomeFinished(t, {false, 0.0, "too_many_iterations"}, view(5));
    ASSERT_LE(trials, o.max_localize_attempts);
  }
  EXPECT_EQ(trials, o.max_localize_attempts);
  EXPECT_EQ(r.type, ExplorationRequest::Type::kFinished);
  EXPECT_EQ(r.end_reason, "lost");
  EXPECT_EQ(p.status().relocalizations, o.max_localize_attempts);
  EXPECT_TRUE(p.status().finished);
}

// max_lost_nodes: once max_localize_attempts trials have failed, a robot clear of obstacles records a
// node where it stands — linked to the node it last stood at by the odometry since — and explores on;
// without a homing success in between, the next time it ends `lost` after all.
TEST_F(Planner, ALostRobotClearOfObstaclesMapsWhereItStandsAndExploresOn) {
  ExplorationOptions o = testOptions();
  o.max_lost_nodes = 1;
  ExplorationPlanner p(o, &mapper, 1);
  double t = 0.0;
  const Pose2 at_one = recordNodeOne(&p, &t, o);
  ExplorationRequest r = p.next(t, view(1));  // the leg from node 1 (turned by β)
  ASSERT_EQ(r.type, ExplorationRequest::Type::kMove);
  const Pose2 turned = turnInPlace(&p, &t, at_one, r.move.turn_rad);
  const Pose2 away = driveStraight(&p, &t, turned, 0.2);
  p.onMoveFinished(t, MoveResult::kStopped, view(4));  // paused mid-leg: off the map
  auto failAll = [&](int kind) {
    int trials = 0;
    for (;;) {
      r = p.next(t, view(kind));
      if (r.type != ExplorationRequest::Type::kHome) break;
      ++trials;
      p.onHomeFinished(t, {false, 0.0, "too_many_iterations"}, view(kind));
      if (trials > o.max_localize_attempts) break;
    }
    return trials;
  };
  EXPECT_EQ(failAll(4), o.max_localize_attempts);
  ASSERT_EQ(r.type, ExplorationRequest::Type::kMove) << r.description;
  EXPECT_TRUE(r.watch) << "route learning from the new node";
  EXPECT_EQ(p.status().lost_nodes, 1);
  ASSERT_EQ(graph_mapper.graph().nodeCount(), 3);
  EXPECT_EQ(p.status().current_node, 2);
  ASSERT_NE(graph_mapper.graph().findEdge(1, 2), nullptr) << "linked to the node the robot last stood at";
  const Eigen::Vector2d leg = graph_mapper.graph().node(2).pose.position() - graph_mapper.graph().node(1).pose.position();
  EXPECT_NEAR(leg.norm(), 0.2, 0.02) << "by the odometry since node 1";
  EXPECT_NEAR(graph_mapper.graph().node(2).pose.x, away.x, 0.02);
  EXPECT_FALSE(p.status().finished);
  // Lost again before any homing success: `lost`.
  driveStraight(&p, &t, away, 0.15);
  p.onMoveFinished(t, MoveResult::kStopped, view(5));
  EXPECT_EQ(failAll(5), o.max_localize_attempts);
  EXPECT_EQ(r.type, ExplorationRequest::Type::kFinished);
  EXPECT_EQ(r.end_reason, "lost");
  EXPECT_EQ(p.status().lost_nodes, 1);
  EXPECT_EQ(graph_mapper.graph().nodeCount(), 3);
  o.max_lost_nodes = -1;
  EXPECT_THROW(o.validate(), InvalidArgument);
}

// ... but not next to an obstacle (max_record_proximity): a node there could not be homed to.
TEST(PlannerLostNodes, NoNodeIsRecordedWhereAnObstacleIsWithinReach) {
  GraphMapper graph_mapper;
  InProcessMapper mapper{&graph_mapper};
  ExplorationOptions o = testOptions();
  o.max_lost_nodes = 3;
  o.max_localize_attempts = 2;
  ExplorationPlanner p(o, &mapper, 1);
  double t = 0.0;
  recordNodeOne(&p, &t, o);
  ExplorationRequest r = p.next(t, view(1));
  driveStraight(&p, &t, {o.max_node_distance_m, 0.0, o.turn_after_node_rad}, 0.2);
  p.onMoveFinished(t, MoveResult::kStopped, view(4));
  p.onProximity(std::vector<std::uint16_t>(8, static_cast<std::uint16_t>(o.max_record_proximity + 1)));
  for (int trial = 0; trial < o.max_localize_attempts; ++trial) {
    r = p.next(t, view(4));
    ASSERT_EQ(r.type, ExplorationRequest::Type::kHome) << r.description;
    p.onHomeFinished(t, {false, 0.0, "too_many_iterations"}, view(4));
  }
  r = p.next(t, view(4));
  EXPECT_EQ(r.type, ExplorationRequest::Type::kFinished);
  EXPECT_EQ(r.end_reason, "lost");
  EXPECT_EQ(p.status().lost_nodes, 0);
  EXPECT_EQ(graph_mapper.graph().nodeCount(), 2);
}

// max_clearance_moves: where an obstacle within reach keeps the lost node from being recorded, the robot
// first turns away from what its IR sensors see and drives escape_distance_m, up to that many times.
TEST(PlannerLostNodes, AnObstacleWithinReachIsLeftFirstThenThePlaceIsMapped) {
  const std::vector<double> bearings = irBearings(IrOptions{});
  ASSERT_EQ(bearings.size(), 8u);
  // Sensors 0 and 1 (the Khepera's left side and front left) read an obstacle.
  std::vector<std::uint16_t> left(8, 0);
  left[0] = left[1] = 400;
  const Eigen::Vector2d obstacle = Eigen::Vector2d(std::cos(bearings[0]) + std::cos(bearings[1]),
                                                   std::sin(bearings[0]) + std::sin(bearings[1])).normalized();
  // A robot lost `clearances` times (the readings stay), then clear of the obstacle or not.
  struct Lost {
    GraphMapper graph_mapper;
    InProcessMapper mapper{&graph_mapper};
    ExplorationOptions o = testOptions();
    std::unique_ptr<ExplorationPlanner> p;
    double t = 0.0;
    Pose2 pose;
    Lost(int max_clearance_moves, const std::vector<double>* bearings, const std::vector<std::uint16_t>& ir) {
      o.max_lost_nodes = 3;
      o.max_localize_attempts = 2;
      o.max_clearance_moves = max_clearance_moves;
      p = std::make_unique<ExplorationPlanner>(o, &mapper, 1);
      if (bearings) p->setIrBearings(*bearings);
      recordNodeOne(p.get(), &t, o);
      p->next(t, view(1));
      pose = driveStraight(p.get(), &t, {o.max_node_distance_m, 0.0, o.turn_after_node_rad}, 0.2);
      p->onMoveFinished(t, MoveResult::kStopped, view(4));
      p->onProximity(ir);
      for (int trial = 0; trial < o.max_localize_attempts; ++trial) {
        const ExplorationRequest r = p->next(t, view(4));
        EXPECT_EQ(r.type, ExplorationRequest::Type::kHome) << r.description;
        p->onHomeFinished(t, {false, 0.0, "too_many_iterations"}, view(4));
      }
    }
    // Executes a clearance move: turn, drive, reached.
    void clear(const ExplorationRequest& r) {
      pose = driveStraight(p.get(), &t, turnInPlace(p.get(), &t, pose, r.move.turn_rad), r.move.distance_m);
      p->onMoveFinished(t, MoveResult::kReached, view(4));
    }
  };
  {
    Lost lost(2, &bearings, left);
    for (int k = 1; k <= 2; ++k) {
      const ExplorationRequest r = lost.p->next(lost.t, view(4));
      ASSERT_EQ(r.type, ExplorationRequest::Type::kMove) << r.description;
      EXPECT_FALSE(r.watch);
      EXPECT_EQ(r.step, ExplorationStep::kRelocalize);
      EXPECT_NE(r.description.find("clearance " + std::to_string(k)), std::string::npos) << r.description;
      EXPECT_NEAR(r.move.distance_m, lost.o.escape_distance_m, 1e-12);
      // Away from the obstacle: the opposite of the readings' direction.
      const Eigen::Vector2d way(std::cos(r.move.turn_rad), std::sin(r.move.turn_rad));
      EXPECT_NEAR(way.dot(obstacle), -1.0, 1e-9) << r.move.turn_rad;
      if (k == 2) lost.p->onProximity(std::vector<std::uint16_t>(8, 0));  // the second one gets clear
      lost.clear(r);
    }
    const ExplorationRequest r = lost.p->next(lost.t, view(4));
    EXPECT_EQ(r.type, ExplorationRequest::Type::kMove) << r.description;
    EXPECT_TRUE(r.watch) << "route learning from the node recorded there";
    EXPECT_EQ(lost.p->status().lost_nodes, 1);
    ASSERT_EQ(lost.graph_mapper.graph().nodeCount(), 3);
    EXPECT_NEAR(lost.graph_mapper.graph().node(2).pose.x, lost.pose.x, 0.02) << "where the robot stands now";
  }
  {
    Lost lost(2, &bearings, left);  // the obstacle stays within reach: two moves, then lost
    for (int k = 1; k <= 2; ++k) {
      const ExplorationRequest r = lost.p->next(lost.t, view(4));
      ASSERT_EQ(r.type, ExplorationRequest::Type::kMove) << r.description;
      lost.clear(r);
    }
    const ExplorationRequest r = lost.p->next(lost.t, view(4));
    EXPECT_EQ(r.type, ExplorationRequest::Type::kFinished);
    EXPECT_EQ(r.end_reason, "lost");
    EXPECT_EQ(lost.graph_mapper.graph().nodeCount(), 2);
  }
  for (const std::vector<double>* b : {static_cast<const std::vector<double>*>(nullptr), &bearings}) {
    Lost lost(b ? 0 : 2, b, left);  // without bearings, or off: lost at once
    const ExplorationRequest r = lost.p->next(lost.t, view(4));
    EXPECT_EQ(r.type, ExplorationRequest::Type::kFinished) << r.description;
    EXPECT_EQ(r.end_reason, "lost");
  }
  ExplorationOptions o = testOptions();
  o.max_clearance_moves = -1;
  EXPECT_THROW(o.validate(), InvalidArgument);
  GraphMapper g;
  InProcessMapper m{&g};
  ExplorationPlanner p(testOptions(), &m, 1);
  EXPECT_THROW(p.setIrBearings({0.0, std::nan("")}), InvalidArgument);
}

// The loop of SimilarViewInTheFocusRegionClosesALoopAndRecalibrates: nodes 0, 1, 2 by route learning,
// then back towards node 0, whose view stops the leg; returns the robot's map heading before the trial
// ends (its prior).
double closeLoopToTheStartNode(ExplorationPlanner* p, const GraphMapper& g, double* t, double upsilon) {
  const Pose2 near = headForNodeZero(p, t, recordTwoNodes(p, t, p->options()));
  EXPECT_TRUE(p->onView(*t, view(0)));
  p->onMoveFinished(*t, MoveResult::kStopped, view(0));
  const ExplorationRequest r = p->next(*t, view(0));
  EXPECT_EQ(r.node, 0);
  return faceAtNode(p, g, *t, near, 0, upsilon);
}

TEST_F(Planner, FusedRecalibrationWeighsTheNodeAgainstTheRobotsOwnHeading) {
  ExplorationOptions o = testOptions();
  o.recalibration = "fused";
  ExplorationPlanner p(o, &mapper, 1);
  double t = 0.0;
  const double prior = closeLoopToTheStartNode(&p, graph_mapper, &t, 0.1);
  const double measured = wrapAngle(graph_mapper.graph().node(0).pose.theta + 0.1);
  ASSERT_GT(std::abs(wrapAngle(prior - measured)), 1e-3) << "the test needs a prior that disagrees";
  p.onHomeFinished(t, {true, 0.1, ""}, view(0));
  EXPECT_EQ(graph_mapper.reference(), 0);
  // Node 0 is the map's frame (variance 0), the robot has driven three legs since: the fused heading
  // lies between the two, much closer to the node's φ + υ, but is not the reset.
  const double after = p.mapPose().theta;
  const double from_measured = wrapAngle(after - measured);
  const double from_prior = wrapAngle(after - prior);
  EXPECT_GT(std::abs(from_measured), 1e-9);
  EXPECT_LT(std::abs(from_measured), 0.1 * std::abs(wrapAngle(prior - measured)));
  EXPECT_LT(from_measured * from_prior, 0.0) << "between prior and measurement";
}

TEST_F(Planner, FusedRecalibrationResetsAtTheNodeTheHeadingCameFrom) {
  // The robot's heading came from node 0 itself (a dead end and back): its error is the node's, so the
  // fused recalibration is the reset, as in the paper.
  ExplorationOptions o = testOptions();
  o.recalibration = "fused";
  ExplorationPlanner p(o, &mapper, 1);
  double t = 0.0;
  p.start(t, {}, Eigen::Matrix3d::Zero());
  p.next(t, view(0));
  const Pose2 hit = driveStraight(&p, &t, {}, 0.05);
  p.onMoveFinished(t, MoveResult::kBlocked, view(3));
  const ExplorationRequest r = p.next(t, view(3));
  ASSERT_EQ(r.type, ExplorationRequest::Type::kHome);
  turnInPlace(&p, &t, hit, 0.4);
  p.onHomeFinished(t, {true, 0.2, ""}, view(0));
  EXPECT_NEAR(wrapAngle(p.mapPose().theta - graph_mapper.graph().node(0).pose.theta), 0.2, 1e-9);
}

TEST_F(Planner, ResetRecalibrationIsThePapers) {
  ExplorationPlanner p(testOptions(), &mapper, 1);
  double t = 0.0;
  closeLoopToTheStartNode(&p, graph_mapper, &t, 0.1);
  p.onHomeFinished(t, {true, 0.1, ""}, view(0));
  EXPECT_NEAR(wrapAngle(p.mapPose().theta - graph_mapper.graph().node(0).pose.theta), 0.1, 1e-9);
}

// Records node 1 (a leg of d_max from node 0) and node 2 (the β-turned leg from node 1); returns the
// request at node 2.
ExplorationRequest chainOfTwo(ExplorationPlanner* p, double* t, Pose2* pose) {
  *pose = recordNodeOne(p, t, p->options());
  ExplorationRequest r = p->next(*t, view(1));
  EXPECT_EQ(r.type, ExplorationRequest::Type::kMove) << r.description;
  *pose = turnInPlace(p, t, *pose, r.move.turn_rad);
  *pose = driveStraight(p, t, *pose, p->options().max_node_distance_m);
  p->onMoveFinished(*t, MoveResult::kReached, view(2));
  return p->next(*t, view(2));
}

TEST_F(Planner, ANodeWhoseHeadingIsTooUncertainIsAnchoredByALoopBeforeItIsExtended) {
  ExplorationOptions o = testOptions();
  o.max_extension_heading_stddev_rad = degToRad(1e-3);  // every recorded node is above it
  ExplorationPlanner p(o, &mapper, 1);
  double t = 0.0;
  const Pose2 pose = recordNodeOne(&p, &t, o);
  const ExplorationRequest r = p.next(t, view(1));
  ASSERT_EQ(r.type, ExplorationRequest::Type::kHome) << r.description;
  EXPECT_EQ(r.node, 0) << "node 0, 0.3 m away, is the map's frame";
  EXPECT_EQ(r.step, ExplorationStep::kCloseLoop);
  EXPECT_EQ(p.status().anchor_loops, 1);
  faceAtNode(&p, graph_mapper, t, pose, 0, 0.0);
  p.onHomeFinished(t, {true, 0.0, ""}, view(0));
  EXPECT_EQ(graph_mapper.graph().headings().size(), 2u) << "the loop measured node 1's heading again";
  // At node 0 (exact) the robot extends.
  const ExplorationRequest at0 = p.next(t, view(0));
  EXPECT_EQ(at0.type, ExplorationRequest::Type::kMove) << at0.description;
  EXPECT_EQ(at0.step, ExplorationStep::kExtend);
  EXPECT_EQ(p.status().anchor_loops, 1);
}

TEST_F(Planner, AnchoringPrefersTheNearestNodeWithinTheBoundToTheBestKnownOne) {
  ExplorationOptions o = testOptions();
  o.loop_distance_m = 0.5;  // node 0 is 0.44 m from node 2, node 1 0.30 m
  double t = 0.0;
  Pose2 pose;
  {
    // Off (the paper): route learning goes on from node 2.
    GraphMapper free_mapper;
    InProcessMapper m{&free_mapper};
    ExplorationPlanner off(o, &m, 1);
    const ExplorationRequest r = chainOfTwo(&off, &t, &pose);
    EXPECT_EQ(r.type, ExplorationRequest::Type::kMove);
    EXPECT_EQ(off.status().anchor_loops, 0);
    ASSERT_EQ(free_mapper.graph().headings().size(), 2u);
    // The bound between node 1's heading sd (one leg) and node 2's (two legs, the second with the turn).
    const double v1 = free_mapper.graph().headings()[0].variance_rad2;
    const double v2 = v1 + free_mapper.graph().headings()[1].variance_rad2;
    ASSERT_LT(v1, 0.25 * v2) << "the test needs node 1 to know its heading twice as well as node 2";
    o.max_extension_heading_stddev_rad = std::sqrt(0.5 * (v1 + v2));
  }
  ExplorationPlanner p(o, &mapper, 1);
  t = 0.0;
  const ExplorationRequest r = chainOfTwo(&p, &t, &pose);
  ASSERT_EQ(r.type, ExplorationRequest::Type::kHome) << "node 1 was extended, node 2 is anchored first";
  EXPECT_EQ(r.node, 1) << "within the bound and nearer than node 0 (exact): " << r.description;
  EXPECT_EQ(p.status().anchor_loops, 1);
}

TEST_F(Planner, WithoutANodeKnownTwiceAsWellInReachTheUncertainNodeIsExtendedAnyway) {
  ExplorationOptions o = testOptions();
  o.max_extension_heading_stddev_rad = degToRad(1e-3);
  o.loop_distance_m = 0.2;  // node 0 is 0.3 m from node 1
  ExplorationPlanner p(o, &mapper, 1);
  double t = 0.0;
  recordNodeOne(&p, &t, o);
  const ExplorationRequest r = p.next(t, view(1));
  EXPECT_EQ(r.type, ExplorationRequest::Type::kMove) << r.description;
  EXPECT_EQ(r.step, ExplorationStep::kExtend);
  EXPECT_EQ(p.status().anchor_loops, 0);
}

// A homing "success" whose recalibration would turn the robot by 150°: a look-alike or a broken node
// heading, refused like a failed trial (no link, no recalibration, re-localise); off, it is applied.
TEST_F(Planner, ARecalibrationThatWouldTurnTheRobotAroundIsRefused) {
  for (const bool gate : {true, false}) {
    GraphMapper local_graph;
    InProcessMapper local{&local_graph};
    ExplorationOptions o = testOptions();
    if (!gate) o.max_recalibration_turn_rad = 0.0;
    ExplorationPlanner p(o, &local, 1);
    double t = 0.0;
    const double prior = closeLoopToTheStartNode(&p, local_graph, &t, 0.1);
    const NodeId reference = local_graph.reference();
    const double upsilon = wrapAngle(prior + degToRad(150.0) - local_graph.graph().node(0).pose.theta);
    p.onHomeFinished(t, {true, upsilon, ""}, view(0));
    if (gate) {
      EXPECT_EQ(local_graph.reference(), reference) << "not recalibrated at node 0";
      EXPECT_NEAR(wrapAngle(p.mapPose().theta - prior), 0.0, 1e-9);
      EXPECT_EQ(p.status().loop_closures, 0);
      EXPECT_EQ(p.status().homing_successes, 0);
      EXPECT_EQ(p.status().implausible_recalibrations, 1);
      EXPECT_NE(p.status().last_error.find("turn the heading by 150 deg"), std::string::npos) << p.status().last_error;
      const ExplorationRequest r = p.next(t, view(0));
      EXPECT_EQ(r.step, ExplorationStep::kRelocalize) << r.description;
    } else {
      EXPECT_EQ(local_graph.reference(), 0);
      EXPECT_NEAR(wrapAngle(p.mapPose().theta - prior), degToRad(150.0), 1e-9);
      EXPECT_EQ(p.status().loop_closures, 1);
    }
  }
  ExplorationOptions bad = testOptions();
  bad.max_recalibration_turn_rad = degToRad(200.0);
  EXPECT_THROW(bad.validate(), InvalidArgument);
}

// A weak match far from the estimate: the trial's last view matched node 0's snapshot with a similarity
// of 0.90 only (weak_success_similarity 0.95) and the robot ended 0.35 m from where its pose estimate puts
// the node — a look-alike, refused like a failed trial. A good match there, a weak one near the node, an
// unknown similarity or the check off (0, the paper) are taken.
TEST_F(Planner, AWeakMatchFarFromThePoseEstimateIsRefusedAsALookAlike) {
  struct Case {
    double similarity;
    double aside_m;  // how far the trial's last steps took the robot beyond the 5 cm it stopped short
    double threshold;
    bool refused;
  };
  const double unknown = std::numeric_limits<double>::quiet_NaN();
  for (const Case c : {Case{0.90, 0.30, 0.95, true}, Case{0.99, 0.30, 0.95, false}, Case{0.90, 0.0, 0.95, false},
                       Case{0.90, 0.30, 0.0, false}, Case{unknown, 0.30, 0.95, false}}) {
    GraphMapper local_graph;
    InProcessMapper local{&local_graph};
    ExplorationOptions o = testOptions();
    o.weak_success_similarity = c.threshold;
    ExplorationPlanner p(o, &local, 1);
    double t = 0.0;
    const double prior = closeLoopToTheStartNode(&p, local_graph, &t, 0.1);
    const Pose2 map_pose = p.mapPose();
    const Eigen::Vector2d away = (map_pose.position() - local_graph.graph().node(0).pose.position()).normalized();
    Pose2 moved = map_pose;
    moved.x += c.aside_m * away.x();
    moved.y += c.aside_m * away.y();
    t += 0.1;
    p.onOdometry(t, compose(inverse(local_graph.mapFromOdom()), moved), 1e-4 * Eigen::Matrix3d::Identity());
    HomeResult result{true, wrapAngle(prior - local_graph.graph().node(0).pose.theta), ""};
    result.similarity = c.similarity;
    p.onHomeFinished(t, result, view(0));
    const std::string what = "similarity " + std::to_string(c.similarity) + ", " + std::to_string(c.aside_m) + " m";
    EXPECT_EQ(p.status().implausible_recalibrations, c.refused ? 1 : 0) << what;
    EXPECT_EQ(p.status().homing_successes, c.refused ? 0 : 1) << what;
    EXPECT_EQ(p.status().loop_closures, c.refused ? 0 : 1) << what;
    if (c.refused) {
      EXPECT_NE(p.status().last_error.find("similarity 0.9 only, 35 cm from"), std::string::npos) << p.status().last_error;
      EXPECT_EQ(p.next(t, view(0)).step, ExplorationStep::kRelocalize);
    } else {
      EXPECT_EQ(local_graph.reference(), 0) << what << ": recalibrated at node 0";
    }
  }
  ExplorationOptions bad = testOptions();
  bad.weak_success_similarity = 1.5;
  EXPECT_THROW(bad.validate(), InvalidArgument);
  bad = testOptions();
  bad.max_weak_success_offset_m = -0.1;
  EXPECT_THROW(bad.validate(), InvalidArgument);
}

// The innovation gate: a turn of 75° is below max_recalibration_turn (90°) but beyond three
// standard deviations of what three legs of odometry drift; a 1° turn passes the same gate.
TEST_F(Planner, TheRecalibrationGateRefusesATurnBeyondTheExpectedError) {
  for (const double turn_deg : {75.0, 1.0}) {
    for (const double sigmas : {3.0, 0.0}) {
      GraphMapper local_graph;
      InProcessMapper local{&local_graph};
      ExplorationOptions o = testOptions();
      o.recalibration_gate_sigma = sigmas;
      ExplorationPlanner p(o, &local, 1);
      double t = 0.0;
      const double prior = closeLoopToTheStartNode(&p, local_graph, &t, 0.1);
      const double upsilon = wrapAngle(prior + degToRad(turn_deg) - local_graph.graph().node(0).pose.theta);
      p.onHomeFinished(t, {true, upsilon, ""}, view(0));
      const bool refused = sigmas > 0.0 && turn_deg > 10.0;
      EXPECT_EQ(p.status().implausible_recalibrations, refused ? 1 : 0) << turn_deg << " deg, gate " << sigmas;
      EXPECT_EQ(p.status().loop_closures, refused ? 0 : 1) << turn_deg << " deg, gate " << sigmas;
      EXPECT_NEAR(wrapAngle(p.mapPose().theta - prior), refused ? 0.0 : degToRad(turn_deg), 1e-9);
      if (refused) {
        EXPECT_NE(p.status().last_error.find("(gate "), std::string::npos) << p.status().last_error;
      }
    }
  }
  ExplorationOptions bad = testOptions();
  bad.recalibration_gate_sigma = -1.0;
  EXPECT_THROW(bad.validate(), InvalidArgument);
}

// The gate weighs the turn against what the robot can have drifted since the node its heading came
// from, not against both nodes' uncertainty relative to the start: back at node 2 right after
// recording it (two legs from node 0, whose turns and lengths node 2's heading carries), a 20° turn is
// refused although it is well within node 2's own uncertainty, until a second success agrees on it; a
// 2° turn is applied at once.
TEST_F(Planner, TheRecalibrationGateWeighsTheTurnAgainstTheDriftSinceTheLegStart) {
  for (const double turn_deg : {20.0, 2.0}) {
    GraphMapper local_graph;
    InProcessMapper local{&local_graph};
    ExplorationOptions o = testOptions();
    o.recalibration_gate_sigma = 3.0;
    ExplorationPlanner p(o, &local, 1);
    double t = 0.0;
    Pose2 pose = recordNodeOne(&p, &t, o);
    ExplorationRequest r = p.next(t, view(1));
    pose = turnInPlace(&p, &t, pose, r.move.turn_rad);
    pose = driveStraight(&p, &t, pose, o.max_node_distance_m);
    p.onMoveFinished(t, MoveResult::kReached, view(2));
    ASSERT_EQ(local_graph.graph().nodeCount(), 3);
    p.next(t, view(2));                                   // the leg from node 2 ...
    p.onMoveFinished(t, MoveResult::kBlocked, view(4));  // ... blocked at once
    r = p.next(t, view(4));
    ASSERT_EQ(r.type, ExplorationRequest::Type::kHome) << r.description;
    ASSERT_EQ(r.node, 2) << r.description;
    const double prior = faceAtNode(&p, local_graph, t, pose, 2, 0.0, degToRad(turn_deg));
    p.onHomeFinished(t, {true, 0.0, ""}, view(2));
    const bool refused = turn_deg > 10.0;
    EXPECT_EQ(p.status().implausible_recalibrations, refused ? 1 : 0) << turn_deg << " deg";
    EXPECT_NEAR(wrapAngle(p.mapPose().theta - prior), refused ? 0.0 : -degToRad(turn_deg), 1e-9) << turn_deg;
    if (!refused) continue;
    // A second success that agrees on the turn is taken: the refusal counted against the robot's own
    // heading too.
    r = p.next(t, view(2));
    ASSERT_EQ(r.type, ExplorationRequest::Type::kHome) << r.description;
    const double again = faceAtNode(&p, local_graph, t, pose, r.node, 0.0, degToRad(turn_deg));
    p.onHomeFinished(t, {true, 0.0, ""}, view(r.node));
    EXPECT_EQ(p.status().implausible_recalibrations, 1);
    EXPECT_EQ(p.status().homing_successes, 1);
    EXPECT_NEAR(wrapAngle(p.mapPose().theta - again), -degToRad(turn_deg), 1e-9);
  }
}

TEST_F(Planner, RepeatedAvoidanceIsFollowedByAnEscapeMoveBeforeRelocalising) {
  ExplorationOptions o = testOptions();
  ExplorationPlanner p(o, &mapper, 1);
  double t = 0.0;
  recordNodeOne(&p, &t, o);
  p.next(t, view(1));
  driveStraight(&p, &t, {o.max_node_distance_m, 0.0, o.turn_after_node_rad}, 0.1);
  p.onMoveFinished(t, MoveResult::kStopped, view(1));  // paused mid-leg: off the map
  ExplorationRequest r = p.next(t, view(1));
  ASSERT_EQ(r.type, ExplorationRequest::Type::kHome);
  EXPECT_EQ(r.description, "relocalize: back to node 1");
  p.onHomeFinished(t, {false, 0.0, "repeated_avoidance"}, view(1));
  r = p.next(t, view(1));
  ASSERT_EQ(r.type, ExplorationRequest::Type::kMove);
  EXPECT_FALSE(r.watch);
  EXPECT_NEAR(r.move.turn_rad, o.escape_turn_rad, 1e-12);
  EXPECT_EQ(r.move.turn_rad, 0.0) << "the default drives on into the open space the avoidance left it facing";
  EXPECT_DOUBLE_EQ(r.move.distance_m, o.escape_distance_m);
  p.onMoveFinished(t, MoveResult::kBlocked, view(1));
  r = p.next(t, view(1));
  EXPECT_EQ(r.type, ExplorationRequest::Type::kHome);
  EXPECT_EQ(r.step, ExplorationStep::kRelocalize);
  EXPECT_NE(r.node, 1) << "the node just failed is not the next target";
}

// escape_retry_turns: an escape that an obstacle blocks turns 90° further and drives again (the same
// distance), up to the limit; then, or once one gets clear, the robot re-localises.
TEST_F(Planner, ABlockedEscapeTurnsAQuarterFurtherUpToItsLimit) {
  ExplorationOptions o = testOptions();
  o.escape_retry_turns = 2;
  ExplorationPlanner p(o, &mapper, 1);
  double t = 0.0;
  recordNodeOne(&p, &t, o);
  p.next(t, view(1));
  driveStraight(&p, &t, {o.max_node_distance_m, 0.0, o.turn_after_node_rad}, 0.1);
  p.onMoveFinished(t, MoveResult::kStopped, view(1));
  ExplorationRequest r = p.next(t, view(1));
  ASSERT_EQ(r.type, ExplorationRequest::Type::kHome);
  p.onHomeFinished(t, {false, 0.0, "repeated_avoidance"}, view(1));
  r = p.next(t, view(1));
  ASSERT_EQ(r.type, ExplorationRequest::Type::kMove);
  EXPECT_EQ(r.move.turn_rad, o.escape_turn_rad);
  const double distance = r.move.distance_m;
  for (int turn = 1; turn <= o.escape_retry_turns; ++turn) {
    p.onMoveFinished(t, MoveResult::kBlocked, view(1));
    r = p.next(t, view(1));
    ASSERT_EQ(r.type, ExplorationRequest::Type::kMove) << turn;
    EXPECT_FALSE(r.watch);
    EXPECT_EQ(r.step, ExplorationStep::kRelocalize);
    EXPECT_NEAR(r.move.turn_rad, 0.5 * kPi, 1e-12) << "a quarter further than the blocked one";
    EXPECT_DOUBLE_EQ(r.move.distance_m, distance);
  }
  p.onMoveFinished(t, MoveResult::kBlocked, view(1));
  r = p.next(t, view(1));
  ASSERT_EQ(r.type, ExplorationRequest::Type::kHome) << "the limit reached: re-localise from here";
  EXPECT_EQ(r.step, ExplorationStep::kRelocalize);
  // The next escape starts its own count, and one that gets clear is not turned.
  p.onHomeFinished(t, {false, 0.0, "repeated_avoidance"}, view(1));
  r = p.next(t, view(1));
  ASSERT_EQ(r.type, ExplorationRequest::Type::kMove);
  p.onMoveFinished(t, MoveResult::kBlocked, view(1));
  r = p.next(t, view(1));
  ASSERT_EQ(r.type, ExplorationRequest::Type::kMove);
  EXPECT_NEAR(r.move.turn_rad, 0.5 * kPi, 1e-12);
  p.onMoveFinished(t, MoveResult::kReached, view(1));
  r = p.next(t, view(1));
  EXPECT_EQ(r.type, ExplorationRequest::Type::kHome);
  o.escape_retry_turns = -1;
  EXPECT_THROW(o.validate(), InvalidArgument);
}

// A robot in a pocket behind an obstacle: every trial runs into it. Each escape in a row drives farther
// (escape_distance_m, 2×, 3×, … up to max_escape_distance_m); a homing success starts the row anew.
TEST_F(Planner, EscapesInARowDriveFartherUpToTheirLimitAndASuccessResetsThem) {
  ExplorationOptions o = testOptions();
  o.escape_distance_m = 0.05;
  o.max_escape_distance_m = 0.12;
  o.max_localize_attempts = 8;
  ExplorationPlanner p(o, &mapper, 1);
  double t = 0.0;
  recordNodeOne(&p, &t, o);
  p.next(t, view(1));
  const Pose2 off = driveStraight(&p, &t, {o.max_node_distance_m, 0.0, o.turn_after_node_rad}, 0.1);
  p.onMoveFinished(t, MoveResult::kStopped, view(1));  // off the map
  std::vector<double> distances;
  NodeId target = -1;
  for (int trial = 0; trial < 4; ++trial) {
    ExplorationRequest r = p.next(t, view(1));
    ASSERT_EQ(r.type, ExplorationRequest::Type::kHome) << r.description;
    ASSERT_EQ(r.step, ExplorationStep::kRelocalize);
    target = r.node;
    p.onHomeFinished(t, {false, 0.0, "repeated_avoidance"}, view(1));
    r = p.next(t, view(1));
    ASSERT_EQ(r.type, ExplorationRequest::Type::kMove);
    EXPECT_FALSE(r.watch);
    distances.push_back(r.move.distance_m);
    p.onMoveFinished(t, MoveResult::kReached, view(1));
  }
  ASSERT_EQ(distances.size(), 4U);
  EXPECT_DOUBLE_EQ(distances[0], 0.05);
  EXPECT_DOUBLE_EQ(distances[1], 0.10);
  EXPECT_DOUBLE_EQ(distances[2], 0.12) << "capped";
  EXPECT_DOUBLE_EQ(distances[3], 0.12);
  // The next re-localising trial succeeds; a later trial forced off again escapes the first distance.
  ExplorationRequest r = p.next(t, view(1));
  ASSERT_EQ(r.type, ExplorationRequest::Type::kHome);
  target = r.node;
  faceAtNode(&p, graph_mapper, t, off, target, 0.0);
  p.onHomeFinished(t, {true, 0.0, ""}, view(target));
  ASSERT_EQ(p.status().current_node, target);
  r = p.next(t, view(target));
  ASSERT_EQ(r.type, ExplorationRequest::Type::kMove) << r.description;
  driveStraight(&p, &t, off, 0.05);
  p.onMoveFinished(t, MoveResult::kStopped, view(1));
  r = p.next(t, view(1));
  ASSERT_EQ(r.type, ExplorationRequest::Type::kHome) << r.description;
  p.onHomeFinished(t, {false, 0.0, "repeated_avoidance"}, view(1));
  r = p.next(t, view(1));
  ASSERT_EQ(r.type, ExplorationRequest::Type::kMove);
  EXPECT_DOUBLE_EQ(r.move.distance_m, 0.05);
  ExplorationOptions bad = testOptions();
  bad.max_escape_distance_m = 0.5 * bad.escape_distance_m;
  EXPECT_THROW(bad.validate(), InvalidArgument);
}

TEST_F(Planner, RelocalisationHomesToTheBestMatchingNode) {
  ExplorationOptions o = testOptions();
  ExplorationPlanner p(o, &mapper, 1);
  double t = 0.0;
  p.start(t, {}, Eigen::Matrix3d::Zero());
  p.next(t, view(0));
  driveStraight(&p, &t, {}, o.max_node_distance_m);
  p.onMoveFinished(t, MoveResult::kReached, view(1));
  // A pause (stopped from outside) leaves the robot between nodes; a resumed run re-localises first.
  p.next(t, view(1));
  p.onMoveFinished(t, MoveResult::kStopped, view(1));
  p.start(t, {o.max_node_distance_m, 0.0, 0.0}, Eigen::Matrix3d::Zero());
  const ExplorationRequest r = p.next(t, view(1));
  ASSERT_EQ(r.type, ExplorationRequest::Type::kHome);
  EXPECT_EQ(r.node, 1);
  EXPECT_EQ(r.step, ExplorationStep::kRelocalize);
}

TEST_F(Planner, RelocalisationCanPreferTheNearestOfTheSimilarNodes) {
  // A resumed graph: node 0 15 cm away with the robot's very view, node 1 5 cm away with a slightly
  // different one; both pass localize_similarity.
  Snapshot near_view = view(5);
  for (std::size_t i = 0; i < near_view.values.size(); i += 7) near_view.values[i] += 6.0;
  graph_mapper.addNode(view(5), {0.15, 0.0, 0.0}, 1e-4 * Eigen::Matrix3d::Identity());
  graph_mapper.addNode(near_view, {0.05, 0.0, 0.0}, 1e-4 * Eigen::Matrix3d::Identity());
  ASSERT_GT(dCorr(view(5), near_view), testOptions().localize_similarity);
  ASSERT_LT(dCorr(view(5), near_view), 1.0 - 1e-6);
  for (const char* choice : {"similarity", "nearest"}) {
    ExplorationOptions o = testOptions();
    o.localize_choice = choice;
    ExplorationPlanner p(o, &mapper, 1);
    p.start(0.0, {0.0, 0.0, 0.0}, Eigen::Matrix3d::Zero());
    const ExplorationRequest r = p.next(0.0, view(5));
    ASSERT_EQ(r.type, ExplorationRequest::Type::kHome) << choice;
    EXPECT_EQ(r.step, ExplorationStep::kRelocalize);
    EXPECT_EQ(r.node, std::string(choice) == "nearest" ? 1 : 0) << choice;
  }
}

TEST_F(Planner, NodeBudgetEndsTheRun) {
  ExplorationOptions o = testOptions();
  ExplorationPlanner p(o, &mapper, 1);
  double t = 0.0;
  p.start(t, {}, Eigen::Matrix3d::Zero(), 2);
  p.next(t, view(0));
  driveStraight(&p, &t, {}, o.max_node_distance_m);
  p.onMoveFinished(t, MoveResult::kReached, view(1));
  const ExplorationRequest r = p.next(t, view(1));
  EXPECT_EQ(r.type, ExplorationRequest::Type::kFinished);
  EXPECT_EQ(r.end_reason, "node_budget");
  EXPECT_EQ(p.status().extendable_left, 2);  // both nodes: the budget ended the run, not the frontier
  // A finished planner keeps answering the same.
  EXPECT_EQ(p.next(t, view(1)).end_reason, "node_budget");
  EXPECT_THROW(p.start(t, {}, Eigen::Matrix3d::Zero(), -1), InvalidArgument);
}

// One extension leg from the node the robot stands at (the pose `*pose`), blocked after `distance`
// (less than min_recognition_distance_m, so the robot homes straight back), and the successful trial
// back to the node. Returns the extension request.
ExplorationRequest blockedLegAndBack(ExplorationPlanner* p, double* t, Pose2* pose, double distance) {
  const ExplorationRequest r = p->next(*t, view(0));
  if (r.type != ExplorationRequest::Type::kMove) return r;
  const Pose2 turned = turnInPlace(p, t, *pose, r.move.turn_rad);
  const Pose2 hit = driveStraight(p, t, turned, distance);
  p->onMoveFinished(*t, MoveResult::kBlocked, view(3));
  const ExplorationRequest back = p->next(*t, view(3));
  EXPECT_EQ(back.type, ExplorationRequest::Type::kHome);
  p->onOdometry(*t, turned, 1e-4 * Eigen::Matrix3d::Identity());  // back at the node, facing the leg
  p->onHomeFinished(*t, {true, wrapAngle(p->mapPose().theta), ""}, view(0));  // node 0: φ = 0
  *pose = turned;
  (void)hit;
  return r;
}

TEST_F(Planner, ANodeWhoseExtensionsKeepFailingIsNoLongerExtendableAndTheRunEndsExplored) {
  // A lone node boxed in: every leg is blocked at once. With a small extendable angle its open angle
  // stays large enough through the single dead-end bearings, so without max_failed_extensions only
  // max_extensions_per_node ends the retries.
  ExplorationOptions o = testOptions();
  o.extendable_angle_rad = degToRad(60.0);
  o.max_extensions_per_node = 6;
  o.max_failed_extensions = 2;
  ExplorationPlanner p(o, &mapper, 1);
  double t = 0.0;
  Pose2 pose;
  p.start(t, pose, Eigen::Matrix3d::Zero());
  int legs = 0;
  ExplorationRequest r;
  for (;;) {
    r = blockedLegAndBack(&p, &t, &pose, 0.02);
    if (r.type != ExplorationRequest::Type::kMove) break;
    ASSERT_LE(++legs, 6);
    if (legs < 2) {
      EXPECT_EQ(p.nodeStates()[0], ExplorationPlanner::NodeState::kExtendable);
    }
  }
  EXPECT_EQ(legs, 2);
  EXPECT_EQ(graph_mapper.graph().node(0).dead_end_bearings_rad.size(), 2u);
  EXPECT_EQ(p.nodeStates()[0], ExplorationPlanner::NodeState::kDeadEnd);
  EXPECT_EQ(r.type, ExplorationRequest::Type::kFinished);
  EXPECT_EQ(r.end_reason, "explored");
  EXPECT_EQ(p.status().extendable_left, 0);  // the frontier is exhausted
  // Off (0, the paper): the same node is retried until max_extensions_per_node.
  GraphMapper other_graph;
  InProcessMapper other{&other_graph};
  o.max_failed_extensions = 0;
  ExplorationPlanner q(o, &other, 1);
  t = 0.0;
  pose = {};
  q.start(t, pose, Eigen::Matrix3d::Zero());
  legs = 0;
  while (blockedLegAndBack(&q, &t, &pose, 0.02).type == ExplorationRequest::Type::kMove) {
    ASSERT_LE(++legs, 6);
  }
  EXPECT_EQ(legs, 6);
  EXPECT_EQ(q.status().end_reason, "explored");
}

TEST(PlannerRetry, WithRetryFailedEdgesAFailedEdgeIsRetriedOnceBeforeTheRunEndsAndASuccessRestoresIt) {
  enum class Mode { kOff, kRetrySucceeds, kRetryFails };
  for (const Mode mode : {Mode::kOff, Mode::kRetrySucceeds, Mode::kRetryFails}) {
    const bool retry = mode != Mode::kOff;
    SCOPED_TRACE(static_cast<int>(mode));
    GraphMapper graph_mapper;
    InProcessMapper mapper{&graph_mapper};
    ExplorationOptions o = testOptions();
    o.max_failed_extensions = 1;
    o.retry_failed_edges = retry;
    ExplorationPlanner p(o, &mapper, 1);
    double t = 0.0;
    Pose2 pose = recordNodeOne(&p, &t, o);
    // Node 1's leg is blocked at once: node 1 is no longer extendable; the robot homes back to it.
    const ExplorationRequest leg = p.next(t, view(1));
    ASSERT_EQ(leg.type, ExplorationRequest::Type::kMove);
    pose = turnInPlace(&p, &t, pose, leg.move.turn_rad);
    p.onMoveFinished(t, MoveResult::kBlocked, view(4));
    const ExplorationRequest back = p.next(t, view(4));
    ASSERT_EQ(back.type, ExplorationRequest::Type::kHome);
    ASSERT_EQ(back.node, 1);
    faceAtNode(&p, graph_mapper, t, pose, 1, 0.0);
    p.onHomeFinished(t, {true, 0.0, ""}, view(1));
    ASSERT_EQ(p.status().current_node, 1);
    // The only edge, to the extendable node 0, failed twice (marked non-traversable).
    graph_mapper.markEdge(0, 1, EdgeKind::kNonTraversable);
    const ExplorationRequest r = p.next(t, view(1));
    if (!retry) {  // nothing extendable over traversable edges, and node 0 only over the failed one
      EXPECT_EQ(r.type, ExplorationRequest::Type::kFinished);
      EXPECT_EQ(r.end_reason, "explored");
      EXPECT_EQ(p.status().extendable_left, 1);  // node 0, out of reach
      continue;
    }
    ASSERT_EQ(r.type, ExplorationRequest::Type::kHome);
    EXPECT_EQ(r.node, 0);
    EXPECT_EQ(r.step, ExplorationStep::kFollow);
    EXPECT_EQ(p.route(), (std::vector<NodeId>{1, 0}));
    if (mode == Mode::kRetryFails) {
      // The retry fails too; back at node 1 the edge is not retried a second time: the run ends.
      p.onHomeFinished(t, {false, 0.0, "too_many_iterations"}, view(4));
      const ExplorationRequest home = p.next(t, view(1));
      ASSERT_EQ(home.type, ExplorationRequest::Type::kHome);
      ASSERT_EQ(home.node, 1);
      faceAtNode(&p, graph_mapper, t, pose, 1, 0.0);
      p.onHomeFinished(t, {true, 0.0, ""}, view(1));
      const ExplorationRequest end = p.next(t, view(1));
      EXPECT_EQ(end.type, ExplorationRequest::Type::kFinished);
      EXPECT_EQ(end.end_reason, "explored");
      EXPECT_EQ(p.status().extendable_left, 1);
      EXPECT_EQ(graph_mapper.graph().findEdge(0, 1)->kind, EdgeKind::kNonTraversable);
      continue;
    }
    faceAtNode(&p, graph_mapper, t, {}, 0, 0.0);
    p.onHomeFinished(t, {true, 0.0, ""}, view(0));
    EXPECT_EQ(p.status().current_node, 0);
    ASSERT_NE(graph_mapper.graph().findEdge(0, 1), nullptr);
    EXPECT_EQ(graph_mapper.graph().findEdge(0, 1)->kind, EdgeKind::kTraversable) << "the trial drove it";
    const ExplorationRequest extend = p.next(t, view(0));
    EXPECT_EQ(extend.type, ExplorationRequest::Type::kMove);
    EXPECT_EQ(extend.step, ExplorationStep::kExtend);
  }
}

// A mapper that is down: every call throws MapperUnavailable.
class DownMapper : public MapperClient {
 public:
  NodeId addNode(const Snapshot&, const Pose2&, const Eigen::Matrix3d&) override { throw down(); }
  void addPoseRelation(const PoseRelation&) override { throw down(); }
  void addTriplet(const TripletMeasurement&) override { throw down(); }
  void addHeading(const HeadingMeasurement&) override { throw down(); }
  void markEdge(NodeId, NodeId, EdgeKind) override { throw down(); }
  void addDeadEnd(NodeId, double) override { throw down(); }
  void recalibrate(NodeId, const Pose2&, double) override { throw down(); }
  std::vector<LocalizeCandidate> localize(const Snapshot&, const Pose2&, const Eigen::Matrix3d&, double,
                                          double) override {
    throw down();
  }
  void optimize(const std::string&) override { throw down(); }
  const ViewGraph& graph() override { return empty_; }
  Pose2 mapFromOdom() override { return {}; }
  int measurementsOn(NodeId, NodeId) override { return 0; }

 private:
  static MapperUnavailable down() { return MapperUnavailable("graph_mapper: add_node did not answer"); }
  ViewGraph empty_;
};

TEST(PlannerWithoutMapper, WaitsForTheMapperAndEventuallyGivesUp) {
  DownMapper down;
  ExplorationPlanner p(testOptions(), &down, 1);
  p.start(0.0, {}, Eigen::Matrix3d::Zero());
  ExplorationRequest r = p.next(0.0, view(0));
  EXPECT_EQ(r.type, ExplorationRequest::Type::kWait);
  EXPECT_NE(p.status().last_error.find("did not answer"), std::string::npos);
  int waits = 1;
  while (r.type == ExplorationRequest::Type::kWait && waits < 1000) {
    r = p.next(1.0 * waits, view(0));
    ++waits;
  }
  EXPECT_EQ(r.type, ExplorationRequest::Type::kFinished);
  EXPECT_EQ(r.end_reason, "mapper_unavailable");
  EXPECT_LT(waits, 1000);
}

TEST(PlannerWithoutMapper, NullMapperIsRefused) {
  EXPECT_THROW(ExplorationPlanner(testOptions(), nullptr, 1), InvalidArgument);
}

}  // namespace
}  // namespace vgn
