#include "view_graph_nav/exploration/route_planner.h"

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include "view_graph_nav/core/errors.h"

namespace vgn {
namespace {

// A graph of nodes at the given positions (no snapshots needed for planning).
ViewGraph graphAt(const std::vector<Eigen::Vector2d>& positions) {
  ViewGraph g;
  for (const Eigen::Vector2d& p : positions) g.addNode(Snapshot{}, Pose2{p.x(), p.y(), 0.0});
  return g;
}

// A cluster: a dead-end node with two neighbours in a row along x, spaced 0.2 m, starting at x0.
void addCluster(std::vector<Eigen::Vector2d>* positions, double x0, double y0) {
  for (int i = 0; i < 3; ++i) positions->push_back({x0 + 0.2 * i, y0});
}
void linkCluster(ViewGraph* g, NodeId first) {
  g->setEdge(first, first + 1, EdgeKind::kTraversable);
  g->setEdge(first + 1, first + 2, EdgeKind::kTraversable);
  g->addDeadEnd(first + 1, 1.0);
}

RoutePlannerOptions options(double max_shortcut = 0.6) {
  RoutePlannerOptions o;
  o.shortcut_links = "nearest";  // the sentence's letter; "all" has its own test
  o.max_shortcut_distance_m = max_shortcut;
  return o;
}

int shortcutCount(const RouteGraph& rg) {
  int n = 0;
  for (const RouteLink& l : rg.links) n += l.shortcut ? 1 : 0;
  return n;
}

TEST(Skeleton, DeadEndNodesAndTheirFirstNeighboursOnly) {
  // 0 - 1 - 2 - 3 - 4, dead end at 1: skeleton {0, 1, 2}; 3 and 4 are open-space nodes.
  ViewGraph g = graphAt({{0, 0}, {0.2, 0}, {0.4, 0}, {0.6, 0}, {0.8, 0}});
  for (int i = 0; i < 4; ++i) g.setEdge(i, i + 1, EdgeKind::kTraversable);
  g.addDeadEnd(1, 0.5);
  EXPECT_EQ(skeletonNodes(g), (std::set<NodeId>{0, 1, 2}));
  // A non-traversable edge does not make a first neighbour.
  g.setEdge(1, 2, EdgeKind::kNonTraversable);
  EXPECT_EQ(skeletonNodes(g), (std::set<NodeId>{0, 1}));
  EXPECT_TRUE(skeletonNodes(graphAt({{0, 0}})).empty());
}

// The reading of the paper's sentence (see route_planner.h): growth from the start, each added node
// linked to its Euclidean nearest neighbour among the nodes reached so far.
TEST(Shortcuts, TwoClustersJoinByOneLinkBetweenTheirNearestNodes) {
  std::vector<Eigen::Vector2d> p;
  addCluster(&p, 0.0, 0.0);  // 0 1 2 : x 0 .. 0.4
  addCluster(&p, 0.9, 0.1);  // 3 4 5 : x 0.9 .. 1.3, gap 0.5 from node 2
  ViewGraph g = graphAt(p);
  linkCluster(&g, 0);
  linkCluster(&g, 3);
  const RouteGraph rg = buildRouteGraph(g, 0, -1, options());
  EXPECT_EQ(rg.nodes, (std::set<NodeId>{0, 1, 2, 3, 4, 5}));
  ASSERT_EQ(shortcutCount(rg), 1);
  for (const RouteLink& l : rg.links) {
    if (!l.shortcut) continue;
    EXPECT_EQ(nodePair(l.a, l.b), nodePair(2, 3));  // node 3 joins first, to its nearest neighbour 2
    EXPECT_NEAR(l.length_m, std::hypot(0.5, 0.1), 1e-12);
  }
}

TEST(Shortcuts, GrowthChainsBeyondTheMaximumDistanceFromTheStart) {
  // Three clusters 0.5 m apart: the third is 1.5 m from the start, reached through the second. A literal
  // "nodes within the maximum distance of the start" reading would leave it out.
  std::vector<Eigen::Vector2d> p;
  addCluster(&p, 0.0, 0.0);
  addCluster(&p, 0.9, 0.0);
  addCluster(&p, 1.8, 0.0);
  ViewGraph g = graphAt(p);
  for (NodeId first : {0, 3, 6}) linkCluster(&g, first);
  const RoutePlan plan = planRoute(g, 0, 8, options());
  ASSERT_TRUE(plan.ok) << plan.reason;
  EXPECT_EQ(plan.nodes, (std::vector<NodeId>{0, 1, 2, 3, 4, 5, 6, 7, 8}));
  EXPECT_EQ(plan.shortcut, (std::vector<bool>{false, false, true, false, false, true, false, false}));
  EXPECT_NEAR(plan.length_m, 2.2, 1e-12);
}

TEST(Shortcuts, TargetBeyondTheShortcutsIsRoutedOverLearnedEdges) {
  // Two skeleton clusters 0.8 m apart (beyond the shortcut distance), joined by a learned chain of open-
  // space nodes without dead ends (6, 7, 8): the skeleton and its shortcuts do not reach cluster 3..5,
  // the driven edges do.
  std::vector<Eigen::Vector2d> p;
  addCluster(&p, 0.0, 0.0);
  addCluster(&p, 1.2, 0.0);
  p.push_back({0.4, 0.5});
  p.push_back({0.8, 0.6});
  p.push_back({1.2, 0.5});
  ViewGraph g = graphAt(p);
  linkCluster(&g, 0);
  linkCluster(&g, 3);
  g.setEdge(2, 6, EdgeKind::kTraversable);
  g.setEdge(6, 7, EdgeKind::kTraversable);
  g.setEdge(7, 8, EdgeKind::kTraversable);
  g.setEdge(8, 3, EdgeKind::kTraversable);
  const RoutePlan plan = planRoute(g, 0, 4, options());
  ASSERT_TRUE(plan.ok) << plan.reason;
  EXPECT_EQ(plan.nodes, (std::vector<NodeId>{0, 1, 2, 6, 7, 8, 3, 4}));
  // A failed (blocked) learned edge cuts that way again.
  EXPECT_FALSE(planRoute(g, 0, 4, options(), {nodePair(7, 8)}).ok);
}

TEST(Shortcuts, ClusterFartherThanTheMaximumDistanceIsUnreachableWithTheReason) {
  std::vector<Eigen::Vector2d> p;
  addCluster(&p, 0.0, 0.0);
  addCluster(&p, 1.2, 0.0);  // gap 0.8 > 0.6
  ViewGraph g = graphAt(p);
  linkCluster(&g, 0);
  linkCluster(&g, 3);
  const RoutePlan plan = planRoute(g, 0, 4, options());
  EXPECT_FALSE(plan.ok);
  EXPECT_EQ(plan.reason.rfind("unreachable", 0), 0u) << plan.reason;
  EXPECT_NE(plan.reason.find("max_shortcut_distance_m"), std::string::npos);
  EXPECT_TRUE(planRoute(g, 0, 4, options(0.9)).ok);
}

TEST(Shortcuts, OpenSpaceStartAndTargetJoinTheSkeleton) {
  // Start 5 and target 6 are no skeleton nodes; they are candidates all the same.
  std::vector<Eigen::Vector2d> p;
  addCluster(&p, 0.0, 0.0);  // 0 1 2
  p.push_back({0.0, 2.0});   // 3, isolated open-space node, never reached
  p.push_back({5.0, 5.0});   // 4, far away
  p.push_back({-0.5, 0.0});  // 5, start
  p.push_back({0.9, 0.0});   // 6, target
  ViewGraph g = graphAt(p);
  linkCluster(&g, 0);
  const RoutePlan plan = planRoute(g, 5, 6, options());
  ASSERT_TRUE(plan.ok) << plan.reason;
  EXPECT_EQ(plan.nodes, (std::vector<NodeId>{5, 0, 1, 2, 6}));
  EXPECT_EQ(plan.graph.nodes.count(3), 0u);
  EXPECT_EQ(plan.graph.nodes.count(4), 0u);
}

TEST(Shortcuts, TheResultDependsOnTheStart) {
  // Target 3 (an open-space node): from 0 it joins the cluster at 2, from 6 (the other cluster) at 4.
  std::vector<Eigen::Vector2d> p;
  addCluster(&p, 0.0, 0.0);  // 0 1 2
  p.push_back({0.8, 0.0});   // 3: 0.4 from 2, 0.5 from 4
  addCluster(&p, 1.3, 0.0);  // 4 5 6
  ViewGraph g = graphAt(p);
  linkCluster(&g, 0);
  linkCluster(&g, 4);
  auto linkOf3 = [&](NodeId start) {
    for (const RouteLink& l : buildRouteGraph(g, start, 3, options()).links) {
      if (l.shortcut && (l.a == 3 || l.b == 3)) return l.a == 3 ? l.b : l.a;
    }
    return -1;
  };
  EXPECT_EQ(linkOf3(0), 2);
  EXPECT_EQ(linkOf3(6), 4);
}

TEST(Shortcuts, AllLinksWithinTheDistanceKeepTheReachedSetAndAddDirectLegs) {
  // A winding learned chain 0-1-2-3 (a U); 0 and 3 are 0.3 m apart but 0.9 m along the chain.
  ViewGraph g = graphAt({{0, 0}, {0, 0.3}, {0.3, 0.3}, {0.3, 0}, {2.0, 0}});
  for (NodeId i = 0; i < 3; ++i) g.setEdge(i, i + 1, EdgeKind::kTraversable);
  g.addDeadEnd(1, 0.0);
  g.addDeadEnd(2, 0.0);
  const RouteGraph nearest = buildRouteGraph(g, 0, -1, options());
  RoutePlannerOptions all = options();
  all.shortcut_links = "all";
  const RouteGraph every = buildRouteGraph(g, 0, -1, all);
  EXPECT_EQ(nearest.nodes, every.nodes);
  EXPECT_EQ(every.nodes.count(4), 0u);  // 1.7 m away: unreachable in both
  EXPECT_EQ(planRoute(g, 0, 3, options()).nodes, (std::vector<NodeId>{0, 1, 2, 3}));
  const RoutePlan direct = planRoute(g, 0, 3, all);
  EXPECT_EQ(direct.nodes, (std::vector<NodeId>{0, 3}));
  EXPECT_EQ(direct.shortcut, (std::vector<bool>{true}));
  // A blocked pair is not linked again.
  EXPECT_EQ(planRoute(g, 0, 3, all, {nodePair(0, 3)}).nodes.size(), 3u);  // 0 -> 2 -> 3 (0.42 + 0.3)
}

TEST(Planner, VariancePenaltyPrefersRecalibrationOnLongLegs) {
  // A learned 1 m edge 0-1 and a two-leg way through node 2, 2 % longer: by length alone the direct leg
  // wins; with the variance penalty (quadratic in the leg length) the way with a recalibration wins.
  ViewGraph g = graphAt({{0, 0}, {1.0, 0}, {0.5, 0.1}});
  g.setEdge(0, 1, EdgeKind::kTraversable);
  g.setEdge(0, 2, EdgeKind::kTraversable);
  g.setEdge(2, 1, EdgeKind::kTraversable);
  for (NodeId n : {0, 1, 2}) g.addDeadEnd(n, 0.0);
  RoutePlannerOptions length_only = options();
  length_only.variance_weight_per_m = 0.0;
  EXPECT_EQ(planRoute(g, 0, 1, length_only).nodes, (std::vector<NodeId>{0, 1}));
  const RoutePlan plan = planRoute(g, 0, 1, options());
  EXPECT_EQ(plan.nodes, (std::vector<NodeId>{0, 2, 1}));
  EXPECT_NEAR(plan.cost, 2.0 * legCost(std::hypot(0.5, 0.1), options()), 1e-12);
  EXPECT_NEAR(predictedLegVariance(1.0, options()), 1e-4 + 0.01, 1e-15);
  EXPECT_DOUBLE_EQ(legCost(0.0, options()), 0.0);
}

TEST(Planner, ShortcutCostFactorKeepsRoutesOnLearnedEdges) {
  // A learned U 0-1-2-3 (0.9 m) and the 0.3 m shortcut 0-3: the shortcut wins unless it costs > 3x.
  ViewGraph g = graphAt({{0, 0}, {0, 0.3}, {0.3, 0.3}, {0.3, 0}});
  for (NodeId i = 0; i < 3; ++i) g.setEdge(i, i + 1, EdgeKind::kTraversable);
  for (NodeId n : {0, 1, 2, 3}) g.addDeadEnd(n, 0.0);
  RoutePlannerOptions o = options();
  o.shortcut_links = "all";
  EXPECT_EQ(planRoute(g, 0, 3, o).nodes, (std::vector<NodeId>{0, 3}));
  o.shortcut_cost_factor = 4.0;
  EXPECT_EQ(planRoute(g, 0, 3, o).nodes, (std::vector<NodeId>{0, 1, 2, 3}));
  o.shortcut_cost_factor = 0.5;
  EXPECT_THROW(o.validate(), InvalidArgument);
}

TEST(Planner, DijkstraTakesTheCheaperOfTwoLearnedWays) {
  // A square 0-1-2 and 0-3-2 with one long detour; all nodes skeleton.
  ViewGraph g = graphAt({{0, 0}, {0.3, 0}, {0.3, 0.3}, {0, 0.9}});
  g.setEdge(0, 1, EdgeKind::kTraversable);
  g.setEdge(1, 2, EdgeKind::kTraversable);
  g.setEdge(0, 3, EdgeKind::kTraversable);
  g.setEdge(3, 2, EdgeKind::kTraversable);
  g.addDeadEnd(0, 0.0);
  g.addDeadEnd(2, 0.0);
  const RoutePlan plan = planRoute(g, 0, 2, options());
  ASSERT_TRUE(plan.ok);
  EXPECT_EQ(plan.nodes, (std::vector<NodeId>{0, 1, 2}));
  // Blocking the leg 1-2 (a failed leg) sends the route the other way.
  const RoutePlan around = planRoute(g, 0, 2, options(), {nodePair(1, 2)});
  ASSERT_TRUE(around.ok);
  EXPECT_EQ(around.nodes, (std::vector<NodeId>{0, 3, 2}));
}

TEST(Planner, UnknownNodesAndTheStartAsTarget) {
  ViewGraph g = graphAt({{0, 0}, {0.2, 0}});
  EXPECT_EQ(planRoute(g, 0, 7, options()).reason.rfind("unknown_node", 0), 0u);
  EXPECT_THROW(buildRouteGraph(g, 9, -1, options()), InvalidArgument);
  const RoutePlan self = planRoute(g, 1, 1, options());
  ASSERT_TRUE(self.ok);
  EXPECT_EQ(self.nodes, (std::vector<NodeId>{1}));
  EXPECT_TRUE(self.shortcut.empty());
}

TEST(Goals, NodeIdsAndPositionsResolveOrAreRefusedWithTheReason) {
  ViewGraph g = graphAt({{0, 0}, {1, 0}});
  EXPECT_EQ(resolveGoal(g, {1, std::nullopt}, 0.3).node, 1);
  EXPECT_EQ(resolveGoal(g, {5, std::nullopt}, 0.3).reason.rfind("unknown_node", 0), 0u);
  const GoalResolution near = resolveGoal(g, {-1, Eigen::Vector2d(0.9, 0.1)}, 0.3);
  EXPECT_EQ(near.node, 1);
  EXPECT_NEAR(near.distance_m, std::hypot(0.1, 0.1), 1e-12);
  const GoalResolution off = resolveGoal(g, {-1, Eigen::Vector2d(3.0, 0.0)}, 0.3);
  EXPECT_EQ(off.node, -1);
  EXPECT_EQ(off.reason.rfind("off_map", 0), 0u) << off.reason;
  EXPECT_NE(off.reason.find("nearest node 1"), std::string::npos) << off.reason;
  EXPECT_EQ(resolveGoal(ViewGraph{}, {0, std::nullopt}, 0.3).reason.rfind("empty_graph", 0), 0u);
  EXPECT_EQ(resolveGoal(g, {-1, Eigen::Vector2d(NAN, 0.0)}, 0.3).reason.rfind("invalid_goal", 0), 0u);
}

TEST(RoutePlannerOptions, ParserRefusesUnknownKeysAndInvalidValues) {
  const YAML::Node good = YAML::Load("{max_shortcut_distance_m: 0.8, max_replans: 3}");
  const RoutePlannerOptions o = parseRoutePlannerOptions(YamlReader(good, "test"));
  EXPECT_DOUBLE_EQ(o.max_shortcut_distance_m, 0.8);
  EXPECT_EQ(o.max_replans, 3);
  EXPECT_THROW(parseRoutePlannerOptions(YamlReader(YAML::Load("{max_shortcut: 1}"), "test")), ConfigError);
  EXPECT_THROW(parseRoutePlannerOptions(YamlReader(YAML::Load("{max_replans: -1}"), "test")), ConfigError);
  RoutePlannerOptions bad;
  bad.localize_similarity = 2.0;
  EXPECT_THROW(bad.validate(), InvalidArgument);
  RoutePlannerOptions links;
  links.shortcut_links = "some";
  EXPECT_THROW(links.validate(), InvalidArgument);
}

}  // namespace
}  // namespace vgn
