// Heading-first initial guess (graph/embedding_init.h): unwrapped linear least squares on the headings,
// Gauss–Newton on eq. 18, then linear least squares on the positions, both with SuiteSparse-free sparse
// Cholesky (Eigen's SimplicialLDLT: the systems are graph Laplacians, tiny next to the Ceres solves).
#include "view_graph_nav/graph/embedding_init.h"

#include <algorithm>
#include <cmath>
#include <deque>
#include <numeric>
#include <string>

#include <Eigen/LU>
#include <Eigen/Sparse>
#include <ceres/ceres.h>

#include "view_graph_nav/core/errors.h"
#include "view_graph_nav/graph/embedding_costs.h"

namespace vgn {
namespace {

// Connected components over (a, b) pairs; returns for every node its component's lowest node, or −1
// for nodes in no pair.
std::vector<int> componentRoots(int n, const std::vector<std::pair<int, int>>& pairs) {
  std::vector<int> parent(static_cast<std::size_t>(n));
  std::iota(parent.begin(), parent.end(), 0);
  auto find = [&](int v) {
    while (parent[static_cast<std::size_t>(v)] != v) {
      parent[static_cast<std::size_t>(v)] = parent[static_cast<std::size_t>(parent[static_cast<std::size_t>(v)])];
      v = parent[static_cast<std::size_t>(v)];
    }
    return v;
  };
  std::vector<bool> touched(static_cast<std::size_t>(n), false);
  for (const auto& [a, b] : pairs) {
    touched[static_cast<std::size_t>(a)] = touched[static_cast<std::size_t>(b)] = true;
    const int ra = find(a), rb = find(b);
    if (ra != rb) parent[static_cast<std::size_t>(std::max(ra, rb))] = std::min(ra, rb);  // root = lowest
  }
  std::vector<int> root(static_cast<std::size_t>(n), -1);
  for (int v = 0; v < n; ++v) {
    if (touched[static_cast<std::size_t>(v)]) root[static_cast<std::size_t>(v)] = find(v);
  }
  return root;
}

// Unknown index of every node (−1 for anchors and untouched nodes).
std::vector<int> unknownIndex(const std::vector<int>& root, int* count) {
  std::vector<int> index(root.size(), -1);
  *count = 0;
  for (std::size_t v = 0; v < root.size(); ++v) {
    if (root[v] >= 0 && root[v] != static_cast<int>(v)) index[v] = (*count)++;
  }
  return index;
}

using Triplets = std::vector<Eigen::Triplet<double>>;

// Solves H z = g (H symmetric positive-definite); throws NumericalError-like InvalidArgument otherwise.
Eigen::VectorXd solveSparse(int size, const Triplets& entries, const Eigen::VectorXd& g, const char* what) {
  Eigen::SparseMatrix<double> h(size, size);
  h.setFromTriplets(entries.begin(), entries.end());
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt(h);
  if (ldlt.info() != Eigen::Success) throw InvalidArgument(std::string(what) + ": singular normal equations");
  return ldlt.solve(g);
}

}  // namespace

HeadingInitReport initialHeadings(const ViewGraph& graph, const EmbeddingOptions& options, std::vector<double>* phi,
                                  int max_rounds, int refine_iterations) {
  const int n = graph.nodeCount();
  if (phi == nullptr || static_cast<int>(phi->size()) != n) {
    throw InvalidArgument("initialHeadings: phi must hold one heading per node");
  }
  HeadingInitReport report;
  const std::vector<HeadingMeasurement>& ms = graph.headings();
  if (ms.empty()) return report;
  std::vector<std::pair<int, int>> pairs;
  pairs.reserve(ms.size());
  for (const HeadingMeasurement& m : ms) pairs.emplace_back(m.from, m.to);
  const std::vector<int> root = componentRoots(n, pairs);
  int unknowns = 0;
  const std::vector<int> index = unknownIndex(root, &unknowns);

  // Spanning tree breadth-first from every root: φ_to = φ_from + Δω (k = 0 on the tree).
  std::vector<std::vector<int>> incident(static_cast<std::size_t>(n));
  for (std::size_t e = 0; e < ms.size(); ++e) {
    incident[static_cast<std::size_t>(ms[e].from)].push_back(static_cast<int>(e));
    incident[static_cast<std::size_t>(ms[e].to)].push_back(static_cast<int>(e));
  }
  std::vector<bool> seen(static_cast<std::size_t>(n), false);
  for (int r = 0; r < n; ++r) {
    if (root[static_cast<std::size_t>(r)] != r) continue;
    std::deque<int> queue{r};
    seen[static_cast<std::size_t>(r)] = true;
    while (!queue.empty()) {
      const int u = queue.front();
      queue.pop_front();
      for (int e : incident[static_cast<std::size_t>(u)]) {
        const HeadingMeasurement& m = ms[static_cast<std::size_t>(e)];
        const int w = m.from == u ? m.to : m.from;
        if (seen[static_cast<std::size_t>(w)]) continue;
        seen[static_cast<std::size_t>(w)] = true;
        (*phi)[static_cast<std::size_t>(w)] =
            (*phi)[static_cast<std::size_t>(u)] + (m.from == u ? m.delta_rad : -m.delta_rad);
        queue.push_back(w);
      }
    }
  }

  // Unwrap, solve, repeat until the wrap counts are stable.
  std::vector<long> turns(ms.size(), 0);
  auto countTurns = [&](std::vector<long>* k) {
    bool changed = false;
    for (std::size_t e = 0; e < ms.size(); ++e) {
      const double r = (*phi)[static_cast<std::size_t>(ms[e].to)] - (*phi)[static_cast<std::size_t>(ms[e].from)] -
                       ms[e].delta_rad;
      const long t = std::lround(r / kTwoPi);
      changed = changed || t != (*k)[e];
      (*k)[e] = t;
    }
    return changed;
  };
  countTurns(&turns);
  for (report.unwrap_rounds = 1; report.unwrap_rounds <= max_rounds; ++report.unwrap_rounds) {
    Triplets h;
    h.reserve(4 * ms.size());
    Eigen::VectorXd g = Eigen::VectorXd::Zero(unknowns);
    for (std::size_t e = 0; e < ms.size(); ++e) {
      const HeadingMeasurement& m = ms[e];
      const double w = 1.0 / std::max(m.variance_rad2, options.heading_variance_floor);
      const double z = m.delta_rad + kTwoPi * static_cast<double>(turns[e]);  // φ_to − φ_from = z
      const int a = index[static_cast<std::size_t>(m.from)], b = index[static_cast<std::size_t>(m.to)];
      const double fa = (*phi)[static_cast<std::size_t>(m.from)], fb = (*phi)[static_cast<std::size_t>(m.to)];
      // Known (anchor) sides move to the right-hand side.
      const double rhs = z + (a < 0 ? fa : 0.0) - (b < 0 ? fb : 0.0);
      if (a >= 0) {
        h.emplace_back(a, a, w);
        g[a] -= w * rhs;
      }
      if (b >= 0) {
        h.emplace_back(b, b, w);
        g[b] += w * rhs;
      }
      if (a >= 0 && b >= 0) {
        h.emplace_back(a, b, -w);
        h.emplace_back(b, a, -w);
      }
    }
    if (unknowns > 0) {
      const Eigen::VectorXd z = solveSparse(unknowns, h, g, "initialHeadings");
      for (int v = 0; v < n; ++v) {
        if (index[static_cast<std::size_t>(v)] >= 0) (*phi)[static_cast<std::size_t>(v)] = z[index[static_cast<std::size_t>(v)]];
      }
    }
    if (!countTurns(&turns)) {
      report.unwrap_stable = true;
      break;
    }
  }
  report.unwrap_rounds = std::min(report.unwrap_rounds, max_rounds);

  // A few Gauss–Newton steps on the unit-vector form (eq. 18), same cost functions as the batch.
  if (refine_iterations > 0 && unknowns > 0) {
    ceres::Problem problem;
    for (const HeadingMeasurement& m : ms) {
      problem.AddResidualBlock(newHeadingCostFunction(m, options), nullptr, &(*phi)[static_cast<std::size_t>(m.from)],
                               &(*phi)[static_cast<std::size_t>(m.to)]);
    }
    for (int v = 0; v < n; ++v) {
      if (root[static_cast<std::size_t>(v)] == v) problem.SetParameterBlockConstant(&(*phi)[static_cast<std::size_t>(v)]);
    }
    ceres::Solver::Options o;
    o.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
    o.max_num_iterations = refine_iterations;
    o.logging_type = ceres::SILENT;
    ceres::Solver::Summary summary;
    ceres::Solve(o, &problem, &summary);
    report.refine_iterations = static_cast<int>(summary.iterations.size()) - 1;
  }
  return report;
}

namespace {

// The linear position problem over the relations `relations` with unknowns index[v] >= 0 (count
// unknowns); the other nodes are anchors at their x.
void solvePositions(const ViewGraph& graph, const std::vector<double>& phi, const std::vector<int>& relations,
                    const std::vector<int>& index, int unknowns, std::vector<Eigen::Vector2d>* x) {
  const int n = graph.nodeCount();
  const std::vector<PoseRelation>& rs = graph.poseRelations();
  Triplets h;
  h.reserve(16 * relations.size());
  Eigen::VectorXd g = Eigen::VectorXd::Zero(2 * unknowns);
  auto add = [&h](int row, int col, const Eigen::Matrix2d& m) {
    for (int r = 0; r < 2; ++r) {
      for (int c = 0; c < 2; ++c) h.emplace_back(2 * row + r, 2 * col + c, m(r, c));
    }
  };
  for (int ri : relations) {
    const PoseRelation& r = rs[static_cast<std::size_t>(ri)];
    const Eigen::Matrix2d rot = rotation(phi[static_cast<std::size_t>(r.from)]);
    const Eigen::Vector2d z = rot * r.delta.position();  // x_to − x_from = z
    const Eigen::Matrix2d sigma = rot * r.covariance.topLeftCorner<2, 2>() * rot.transpose();
    const Eigen::Matrix2d w = sigma.inverse();
    const int a = index[static_cast<std::size_t>(r.from)], b = index[static_cast<std::size_t>(r.to)];
    const Eigen::Vector2d rhs =
        z + (a < 0 ? (*x)[static_cast<std::size_t>(r.from)] : Eigen::Vector2d::Zero()) -
        (b < 0 ? (*x)[static_cast<std::size_t>(r.to)] : Eigen::Vector2d::Zero());
    if (a >= 0) {
      add(a, a, w);
      g.segment<2>(2 * a) -= w * rhs;
    }
    if (b >= 0) {
      add(b, b, w);
      g.segment<2>(2 * b) += w * rhs;
    }
    if (a >= 0 && b >= 0) {
      add(a, b, -w);
      add(b, a, -w);
    }
  }
  const Eigen::VectorXd s = solveSparse(2 * unknowns, h, g, "initialPositions");
  for (int v = 0; v < n; ++v) {
    const int i = index[static_cast<std::size_t>(v)];
    if (i >= 0) (*x)[static_cast<std::size_t>(v)] = s.segment<2>(2 * i);
  }
}

}  // namespace

void initialPositions(const ViewGraph& graph, const std::vector<double>& phi, std::vector<Eigen::Vector2d>* x) {
  const int n = graph.nodeCount();
  if (x == nullptr || static_cast<int>(x->size()) != n || static_cast<int>(phi.size()) != n) {
    throw InvalidArgument("initialPositions: phi and x must hold one entry per node");
  }
  const std::vector<PoseRelation>& rs = graph.poseRelations();
  if (rs.empty()) return;
  std::vector<std::pair<int, int>> pairs;
  pairs.reserve(rs.size());
  for (const PoseRelation& r : rs) pairs.emplace_back(r.from, r.to);
  const std::vector<int> root = componentRoots(n, pairs);
  int unknowns = 0;
  const std::vector<int> index = unknownIndex(root, &unknowns);
  if (unknowns == 0) return;
  std::vector<int> all(rs.size());
  std::iota(all.begin(), all.end(), 0);
  solvePositions(graph, phi, all, index, unknowns, x);
}

void initialPositions(const ViewGraph& graph, const std::vector<double>& phi, const std::vector<NodeId>& free_nodes,
                      std::vector<Eigen::Vector2d>* x) {
  const int n = graph.nodeCount();
  if (x == nullptr || static_cast<int>(x->size()) != n || static_cast<int>(phi.size()) != n) {
    throw InvalidArgument("initialPositions: phi and x must hold one entry per node");
  }
  std::vector<int> index(static_cast<std::size_t>(n), -1), relations;
  int unknowns = 0;
  for (NodeId v : free_nodes) {
    if (!graph.hasNode(v)) throw InvalidArgument("initialPositions: unknown free node " + std::to_string(v));
    if (index[static_cast<std::size_t>(v)] >= 0 || graph.poseRelationsOf(v).empty()) continue;
    index[static_cast<std::size_t>(v)] = unknowns++;
    for (int r : graph.poseRelationsOf(v)) relations.push_back(r);
  }
  if (unknowns == 0) return;
  std::sort(relations.begin(), relations.end());
  relations.erase(std::unique(relations.begin(), relations.end()), relations.end());
  solvePositions(graph, phi, relations, index, unknowns, x);
}

HeadingInitReport initialiseFromHeadings(ViewGraph* graph, const EmbeddingOptions& options, int refine_iterations) {
  if (graph == nullptr) throw InvalidArgument("initialiseFromHeadings: graph is null");
  const int n = graph->nodeCount();
  std::vector<double> phi(static_cast<std::size_t>(n));
  std::vector<Eigen::Vector2d> x(static_cast<std::size_t>(n));
  for (int v = 0; v < n; ++v) {
    phi[static_cast<std::size_t>(v)] = graph->node(v).pose.theta;
    x[static_cast<std::size_t>(v)] = graph->node(v).pose.position();
  }
  const HeadingInitReport report = initialHeadings(*graph, options, &phi, 20, refine_iterations);
  initialPositions(*graph, phi, &x);
  for (int v = 0; v < n; ++v) {
    const std::size_t s = static_cast<std::size_t>(v);
    graph->setPose(v, {x[s].x(), x[s].y(), wrapAngle(phi[s])});
  }
  return report;
}

}  // namespace vgn
