// Local relaxation as a Ceres window (graph/relaxation.h, relaxWindow): the k-hop neighbourhood of the
// node with the new measurement free, the ring of nodes it shares measurements with fixed.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <string>
#include <unordered_map>
#include <vector>

#include <ceres/ceres.h>

#include "view_graph_nav/core/errors.h"
#include "view_graph_nav/graph/embedding_costs.h"
#include "view_graph_nav/graph/relaxation.h"

namespace vgn {
namespace {

// Nodes within `hops` edges of v, breadth-first.
std::vector<NodeId> window(const ViewGraph& graph, NodeId v, int hops) {
  std::vector<NodeId> nodes{v};
  std::unordered_map<NodeId, int> depth{{v, 0}};
  for (std::size_t head = 0; head < nodes.size(); ++head) {
    const NodeId u = nodes[head];
    const int d = depth[u];
    if (d >= hops) continue;
    for (NodeId w : graph.neighbours(u)) {
      if (depth.emplace(w, d + 1).second) nodes.push_back(w);
    }
  }
  return nodes;
}

ceres::Solver::Options windowSolverOptions(const RelaxationOptions& options) {
  ceres::Solver::Options o;
  o.linear_solver_type = ceres::DENSE_NORMAL_CHOLESKY;
  o.max_num_iterations = options.window_max_iterations;
  o.function_tolerance = 1e-10;
  o.gradient_tolerance = 1e-12;
  o.parameter_tolerance = 1e-10;
  o.num_threads = 1;
  o.logging_type = ceres::SILENT;
  return o;
}

struct WindowResult {
  int free_nodes = 0;
  double move_m = 0.0;
  double cost_per_block = 0.0;
  bool capped = false;
};

WindowResult solveWindow(ViewGraph* graph, NodeId v, int hops, const RelaxationOptions& options);

}  // namespace

RelaxationReport relaxWindow(ViewGraph* graph, NodeId v, const RelaxationOptions& options) {
  if (graph == nullptr) throw InvalidArgument("relaxWindow: graph is null");
  if (!graph->hasNode(v)) throw InvalidArgument("relaxWindow: unknown node " + std::to_string(v));
  if (options.window_hops < 0 || options.window_max_iterations < 1 || !(options.window_growth_cost >= 0.0) ||
      options.window_max_free_nodes < 1) {
    throw InvalidArgument(
        "relaxWindow: window_hops and window_growth_cost must be >= 0, window_max_iterations and "
        "window_max_free_nodes >= 1");
  }
  const auto start = std::chrono::steady_clock::now();
  RelaxationReport report;
  int hops = options.window_hops;
  for (;;) {
    const WindowResult r = solveWindow(graph, v, hops, options);
    report.node_updates += r.free_nodes;
    report.total_move_m += r.move_m;
    report.capped = r.capped;
    if (options.window_growth_cost <= 0.0 || r.cost_per_block <= options.window_growth_cost) break;
    if (r.free_nodes >= graph->nodeCount() || 2 * r.free_nodes > options.window_max_free_nodes) {
      report.capped = true;
      break;
    }
    hops = std::max(1, 2 * hops);
  }
  report.time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return report;
}

namespace {

WindowResult solveWindow(ViewGraph* graph, NodeId v, int hops, const RelaxationOptions& options) {
  WindowResult report;
  const std::vector<NodeId> free_nodes = window(*graph, v, hops);
  std::unordered_map<NodeId, std::size_t> slot;  // node → index into the parameter arrays
  std::vector<NodeId> nodes;
  auto slotOf = [&](NodeId u) {
    auto [it, added] = slot.emplace(u, nodes.size());
    if (added) nodes.push_back(u);
    return it->second;
  };
  for (NodeId u : free_nodes) slotOf(u);
  const std::size_t free_count = nodes.size();

  // Residuals touching a free node, each once.
  std::vector<int> triplets, headings, relations;
  for (NodeId u : free_nodes) {
    for (int t : graph->tripletsOf(u)) triplets.push_back(t);
    for (int h : graph->headingsOf(u)) headings.push_back(h);
    if (options.embedding.leg_length_terms) {
      for (int r : graph->poseRelationsOf(u)) relations.push_back(r);
    }
  }
  std::sort(relations.begin(), relations.end());
  relations.erase(std::unique(relations.begin(), relations.end()), relations.end());
  for (int r : relations) {
    slotOf(graph->poseRelations()[static_cast<std::size_t>(r)].from);
    slotOf(graph->poseRelations()[static_cast<std::size_t>(r)].to);
  }
  std::sort(triplets.begin(), triplets.end());
  triplets.erase(std::unique(triplets.begin(), triplets.end()), triplets.end());
  std::sort(headings.begin(), headings.end());
  headings.erase(std::unique(headings.begin(), headings.end()), headings.end());
  for (int t : triplets) {
    const TripletMeasurement& m = graph->triplets()[static_cast<std::size_t>(t)];
    slotOf(m.i);
    slotOf(m.j);
    slotOf(m.k);
  }
  for (int h : headings) {
    const HeadingMeasurement& m = graph->headings()[static_cast<std::size_t>(h)];
    slotOf(m.from);
    slotOf(m.to);
  }
  std::vector<Eigen::Vector2d> x(nodes.size());
  std::vector<double> phi(nodes.size());
  for (std::size_t s = 0; s < nodes.size(); ++s) {
    x[s] = graph->node(nodes[s]).pose.position();
    phi[s] = graph->node(nodes[s]).pose.theta;
  }
  const ceres::Solver::Options solver_options = windowSolverOptions(options);
  auto isFree = [&](NodeId u) { return slot.at(u) < free_count; };

  if (!triplets.empty() || !relations.empty()) {
    ceres::Problem problem;
    for (int r : relations) {
      const PoseRelation& p = graph->poseRelations()[static_cast<std::size_t>(r)];
      problem.AddResidualBlock(newLegLengthCostFunction(p, options.embedding), nullptr, x[slot.at(p.from)].data(),
                               x[slot.at(p.to)].data());
    }
    for (int t : triplets) {
      const TripletMeasurement& m = graph->triplets()[static_cast<std::size_t>(t)];
      double* xi = x[slot.at(m.i)].data();
      double* xj = x[slot.at(m.j)].data();
      if (m.k == m.i) {
        problem.AddResidualBlock(newTripletCostFunction(m, options.embedding), nullptr, xi, xj);
      } else {
        problem.AddResidualBlock(newTripletCostFunction(m, options.embedding), nullptr, xi, xj,
                                 x[slot.at(m.k)].data());
      }
    }
    for (std::size_t s = 0; s < nodes.size(); ++s) {
      double* p = x[s].data();
      if (!problem.HasParameterBlock(p)) continue;
      if (s >= free_count || nodes[s] == 0) {
        problem.SetParameterBlockConstant(p);
      } else if (nodes[s] == 1) {
        problem.SetManifold(p, new ceres::SubsetManifold(2, {1}));  // gauge: y_1 fixed
      }
    }
    ceres::Solver::Summary summary;
    ceres::Solve(solver_options, &problem, &summary);
    if (!summary.IsSolutionUsable()) {
      for (std::size_t s = 0; s < nodes.size(); ++s) x[s] = graph->node(nodes[s]).pose.position();
    }
    report.capped = summary.termination_type == ceres::NO_CONVERGENCE;
    report.cost_per_block = summary.final_cost / static_cast<double>(triplets.size() + relations.size());
  }
  if (!headings.empty()) {
    ceres::Problem problem;
    for (int h : headings) {
      const HeadingMeasurement& m = graph->headings()[static_cast<std::size_t>(h)];
      problem.AddResidualBlock(newHeadingCostFunction(m, options.embedding), nullptr, &phi[slot.at(m.from)],
                               &phi[slot.at(m.to)]);
    }
    for (std::size_t s = 0; s < nodes.size(); ++s) {
      if (problem.HasParameterBlock(&phi[s]) && (s >= free_count || nodes[s] == 0)) {
        problem.SetParameterBlockConstant(&phi[s]);
      }
    }
    ceres::Solver::Summary summary;
    ceres::Solve(solver_options, &problem, &summary);
    if (!summary.IsSolutionUsable()) {
      for (std::size_t s = 0; s < nodes.size(); ++s) phi[s] = graph->node(nodes[s]).pose.theta;
    }
    report.capped = report.capped || summary.termination_type == ceres::NO_CONVERGENCE;
  }
  for (std::size_t s = 0; s < free_count; ++s) {
    const NodeId u = nodes[s];
    if (u == 0 || !isFree(u)) continue;
    const Pose2& old = graph->node(u).pose;
    const Pose2 updated{x[s].x(), u == 1 ? old.y : x[s].y(), wrapAngle(phi[s])};
    report.move_m += std::hypot(updated.x - old.x, updated.y - old.y);
    graph->setPose(u, updated);
  }
  report.free_nodes = static_cast<int>(free_count);
  return report;
}

}  // namespace

}  // namespace vgn
