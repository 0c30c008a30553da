// Batch solvers of the embedding (paper §3): eqs 10 + 18 (positions and headings as two separate
// problems, as the paper separates them) and the SE(2) baseline of eq. 9, in Ceres with
// SPARSE_NORMAL_CHOLESKY (Eigen's sparse Cholesky).
#include <chrono>
#include <string>
#include <vector>

#include <ceres/ceres.h>

#include "view_graph_nav/core/errors.h"
#include "view_graph_nav/graph/embedding.h"
#include "view_graph_nav/graph/embedding_costs.h"
#include "view_graph_nav/graph/embedding_init.h"

namespace vgn {
namespace {

ceres::Solver::Options solverOptions(const EmbeddingOptions& options) {
  if (options.max_iterations < 0 || options.threads < 1) {
    throw InvalidArgument("EmbeddingOptions: max_iterations must be >= 0 and threads >= 1");
  }
  ceres::Solver::Options o;
  o.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  // Eigen's simplicial Cholesky: on intel's triplet problem (3 456 unknowns, denser than the SE(2)
  // problem's) 5 ms per factorisation against SuiteSparse's 7.5–8.6 ms; the SE(2) baseline is as fast
  // either way on intel (0.030 s) and faster on manhattan (0.21 s against 0.23–0.27 s).
  o.sparse_linear_algebra_library_type = ceres::EIGEN_SPARSE;
  o.max_num_iterations = options.max_iterations;
  o.function_tolerance = options.function_tolerance;
  o.gradient_tolerance = options.gradient_tolerance;
  o.parameter_tolerance = options.parameter_tolerance;
  o.num_threads = options.threads;
  o.logging_type = ceres::SILENT;
  o.minimizer_progress_to_stdout = false;
  return o;
}

void accumulate(const ceres::Solver::Summary& summary, const char* name, SolveReport* report) {
  report->iterations += static_cast<int>(summary.iterations.size()) - 1;  // iteration 0 is the start
  report->initial_cost += summary.initial_cost;
  report->final_cost += summary.final_cost;
  report->converged = report->converged && summary.termination_type == ceres::CONVERGENCE;
  if (!summary.IsSolutionUsable()) report->converged = report->usable = false;
  if (!report->message.empty()) report->message += "; ";
  report->message += std::string(name) + ": " + summary.BriefReport();
}

// x + δ·u: a point that may move only along the unit direction u (the far-node rotation gauge).
struct AlongLine {
  Eigen::Vector2d u;
  template <typename T>
  bool Plus(const T* x, const T* delta, T* x_plus_delta) const {
    x_plus_delta[0] = x[0] + delta[0] * u.x();
    x_plus_delta[1] = x[1] + delta[0] * u.y();
    return true;
  }
  template <typename T>
  bool Minus(const T* y, const T* x, T* y_minus_x) const {
    y_minus_x[0] = (y[0] - x[0]) * u.x() + (y[1] - x[1]) * u.y();
    return true;
  }
};

// The node of the position problem farthest from x_0 (−1 if none is away from it).
int farthestFromNodeZero(const std::vector<Eigen::Vector2d>& x, const std::vector<bool>& in_problem) {
  int best = -1;
  double best_d = 0.0;
  for (std::size_t v = 1; v < x.size(); ++v) {
    const double d = (x[v] - x[0]).norm();
    if (in_problem[v] && d > best_d) {
      best_d = d;
      best = static_cast<int>(v);
    }
  }
  return best_d > 0.0 ? best : -1;
}

double secondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace

EmbeddingOptions poseGraphSe2Options() {
  EmbeddingOptions o;
  o.function_tolerance = 1e-9;
  return o;
}

EmbeddingOptions poseGraphEmbeddingOptions() {
  EmbeddingOptions o = poseGraphSe2Options();
  o.leg_length_terms = true;
  o.measurement_variance_floor = true;
  o.initialise_from_headings = true;
  o.far_node_rotation_gauge = true;
  return o;
}

SolveReport solveTripletBatch(ViewGraph* graph, const EmbeddingOptions& options) {
  if (graph == nullptr) throw InvalidArgument("solveTripletBatch: graph is null");
  const auto start = std::chrono::steady_clock::now();
  const ceres::Solver::Options solver_options = solverOptions(options);
  SolveReport report;
  report.converged = true;
  const int n = graph->nodeCount();
  // The start's linear headings without its Gauss–Newton steps on eq. 18: the heading solve below is
  // eq. 18 itself, to the solver's tolerances (the steps would cost a Ceres solve of their own).
  if (options.initialise_from_headings) initialiseFromHeadings(graph, options, 0);

  // Positions, eq. 10. Gauge: x_0 fixed, y_1 fixed (the paper's P_0 = 0, y_1 = 0, held at their values),
  // or with far_node_rotation_gauge the farthest node from x_0 held on its line through x_0.
  std::vector<Eigen::Vector2d> x(static_cast<std::size_t>(n));
  for (int v = 0; v < n; ++v) x[static_cast<std::size_t>(v)] = graph->node(v).pose.position();
  std::vector<bool> in_position_problem(static_cast<std::size_t>(n), false);
  bool positions_usable = true, headings_usable = true;  // a failed solve leaves that part unchanged
  {
    ceres::Problem problem;
    for (const TripletMeasurement& m : graph->triplets()) {
      double* xi = x[static_cast<std::size_t>(m.i)].data();
      double* xj = x[static_cast<std::size_t>(m.j)].data();
      if (m.k == m.i) {
        problem.AddResidualBlock(newTripletCostFunction(m, options), nullptr, xi, xj);
      } else {
        problem.AddResidualBlock(newTripletCostFunction(m, options), nullptr, xi, xj,
                                 x[static_cast<std::size_t>(m.k)].data());
      }
      in_position_problem[static_cast<std::size_t>(m.i)] = true;
      in_position_problem[static_cast<std::size_t>(m.j)] = true;
      in_position_problem[static_cast<std::size_t>(m.k)] = true;
    }
    if (options.leg_length_terms) {  // the extension: |x_to − x_from|² against the measured |t|²
      for (const PoseRelation& r : graph->poseRelations()) {
        problem.AddResidualBlock(newLegLengthCostFunction(r, options), nullptr,
                                 x[static_cast<std::size_t>(r.from)].data(), x[static_cast<std::size_t>(r.to)].data());
        in_position_problem[static_cast<std::size_t>(r.from)] = true;
        in_position_problem[static_cast<std::size_t>(r.to)] = true;
      }
    }
    if (n > 0 && in_position_problem[0]) problem.SetParameterBlockConstant(x[0].data());
    const int far = options.far_node_rotation_gauge && n > 0 && in_position_problem[0]
                        ? farthestFromNodeZero(x, in_position_problem)
                        : -1;
    if (far > 0) {
      const Eigen::Vector2d u = (x[static_cast<std::size_t>(far)] - x[0]).normalized();
      problem.SetManifold(x[static_cast<std::size_t>(far)].data(),
                          new ceres::AutoDiffManifold<AlongLine, 2, 1>(new AlongLine{u}));
    } else if (n > 1 && in_position_problem[1]) {
      problem.SetManifold(x[1].data(), new ceres::SubsetManifold(2, {1}));
    }
    if (problem.NumResidualBlocks() > 0) {
      ceres::Solver::Summary summary;
      ceres::Solve(solver_options, &problem, &summary);
      accumulate(summary, "positions", &report);
      positions_usable = summary.IsSolutionUsable();
    }
  }

  // Headings, eq. 18. Gauge: φ_0 fixed.
  std::vector<double> phi(static_cast<std::size_t>(n));
  for (int v = 0; v < n; ++v) phi[static_cast<std::size_t>(v)] = graph->node(v).pose.theta;
  {
    ceres::Problem problem;
    bool has_node0 = false;
    for (const HeadingMeasurement& m : graph->headings()) {
      problem.AddResidualBlock(newHeadingCostFunction(m, options), nullptr,
                               &phi[static_cast<std::size_t>(m.from)], &phi[static_cast<std::size_t>(m.to)]);
      has_node0 = has_node0 || m.from == 0 || m.to == 0;
    }
    if (has_node0) problem.SetParameterBlockConstant(&phi[0]);
    if (problem.NumResidualBlocks() > 0) {
      ceres::Solver::Summary summary;
      ceres::Solve(solver_options, &problem, &summary);
      accumulate(summary, "headings", &report);
      headings_usable = summary.IsSolutionUsable();
    }
  }

  for (int v = 0; v < n; ++v) {
    const std::size_t s = static_cast<std::size_t>(v);
    const Pose2& old = graph->node(v).pose;
    graph->setPose(v, {positions_usable ? x[s].x() : old.x, positions_usable ? x[s].y() : old.y,
                       headings_usable ? wrapAngle(phi[s]) : old.theta});
  }
  if (report.message.empty()) report.message = "no triplet or heading measurements";
  report.time_s = secondsSince(start);
  return report;
}

SolveReport solveSe2Batch(ViewGraph* graph, const EmbeddingOptions& options) {
  if (graph == nullptr) throw InvalidArgument("solveSe2Batch: graph is null");
  const auto start = std::chrono::steady_clock::now();
  const ceres::Solver::Options solver_options = solverOptions(options);
  SolveReport report;
  report.converged = true;
  const int n = graph->nodeCount();
  if (options.initialise_from_headings) initialiseFromHeadings(graph, options);
  std::vector<Eigen::Vector3d> p(static_cast<std::size_t>(n));
  for (int v = 0; v < n; ++v) p[static_cast<std::size_t>(v)] = graph->node(v).pose.vector();

  // Eq. 9 in g2o's convention, Ω = C⁻¹ weighted by U (UᵀU = Ω). Gauge: P_0 fixed.
  ceres::Problem problem;
  bool has_node0 = false;
  for (const PoseRelation& r : graph->poseRelations()) {
    problem.AddResidualBlock(newSe2CostFunction(r), nullptr, p[static_cast<std::size_t>(r.from)].data(),
                             p[static_cast<std::size_t>(r.to)].data());
    has_node0 = has_node0 || r.from == 0 || r.to == 0;
  }
  if (has_node0) problem.SetParameterBlockConstant(p[0].data());
  if (problem.NumResidualBlocks() > 0) {
    ceres::Solver::Summary summary;
    ceres::Solve(solver_options, &problem, &summary);
    accumulate(summary, "se2", &report);
    if (!summary.IsSolutionUsable()) {  // poses left unchanged; the message says why
      report.time_s = secondsSince(start);
      return report;
    }
  } else {
    report.message = "no pose relations";
  }
  for (int v = 0; v < n; ++v) {
    const Eigen::Vector3d& q = p[static_cast<std::size_t>(v)];
    graph->setPose(v, {q.x(), q.y(), wrapAngle(q.z())});  // angles normalised after the solve
  }
  report.time_s = secondsSince(start);
  return report;
}

}  // namespace vgn
