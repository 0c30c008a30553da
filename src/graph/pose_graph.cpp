// SE(2) pose graphs in g2o and TORO files, their χ², and the conversion to and from a view graph with
// pose relations (eq. 9), heading measurements (eqs 16–18) and triplets (eqs 10–14, notes §3).
// File I/O (g2o, TORO) is pose_graph_io.cpp.
#include "view_graph_nav/graph/pose_graph.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <map>
#include <numeric>
#include <queue>
#include <sstream>

#include <Eigen/Cholesky>
#include <Eigen/LU>

#include "view_graph_nav/core/atomic_file.h"
#include "view_graph_nav/core/errors.h"
#include "view_graph_nav/graph/view_graph_io.h"
#include "pose_graph_detail.h"

namespace vgn {

namespace pose_graph_detail {

void requireConsistent(const PoseGraph2D& graph, const char* where) {
  const int n = static_cast<int>(graph.poses.size());
  if (!graph.original_ids.empty() && graph.original_ids.size() != graph.poses.size()) {
    throw InvalidArgument(std::string(where) + ": original_ids has " +
                          std::to_string(graph.original_ids.size()) + " entries for " + std::to_string(n) +
                          " poses");
  }
  for (std::size_t v = 0; v < graph.poses.size(); ++v) {
    const Pose2& p = graph.poses[v];
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.theta)) {
      throw InvalidArgument(std::string(where) + ": pose of vertex " + std::to_string(v) + " is not finite");
    }
  }
  for (std::size_t e = 0; e < graph.edges.size(); ++e) {
    const PoseGraphEdge& edge = graph.edges[e];
    const std::string name = std::string(where) + ": edge " + std::to_string(e) + " (" +
                             std::to_string(edge.from) + " -> " + std::to_string(edge.to) + ")";
    if (edge.from < 0 || edge.from >= n || edge.to < 0 || edge.to >= n) {
      throw InvalidArgument(name + ": vertex index out of range (" + std::to_string(n) + " vertices)");
    }
    if (edge.from == edge.to) throw InvalidArgument(name + ": self edge");
    const Pose2& z = edge.measurement;
    if (!std::isfinite(z.x) || !std::isfinite(z.y) || !std::isfinite(z.theta) ||
        !edge.information.allFinite()) {
      throw InvalidArgument(name + ": measurement or information is not finite");
    }
  }
  for (int f : graph.fixed) {
    if (f < 0 || f >= n) {
      throw InvalidArgument(std::string(where) + ": fixed vertex " + std::to_string(f) + " out of range");
    }
  }
}

}  // namespace pose_graph_detail

using pose_graph_detail::requireConsistent;

namespace {

// Union–find for the spanning tree.
int findRoot(std::vector<int>& parent, int v) {
  auto at = [&](int u) -> int& { return parent[static_cast<std::size_t>(u)]; };
  while (at(v) != v) {
    at(v) = at(at(v));  // path halving
    v = at(v);
  }
  return v;
}

}  // namespace

std::vector<Pose2> spanningTreePoses(int vertex_count, const std::vector<PoseGraphEdge>& edges) {
  if (vertex_count < 0) throw InvalidArgument("spanningTreePoses: negative vertex count");
  const auto n = static_cast<std::size_t>(vertex_count);
  for (const PoseGraphEdge& e : edges) {
    if (e.from < 0 || e.from >= vertex_count || e.to < 0 || e.to >= vertex_count) {
      throw InvalidArgument("spanningTreePoses: edge " + std::to_string(e.from) + " -> " +
                            std::to_string(e.to) + " out of range (" + std::to_string(vertex_count) +
                            " vertices)");
    }
  }
  // Kruskal with priority: odometry edges (consecutive indices) first, then the rest, each in file order.
  std::vector<std::size_t> order(edges.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_partition(order.begin(), order.end(),
                        [&](std::size_t e) { return std::abs(edges[e].from - edges[e].to) == 1; });
  std::vector<int> parent(n);
  std::iota(parent.begin(), parent.end(), 0);
  std::vector<std::vector<std::size_t>> tree(n);  // tree edges incident to each vertex
  for (std::size_t e : order) {
    const int a = findRoot(parent, edges[e].from);
    const int b = findRoot(parent, edges[e].to);
    if (a == b) continue;
    parent[static_cast<std::size_t>(a)] = b;
    tree[static_cast<std::size_t>(edges[e].from)].push_back(e);
    tree[static_cast<std::size_t>(edges[e].to)].push_back(e);
  }
  for (auto& incident : tree) std::sort(incident.begin(), incident.end());
  std::vector<Pose2> poses(n);
  std::vector<bool> placed(n, false);
  for (std::size_t root = 0; root < n; ++root) {
    if (placed[root]) continue;
    placed[root] = true;  // the origin
    std::queue<std::size_t> queue;
    queue.push(root);
    while (!queue.empty()) {
      const std::size_t v = queue.front();
      queue.pop();
      for (std::size_t e : tree[v]) {
        const PoseGraphEdge& edge = edges[e];
        const bool forwards = static_cast<std::size_t>(edge.from) == v;
        const auto other = static_cast<std::size_t>(forwards ? edge.to : edge.from);
        if (placed[other]) continue;
        poses[other] = compose(poses[v], forwards ? edge.measurement : inverse(edge.measurement));
        placed[other] = true;
        queue.push(other);
      }
    }
  }
  return poses;
}

Eigen::Vector3d g2oEdgeError(const PoseGraphEdge& edge, const Pose2& x_i, const Pose2& x_j) {
  // toVector(Z⁻¹·(X_i⁻¹·X_j)): translation R(dθ)ᵀ(R_iᵀ(p_j − p_i) − t_ij), angle wrapped.
  const Eigen::Vector2d frame_i = rotation(x_i.theta).transpose() * (x_j.position() - x_i.position());
  const Eigen::Vector2d t =
      rotation(edge.measurement.theta).transpose() * (frame_i - edge.measurement.position());
  return {t.x(), t.y(), wrapAngle(x_j.theta - x_i.theta - edge.measurement.theta)};
}

Eigen::Vector3d toroEdgeError(const PoseGraphEdge& edge, const Pose2& x_i, const Pose2& x_j) {
  // Eq. 9 as corrected in notes §5: R_iᵀ(p_j − p_i) − t_ij, angle wrapped.
  const Eigen::Vector2d t =
      rotation(x_i.theta).transpose() * (x_j.position() - x_i.position()) - edge.measurement.position();
  return {t.x(), t.y(), wrapAngle(x_j.theta - x_i.theta - edge.measurement.theta)};
}

namespace {

template <typename ErrorFn>
double chi2(const PoseGraph2D& graph, const std::vector<Pose2>& poses, ErrorFn error, const char* where) {
  if (poses.size() != graph.poses.size()) {
    throw InvalidArgument(std::string(where) + ": " + std::to_string(poses.size()) +
                          " poses for a graph of " + std::to_string(graph.poses.size()) + " vertices");
  }
  const int n = static_cast<int>(poses.size());
  double sum = 0.0;
  for (std::size_t e = 0; e < graph.edges.size(); ++e) {
    const PoseGraphEdge& edge = graph.edges[e];
    if (edge.from < 0 || edge.from >= n || edge.to < 0 || edge.to >= n) {
      throw InvalidArgument(std::string(where) + ": edge " + std::to_string(e) +
                            " names a vertex out of range");
    }
    const Eigen::Vector3d r =
        error(edge, poses[static_cast<std::size_t>(edge.from)], poses[static_cast<std::size_t>(edge.to)]);
    sum += r.dot(edge.information * r);
  }
  return sum;
}

Eigen::Matrix3d symmetricInverse(const Eigen::Matrix3d& m) {
  const Eigen::Matrix3d inv = m.inverse();
  return 0.5 * (inv + inv.transpose());
}

}  // namespace

double g2oChi2(const PoseGraph2D& graph, const std::vector<Pose2>& poses) {
  return chi2(graph, poses, g2oEdgeError, "g2oChi2");
}

double toroChi2(const PoseGraph2D& graph, const std::vector<Pose2>& poses) {
  return chi2(graph, poses, toroEdgeError, "toroChi2");
}

Eigen::Matrix3d measurementVectorCovariance(const PoseGraphEdge& edge, PoseGraphFormat convention) {
  const Eigen::Matrix3d sigma = symmetricInverse(edge.information);
  if (convention == PoseGraphFormat::kToro) return sigma;
  // g2o: X_ij = Z ⊕ δ ⇒ t = t_z + R(dθ) δ_t, θ = dθ + δ_θ (exact in t, additive in θ).
  Eigen::Matrix3d m = Eigen::Matrix3d::Identity();
  m.topLeftCorner<2, 2>() = rotation(edge.measurement.theta);
  const Eigen::Matrix3d c = m * sigma * m.transpose();
  return 0.5 * (c + c.transpose());
}

Eigen::Matrix3d inverseJacobian(const Pose2& z) {
  // z⁻¹ = (−c x − s y, s x − c y, −θ).
  const double c = std::cos(z.theta);
  const double s = std::sin(z.theta);
  Eigen::Matrix3d j;
  j << -c, -s, s * z.x - c * z.y,  //
      s, -c, c * z.x + s * z.y,    //
      0.0, 0.0, -1.0;
  return j;
}

void tripletJacobians(const Pose2& a, const Pose2& b, Eigen::Matrix<double, 4, 3>* j_a,
                      Eigen::Matrix<double, 4, 3>* j_b) {
  // x_j = t_A; x_k = t_A + R(θ_A) t_B.
  const double c = std::cos(a.theta);
  const double s = std::sin(a.theta);
  if (j_a) {
    *j_a << 1.0, 0.0, 0.0,              //
        0.0, 1.0, 0.0,                  //
        1.0, 0.0, -s * b.x - c * b.y,   //
        0.0, 1.0, c * b.x - s * b.y;
  }
  if (j_b) {
    *j_b << 0.0, 0.0, 0.0,  //
        0.0, 0.0, 0.0,      //
        c, -s, 0.0,         //
        s, c, 0.0;
  }
}

void composeWithCovariance(const Pose2& a, const Eigen::Matrix3d& cov_a, const Pose2& b, const Eigen::Matrix3d& cov_b,
                           Pose2* c, Eigen::Matrix3d* cov_c) {
  // C = (t_A + R(θ_A) t_B, θ_A + θ_B).
  const double cs = std::cos(a.theta);
  const double sn = std::sin(a.theta);
  Eigen::Matrix3d j_a;
  j_a << 1.0, 0.0, -sn * b.x - cs * b.y,  //
      0.0, 1.0, cs * b.x - sn * b.y,      //
      0.0, 0.0, 1.0;
  Eigen::Matrix3d j_b = Eigen::Matrix3d::Identity();
  j_b.topLeftCorner<2, 2>() = rotation(a.theta);
  *c = compose(a, b);
  const Eigen::Matrix3d m = j_a * cov_a * j_a.transpose() + j_b * cov_b * j_b.transpose();
  *cov_c = 0.5 * (m + m.transpose());
}

TripletMeasurement composeTriplet(NodeId i, NodeId j, NodeId k, const Pose2& a, const Eigen::Matrix3d& cov_a,
                                  const Pose2& b, const Eigen::Matrix3d& cov_b) {
  TripletMeasurement t;
  t.i = i;
  t.j = j;
  t.k = k;
  t.x_j = a.position();
  t.x_k = a.position() + rotation(a.theta) * b.position();
  Eigen::Matrix<double, 4, 3> j_a;
  Eigen::Matrix<double, 4, 3> j_b;
  tripletJacobians(a, b, &j_a, &j_b);
  // A and B are independent measurements; x_k inherits A's error, hence the cross-covariance.
  const Eigen::Matrix4d c = j_a * cov_a * j_a.transpose() + j_b * cov_b * j_b.transpose();
  t.covariance = 0.5 * (c + c.transpose());
  return t;
}

namespace {

// The incident edges of every vertex, in edge order.
std::vector<std::vector<int>> incidentEdges(const PoseGraph2D& graph) {
  std::vector<std::vector<int>> incident(graph.poses.size());
  for (std::size_t e = 0; e < graph.edges.size(); ++e) {
    incident[static_cast<std::size_t>(graph.edges[e].from)].push_back(static_cast<int>(e));
    incident[static_cast<std::size_t>(graph.edges[e].to)].push_back(static_cast<int>(e));
  }
  return incident;
}

// The pairs (a, b) of positions in a node's incident-edge list, by increasing gap, at most `cap`
// (gap 1 only with consecutive_only).
std::vector<std::pair<int, int>> edgePairs(int degree, int cap, bool consecutive_only) {
  std::vector<std::pair<int, int>> pairs;
  const int max_gap = consecutive_only ? 1 : degree;
  for (int gap = 1; gap < degree && gap <= max_gap; ++gap) {
    for (int a = 0; a + gap < degree; ++a) {
      if (static_cast<int>(pairs.size()) >= cap) return pairs;
      pairs.emplace_back(a, a + gap);
    }
  }
  return pairs;
}

void requireImportOptions(const PoseGraphImportOptions& options) {
  if (options.max_triplets_per_node < 0) {
    throw InvalidArgument("PoseGraphImportOptions: max_triplets_per_node must be >= 0, got " +
                          std::to_string(options.max_triplets_per_node));
  }
  if (options.two_hop_triplets_per_edge < 0) {
    throw InvalidArgument("PoseGraphImportOptions: two_hop_triplets_per_edge must be >= 0, got " +
                          std::to_string(options.two_hop_triplets_per_edge));
  }
}

// A two-hop triplet (i, u, w): edge f = i–u, edge e = u–v, edge g = v–w.
struct TwoHop {
  int e, u, f, g;
};

int otherEnd(const PoseGraphEdge& edge, int v) { return edge.from == v ? edge.to : edge.from; }

// The two-hop triplets of every edge end, at most `cap` each, by increasing |f − e| + |g − e|.
std::vector<TwoHop> twoHopTriplets(const PoseGraph2D& graph, const std::vector<std::vector<int>>& incident, int cap) {
  std::vector<TwoHop> out;
  if (cap == 0) return out;
  std::vector<std::pair<int, TwoHop>> candidates;
  for (std::size_t es = 0; es < graph.edges.size(); ++es) {
    const int e = static_cast<int>(es);
    for (const int u : {graph.edges[es].from, graph.edges[es].to}) {
      const int v = otherEnd(graph.edges[es], u);
      candidates.clear();
      for (int f : incident[static_cast<std::size_t>(u)]) {
        if (f == e) continue;
        const int i = otherEnd(graph.edges[static_cast<std::size_t>(f)], u);
        for (int g : incident[static_cast<std::size_t>(v)]) {
          if (g == e) continue;
          const int w = otherEnd(graph.edges[static_cast<std::size_t>(g)], v);
          if (w == i || w == u) continue;  // back to i (no angle) or a parallel edge to u
          candidates.push_back({std::abs(f - e) + std::abs(g - e), TwoHop{e, u, f, g}});
        }
      }
      std::stable_sort(candidates.begin(), candidates.end(),
                       [](const auto& a, const auto& b) { return a.first < b.first; });
      for (std::size_t c = 0; c < candidates.size() && c < static_cast<std::size_t>(cap); ++c) {
        out.push_back(candidates[c].second);
      }
    }
  }
  return out;
}

}  // namespace

int tripletCountForPoseGraph(const PoseGraph2D& graph, const PoseGraphImportOptions& options) {
  requireConsistent(graph, "tripletCountForPoseGraph");
  requireImportOptions(options);
  int count = options.go_and_return_triplets ? static_cast<int>(graph.edges.size()) : 0;
  for (const auto& incident : incidentEdges(graph)) {
    const int degree = static_cast<int>(incident.size());
    const auto pairs = edgePairs(degree, options.max_triplets_per_node, options.consecutive_pairs_only);
    count += static_cast<int>(pairs.size());
  }
  count += static_cast<int>(twoHopTriplets(graph, incidentEdges(graph), options.two_hop_triplets_per_edge).size());
  return count;
}

ViewGraph viewGraphFromPoseGraph(const PoseGraph2D& graph, const PoseGraphImportOptions& options) {
  requireConsistent(graph, "viewGraphFromPoseGraph");
  requireImportOptions(options);
  ViewGraph view_graph;
  for (const Pose2& pose : graph.poses) view_graph.addNode(Snapshot{}, pose, pose, Eigen::Matrix3d::Zero());

  // Vector covariances of the measurements, and of their inverses (an edge traversed backwards).
  std::vector<Eigen::Matrix3d> forward_cov(graph.edges.size());
  std::vector<Eigen::Matrix3d> backward_cov(graph.edges.size());
  for (std::size_t e = 0; e < graph.edges.size(); ++e) {
    const PoseGraphEdge& edge = graph.edges[e];
    const Eigen::Matrix3d sigma = symmetricInverse(edge.information);
    // Eq. 9: ΔP_ij with covariance Ω⁻¹ (the SE(2) baseline uses g2o's convention with it).
    view_graph.addPoseRelation(PoseRelation{edge.from, edge.to, edge.measurement, sigma});
    // Eqs 16–18: Δω_ij = dθ with variance (Ω⁻¹)₂₂.
    view_graph.addHeading(HeadingMeasurement{edge.from, edge.to, edge.measurement.theta, sigma(2, 2)});
    forward_cov[e] = measurementVectorCovariance(edge, graph.format);
    const Eigen::Matrix3d g = inverseJacobian(edge.measurement);
    const Eigen::Matrix3d c = g * forward_cov[e] * g.transpose();
    backward_cov[e] = 0.5 * (c + c.transpose());
  }

  // The relative pose of `to_node` in the frame of `from_node` along edge e, and its vector covariance.
  auto along = [&](int e, int from_node, Pose2* pose, Eigen::Matrix3d* cov) {
    const PoseGraphEdge& edge = graph.edges[static_cast<std::size_t>(e)];
    if (edge.from == from_node) {
      *pose = edge.measurement;
      *cov = forward_cov[static_cast<std::size_t>(e)];
    } else {
      *pose = inverse(edge.measurement);
      *cov = backward_cov[static_cast<std::size_t>(e)];
    }
  };

  // Pair triplets (eq. 10): through every node j, for pairs of incident edges i–j, j–k (capped).
  const auto incident = incidentEdges(graph);
  for (std::size_t j = 0; j < incident.size(); ++j) {
    const auto& edges_j = incident[j];
    const int node_j = static_cast<int>(j);
    for (const auto& [p, q] : edgePairs(static_cast<int>(edges_j.size()), options.max_triplets_per_node,
                                         options.consecutive_pairs_only)) {
      const PoseGraphEdge& e1 = graph.edges[static_cast<std::size_t>(edges_j[static_cast<std::size_t>(p)])];
      const PoseGraphEdge& e2 = graph.edges[static_cast<std::size_t>(edges_j[static_cast<std::size_t>(q)])];
      const int node_i = e1.from == node_j ? e1.to : e1.from;
      const int node_k = e2.from == node_j ? e2.to : e2.from;
      Pose2 a, b;
      Eigen::Matrix3d cov_a, cov_b;
      along(edges_j[static_cast<std::size_t>(p)], node_i, &a, &cov_a);  // j in the frame of i
      along(edges_j[static_cast<std::size_t>(q)], node_j, &b, &cov_b);  // k in the frame of j
      view_graph.addTriplet(composeTriplet(node_i, node_j, node_k, a, cov_a, b, cov_b));
    }
  }

  // Two-hop triplets (extension): (i, u, w) with A = u in the frame of i along f, B = w in the frame of
  // u along e then g (three distinct edges, so A and B are independent).
  for (const TwoHop& t : twoHopTriplets(graph, incident, options.two_hop_triplets_per_edge)) {
    const int node_i = otherEnd(graph.edges[static_cast<std::size_t>(t.f)], t.u);
    const int node_v = otherEnd(graph.edges[static_cast<std::size_t>(t.e)], t.u);
    const int node_w = otherEnd(graph.edges[static_cast<std::size_t>(t.g)], node_v);
    Pose2 a, uv, vw, b;
    Eigen::Matrix3d cov_a, cov_uv, cov_vw, cov_b;
    along(t.f, node_i, &a, &cov_a);
    along(t.e, t.u, &uv, &cov_uv);
    along(t.g, node_v, &vw, &cov_vw);
    composeWithCovariance(uv, cov_uv, vw, cov_vw, &b, &cov_b);
    view_graph.addTriplet(composeTriplet(node_i, t.u, node_w, a, cov_a, b, cov_b));
  }

  // Go-and-return triplets {i, j, i} (notes §3: they fix the edge lengths). Composing Z with Z⁻¹ of
  // the same measurement would give x_k = 0 with zero variance (the errors cancel exactly), i.e. a
  // singular covariance that says nothing. A real go-and-return traversal measures the return leg
  // again with fresh odometry noise, so the model here is: the return leg B is a second, independent
  // measurement of the same relative pose Z⁻¹, with the covariance the edge gives for it. Its mean is
  // the inverse of the forward measurement, so x_k = 0 exactly, and C_kk = J Σ_A Jᵀ + R Σ_B,tt Rᵀ
  // (the return leg is driven in the robot's believed frame, so A's heading error rotates it).
  if (options.go_and_return_triplets) {
    for (std::size_t e = 0; e < graph.edges.size(); ++e) {
      const PoseGraphEdge& edge = graph.edges[e];
      TripletMeasurement t = composeTriplet(edge.from, edge.to, edge.from, edge.measurement, forward_cov[e],
                                            inverse(edge.measurement), backward_cov[e]);
      t.x_k = Eigen::Vector2d::Zero();  // exactly, instead of the round-off of Z ⊕ Z⁻¹
      view_graph.addTriplet(t);
    }
  }
  return view_graph;
}

PoseGraphImportOptions poseGraphImportOptions() {
  PoseGraphImportOptions o;
  o.two_hop_triplets_per_edge = 1;
  // d − 1 pairs at a node of degree d (the independent angles): on intel 3.3× the SE(2) time instead
  // of 4.0×, and closer to the SE(2) optimum on intel, ring and manhattan alike (README).
  o.consecutive_pairs_only = true;
  // The leg-length terms measure |t|² once per edge; a go-and-return triplet would measure it again
  // (as if independent) with a residual quadratic in a leg of near-zero length, whose cost has no
  // curvature there: on intel it is the slow tail of the solve (21 iterations with it, 15 without).
  o.go_and_return_triplets = false;
  return o;
}

PoseGraph2D posesOf(const ViewGraph& graph) {
  PoseGraph2D out;
  out.poses = nodePoses(graph);
  out.had_vertices = true;
  out.format = PoseGraphFormat::kG2o;
  for (const PoseRelation& r : graph.poseRelations()) {
    out.edges.push_back(PoseGraphEdge{r.from, r.to, r.delta, symmetricInverse(r.covariance)});
  }
  return out;
}

std::vector<Pose2> nodePoses(const ViewGraph& graph) {
  std::vector<Pose2> poses;
  poses.reserve(static_cast<std::size_t>(graph.nodeCount()));
  for (const ViewNode& n : graph.nodes()) poses.push_back(n.pose);
  return poses;
}

}  // namespace vgn
