// Local relaxation (eq. 19, notes §4): single-node position and heading updates, the gauge, the
// queue and its caps, and its accuracy against the batch solution.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include <gtest/gtest.h>

#include "view_graph_nav/core/errors.h"
#include "view_graph_nav/core/random.h"
#include "view_graph_nav/graph/embedding.h"
#include "view_graph_nav/graph/pose_graph.h"
#include "view_graph_nav/graph/relaxation.h"
#include "view_graph_nav/graph/synthetic_graph.h"

namespace vgn {
namespace {

// RMS position error after the best rigid alignment to the truth (the embedding's gauge is arbitrary).
double alignedRmsError(const ViewGraph& g, const std::vector<Pose2>& truth) {
  const int n = g.nodeCount();
  Eigen::Vector2d ce = Eigen::Vector2d::Zero(), ct = Eigen::Vector2d::Zero();
  for (int v = 0; v < n; ++v) {
    ce += g.node(v).pose.position();
    ct += truth[static_cast<std::size_t>(v)].position();
  }
  ce /= n;
  ct /= n;
  double c = 0.0, s = 0.0;
  for (int v = 0; v < n; ++v) {
    const Eigen::Vector2d a = g.node(v).pose.position() - ce;
    const Eigen::Vector2d b = truth[static_cast<std::size_t>(v)].position() - ct;
    c += a.dot(b);
    s += a.x() * b.y() - a.y() * b.x();
  }
  const Eigen::Matrix2d r = rotation(std::atan2(s, c));
  double sum = 0.0;
  for (int v = 0; v < n; ++v) {
    const Eigen::Vector2d t = truth[static_cast<std::size_t>(v)].position();
    sum += (r * (g.node(v).pose.position() - ce) + ct - t).squaredNorm();
  }
  return std::sqrt(sum / n);
}

int lastNode(const TripletMeasurement& m) { return std::max(m.i, std::max(m.j, m.k)); }

TEST(RelaxLocally, ClosedFormHeadingIsTheNumericalMinimum) {
  // Node 3 with heading measurements in both directions whose predictions straddle ±π (a plain mean
  // of the angles would be wrong), different variances; no triplets, so only φ_3 changes.
  ViewGraph g;
  g.addNode(Snapshot{}, {0.0, 0.0, 0.0});
  g.addNode(Snapshot{}, {1.0, 0.0, 1.0});
  g.addNode(Snapshot{}, {0.0, 1.0, -2.0});
  g.addNode(Snapshot{}, {1.0, 1.0, 0.0});
  g.addHeading({0, 3, 3.05, 0.01});    // predicts φ_3 = 3.05
  g.addHeading({3, 1, 1.0 + 3.0, 0.02});  // predicts φ_1 − Δω = −3.0
  g.addHeading({2, 3, -1.05, 0.04});   // predicts −3.05
  RelaxationOptions options;
  options.max_node_updates = 1;
  const RelaxationReport r = relaxLocally(&g, 3, options);
  EXPECT_EQ(r.node_updates, 1);
  const double phi = g.node(3).pose.theta;
  // Numerical minimum of Q_r over φ_3: a scan, then golden-section refinement around the best sample.
  const auto q = [&](double p) {
    ViewGraph h = g;
    h.setPose(3, {1.0, 1.0, p});
    return headingObjective(h);
  };
  double best = -kPi, best_q = q(best);
  for (int n = 1; n < 3600; ++n) {
    const double p = -kPi + n * kTwoPi / 3600;
    if (q(p) < best_q) {
      best_q = q(p);
      best = p;
    }
  }
  double lo = best - kTwoPi / 3600, hi = best + kTwoPi / 3600;
  const double golden = 0.5 * (std::sqrt(5.0) - 1.0);
  for (int it = 0; it < 80; ++it) {
    const double a = hi - golden * (hi - lo), b = lo + golden * (hi - lo);
    if (q(a) < q(b)) {
      hi = b;
    } else {
      lo = a;
    }
  }
  EXPECT_NEAR(wrapAngle(phi - 0.5 * (lo + hi)), 0.0, 1e-7);
  EXPECT_GT(std::abs(phi), 3.0);  // near ±π, not near the naive mean ≈ 1
  EXPECT_LE(headingObjective(g), best_q + 1e-12);
  EXPECT_EQ(g.node(3).pose.x, 1.0);
}

TEST(RelaxLocally, GaugeNodeZeroNeverMovesAndNodeOneOnlyAlongX) {
  GridGraphOptions o;
  o.rows = 3;
  o.cols = 3;
  o.noise = false;
  const SyntheticViewGraph s = makeGridViewGraph(o);
  ViewGraph g = s.makeGraph(perturbedPoses(s.truth, 0.1, 0.2, 1));
  g.setPose(0, {0.3, 0.2, 0.1});
  g.setPose(1, {1.2, 0.4, 0.0});
  RelaxationOptions options;
  options.max_node_updates = 1;
  relaxLocally(&g, 0, options);
  EXPECT_EQ(g.node(0).pose.x, 0.3);
  EXPECT_EQ(g.node(0).pose.y, 0.2);
  EXPECT_EQ(g.node(0).pose.theta, 0.1);
  relaxLocally(&g, 1, options);
  EXPECT_EQ(g.node(1).pose.y, 0.4);
  EXPECT_NE(g.node(1).pose.x, 1.2);
  EXPECT_NE(g.node(1).pose.theta, 0.0);
  // Many more updates everywhere: still fixed.
  options.max_node_updates = 500;
  for (int v = 0; v < g.nodeCount(); ++v) relaxLocally(&g, v, options);
  EXPECT_EQ(g.node(0).pose.x, 0.3);
  EXPECT_EQ(g.node(0).pose.theta, 0.1);
  EXPECT_EQ(g.node(1).pose.y, 0.4);
}

TEST(RelaxLocally, NeverIncreasesTheObjectives) {
  GridGraphOptions o;
  o.rows = 4;
  o.cols = 5;
  o.seed = 3;
  const SyntheticViewGraph s = makeGridViewGraph(o);
  ViewGraph g = s.makeGraph(perturbedPoses(s.truth, 0.2, 0.5, 2));
  for (int round = 0; round < 3; ++round) {
    for (int v = 0; v < g.nodeCount(); ++v) {
      const double qp = positionObjective(g), qr = headingObjective(g);
      RelaxationOptions options;
      options.max_node_updates = 1;  // one single-node minimisation: Q_p and Q_r cannot go up
      relaxLocally(&g, v, options);
      EXPECT_LE(positionObjective(g), qp * (1.0 + 1e-12));
      EXPECT_LE(headingObjective(g), qr * (1.0 + 1e-12) + 1e-12);
    }
  }
}

TEST(RelaxLocally, RecoversNoiseFreeGridFromPerturbedStart) {
  GridGraphOptions o;
  o.rows = 4;
  o.cols = 4;
  o.noise = false;
  o.seed = 5;
  const SyntheticViewGraph s = makeGridViewGraph(o);
  ViewGraph g = s.makeGraph(perturbedPoses(s.truth, 0.15, 0.3, 21));
  RelaxationOptions options;
  options.move_threshold_m = 1e-10;
  options.heading_threshold_rad = 1e-10;
  options.total_move_threshold_m = 1e-11;
  options.max_node_updates = 20000;
  // Relaxation is Gauss–Seidel on a nonlinear problem: linear convergence, slowest for the near-rigid
  // rotation held only by y_1 (Frese et al. 2005). Rounds from every node until converged.
  int rounds = 0;
  while (rounds < 30 && (maxPositionError(g, s.truth) > 1e-7 || maxHeadingError(g, s.truth) > 1e-7)) {
    for (int v = 0; v < g.nodeCount(); ++v) relaxLocally(&g, v, options);
    ++rounds;
  }
  EXPECT_LT(maxPositionError(g, s.truth), 1e-6) << rounds << " rounds";
  EXPECT_LT(maxHeadingError(g, s.truth), 1e-6);
}

// The extension's leg-length terms (issue 12) in the node sweep: swept to convergence with them, a noisy
// grid ends at the extended batch optimum (same gauge: x_0 fixed, y_1 fixed), which is not the paper's.
TEST(RelaxLocally, WithLegLengthTermsTheSweepConvergesToTheExtendedBatchOptimum) {
  GridGraphOptions o;
  o.rows = 4;
  o.cols = 4;
  o.seed = 5;
  const SyntheticViewGraph s = makeGridViewGraph(o);
  const std::vector<Pose2> start = perturbedPoses(s.truth, 0.05, 0.05, 21);
  EmbeddingOptions extended;
  extended.leg_length_terms = true;
  ViewGraph paper_batch = s.makeGraph(start), extended_batch = s.makeGraph(start), swept = s.makeGraph(start);
  ASSERT_TRUE(solveTripletBatch(&paper_batch).converged);
  ASSERT_TRUE(solveTripletBatch(&extended_batch, extended).converged);
  RelaxationOptions options;
  options.embedding = extended;
  options.move_threshold_m = 1e-12;
  options.heading_threshold_rad = 1e-12;
  options.total_move_threshold_m = 1e-13;
  options.max_node_updates = 20000;
  std::vector<Pose2> previous;
  for (int round = 0; round < 300; ++round) {
    previous.clear();
    for (const ViewNode& n : swept.nodes()) previous.push_back(n.pose);
    for (int v = 0; v < swept.nodeCount(); ++v) relaxLocally(&swept, v, options);
    if (maxPositionError(swept, previous) < 1e-11) break;
  }
  std::vector<Pose2> extended_optimum, paper_optimum;
  for (const ViewNode& n : extended_batch.nodes()) extended_optimum.push_back(n.pose);
  for (const ViewNode& n : paper_batch.nodes()) paper_optimum.push_back(n.pose);
  EXPECT_LT(maxPositionError(swept, extended_optimum), 1e-5);
  EXPECT_GT(maxPositionError(swept, paper_optimum), 1e-3);  // the terms moved the optimum
  EXPECT_LE(positionObjective(swept, extended), positionObjective(extended_batch, extended) * (1.0 + 1e-9));
}

// Nodes arrive in id order with their measurements; each new node starts from dead reckoning along
// the relation from an older neighbour and is relaxed as it is added (eq. 19 as the paper applies it).
struct IncrementalStats {
  int node_updates = 0;
  int capped_calls = 0;
  double time_s = 0.0;
};

ViewGraph buildIncrementally(const SyntheticViewGraph& s, int cols, const RelaxationOptions& options,
                             IncrementalStats* total) {
  ViewGraph g;
  for (int v = 0; v < static_cast<int>(s.truth.size()); ++v) {
    Pose2 start = s.truth[0];
    if (v > 0) {
      const int u = v % cols != 0 ? v - 1 : v - cols;
      for (const PoseRelation& r : s.relations) {
        if (r.from == u && r.to == v) start = compose(g.node(u).pose, r.delta);
      }
    }
    g.addNode(Snapshot{}, start);
    for (const PoseRelation& r : s.relations) {
      if (r.to == v) g.addPoseRelation(r);
    }
    for (const HeadingMeasurement& h : s.headings) {
      if (h.to == v) g.addHeading(h);
    }
    for (const TripletMeasurement& m : s.triplets) {
      if (lastNode(m) == v) g.addTriplet(m);
    }
    const RelaxationReport r = relaxLocally(&g, v, options);
    total->node_updates += r.node_updates;
    total->capped_calls += r.capped ? 1 : 0;
    total->time_s += r.time_s;
  }
  return g;
}

class IncrementalRelaxation : public ::testing::TestWithParam<int> {};

TEST_P(IncrementalRelaxation, ReachesWithinTenPercentOfTheBatchPositionError) {
  GridGraphOptions o;
  o.rows = 6;
  o.cols = 6;
  o.seed = static_cast<std::uint64_t>(GetParam());
  const SyntheticViewGraph s = makeGridViewGraph(o);
  IncrementalStats total;
  ViewGraph relaxed = buildIncrementally(s, o.cols, RelaxationOptions{}, &total);
  ViewGraph batch = relaxed;
  ASSERT_TRUE(solveTripletBatch(&batch).converged);
  const double e_relax = alignedRmsError(relaxed, s.truth), e_batch = alignedRmsError(batch, s.truth);
  EXPECT_LE(e_relax, 1.1 * e_batch) << "relaxation " << e_relax << " batch " << e_batch;
  EXPECT_LE(positionObjective(relaxed), 1.1 * positionObjective(batch));
  EXPECT_LT(maxHeadingError(relaxed, s.truth), 0.1);
  std::printf("[          ] %d node updates, %d of 36 calls capped, %.0f us per call\n", total.node_updates,
              total.capped_calls, 1e6 * total.time_s / 36);
}

INSTANTIATE_TEST_SUITE_P(Seeds, IncrementalRelaxation, ::testing::Values(1, 2, 3));

TEST(RelaxLocally, StaysLocalAfterANewMeasurement) {
  // A converged 12×12 graph; one new measurement in a corner moves only nodes near it.
  GridGraphOptions o;
  o.rows = 12;
  o.cols = 12;
  o.seed = 4;
  const SyntheticViewGraph s = makeGridViewGraph(o);
  ViewGraph g = s.makeGraph(s.truth);
  ASSERT_TRUE(solveTripletBatch(&g).converged);
  const ViewGraph before = g;
  TripletMeasurement m = modelTriplet(s.truth[143], s.truth[142], s.truth[130], 143, 142, 130, o);
  m.x_j += Eigen::Vector2d(0.03, -0.02);  // a 3-sigma-ish outlier in a corner
  g.addTriplet(m);
  const RelaxationReport r = relaxLocally(&g, 143, RelaxationOptions{});
  EXPECT_GT(r.node_updates, 1);
  EXPECT_FALSE(r.capped);
  EXPECT_GT(r.total_move_m, 1e-4);
  EXPECT_NE(g.node(143).pose.x, before.node(143).pose.x);
  int unchanged = 0;
  for (int v = 0; v < 72; ++v) {  // the lower half of the grid
    if (g.node(v).pose.x == before.node(v).pose.x && g.node(v).pose.y == before.node(v).pose.y) ++unchanged;
  }
  EXPECT_EQ(unchanged, 72);
}

TEST(RelaxLocally, CapAndValidation) {
  GridGraphOptions o;
  o.rows = 4;
  o.cols = 4;
  const SyntheticViewGraph s = makeGridViewGraph(o);
  ViewGraph g = s.makeGraph(perturbedPoses(s.truth, 0.2, 0.3, 7));
  RelaxationOptions options;
  options.max_node_updates = 3;
  const RelaxationReport r = relaxLocally(&g, 5, options);
  EXPECT_EQ(r.node_updates, 3);
  EXPECT_TRUE(r.capped);
  EXPECT_GT(r.total_move_m, 0.0);
  EXPECT_THROW(relaxLocally(&g, 16, options), InvalidArgument);
  EXPECT_THROW(relaxLocally(&g, -1, options), InvalidArgument);
  EXPECT_THROW(relaxLocally(nullptr, 0, options), InvalidArgument);
  options.max_node_updates = 0;
  EXPECT_THROW(relaxLocally(&g, 5, options), InvalidArgument);
  options.max_node_updates = 10;
  options.move_threshold_m = -1.0;
  EXPECT_THROW(relaxLocally(&g, 5, options), InvalidArgument);
}

// The perimeter of a rows × cols grid as one loop: its nodes renumbered 0, 1, … in driving order, with
// the grid's measurements along perimeter edges only, so the last node closes a loop of 2(rows+cols)−4
// edges. Ring-shaped maps (one long loop, few closures) are where a local window fails.
struct RingGraph {
  std::vector<Pose2> truth;
  SyntheticViewGraph measurements;  // relabelled, perimeter only
};

RingGraph perimeterRing(const GridGraphOptions& o) {
  const SyntheticViewGraph s = makeGridViewGraph(o);
  std::vector<int> order;  // grid ids in driving order
  for (int c = 0; c < o.cols; ++c) order.push_back(c);
  for (int r = 1; r < o.rows; ++r) order.push_back(r * o.cols + o.cols - 1);
  for (int c = o.cols - 2; c >= 0; --c) order.push_back((o.rows - 1) * o.cols + c);
  for (int r = o.rows - 2; r >= 1; --r) order.push_back(r * o.cols);
  std::vector<int> label(s.truth.size(), -1);
  RingGraph ring;
  for (std::size_t n = 0; n < order.size(); ++n) {
    label[static_cast<std::size_t>(order[n])] = static_cast<int>(n);
    ring.truth.push_back(s.truth[static_cast<std::size_t>(order[n])]);
  }
  const int count = static_cast<int>(order.size());
  ring.measurements.truth = ring.truth;
  auto onRing = [&](NodeId a, NodeId b) {
    const int la = label[static_cast<std::size_t>(a)], lb = label[static_cast<std::size_t>(b)];
    return la >= 0 && lb >= 0 && (std::abs(la - lb) == 1 || std::abs(la - lb) == count - 1);
  };
  auto relabel = [&](NodeId v) { return label[static_cast<std::size_t>(v)]; };
  for (PoseRelation r : s.relations) {
    if (!onRing(r.from, r.to)) continue;
    r.from = relabel(r.from);
    r.to = relabel(r.to);
    ring.measurements.relations.push_back(r);
  }
  for (HeadingMeasurement h : s.headings) {
    if (!onRing(h.from, h.to)) continue;
    h.from = relabel(h.from);
    h.to = relabel(h.to);
    ring.measurements.headings.push_back(h);
  }
  for (TripletMeasurement m : s.triplets) {
    if (!onRing(m.i, m.j) || !onRing(m.j, m.k)) continue;
    m.i = relabel(m.i);
    m.j = relabel(m.j);
    m.k = relabel(m.k);
    ring.measurements.triplets.push_back(m);
  }
  return ring;
}

// Nodes arrive in driving order, each at dead reckoning from its predecessor, with the measurements
// whose nodes are all known; relaxed with the edges they added as new.
ViewGraph replayRing(const RingGraph& ring, const RelaxationOptions& options, int* escalations) {
  const SyntheticViewGraph& s = ring.measurements;
  ViewGraph g;
  *escalations = 0;
  for (int v = 0; v < static_cast<int>(ring.truth.size()); ++v) {
    Pose2 start = ring.truth[0];
    for (const PoseRelation& r : s.relations) {
      if (r.from == v - 1 && r.to == v) start = compose(g.node(v - 1).pose, r.delta);
      if (r.to == v - 1 && r.from == v) start = compose(g.node(v - 1).pose, inverse(r.delta));
    }
    g.addNode(Snapshot{}, start);
    const std::size_t edges_before = g.edges().size();
    for (const PoseRelation& r : s.relations) {
      if (std::max(r.from, r.to) == v) g.addPoseRelation(r);
    }
    for (const HeadingMeasurement& h : s.headings) {
      if (std::max(h.from, h.to) == v) g.addHeading(h);
    }
    for (const TripletMeasurement& m : s.triplets) {
      if (lastNode(m) == v) g.addTriplet(m);
    }
    std::vector<std::pair<NodeId, NodeId>> added;
    for (std::size_t e = edges_before; e < g.edges().size(); ++e) added.emplace_back(g.edges()[e].a, g.edges()[e].b);
    *escalations += relaxLocally(&g, v, options, added).escalations;
  }
  return g;
}

TEST(LoopClosure, HopsAvoidingEdge) {
  ViewGraph g;
  for (int v = 0; v < 7; ++v) g.addNode(Snapshot{}, {static_cast<double>(v), 0.0, 0.0});
  for (int v = 0; v < 5; ++v) g.setEdge(v, v + 1, EdgeKind::kTraversable);
  g.setEdge(5, 0, EdgeKind::kTraversable);  // a loop of six edges
  g.setEdge(5, 6, EdgeKind::kTraversable);  // a leaf: a bridge
  EXPECT_EQ(hopsAvoidingEdge(g, 0, 5, 10), 5);
  EXPECT_EQ(hopsAvoidingEdge(g, 5, 0, 10), 5);
  EXPECT_EQ(hopsAvoidingEdge(g, 0, 5, 3), 4);  // farther than the bound
  EXPECT_EQ(hopsAvoidingEdge(g, 5, 6, 3), -1);
  EXPECT_EQ(hopsAvoidingEdge(g, 6, 5, 3), -1);
  EXPECT_EQ(hopsAvoidingEdge(g, 0, 3, 10), 3);  // not an edge: the plain hop distance
  EXPECT_THROW(hopsAvoidingEdge(g, 0, 0, 3), InvalidArgument);
  EXPECT_THROW(hopsAvoidingEdge(g, 0, 7, 3), InvalidArgument);
  EXPECT_THROW(hopsAvoidingEdge(g, 0, 5, -1), InvalidArgument);
}

TEST(LoopClosure, HopsCountMeasuredEdgesNotTheTwoHopTripletsLinks) {
  // A loop of six edges imported with two-hop triplets: their links (0–2, 1–3, …) join nodes two edges
  // apart and would make 0 and 5 three steps apart; the loop check counts the five measured edges.
  PoseGraph2D pg;
  for (int v = 0; v < 6; ++v) pg.poses.push_back({std::cos(v), std::sin(v), v + kPi / 2});
  for (int v = 0; v < 6; ++v) {
    const int w = (v + 1) % 6;
    pg.edges.push_back({v, w, between(pg.poses[static_cast<std::size_t>(v)], pg.poses[static_cast<std::size_t>(w)]),
                        Eigen::Matrix3d::Identity() * 100.0});
  }
  pg.had_vertices = true;
  const ViewGraph g = viewGraphFromPoseGraph(pg, poseGraphImportOptions());
  EXPECT_GT(g.edges().size(), pg.edges.size());  // the links are view-graph edges
  EXPECT_EQ(hopsAvoidingEdge(g, 0, 5, 10), 5);
  EXPECT_EQ(hopsAvoidingEdge(g, 0, 2, 10), 2);  // a link is not a step, even avoiding itself
}

class LoopClosureReplay : public ::testing::TestWithParam<int> {};

TEST_P(LoopClosureReplay, EscalationBringsTheRelaxationWithinOneAndAHalfOfTheBatch) {
  GridGraphOptions o;
  o.rows = 7;
  o.cols = 8;  // a loop of 26 edges
  o.seed = static_cast<std::uint64_t>(GetParam());
  const RingGraph ring = perimeterRing(o);
  RelaxationOptions window;
  window.method = RelaxationMethod::kWindow;
  int escalations = 0;
  const ViewGraph plain = replayRing(ring, window, &escalations);
  EXPECT_EQ(escalations, 0);  // loop_closure_hops = 0: no check
  ViewGraph batch = plain;
  EmbeddingOptions batch_options;
  batch_options.initialise_from_headings = true;
  ASSERT_TRUE(solveTripletBatch(&batch, batch_options).converged);
  const double e_batch = alignedRmsError(batch, ring.truth), e_plain = alignedRmsError(plain, ring.truth);

  window.loop_closure_hops = 8;
  const ViewGraph loop = replayRing(ring, window, &escalations);
  EXPECT_EQ(escalations, 1);  // only the closing edge
  const double e_loop = alignedRmsError(loop, ring.truth);
  EXPECT_LE(e_loop, 1.5 * e_batch) << "loop window " << e_loop << " batch " << e_batch << " plain " << e_plain;
  EXPECT_LT(e_loop, e_plain);

  window.loop_closure_action = LoopClosureAction::kBatch;
  const ViewGraph escalated = replayRing(ring, window, &escalations);
  EXPECT_EQ(escalations, 1);
  EXPECT_LE(alignedRmsError(escalated, ring.truth), 1.5 * e_batch);
  std::printf("[          ] RMSE batch %.3f, window %.3f, loop window %.3f, loop batch %.3f m\n", e_batch, e_plain,
              e_loop, alignedRmsError(escalated, ring.truth));
}

INSTANTIATE_TEST_SUITE_P(Seeds, LoopClosureReplay, ::testing::Values(1, 2, 3));

TEST(LoopClosure, WildfireGrowsTheWindowUntilTheCorrectionDiesOut) {
  // The ring at the batch optimum of its open chain; then the closing edge's measurements arrive. The
  // 2-hop window (5 nodes on a ring) cannot take the closure's correction: its boundary moves by far
  // more than 1 mm, so with the wildfire rule the window grows and ends nearer the closed ring's batch.
  GridGraphOptions o;
  o.rows = 7;
  o.cols = 8;
  o.seed = 5;
  const RingGraph ring = perimeterRing(o);
  const SyntheticViewGraph& s = ring.measurements;
  const int last = static_cast<int>(ring.truth.size()) - 1;
  auto closes = [last](NodeId a, NodeId b) { return (a == 0 && b == last) || (a == last && b == 0); };
  ViewGraph g;
  for (const Pose2& p : ring.truth) g.addNode(Snapshot{}, p);
  std::vector<PoseRelation> late_relations;
  std::vector<HeadingMeasurement> late_headings;
  std::vector<TripletMeasurement> late_triplets;
  for (const PoseRelation& r : s.relations) closes(r.from, r.to) ? late_relations.push_back(r) : g.addPoseRelation(r);
  for (const HeadingMeasurement& h : s.headings) closes(h.from, h.to) ? late_headings.push_back(h) : g.addHeading(h);
  for (const TripletMeasurement& m : s.triplets) {
    closes(m.i, m.j) || closes(m.j, m.k) ? late_triplets.push_back(m) : g.addTriplet(m);
  }
  ASSERT_TRUE(solveTripletBatch(&g).converged);
  for (const PoseRelation& r : late_relations) g.addPoseRelation(r);
  for (const HeadingMeasurement& h : late_headings) g.addHeading(h);
  for (const TripletMeasurement& m : late_triplets) g.addTriplet(m);
  ViewGraph batch = g;
  ASSERT_TRUE(solveTripletBatch(&batch).converged);

  RelaxationOptions options;
  options.method = RelaxationMethod::kWindow;
  options.window_growth_cost = 0.0;  // only the wildfire rule grows the window
  ViewGraph local = g;
  EXPECT_EQ(relaxLocally(&local, last, options).node_updates, 5);
  options.window_wildfire_m = 1e-3;
  ViewGraph grown = g;
  EXPECT_GT(relaxLocally(&grown, last, options).node_updates, 5 + 9);  // at least one growth (4 hops: 9 nodes)
  EXPECT_LT(positionObjective(grown), positionObjective(local));
  EXPECT_LT(maxPositionError(grown, nodePoses(batch)), 0.5 * maxPositionError(local, nodePoses(batch)));
  options.window_wildfire_m = -1.0;
  EXPECT_THROW(relaxLocally(&g, last, options), InvalidArgument);
}

TEST(LoopClosure, Validation) {
  GridGraphOptions o;
  const SyntheticViewGraph s = makeGridViewGraph(o);
  ViewGraph g = s.makeGraph(s.truth);
  RelaxationOptions options;
  options.loop_closure_hops = -1;
  EXPECT_THROW(relaxLocally(&g, 5, options), InvalidArgument);
  options.loop_closure_hops = 4;
  options.loop_max_iterations = 0;
  EXPECT_THROW(relaxLocally(&g, 5, options), InvalidArgument);
  options.loop_max_iterations = 10;
  EXPECT_THROW(relaxLocally(&g, 5, options, {{5, 5}}), InvalidArgument);
  EXPECT_THROW(relaxLocally(&g, 5, options, {{5, 99}}), InvalidArgument);
  EXPECT_EQ(relaxLocally(&g, 5, options, {{5, 6}}).escalations, 0);  // a 4-edge grid loop
}

TEST(RelaxLocally, NodeWithoutMeasurementsStaysPut) {
  ViewGraph g;
  g.addNode(Snapshot{}, {0.0, 0.0, 0.0});
  g.addNode(Snapshot{}, {1.0, 2.0, 0.5});
  g.addNode(Snapshot{}, {3.0, -1.0, -0.5});
  const RelaxationReport r = relaxLocally(&g, 2);
  EXPECT_EQ(r.node_updates, 1);
  EXPECT_EQ(r.total_move_m, 0.0);
  EXPECT_EQ(g.node(2).pose.x, 3.0);
  EXPECT_EQ(g.node(2).pose.theta, -0.5);
}

TEST(RelaxWindow, AWindowOverTheWholeGridRecoversItInOneCallAndKeepsTheGauge) {
  GridGraphOptions o;
  o.rows = 4;
  o.cols = 4;
  o.noise = false;
  o.seed = 5;
  const SyntheticViewGraph s = makeGridViewGraph(o);
  ViewGraph g = s.makeGraph(perturbedPoses(s.truth, 0.15, 0.3, 21));
  RelaxationOptions options;
  options.method = RelaxationMethod::kWindow;
  options.window_hops = 6;  // every node of the 4 × 4 grid
  options.window_max_iterations = 100;
  const RelaxationReport r = relaxLocally(&g, 5, options);
  EXPECT_EQ(r.node_updates, 16);
  EXPECT_LT(maxPositionError(g, s.truth), 1e-6);
  EXPECT_LT(maxHeadingError(g, s.truth), 1e-6);
  EXPECT_EQ(g.node(0).pose.vector(), s.truth[0].vector());
  EXPECT_EQ(g.node(1).pose.y, s.truth[1].y);
}

TEST(RelaxWindow, OnlyTheWindowMovesAndTheObjectiveDoesNotIncrease) {
  GridGraphOptions o;
  o.rows = 6;
  o.cols = 6;
  o.seed = 3;
  const SyntheticViewGraph s = makeGridViewGraph(o);
  ViewGraph g = s.makeGraph(perturbedPoses(s.truth, 0.05, 0.05, 2));
  const ViewGraph before = g;
  RelaxationOptions options;
  options.method = RelaxationMethod::kWindow;
  options.window_hops = 1;
  options.window_growth_cost = 0.0;  // no growth: exactly the 1-hop window of node 14
  const RelaxationReport r = relaxLocally(&g, 14, options);
  const std::vector<NodeId> free_nodes{8, 13, 14, 15, 20};
  EXPECT_EQ(r.node_updates, 5);
  for (int v = 0; v < g.nodeCount(); ++v) {
    const bool free = std::find(free_nodes.begin(), free_nodes.end(), v) != free_nodes.end();
    if (!free) {
      EXPECT_EQ(g.node(v).pose.vector(), before.node(v).pose.vector()) << v;
    }
  }
  EXPECT_LE(positionObjective(g), positionObjective(before));
  EXPECT_LE(headingObjective(g), headingObjective(before));
  options.window_max_iterations = 0;
  EXPECT_THROW(relaxLocally(&g, 14, options), InvalidArgument);
}

TEST_P(IncrementalRelaxation, TheWindowReachesWithinOnePointFiveOfTheBatchPositionError) {
  GridGraphOptions o;
  o.rows = 6;
  o.cols = 6;
  o.seed = static_cast<std::uint64_t>(GetParam());
  const SyntheticViewGraph s = makeGridViewGraph(o);
  IncrementalStats total;
  RelaxationOptions options;
  options.method = RelaxationMethod::kWindow;
  ViewGraph relaxed = buildIncrementally(s, o.cols, options, &total);
  ViewGraph batch = relaxed;
  ASSERT_TRUE(solveTripletBatch(&batch).converged);
  const double e_relax = alignedRmsError(relaxed, s.truth), e_batch = alignedRmsError(batch, s.truth);
  EXPECT_LE(e_relax, 1.5 * e_batch) << "window " << e_relax << " batch " << e_batch;
  std::printf("[          ] window: %d node updates, %.0f us per call\n", total.node_updates, 1e6 * total.time_s / 36);
}

}  // namespace
}  // namespace vgn
