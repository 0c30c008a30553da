// Batch solvers of the embedding: eqs 10 + 18 (solveTripletBatch) and the SE(2) baseline of eq. 9
// (solveSe2Batch), on synthetic grid view graphs with known truth.
#include <cmath>
#include <cstdint>
#include <vector>

#include <gtest/gtest.h>

#include "view_graph_nav/core/errors.h"
#include "view_graph_nav/core/random.h"
#include "view_graph_nav/graph/embedding.h"
#include "view_graph_nav/graph/embedding_costs.h"
#include "view_graph_nav/graph/embedding_init.h"
#include "view_graph_nav/graph/pose_graph.h"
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

TEST(InitialiseFromHeadings, RecoversNoiseFreeGridWithWrappedHeadingsFromAnyStart) {
  const SyntheticViewGraph s = noiseFreeGrid();
  std::vector<Pose2> start = perturbedPoses(s.truth, 3.0, 3.0, 8);  // far off, headings across the wrap
  ViewGraph g = s.makeGraph(start);
  const HeadingInitReport r = initialiseFromHeadings(&g);
  EXPECT_TRUE(r.unwrap_stable);
  EXPECT_LT(maxHeadingError(g, s.truth), 1e-9);
  EXPECT_LT(maxPositionError(g, s.truth), 1e-9);  // node 0 (the gauge) is at the truth in `start`
}

TEST(InitialiseFromHeadings, NodesWithoutMeasurementsKeepTheirPose) {
  ViewGraph g;
  g.addNode(Snapshot{}, {0.0, 0.0, 0.0});
  g.addNode(Snapshot{}, {5.0, 5.0, 1.0});
  g.addNode(Snapshot{}, {7.0, -1.0, 2.0});  // no measurement
  PoseRelation r;
  r.from = 0;
  r.to = 1;
  r.delta = {1.0, 0.0, 0.5};
  r.covariance = 0.01 * Eigen::Matrix3d::Identity();
  g.addPoseRelation(r);
  g.addHeading({0, 1, 0.5, 0.01});
  initialiseFromHeadings(&g);
  EXPECT_NEAR(g.node(1).pose.x, 1.0, 1e-12);
  EXPECT_NEAR(g.node(1).pose.y, 0.0, 1e-12);
  EXPECT_NEAR(g.node(1).pose.theta, 0.5, 1e-12);
  EXPECT_EQ(g.node(2).pose.x, 7.0);
  EXPECT_EQ(g.node(2).pose.theta, 2.0);
}

TEST(LegLengthTerms, VarianceIsExactForTheSquaredLengthAndTheyAddToQp) {
  PoseRelation r;
  r.from = 0;
  r.to = 1;
  r.delta = {3.0, 4.0, 0.0};
  r.covariance << 0.04, 0.01, 0.0, 0.01, 0.09, 0.0, 0.0, 0.0, 0.01;
  const LegLengthCost c = makeLegLengthCost(r);
  const Eigen::Vector2d t(3.0, 4.0);
  const Eigen::Matrix2d sigma = r.covariance.topLeftCorner<2, 2>();
  EXPECT_DOUBLE_EQ(c.length2, 25.0);
  EXPECT_NEAR(1.0 / (c.weight * c.weight), 4.0 * t.dot(sigma * t) + 2.0 * (sigma * sigma).trace(), 1e-12);
  // In Q_p only with the option; the extended solve still recovers a noise-free grid.
  const SyntheticViewGraph s = noiseFreeGrid();
  ViewGraph g = s.makeGraph(perturbedPoses(s.truth, 0.15, 0.3, 21));
  EmbeddingOptions with = poseGraphEmbeddingOptions();
  EmbeddingOptions without = with;
  without.leg_length_terms = false;
  EXPECT_GT(positionObjective(g, with), positionObjective(g, without));
  const SolveReport report = solveTripletBatch(&g, with);
  EXPECT_TRUE(report.converged) << report.message;
  EXPECT_LT(maxPositionError(g, s.truth), 1e-6);
  EXPECT_LT(maxHeadingError(g, s.truth), 1e-6);
}

TEST(MeasurementVarianceFloor, EqualsTheExactVarianceAndIsPositiveForAZeroLengthLeg) {
  TripletMeasurement m;
  m.i = 0;
  m.j = 1;
  m.k = 0;
  m.covariance = 0.01 * Eigen::Matrix4d::Identity();  // x_j = x_k = 0: the first-order variance is 0
  EmbeddingOptions floored, exact;
  floored.measurement_variance_floor = true;
  exact.second_order_variance = true;
  EXPECT_GT(tripletObservables(m, floored).dot_variance, 1e-6);
  EXPECT_DOUBLE_EQ(tripletObservables(m, floored).dot_variance, tripletObservables(m, exact).dot_variance);
  EXPECT_DOUBLE_EQ(tripletObservables(m, floored).cross_variance, tripletObservables(m, exact).cross_variance);
  EXPECT_DOUBLE_EQ(tripletObservables(m).dot_variance, EmbeddingOptions{}.dot_variance_floor);
}

// RMS distance between two sets of positions after the best rigid alignment of a onto b.
double alignedRms(const std::vector<Pose2>& a, const std::vector<Pose2>& b) {
  Eigen::Vector2d ca = Eigen::Vector2d::Zero(), cb = Eigen::Vector2d::Zero();
  for (std::size_t v = 0; v < a.size(); ++v) {
    ca += a[v].position() / static_cast<double>(a.size());
    cb += b[v].position() / static_cast<double>(b.size());
  }
  double c = 0.0, s = 0.0;
  for (std::size_t v = 0; v < a.size(); ++v) {
    const Eigen::Vector2d p = a[v].position() - ca, q = b[v].position() - cb;
    c += p.dot(q);
    s += p.x() * q.y() - p.y() * q.x();
  }
  const Eigen::Matrix2d r = rotation(std::atan2(s, c));
  double sum = 0.0;
  for (std::size_t v = 0; v < a.size(); ++v) sum += (r * (a[v].position() - ca) + cb - b[v].position()).squaredNorm();
  return std::sqrt(sum / static_cast<double>(a.size()));
}

// Vertigo's ring in small: a square of 4 × 20 one-metre steps, turning in place at each corner (a
// zero-length edge with a 90° rotation), then 10 steps more over the first side, each new node closed
// to its twin by a zero-length edge. Odometry is noisy mostly along the track and declared isotropic
// with a large heading variance, as there.
PoseGraph2D squareWithInPlaceTurns(std::uint64_t seed) {
  PoseGraph2D g;
  Random rng(seed);
  Pose2 p;
  std::vector<Pose2> steps;
  for (int side = 0; side < 4; ++side) {
    for (int s = 0; s < 20; ++s) steps.push_back({1.0, 0.0, 0.0});
    steps.push_back({0.0, 0.0, kPi / 2});  // the corner: a turn in place
  }
  for (int s = 0; s < 10; ++s) steps.push_back({1.0, 0.0, 0.0});
  g.poses.push_back(p);
  Eigen::Matrix3d odometry = Eigen::Matrix3d::Identity() * 400.0, closure = Eigen::Matrix3d::Identity() * 100.0;
  odometry(2, 2) = closure(2, 2) = 131.0;
  for (const Pose2& z : steps) {
    const int v = static_cast<int>(g.poses.size()) - 1;
    p = compose(p, z);
    g.poses.push_back(p);
    g.edges.push_back({v, v + 1, compose(z, Pose2{rng.gaussian(0.05), rng.gaussian(0.003), rng.gaussian(0.01)}),
                       odometry});
  }
  const int lap = 84;  // node 84 is at the start again, heading 0
  for (int v = lap; v < static_cast<int>(g.poses.size()); ++v) g.edges.push_back({v, v - lap, Pose2{}, closure});
  g.poses = spanningTreePoses(static_cast<int>(g.poses.size()), g.edges);  // the odometry chain
  g.had_vertices = true;
  return g;
}

TEST(TwoHopTriplets, BridgeInPlaceTurnsSoTheExtendedBatchReachesTheSe2Optimum) {
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    const PoseGraph2D pg = squareWithInPlaceTurns(seed);
    ViewGraph se2 = viewGraphFromPoseGraph(pg);
    ASSERT_TRUE(solveSe2Batch(&se2).converged);
    const EmbeddingOptions extended = poseGraphEmbeddingOptions();
    ViewGraph pairs = viewGraphFromPoseGraph(pg);  // the paper's triplets, with the leg-length terms
    ViewGraph two_hop = viewGraphFromPoseGraph(pg, poseGraphImportOptions());
    const SolveReport with_pairs = solveTripletBatch(&pairs, extended);
    const SolveReport with_two_hop = solveTripletBatch(&two_hop, extended);
    EXPECT_TRUE(with_two_hop.converged) << with_two_hop.message;
    const double d_pairs = alignedRms(nodePoses(pairs), nodePoses(se2));
    const double d_two_hop = alignedRms(nodePoses(two_hop), nodePoses(se2));
    // Measured (seeds 1–3): pairs 0.069 / 0.099 / 0.045 m, two-hop 0.008 / 0.006 / 0.008 m: the pair
    // triplets cannot carry a corner's rotation through its leg without direction (a hinge).
    EXPECT_LT(d_two_hop, 0.02) << "seed " << seed;
    EXPECT_LT(d_two_hop, 0.3 * d_pairs) << "seed " << seed << ", pairs " << d_pairs << " (" << with_pairs.iterations
                                        << " iterations)";
  }
}

TEST(PoseGraphTolerance, BothMethodsStopAtTheSameCriterionWithinAMillimetreOfTheTightOne) {
  // poseGraphSe2Options / poseGraphEmbeddingOptions stop at |Δcost| ≤ 1e-9·cost, the default at 1e-12:
  // the looser stop must be the same for the two methods (their time ratio is a target) and change
  // neither solution by more than a millimetre.
  EXPECT_EQ(poseGraphSe2Options().function_tolerance, poseGraphEmbeddingOptions().function_tolerance);
  EXPECT_GT(poseGraphSe2Options().function_tolerance, EmbeddingOptions{}.function_tolerance);
  for (std::uint64_t seed : {1u, 2u}) {
    const PoseGraph2D pg = squareWithInPlaceTurns(seed);
    ViewGraph se2_loose = viewGraphFromPoseGraph(pg), se2_tight = se2_loose;
    ASSERT_TRUE(solveSe2Batch(&se2_loose, poseGraphSe2Options()).converged);
    ASSERT_TRUE(solveSe2Batch(&se2_tight, EmbeddingOptions{}).converged);
    EXPECT_LT(alignedRms(nodePoses(se2_loose), nodePoses(se2_tight)), 1e-3) << "seed " << seed;
    EmbeddingOptions tight = poseGraphEmbeddingOptions();
    tight.function_tolerance = EmbeddingOptions{}.function_tolerance;
    ViewGraph loose_graph = viewGraphFromPoseGraph(pg, poseGraphImportOptions()), tight_graph = loose_graph;
    const SolveReport loose = solveTripletBatch(&loose_graph, poseGraphEmbeddingOptions());
    const SolveReport strict = solveTripletBatch(&tight_graph, tight);
    EXPECT_TRUE(loose.converged) << loose.message;
    EXPECT_LE(loose.iterations, strict.iterations) << "seed " << seed;
    EXPECT_LT(alignedRms(nodePoses(loose_graph), nodePoses(tight_graph)), 1e-3) << "seed " << seed;
  }
}

TEST(ToroFiles, ThePrintedChi2IsTwiceTheFinalCostOfTheSe2Solve) {
  // A TORO graph with anisotropic information (I11 I12 I22 I33 I13 I23) and a loop closure.
  const std::string text =
      "VERTEX2 0 0 0 0\nVERTEX2 1 1.1 0.1 1.5\nVERTEX2 2 1.0 1.2 3.0\nVERTEX2 3 -0.1 0.9 -1.6\n"
      "EDGE2 0 1 1 0 1.5708 100 20 50 400 5 3\nEDGE2 1 2 1.2 0.1 1.5 80 -10 60 300 2 -4\n"
      "EDGE2 2 3 0.9 0 1.5708 120 15 40 500 -3 6\nEDGE2 3 0 1 0 1.5708 90 5 70 350 1 1\n";
  PoseGraph2D pg = parsePoseGraph(text, PoseGraphFormat::kToro, "test.graph");
  ViewGraph g = viewGraphFromPoseGraph(pg);
  const SolveReport r = solveSe2Batch(&g);
  EXPECT_TRUE(r.converged) << r.message;
  EXPECT_GT(r.final_cost, 1e-3);  // the loop is inconsistent: a non-trivial optimum
  EXPECT_NEAR(baselineChi2(pg, nodePoses(g)), 2.0 * r.final_cost, 1e-9 * (1.0 + r.final_cost));
}

}  // namespace
}  // namespace vgn
