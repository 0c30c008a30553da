// Local relaxation of the embedding (paper eq. 19, notes §4): X_v = {u}, X_f = the nodes sharing a
// triplet with u (its first and second neighbours), D' = the triplets containing u (and, with the
// extension's EmbeddingOptions::leg_length_terms, the leg lengths of u's pose relations). Each single-node
// problem minimises Q_p over x_u alone with Levenberg–Marquardt on the 2×2 normal equations, the
// Jacobians coming from the same templated functors Ceres uses (autodiff with ceres::Jet); φ_u is then
// set by the closed-form minimiser of Q_r over φ_u (notes §3).
#include "view_graph_nav/graph/relaxation.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <string>
#include <unordered_set>
#include <vector>

#include <Eigen/Cholesky>
#include <ceres/jet.h>

#include "view_graph_nav/core/errors.h"
#include "view_graph_nav/graph/embedding.h"
#include "view_graph_nav/graph/embedding_costs.h"
#include "relaxation_detail.h"

namespace vgn {
namespace {

using Jet2 = ceres::Jet<double, 2>;

// One term of the single-node problem: a triplet, a go-and-return triplet or (with the extension's
// leg_length_terms) a pose relation's leg length; which of its nodes is u, and the other positions.
struct LocalTerm {
  enum class Kind { kTriplet, kGoAndReturn, kLegLength } kind = Kind::kTriplet;
  TripletCost triplet;
  GoAndReturnCost go_return;
  LegLengthCost leg;
  int role = 0;                  // index of u among (i, j, k), or (from, to) for a leg
  Eigen::Vector2d others[3];     // positions of i, j, k (u's entry unused)
};

// Residuals of a term at x_u = (x, y), as Jets with derivatives w.r.t. (x, y) when T = Jet2.
template <typename T>
void evaluateTerm(const LocalTerm& t, const T* xu, T* r) {
  T p[3][2];
  for (int n = 0; n < 3; ++n) {
    if (n == t.role) {
      p[n][0] = xu[0];
      p[n][1] = xu[1];
    } else {
      p[n][0] = T(t.others[n].x());
      p[n][1] = T(t.others[n].y());
    }
  }
  switch (t.kind) {
    case LocalTerm::Kind::kGoAndReturn:
      t.go_return(p[0], p[1], r);
      break;
    case LocalTerm::Kind::kLegLength:
      t.leg(p[0], p[1], r);
      r[1] = T(0.0);
      break;
    case LocalTerm::Kind::kTriplet:
      t.triplet(p[0], p[1], p[2], r);
      break;
  }
}

double localCost(const std::vector<LocalTerm>& terms, const Eigen::Vector2d& x) {
  double cost = 0.0;
  double r[2] = {0.0, 0.0};  // a leg-length term sets r[0] only
  for (const LocalTerm& t : terms) {
    evaluateTerm(t, x.data(), r);
    cost += r[0] * r[0] + r[1] * r[1];
  }
  return cost;
}

// Minimises Σ r² over x_u (only its x when y_fixed: node 1's gauge). Returns the new position.
Eigen::Vector2d minimiseNodePosition(const std::vector<LocalTerm>& terms, Eigen::Vector2d x, bool y_fixed) {
  constexpr int kMaxIterations = 30;
  double lambda = 1e-4;
  double cost = localCost(terms, x);
  for (int it = 0; it < kMaxIterations; ++it) {
    Eigen::Matrix2d h = Eigen::Matrix2d::Zero();
    Eigen::Vector2d g = Eigen::Vector2d::Zero();
    const Jet2 xu[2] = {Jet2(x.x(), 0), Jet2(x.y(), 1)};
    Jet2 r[2];
    for (const LocalTerm& t : terms) {
      evaluateTerm(t, xu, r);
      for (const Jet2& ri : r) {
        h += ri.v * ri.v.transpose();
        g += ri.a * ri.v;
      }
    }
    if (y_fixed) {
      h(0, 1) = h(1, 0) = 0.0;
      h(1, 1) = 1.0;
      g.y() = 0.0;
    }
    if (g.norm() < 1e-14 * (1.0 + cost)) break;
    bool improved = false;
    for (int attempt = 0; attempt < 12 && !improved; ++attempt) {
      Eigen::Matrix2d damped = h;
      damped.diagonal() += lambda * (h.diagonal().array() + 1e-12).matrix();
      const Eigen::Vector2d step = damped.ldlt().solve(-g);
      if (!step.allFinite()) break;
      const Eigen::Vector2d candidate = x + step;
      const double candidate_cost = localCost(terms, candidate);
      if (candidate_cost <= cost) {
        const double decrease = cost - candidate_cost;
        x = candidate;
        cost = candidate_cost;
        lambda = std::max(lambda * 0.1, 1e-12);
        improved = true;
        if (step.norm() < 1e-12 * (1.0 + x.norm()) || decrease <= 1e-15 * cost) return x;
      } else {
        lambda *= 10.0;
      }
    }
    if (!improved) break;
  }
  return x;
}

// Closed-form minimiser of Q_r over φ_u (notes §3): atan2 of the weighted unit vectors of the
// predictions φ_a + Δω_au (u = to) and φ_b − Δω_ub (u = from). Returns false without measurements.
bool minimiseNodeHeading(const ViewGraph& graph, NodeId u, const EmbeddingOptions& options, double* phi) {
  double sum_sin = 0.0, sum_cos = 0.0;
  for (int index : graph.headingsOf(u)) {
    const HeadingMeasurement& m = graph.headings()[static_cast<std::size_t>(index)];
    const double w = 1.0 / std::max(m.variance_rad2, options.heading_variance_floor);
    const double prediction = m.to == u ? graph.node(m.from).pose.theta + m.delta_rad
                                        : graph.node(m.to).pose.theta - m.delta_rad;
    sum_sin += w * std::sin(prediction);
    sum_cos += w * std::cos(prediction);
  }
  if (sum_sin == 0.0 && sum_cos == 0.0) return false;
  *phi = std::atan2(sum_sin, sum_cos);
  return true;
}

struct NodeMove {
  double position_m = 0.0;
  double heading_rad = 0.0;
};

NodeMove relaxNode(ViewGraph* graph, NodeId u, const EmbeddingOptions& options,
                   std::vector<LocalTerm>* terms) {
  NodeMove move;
  if (u == 0) return move;  // gauge: P_0 and φ_0 fixed
  const Pose2 old = graph->node(u).pose;
  Pose2 updated = old;

  terms->clear();
  for (int index : graph->tripletsOf(u)) {
    const TripletMeasurement& m = graph->triplets()[static_cast<std::size_t>(index)];
    LocalTerm t;
    t.kind = m.k == m.i ? LocalTerm::Kind::kGoAndReturn : LocalTerm::Kind::kTriplet;
    if (t.kind == LocalTerm::Kind::kGoAndReturn) {
      t.go_return = makeGoAndReturnCost(m, options);
    } else {
      t.triplet = makeTripletCost(m, options);
    }
    t.role = m.i == u ? 0 : (m.j == u ? 1 : 2);
    t.others[0] = graph->node(m.i).pose.position();
    t.others[1] = graph->node(m.j).pose.position();
    t.others[2] = graph->node(m.k).pose.position();
    terms->push_back(t);
  }
  if (options.leg_length_terms) {
    for (int index : graph->poseRelationsOf(u)) {
      const PoseRelation& r = graph->poseRelations()[static_cast<std::size_t>(index)];
      if (r.from == r.to) continue;
      LocalTerm t;
      t.kind = LocalTerm::Kind::kLegLength;
      t.leg = makeLegLengthCost(r, options);
      t.role = r.from == u ? 0 : 1;
      t.others[0] = graph->node(r.from).pose.position();
      t.others[1] = graph->node(r.to).pose.position();
      terms->push_back(t);
    }
  }
  if (!terms->empty()) {
    const Eigen::Vector2d x = minimiseNodePosition(*terms, old.position(), u == 1);
    updated.x = x.x();
    updated.y = u == 1 ? old.y : x.y();
  }
  double phi = 0.0;
  if (minimiseNodeHeading(*graph, u, options, &phi)) updated.theta = phi;

  move.position_m = std::hypot(updated.x - old.x, updated.y - old.y);
  move.heading_rad = std::abs(wrapAngle(updated.theta - old.theta));
  if (move.position_m > 0.0 || move.heading_rad > 0.0) graph->setPose(u, updated);
  return move;
}

}  // namespace

RelaxationReport relaxLocally(ViewGraph* graph, NodeId v, const RelaxationOptions& options,
                              const std::vector<std::pair<NodeId, NodeId>>& new_edges) {
  if (graph == nullptr) throw InvalidArgument("relaxLocally: graph is null");
  if (!graph->hasNode(v)) throw InvalidArgument("relaxLocally: unknown node " + std::to_string(v));
  if (options.max_node_updates < 1 || !(options.move_threshold_m >= 0.0) ||
      !(options.heading_threshold_rad >= 0.0) || !(options.total_move_threshold_m >= 0.0)) {
    throw InvalidArgument("relaxLocally: RelaxationOptions need max_node_updates >= 1 and thresholds >= 0");
  }
  if (options.loop_closure_hops < 0 || options.loop_max_iterations < 1) {
    throw InvalidArgument("relaxLocally: RelaxationOptions need loop_closure_hops >= 0 and loop_max_iterations >= 1");
  }
  const auto start = std::chrono::steady_clock::now();
  RelaxationReport report;
  // A loop closure first (the loop or the batch); after the batch nothing local is left to do.
  if (options.loop_closure_hops > 0 && !new_edges.empty() &&
      relaxation_detail::escalateLoopClosures(graph, new_edges, options, &report) &&
      options.loop_closure_action == LoopClosureAction::kBatch) {
    report.time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return report;
  }
  if (options.method == RelaxationMethod::kWindow) {
    const RelaxationReport local = relaxWindow(graph, v, options);
    report.node_updates += local.node_updates;
    report.total_move_m += local.total_move_m;
    report.capped = report.capped || local.capped;
    report.time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return report;
  }
  std::vector<LocalTerm> terms;
  std::vector<NodeId> pass{v}, next;
  std::unordered_set<NodeId> queued_next;
  // Passes: the nodes queued by the previous pass (breadth-first from v). A node that moved more than
  // the thresholds queues its neighbours; stop on an empty queue, a pass that moved less than the total
  // threshold (and turned less than the heading threshold), or the cap.
  while (!pass.empty()) {
    double pass_move = 0.0, pass_turn = 0.0;
    for (NodeId u : pass) {
      if (report.node_updates >= options.max_node_updates) {
        report.capped = true;
        break;
      }
      const NodeMove move = relaxNode(graph, u, options.embedding, &terms);
      ++report.node_updates;
      pass_move += move.position_m;
      pass_turn = std::max(pass_turn, move.heading_rad);
      if (move.position_m > options.move_threshold_m || move.heading_rad > options.heading_threshold_rad) {
        for (NodeId w : graph->neighbours(u)) {
          if (queued_next.insert(w).second) next.push_back(w);
        }
      }
    }
    report.total_move_m += pass_move;
    if (report.capped) break;
    if (pass_move < options.total_move_threshold_m && pass_turn <= options.heading_threshold_rad) break;
    pass.swap(next);
    next.clear();
    queued_next.clear();
  }
  report.time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return report;
}

}  // namespace vgn
