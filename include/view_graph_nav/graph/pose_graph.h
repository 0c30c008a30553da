// Plain SE(2) pose graphs: g2o and TORO files, their χ² and the conversion to and from a ViewGraph.
//
//   g2o:  VERTEX_SE2 id x y θ
//         EDGE_SE2 i j dx dy dθ I11 I12 I13 I22 I23 I33        (upper triangle, row-major)
//         FIX id …                                              (gauge vertices)
//   TORO: VERTEX2 id x y θ            (VERTEX accepted too)
//         EDGE2 i j dx dy dθ I11 I12 I22 I33 I13 I23            (EDGE accepted too; note the order)
// Error conventions (shared/data/posegraph/README.md):
//   g2o:  e = toVector(Z⁻¹·(X_i⁻¹·X_j)) = (R(dθ)ᵀ(R_iᵀ(p_j − p_i) − t_ij), wrap(θ_j − θ_i − dθ)),
//         i.e. the noise δ perturbs the measurement in its own frame: X_ij = Z ⊕ δ;
//   TORO: e = (R_iᵀ(p_j − p_i) − t_ij, wrap(θ_j − θ_i − dθ)) (frame-i error: additive noise on (x, y, θ)).
// χ² = Σ eᵀ Ω e.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "view_graph_nav/core/geometry.h"
#include "view_graph_nav/graph/view_graph.h"

namespace vgn {

enum class PoseGraphFormat { kG2o, kToro };

struct PoseGraphEdge {
  int from = -1;  // vertex indices 0..n−1
  int to = -1;
  Pose2 measurement;  // pose of `to` in the frame of `from`, as written in the file (θ not re-wrapped)
  Eigen::Matrix3d information = Eigen::Matrix3d::Identity();
};

struct PoseGraph2D {
  std::vector<Pose2> poses;  // initial guess: the file's vertices, or the spanning-tree composition
  std::vector<PoseGraphEdge> edges;
  bool had_vertices = false;  // whether the poses came from VERTEX lines
  // Original vertex id of each index (indices follow the ascending order of the ids in the file).
  // Empty means index == id.
  std::vector<long long> original_ids;
  std::vector<int> fixed;  // indices of the vertices named on FIX lines, ascending
  PoseGraphFormat format = PoseGraphFormat::kG2o;  // the file's format; selects the noise convention
  int ignored_lines = 0;   // lines with an unknown tag skipped under ignore_unknown_tags
  std::vector<long long> unconstrained_ids;  // original ids of the vertices in no edge (a warning, not an error)
};

struct PoseGraphReadOptions {
  // Lines with a tag that is not a vertex, edge or FIX of the format (e.g. VERTEX_XY, EDGE_SE2_XY,
  // PARAMS_*) are refused by default: skipping them would silently change the problem. With this set
  // they are skipped and counted in PoseGraph2D::ignored_lines.
  bool ignore_unknown_tags = false;
};

// The format from the extension (.g2o → g2o, .graph → TORO), else from the first tag in `text`.
// Throws ConfigError naming `source` when neither tells.
PoseGraphFormat detectPoseGraphFormat(const std::string& source, const std::string& text);
// Parses a file text. Vertex ids may be sparse and unordered; they are mapped to 0..n−1 in ascending
// order. Without VERTEX lines the poses are built by spanningTreePoses. Throws ConfigError
// "SOURCE:LINE: what is wrong" on a malformed line (wrong field count, a field that is not a number,
// non-finite value, information not positive-definite, self edge, duplicate vertex, unknown vertex in
// an edge or FIX line when the file has vertices, unknown tag), on values outside core/physical_limits.h
// (a pose beyond the bounds, an information whose covariance is not representable) and on an empty
// file (no vertex, no edge). Bytes of the file are quoted escaped (\xHH).
PoseGraph2D parsePoseGraph(const std::string& text, PoseGraphFormat format, const std::string& source,
                           const PoseGraphReadOptions& options = {});
// Reads a file, detecting the format. Throws IoError when it cannot be read.
PoseGraph2D readPoseGraph(const std::string& path, const PoseGraphReadOptions& options = {});
// File text with the original ids, doubles in their shortest exact form (write → read is exact).
// Throws InvalidArgument on an inconsistent graph (edge index out of range, non-finite value, …).
std::string poseGraphToString(const PoseGraph2D& graph, PoseGraphFormat format);
// Writes atomically; the format follows the extension (.graph → TORO, anything else → g2o).
void writePoseGraph(const PoseGraph2D& graph, const std::string& path);

// The initial guess by composing measurements along a spanning tree: the tree takes the odometry
// edges (consecutive indices) first, then the other edges in file order (Kruskal with that priority),
// and is walked breadth-first from vertex 0, composing X_to = X_from ⊕ Z forwards and
// X_from = X_to ⊕ Z⁻¹ backwards. Each further connected component starts at the origin from its
// lowest vertex. For a noise-free graph the result is the true poses up to the gauge of vertex 0.
std::vector<Pose2> spanningTreePoses(int vertex_count, const std::vector<PoseGraphEdge>& edges);

// Per-edge errors and χ² (see the conventions above). Throw InvalidArgument when `poses` does not
// match the graph.
Eigen::Vector3d g2oEdgeError(const PoseGraphEdge& edge, const Pose2& x_i, const Pose2& x_j);
Eigen::Vector3d toroEdgeError(const PoseGraphEdge& edge, const Pose2& x_i, const Pose2& x_j);
double g2oChi2(const PoseGraph2D& graph, const std::vector<Pose2>& poses);
double toroChi2(const PoseGraph2D& graph, const std::vector<Pose2>& poses);
inline double g2oChi2(const PoseGraph2D& graph) { return g2oChi2(graph, graph.poses); }
inline double toroChi2(const PoseGraph2D& graph) { return toroChi2(graph, graph.poses); }
// The χ² that solveSe2Batch minimises on viewGraphFromPoseGraph(graph) (twice its final Ceres cost), and
// the one `vgn optimize` prints: g2o's convention whatever the file's format — a TORO file's information
// entries are reordered on reading, as g2o's own converter reads TORO.
inline double baselineChi2(const PoseGraph2D& graph, const std::vector<Pose2>& poses) {
  return g2oChi2(graph, poses);
}

// ---------------------------------------------------------------------------------------------------
// Conversion to a view graph.

struct PoseGraphImportOptions {
  // Cap on the pair triplets centred at one node: a node of degree d has d(d−1)/2 pairs of incident
  // edges; at most this many are used, taken by increasing gap in the node's incident-edge order
  // (gap 1 first: (e0,e1), (e1,e2), … chains all incident edges, then (e0,e2), …). Must be >= 0.
  int max_triplets_per_node = 12;
  // Extension of the paper (false = every pair up to the cap): only the d − 1 pairs of consecutive
  // incident edges, (e0,e1), (e1,e2), …, at a node of degree d (still at most max_triplets_per_node).
  // They fix the d − 1 independent angles between d edges; the other pairs measure the same angles
  // again, sharing their legs' noise, as if independent — and couple every two neighbours of the node,
  // which fills the normal equations (intel: 8 316 triplets against 10 372; the Cholesky factor has
  // 8 % fewer blocks and takes 13 % fewer operations).
  bool consecutive_pairs_only = false;
  bool go_and_return_triplets = true;  // one {i, j, i} per edge
  // Extension of the paper (0 = the paper's pairs only): two-hop triplets. For every edge u–v and each
  // of its ends u, up to this many triplets (i, u, w) whose leg u → w is the edge composed with an edge
  // v–w at its far end (i the far end of another edge at u); the candidates (f at u, g at v) are taken
  // by increasing |f − e| + |g − e| in edge order (on an odometry chain: its neighbours). A pair triplet's
  // angle at u carries the direction noise of both its legs, which the next triplet along the chain
  // shares with the opposite sign; weighted as independent, that noise makes the turn angles look
  // noisier than the headings are, and a leg shorter than its position noise (no direction) is a hinge.
  // The two-hop leg's direction rests on the edge's rotation and only on its translation's lever.
  int two_hop_triplets_per_edge = 0;
};

// The import options that go with poseGraphEmbeddingOptions() (the extended objective): pair triplets
// of consecutive incident edges plus one two-hop triplet per edge end, without the go-and-return
// triplets (the leg-length terms measure the same |t|²).
PoseGraphImportOptions poseGraphImportOptions();

// Covariance of the measurement vector (x, y, θ) of an edge under the graph's noise convention:
// Ω⁻¹ for TORO; M Ω⁻¹ Mᵀ with M = diag(R(dθ), 1) for g2o (X_ij = Z ⊕ δ, δ ~ N(0, Ω⁻¹)).
Eigen::Matrix3d measurementVectorCovariance(const PoseGraphEdge& edge, PoseGraphFormat convention);
// ∂ toVector(Z⁻¹) / ∂ toVector(Z).
Eigen::Matrix3d inverseJacobian(const Pose2& z);
// Triplet positions from A (pose of j in frame i) and B (pose of k in frame j):
//   x_j = t_A, x_k = t_A + R(θ_A) t_B;  J_a = ∂(x_j, x_k)/∂A, J_b = ∂(x_j, x_k)/∂B.
void tripletJacobians(const Pose2& a, const Pose2& b, Eigen::Matrix<double, 4, 3>* j_a,
                      Eigen::Matrix<double, 4, 3>* j_b);
// The pose C = A ⊕ B (k in the frame of i, through j) and its covariance, to first order, for
// independent A and B.
void composeWithCovariance(const Pose2& a, const Eigen::Matrix3d& cov_a, const Pose2& b, const Eigen::Matrix3d& cov_b,
                           Pose2* c, Eigen::Matrix3d* cov_c);
// The triplet (i, j, k) from A and B with independent vector covariances, propagated to first order:
// C = J_a Σ_A J_aᵀ + J_b Σ_B J_bᵀ (the cross-covariance of x_j and x_k comes from A).
TripletMeasurement composeTriplet(NodeId i, NodeId j, NodeId k, const Pose2& a, const Eigen::Matrix3d& cov_a,
                                  const Pose2& b, const Eigen::Matrix3d& cov_b);

// A view graph with the pose graph's poses (no snapshots; odometry pose = pose, zero odometry
// covariance), one PoseRelation per edge (covariance Ω⁻¹), one HeadingMeasurement per edge
// (Δω = dθ, variance (Ω⁻¹)₂₂), pair triplets through every node (capped, see above) and, if enabled,
// one go-and-return triplet per edge. Throws InvalidArgument on an inconsistent graph.
ViewGraph viewGraphFromPoseGraph(const PoseGraph2D& graph, const PoseGraphImportOptions& options = {});
// The number of triplets viewGraphFromPoseGraph makes for a graph (without making them).
int tripletCountForPoseGraph(const PoseGraph2D& graph, const PoseGraphImportOptions& options = {});

// Back to a pose graph: the node poses, one edge per pose relation (information = covariance⁻¹),
// had_vertices = true, ids 0..n−1, g2o format.
PoseGraph2D posesOf(const ViewGraph& graph);
// Just the node poses, in id order (e.g. to put a solved embedding back into an imported graph:
// `PoseGraph2D out = original; out.poses = nodePoses(view_graph);`).
std::vector<Pose2> nodePoses(const ViewGraph& graph);

}  // namespace vgn
