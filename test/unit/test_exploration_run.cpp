#include "view_graph_nav/experiments/exploration_run.h"

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "view_graph_nav/core/errors.h"
#include "view_graph_nav/graph/view_graph_io.h"

namespace vgn {
namespace {

Arena smallArena() {
  ArenaGeneratorOptions g;
  g.name = "small";
  g.width_m = 1.4;
  g.height_m = 1.4;
  g.min_obstacles = 4;
  g.max_obstacles = 6;
  g.start_free_radius_m = 0.2;
  return generateArena(g, 5);
}

ExplorationRunOptions runOptions(int max_nodes) {
  ExplorationRunOptions o;
  o.planner.max_nodes = max_nodes;
  return o;
}

std::string readFile(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

bool connected(const ViewGraph& g) {
  if (g.nodeCount() == 0) return true;
  std::vector<bool> seen(static_cast<std::size_t>(g.nodeCount()), false);
  std::vector<NodeId> queue{0};
  seen[0] = true;
  for (std::size_t q = 0; q < queue.size(); ++q) {
    for (NodeId v : g.neighbours(queue[q])) {
      if (!seen[static_cast<std::size_t>(v)]) {
        seen[static_cast<std::size_t>(v)] = true;
        queue.push_back(v);
      }
    }
  }
  return queue.size() == static_cast<std::size_t>(g.nodeCount());
}

TEST(ExplorationRun, SmallArenaToANodeBudgetIsConnectedAccurateAndReproducible) {
  const Arena arena = smallArena();
  const RobotDescription robot;
  const ExplorationRecord a = runExploration(arena, robot, arena.start, runOptions(12), 3);
  EXPECT_EQ(a.status.end_reason, "node_budget");
  EXPECT_EQ(a.graph.nodeCount(), 12);
  EXPECT_EQ(a.node_truth.size(), 12u);
  EXPECT_TRUE(connected(a.graph));
  const ExplorationSummary s = summarizeExploration(a, robot.drive.body_radius_m);
  EXPECT_LT(s.node_rmse_rigid_cm, 5.0);
  EXPECT_GT(s.coverage, 0.0);
  EXPECT_GE(s.edges, s.nodes - 1);
  EXPECT_GT(s.distance_m, 1.0);
  EXPECT_LE(s.trajectory_error_p95_cm, s.uncalibrated_trajectory_error_p95_cm + 5.0);
  // Every recorded node re-anchors map → odom (and so does every homing success), after the start.
  ASSERT_GE(a.anchorings.size(), 12u);
  for (std::size_t i = 1; i < a.anchorings.size(); ++i) EXPECT_LE(a.anchorings[i - 1].t_s, a.anchorings[i].t_s);
  EXPECT_GT(s.heading_drift_max_deg, 0.0);
  EXPECT_LE(s.heading_drift_p95_deg, s.heading_drift_max_deg);

  // Same seed → the same graph file, byte for byte.
  const ExplorationRecord b = runExploration(arena, robot, arena.start, runOptions(12), 3);
  const std::string dir = (std::filesystem::temp_directory_path() / "vgn_test_exploration_run").string();
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  saveViewGraph(a.graph, dir + "/a.yaml");
  saveViewGraph(b.graph, dir + "/b.yaml");
  EXPECT_EQ(readFile(dir + "/a.yaml"), readFile(dir + "/b.yaml"));
  // Another seed is another run.
  const ExplorationRecord c = runExploration(arena, robot, arena.start, runOptions(12), 4);
  saveViewGraph(c.graph, dir + "/c.yaml");
  EXPECT_NE(readFile(dir + "/a.yaml"), readFile(dir + "/c.yaml"));

  writeExplorationResults(a, s, dir + "/out");
  for (const char* f : {"summary.yaml", "fig8.png", "fig9.png", "fig10a.png", "nodes_truth.tum", "nodes_estimated.tum",
                        "trajectory_truth.tum", "trajectory_estimated.tum", "trajectory_uncalibrated.tum", "events.csv", "graph.yaml"}) {
    EXPECT_TRUE(std::filesystem::exists(dir + "/out/" + f)) << f;
  }
  const YAML::Node summary = YAML::LoadFile(dir + "/out/summary.yaml");
  for (const char* key : {"nodes", "edges", "dead_ends", "loop_closures", "homing_trials", "homing_successes",
                          "coverage", "node_rmse_rigid_cm", "node_scale", "heading_error_max_deg",
                          "heading_error_p95_deg", "heading_drift_max_deg", "heading_drift_p95_deg",
                          "trajectory_error_p95_cm", "uncalibrated_trajectory_error_p95_cm", "distance_m",
                          "sim_time_s", "wall_time_s", "anchor_loops", "lost_nodes", "extendable_left",
                          "implausible_recalibrations", "end_reason"}) {
    EXPECT_TRUE(summary[key].IsDefined()) << key;
  }
  EXPECT_EQ(summary["nodes"].as<int>(), 12);
  // The saved graph loads again (load_graph, vgn optimize).
  EXPECT_TRUE(loadViewGraph(dir + "/out/graph.yaml") == a.graph);
}

TEST(ExplorationRun, SmallArenaWithoutBudgetEndsByItselfCoveredByAMesh) {
  // The shipped 120 x 120 cm arena of exploration.test, explored until no extendable node is left.
  const Arena arena = loadArena(std::string(VGN_SOURCE_DIR) + "/config/arenas/small_120x120.yaml");
  const RobotDescription robot;
  const ExplorationRecord r = runExploration(arena, robot, arena.start, runOptions(0), 1);
  EXPECT_EQ(r.status.end_reason, "explored");
  const ExplorationSummary s = summarizeExploration(r, robot.drive.body_radius_m);
  EXPECT_GT(s.coverage, 0.95);
  EXPECT_GT(s.loop_closures, 5) << "a mesh, not a tree";
  EXPECT_GT(s.mean_degree, 2.3);
  EXPECT_LT(s.node_rmse_rigid_cm, 3.0);
  EXPECT_LT(s.trajectory_error_p95_cm, s.uncalibrated_trajectory_error_p95_cm);
  EXPECT_GT(s.dead_ends, 0) << "the walls are met";
}

// events.csv: a homing success carries the similarity of its last view, and a success the planner
// refuses is followed by a "refused" line saying why. With the weak-success check at similarity 1 and
// offset 0 every success is refused as a look-alike (none can match perfectly where the estimate is).
TEST(ExplorationRun, EventsNameEverySuccessesSimilarityAndEveryRefusal) {
  const Arena arena = smallArena();
  const RobotDescription robot;
  ExplorationRunOptions o = runOptions(0);
  o.planner.max_time_s = 400.0;
  o.planner.weak_success_similarity = 1.0;
  o.planner.max_weak_success_offset_m = 0.0;
  const ExplorationRecord r = runExploration(arena, robot, arena.start, o, 3);
  int successes = 0;
  int refused = 0;
  for (const std::string& line : r.events) {
    std::vector<std::string> fields;
    std::stringstream in(line);
    for (std::string f; std::getline(in, f, ',');) fields.push_back(f);
    ASSERT_EQ(fields.size(), 5u) << line;
    if (fields[1] == "home_result" && fields[4].rfind("success", 0) == 0) {
      ++successes;
      EXPECT_NE(fields[4].find("similarity 0."), std::string::npos) << line;
    }
    if (fields[1] == "refused") {
      ++refused;
      EXPECT_NE(fields[4].find("refused: its last view matched with similarity"), std::string::npos) << line;
      EXPECT_NE(fields[3], "-1") << line;
    }
  }
  EXPECT_GT(successes, 0);
  EXPECT_EQ(refused, successes);
  EXPECT_EQ(r.status.implausible_recalibrations, refused);
  EXPECT_EQ(r.status.homing_successes, 0);
}

// A record whose odometry turns 1 % faster than the robot and whose trajectory is sampled every second.
ExplorationRecord turningRecord(const std::vector<double>& anchor_times_s) {
  ExplorationRecord r;
  r.arena = smallArena();
  const double omega = 0.3;  // rad/s, so the true heading crosses ±π
  auto odometry = [&](double t) { return wrapAngle(1.01 * omega * t); };
  auto truth = [&](double t) { return wrapAngle(omega * t + 0.2); };  // another frame: world = map rotated by 0.2
  r.world_from_map = {0.0, 0.0, 0.2};
  for (int i = 0; i <= 40; ++i) {
    const double t = i;
    r.trajectory_truth.push_back({t, {0.0, 0.0, truth(t)}});
    r.trajectory_estimated.push_back({t, {0.0, 0.0, odometry(t)}});
    r.trajectory_uncalibrated.push_back({t, {0.0, 0.0, odometry(t)}});
  }
  for (double t : anchor_times_s) r.anchorings.push_back({t, odometry(t), truth(t)});
  return r;
}

TEST(ExplorationRun, HeadingDriftIsMeasuredSinceTheLastAnchoring) {
  const double per_s = radToDeg(0.01 * 0.3);  // the odometry's drift rate, deg/s
  // Anchored at the start only: the drift is the whole heading error, 40 s of it at the end.
  const ExplorationSummary once = summarizeExploration(turningRecord({0.0}), 0.03);
  EXPECT_NEAR(once.heading_drift_max_deg, 40.0 * per_s, 1e-9);
  EXPECT_NEAR(once.heading_error_max_deg, 40.0 * per_s, 1e-9);
  // Anchored again at 10 s and 25 s: at most 15 s of drift (25 → 40 s), although the heading error
  // itself (never corrected here) still grows to 40 s of it.
  const ExplorationSummary thrice = summarizeExploration(turningRecord({0.0, 10.0, 25.0}), 0.03);
  EXPECT_NEAR(thrice.heading_drift_max_deg, 15.0 * per_s, 1e-9);
  EXPECT_NEAR(thrice.heading_error_max_deg, 40.0 * per_s, 1e-9);
  EXPECT_LT(thrice.heading_drift_p95_deg, thrice.heading_drift_max_deg + 1e-12);
  EXPECT_GT(thrice.heading_drift_p95_deg, 10.0 * per_s);
  // Without anchorings (the ROS client's record) there is nothing to measure, and summary.yaml says so
  // by leaving the keys out.
  const ExplorationRecord none = turningRecord({});
  const ExplorationSummary s = summarizeExploration(none, 0.03);
  EXPECT_EQ(s.heading_drift_max_deg, 0.0);
  const std::string dir = (std::filesystem::temp_directory_path() / "vgn_test_exploration_drift").string();
  std::filesystem::remove_all(dir);
  writeExplorationResults(none, s, dir);
  EXPECT_FALSE(YAML::LoadFile(dir + "/summary.yaml")["heading_drift_max_deg"].IsDefined());
  const ExplorationRecord anchored = turningRecord({0.0, 10.0});
  writeExplorationResults(anchored, summarizeExploration(anchored, 0.03), dir);
  EXPECT_NEAR(YAML::LoadFile(dir + "/summary.yaml")["heading_drift_max_deg"].as<double>(), 30.0 * per_s, 1e-9);
}

// fig9's lower panel: estimated − true heading per sample, wrapped, paired by index as the summary's
// heading_error_max_deg is (the same number is the panel's largest |error|).
TEST(ExplorationRun, HeadingErrorsAreWrappedAndPairedLikeTheSummarys) {
  const std::vector<StampedPose> truth{{0.0, {0, 0, degToRad(179.0)}}, {1.0, {0, 0, 0.0}}, {2.0, {0, 0, 1.0}}};
  const std::vector<StampedPose> estimate{{0.0, {0, 0, degToRad(-179.0)}}, {1.0, {0, 0, degToRad(-15.0)}}};
  const std::vector<HeadingErrorSample> e = headingErrors(truth, estimate);
  ASSERT_EQ(e.size(), 2u);  // the shorter of the two
  EXPECT_EQ(e[0].t_s, 0.0);
  EXPECT_NEAR(e[0].error_deg, 2.0, 1e-9);  // across ±180°: 2°, not −358°
  EXPECT_EQ(e[1].t_s, 1.0);
  EXPECT_NEAR(e[1].error_deg, -15.0, 1e-9);
  const ExplorationRecord r = turningRecord({0.0, 10.0});
  const ExplorationSummary s = summarizeExploration(r, 0.03);
  std::vector<StampedPose> world;
  for (const StampedPose& p : r.trajectory_estimated) world.push_back({p.t_s, compose(r.world_from_map, p.pose)});
  double largest = 0.0;
  for (const HeadingErrorSample& x : headingErrors(r.trajectory_truth, world)) largest = std::max(largest, std::abs(x.error_deg));
  EXPECT_GT(largest, 0.0);
  EXPECT_NEAR(largest, s.heading_error_max_deg, 1e-9);
}

TEST(ExplorationRun, StartInsideAnObstacleIsRefused) {
  Arena arena = smallArena();
  const RobotDescription robot;
  const Pose2 inside{arena.obstacles[0].center_m.x(), arena.obstacles[0].center_m.y(), 0.0};
  EXPECT_THROW(runExploration(arena, robot, inside, runOptions(3), 1), InvalidArgument);
}

// make demo FULL=1 gives the planner the same time budget as the safety net: the net must leave the
// budget room to end the run, which then reads time_budget, not sim_time_limit.
TEST(ExplorationRun, SafetyNetLeavesThePlannersBudgetRoomToEnd) {
  EXPECT_DOUBLE_EQ(safetyNetS(20000.0, 0.0), 20000.0);  // no budget: the limit as set
  EXPECT_DOUBLE_EQ(safetyNetS(20000.0, 100.0), 20000.0);
  EXPECT_DOUBLE_EQ(safetyNetS(20000.0, 20000.0), 20000.0 + kBudgetOverrunS);
  const Arena arena = smallArena();
  ExplorationRunOptions o = runOptions(0);
  o.planner.max_time_s = 40.0;
  o.max_sim_time_s = 40.0;
  const ExplorationRecord r = runExploration(arena, RobotDescription{}, arena.start, o, 3);
  EXPECT_EQ(r.status.end_reason, "time_budget");
  EXPECT_GE(r.sim_time_s, 40.0);
  EXPECT_LT(r.sim_time_s, 40.0 + kBudgetOverrunS);
}

TEST(ExplorationRun, InvalidOptionsAreRefusedBeforeRunning) {
  const Arena arena = smallArena();
  ExplorationRunOptions o = runOptions(3);
  o.planner.min_node_distance_m = 1.0;
  EXPECT_THROW(runExploration(arena, RobotDescription{}, arena.start, o, 1), InvalidArgument);
}

}  // namespace
}  // namespace vgn
