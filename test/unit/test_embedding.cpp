// Batch solvers of the embedding: eqs 10 + 18 (solveTripletBatch) and the SE(2) baseline of eq. 9
// (solveSe2Batch), on synthetic grid view graphs with known truth.
#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "view_graph_nav/core/errors.h"
#include "view_graph_nav/core/random.h"
#include "view_graph_nav/graph/embedding.h"
#include "view_graph_nav/graph/embedding_costs.h"
#include "view_graph_nav/graph/synthetic_graph.h"

namespace vgn {
namespace {

SyntheticViewGraph noiseFreeGrid() {
  GridGraphOptions o;
  o.rows = 4;
  o.cols = 4;
  o.noise = false;
  o.seed = 5;
  return makeGridViewGraph(o);
}

TEST(SolveTripletBatch, RecoversNoiseFreeGridFromPerturbedStart) {
  const SyntheticViewGraph s = noiseFreeGrid();
  ViewGraph g = s.makeGraph(perturbedPoses(s.truth, 0.15, 0.3, 21));
  ASSERT_GT(maxPositionError(g, s.truth), 0.1);
  const SolveReport r = solveTripletBatch(&g);
  EXPECT_TRUE(r.converged) << r.message;
  EXPECT_GT(r.iterations, 0);
  EXPECT_GT(r.initial_cost, r.final_cost);
  EXPECT_LT(maxPositionError(g, s.truth), 1e-6);
  EXPECT_LT(maxHeadingError(g, s.truth), 1e-6);
  EXPECT_LT(positionObjective(g) + headingObjective(g), 1e-12);
}

TEST(SolveTripletBatch, KeepsTheGaugeAndReportsCeresCost) {
  GridGraphOptions o;
  o.rows = 3;
  o.cols = 3;
  o.seed = 8;
  const SyntheticViewGraph s = makeGridViewGraph(o);
  std::vector<Pose2> start = perturbedPoses(s.truth, 0.05, 0.1, 3);
  start[0] = {0.2, -0.1, 0.4};  // a gauge that is not the origin is held where it is
  start[1].y = 0.05;
  ViewGraph g = s.makeGraph(start);
  const SolveReport r = solveTripletBatch(&g);
  EXPECT_TRUE(r.converged) << r.message;
  EXPECT_EQ(g.node(0).pose.x, 0.2);
  EXPECT_EQ(g.node(0).pose.y, -0.1);
  EXPECT_EQ(g.node(0).pose.theta, 0.4);
  EXPECT_EQ(g.node(1).pose.y, 0.05);
  EXPECT_NE(g.node(1).pose.x, start[1].x);
  // Ceres' cost is ½ Σ r², so the objectives at the solution are twice the final cost.
  EXPECT_NEAR(positionObjective(g) + headingObjective(g), 2.0 * r.final_cost, 1e-9 * (1.0 + r.final_cost));
  // Noisy measurements: a true minimum of both objectives, below their values at the truth.
  ViewGraph at_truth = s.makeGraph(s.truth);
  EXPECT_LT(positionObjective(g), positionObjective(at_truth));
}

TEST(SolveTripletBatch, EmptyAndNullGraphs) {
  ViewGraph g;
  g.addNode(Snapshot{}, {1.0, 2.0, 0.5});
  const SolveReport r = solveTripletBatch(&g);
  EXPECT_EQ(r.iterations, 0);
  EXPECT_EQ(g.node(0).pose.x, 1.0);
  EXPECT_FALSE(r.message.empty());
  EXPECT_THROW(solveTripletBatch(nullptr), InvalidArgument);
  EXPECT_THROW(solveSe2Batch(nullptr), InvalidArgument);
  EmbeddingOptions bad;
  bad.threads = 0;
  EXPECT_THROW(solveTripletBatch(&g, bad), InvalidArgument);
}

TEST(SolveSe2Batch, RecoversNoiseFreeGridFromPerturbedStart) {
  const SyntheticViewGraph s = noiseFreeGrid();
  ViewGraph g = s.makeGraph(perturbedPoses(s.truth, 0.15, 0.3, 22));
  const SolveReport r = solveSe2Batch(&g);
  EXPECT_TRUE(r.converged) << r.message;
  EXPECT_LT(maxPositionError(g, s.truth), 1e-6);
  EXPECT_LT(maxHeadingError(g, s.truth), 1e-6);
  EXPECT_LT(se2Chi2(g), 1e-12);
}

TEST(SolveSe2Batch, Chi2IsTwiceCeresCostAndAnglesAreWrapped) {
  GridGraphOptions o;
  o.rows = 3;
  o.cols = 4;
  o.seed = 9;
  o.cross_sigma_per_m = 0.08;  // anisotropic, rotated position covariances: U differs from L
  const SyntheticViewGraph s = makeGridViewGraph(o);
  std::vector<Pose2> start = perturbedPoses(s.truth, 0.05, 0.1, 4);
  start[5].theta = 3.1;  // a start near the wrap
  ViewGraph g = s.makeGraph(start);
  const SolveReport r = solveSe2Batch(&g);
  EXPECT_TRUE(r.converged) << r.message;
  // The residual U·e with UᵀU = Ω: Ceres' ½‖Ue‖² is exactly half of g2o's χ² = Σ eᵀΩe.
  EXPECT_NEAR(se2Chi2(g), 2.0 * r.final_cost, 1e-9 * (1.0 + r.final_cost));
  for (const ViewNode& n : g.nodes()) {
    EXPECT_GT(n.pose.theta, -kPi);
    EXPECT_LE(n.pose.theta, kPi);
  }
  EXPECT_EQ(g.node(0).pose.x, start[0].x);
  EXPECT_EQ(g.node(0).pose.theta, start[0].theta);
  // Noise from the model, 12 nodes: the estimate is close to, but not at, the truth.
  EXPECT_LT(maxPositionError(g, s.truth), 0.2);
  EXPECT_LT(se2Chi2(g), se2Chi2(s.makeGraph(s.truth)));
}

}  // namespace
}  // namespace vgn
