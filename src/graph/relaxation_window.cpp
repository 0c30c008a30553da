// Local relaxation as a Ceres window (graph/relaxation.h, relaxWindow): the k-hop neighbourhood of the
// node with the new measurement free, the ring of nodes it shares measurements with fixed.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <string>
#include <unordered_map>
#include <unordered_set>
#include <utility>
#include <vector>

#include <ceres/ceres.h>

#include "view_graph_nav/core/errors.h"
#include "view_graph_nav/graph/embedding_costs.h"
#include "view_graph_nav/graph/embedding_init.h"
#include "view_graph_nav/graph/relaxation.h"
#include "relaxation_detail.h"

namespace vgn {
namespace relaxation_detail {

std::vector<NodeId> nodesWithinHops(const ViewGraph& graph, const std::vector<NodeId>& sources, int hops) {
  std::vector<NodeId> nodes;
  std::unordered_map<NodeId, int> depth;
  for (NodeId s : sources) {
    if (depth.emplace(s, 0).second) nodes.push_back(s);
  }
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

namespace {

// Above this many free nodes the window's normal equations are factored sparsely.
constexpr std::size_t kDenseLimit = 60;

ceres::Solver::Options windowSolverOptions(std::size_t free_count, int max_iterations) {
  ceres::Solver::Options o;
  if (free_count > kDenseLimit) {
    o.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
    o.sparse_linear_algebra_library_type = ceres::SUITE_SPARSE;
  } else {
    o.linear_solver_type = ceres::DENSE_NORMAL_CHOLESKY;
  }
  o.max_num_iterations = max_iterations;
  o.function_tolerance = 1e-10;
  o.gradient_tolerance = 1e-12;
  o.parameter_tolerance = 1e-10;
  o.num_threads = 1;
  o.logging_type = ceres::SILENT;
  return o;
}

}  // namespace
}  // namespace relaxation_detail

RelaxationReport relaxWindow(ViewGraph* graph, NodeId v, const RelaxationOptions& options) {
  if (graph == nullptr) throw InvalidArgument("relaxWindow: graph is null");
  if (!graph->hasNode(v)) throw InvalidArgument("relaxWindow: unknown node " + std::to_string(v));
  if (options.window_hops < 0 || options.window_max_iterations < 1 || !(options.window_growth_cost >= 0.0) ||
      options.window_max_free_nodes < 1 || !(options.window_wildfire_m >= 0.0)) {
    throw InvalidArgument(
        "relaxWindow: window_hops, window_growth_cost and window_wildfire_m must be >= 0, window_max_iterations "
        "and window_max_free_nodes >= 1");
  }
  const auto start = std::chrono::steady_clock::now();
  RelaxationReport report = relaxation_detail::solveGrowingWindow(
      graph, {v}, options.window_hops, options.window_max_iterations, relaxation_detail::WindowOrder::kPositionsFirst,
      options);
  report.time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return report;
}

namespace relaxation_detail {

RelaxationReport solveGrowingWindow(ViewGraph* graph, const std::vector<NodeId>& sources, int hops, int max_iterations,
                                    WindowOrder order, const RelaxationOptions& options) {
  RelaxationReport report;
  for (;;) {
    const std::vector<NodeId> free_nodes = nodesWithinHops(*graph, sources, hops);
    // The window's boundary layer (free nodes with a neighbour outside) and where it starts.
    std::vector<std::pair<NodeId, Eigen::Vector2d>> boundary;
    if (options.window_wildfire_m > 0.0) {
      const std::unordered_set<NodeId> inside(free_nodes.begin(), free_nodes.end());
      for (NodeId u : free_nodes) {
        for (NodeId w : graph->neighbours(u)) {
          if (inside.count(w) == 0) {
            boundary.emplace_back(u, graph->node(u).pose.position());
            break;
          }
        }
      }
    }
    const WindowResult r = solveWindow(graph, free_nodes, options, max_iterations, order);
    report.node_updates += r.free_nodes;
    report.total_move_m += r.move_m;
    report.capped = r.capped;
    double boundary_move = 0.0;
    for (const auto& [u, before] : boundary) {
      boundary_move = std::max(boundary_move, (graph->node(u).pose.position() - before).norm());
    }
    const bool strained = options.window_growth_cost > 0.0 && r.cost_per_block > options.window_growth_cost;
    const bool spreading = options.window_wildfire_m > 0.0 && boundary_move > options.window_wildfire_m;
    if (!strained && !spreading) break;
    if (r.free_nodes >= graph->nodeCount() || 2 * r.free_nodes > options.window_max_free_nodes) {
      report.capped = r.capped || strained;
      break;
    }
    hops = std::max(1, 2 * hops);
    // A grown window is a loop's correction: solved as the loop window is (headings first).
    max_iterations = std::max(max_iterations, options.loop_max_iterations);
    order = WindowOrder::kHeadingsFirst;
  }
  return report;
}

WindowResult solveWindow(ViewGraph* graph, const std::vector<NodeId>& free_nodes, const RelaxationOptions& options,
                         int max_iterations, WindowOrder order) {
  WindowResult report;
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
  const ceres::Solver::Options solver_options = windowSolverOptions(free_count, max_iterations);
  auto isFree = [&](NodeId u) { return slot.at(u) < free_count; };

  auto solveHeadings = [&] {
    if (headings.empty()) return;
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
  };
  // Headings first (the batch's order with the heading-first start): the free positions restart from
  // the pose relations rotated by the new headings, with the ring as anchors, as a loop closure turns the
  // legs along the whole loop; the position solve then starts there.
  if (order == WindowOrder::kHeadingsFirst) {
    solveHeadings();
    std::vector<double> all_phi(static_cast<std::size_t>(graph->nodeCount()));
    std::vector<Eigen::Vector2d> all_x(static_cast<std::size_t>(graph->nodeCount()));
    for (NodeId u = 0; u < graph->nodeCount(); ++u) {
      all_phi[static_cast<std::size_t>(u)] = graph->node(u).pose.theta;
      all_x[static_cast<std::size_t>(u)] = graph->node(u).pose.position();
    }
    std::vector<NodeId> unknown;
    for (std::size_t s = 0; s < nodes.size(); ++s) {
      all_phi[static_cast<std::size_t>(nodes[s])] = phi[s];
      if (s < free_count && nodes[s] > 1) unknown.push_back(nodes[s]);  // nodes 0 and 1 keep the gauge
    }
    try {
      initialPositions(*graph, all_phi, unknown, &all_x);
      for (std::size_t s = 0; s < free_count; ++s) x[s] = all_x[static_cast<std::size_t>(nodes[s])];
    } catch (const InvalidArgument&) {
      // free nodes tied to no anchor: the position solve starts from the current estimate
    }
  }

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
    report.capped = report.capped || summary.termination_type == ceres::NO_CONVERGENCE;
    report.cost_per_block = summary.final_cost / static_cast<double>(triplets.size() + relations.size());
  }
  if (order == WindowOrder::kPositionsFirst) solveHeadings();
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

}  // namespace relaxation_detail

}  // namespace vgn
