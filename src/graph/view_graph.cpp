// The view graph of the paper's §3 (see view_graph.h). Every mutator validates all of its input before
// it changes anything, reserves the capacity it needs, and only then mutates with operations that
// cannot throw, so a failed call leaves the graph exactly as it was (strong exception guarantee).
#include "view_graph_nav/graph/view_graph.h"

#include <algorithm>
#include <cmath>
#include <sstream>


#include "view_graph_nav/core/errors.h"
#include "view_graph_nav/core/physical_limits.h"
#include "view_graph_nav/core/validation.h"

namespace vgn {

namespace {

constexpr double kSymmetryTolerance = 1e-9;  // relative to the largest |entry|

// Makes room for one more element with geometric growth (reserve(size() + 1) would reallocate on every
// call), so that the push_back that follows cannot throw.
template <typename T>
void reserveOneMore(std::vector<T>* v) {
  if (v->size() == v->capacity()) v->reserve(std::max<std::size_t>(8, 2 * v->capacity()));
}

bool isFinitePose(const Pose2& p) {
  return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.theta);
}

std::string poseText(const Pose2& p) {
  std::ostringstream s;
  s << "(" << p.x << ", " << p.y << ", " << p.theta << ")";
  return s.str();
}

// Finite and symmetric within the relative tolerance.
bool isFiniteSymmetric(const Eigen::MatrixXd& m, std::string* why) {
  if (m.rows() != m.cols() || m.rows() == 0) {
    if (why) *why = "not a non-empty square matrix";
    return false;
  }
  if (!m.allFinite()) {
    if (why) *why = "has a non-finite entry";
    return false;
  }
  const double scale = m.cwiseAbs().maxCoeff();
  for (Eigen::Index r = 0; r < m.rows(); ++r) {
    for (Eigen::Index c = r + 1; c < m.cols(); ++c) {
      if (std::abs(m(r, c) - m(c, r)) > kSymmetryTolerance * scale) {
        if (why) {
          std::ostringstream s;
          s << "is not symmetric (entry (" << r << "," << c << ") = " << m(r, c) << " vs (" << c << ","
            << r << ") = " << m(c, r) << ")";
          *why = s.str();
        }
        return false;
      }
    }
  }
  return true;
}

// The pivots of a symmetric LDLᵀ factorisation with diagonal pivoting (largest remaining diagonal
// first), written out so that it works for any small size without Eigen's dynamic-size kernels.
// Returns the pivots in elimination order; stops early (shorter result) when the largest remaining
// diagonal entry is not above `stop`; *remainder is then the not yet eliminated Schur complement.
std::vector<double> pivotedLdltPivots(const Eigen::MatrixXd& m, double stop, Eigen::MatrixXd* remainder) {
  Eigen::MatrixXd a = 0.5 * (m + m.transpose());
  const Eigen::Index n = a.rows();
  std::vector<bool> done(static_cast<std::size_t>(n), false);
  std::vector<double> pivots;
  for (Eigen::Index step = 0; step < n; ++step) {
    Eigen::Index p = -1;
    for (Eigen::Index r = 0; r < n; ++r) {
      if (!done[static_cast<std::size_t>(r)] && (p < 0 || a(r, r) > a(p, p))) p = r;
    }
    if (!(a(p, p) > stop)) break;
    const double pivot = a(p, p);
    pivots.push_back(pivot);
    done[static_cast<std::size_t>(p)] = true;
    for (Eigen::Index r = 0; r < n; ++r) {
      if (done[static_cast<std::size_t>(r)]) continue;
      const double factor = a(r, p) / pivot;
      for (Eigen::Index c = 0; c < n; ++c) {
        if (!done[static_cast<std::size_t>(c)]) a(r, c) -= factor * a(p, c);
      }
    }
  }
  if (remainder) {
    for (Eigen::Index r = 0; r < n; ++r) {
      for (Eigen::Index c = 0; c < n; ++c) {
        if (done[static_cast<std::size_t>(r)] || done[static_cast<std::size_t>(c)]) a(r, c) = 0.0;
      }
    }
    *remainder = a;
  }
  return pivots;
}

// Symmetric positive semi-definite, zero allowed (for the odometry covariance of a node, which is zero
// at the start of a run): after eliminating all clearly positive pivots, what remains must be zero
// within round-off.
bool isSymmetricPositiveSemiDefinite(const Eigen::MatrixXd& m, std::string* why) {
  if (!isFiniteSymmetric(m, why)) return false;
  const double scale = m.cwiseAbs().maxCoeff();
  if (scale == 0.0) return true;
  Eigen::MatrixXd remainder;
  pivotedLdltPivots(m, 1e-12 * scale, &remainder);
  const double residual = remainder.cwiseAbs().maxCoeff();
  if (residual > 1e-12 * scale) {
    if (why) {
      std::ostringstream s;
      s << "is not positive semi-definite (a negative direction of size " << residual << ")";
      *why = s.str();
    }
    return false;
  }
  return true;
}

}  // namespace

bool isSymmetricPositiveDefinite(const Eigen::MatrixXd& covariance, std::string* why) {
  if (!isFiniteSymmetric(covariance, why)) return false;
  // Positive-definite iff all n pivots of the (pivoted) LDLᵀ factorisation are positive; demand that
  // each is clearly above the round-off of the largest entry so numerically singular matrices fail.
  const double scale = covariance.cwiseAbs().maxCoeff();
  const std::vector<double> pivots = pivotedLdltPivots(covariance, 0.0, nullptr);
  if (static_cast<Eigen::Index>(pivots.size()) < covariance.rows()) {
    if (why) *why = "is not positive-definite (a non-positive pivot)";
    return false;
  }
  for (double pivot : pivots) {
    if (!(pivot > 1e-14 * scale)) {
      if (why) *why = "is not positive-definite (numerically singular)";
      return false;
    }
  }
  return true;
}

void ViewGraph::requireNode(NodeId id, const char* what) const {
  if (!hasNode(id)) {
    throw InvalidArgument(std::string("ViewGraph::") + what + ": unknown node id " + std::to_string(id) +
                          " (graph has " + std::to_string(nodeCount()) + " nodes)");
  }
}

NodeId ViewGraph::addNode(const Snapshot& snapshot, const Pose2& pose, const Pose2& odometry_pose,
                          const Eigen::Matrix3d& odometry_covariance) {
  const std::string where = "ViewGraph::addNode(node " + std::to_string(nodeCount()) + ")";
  if (!isFinitePose(pose)) throw InvalidArgument(where + ": pose " + poseText(pose) + " is not finite");
  if (!isFinitePose(odometry_pose)) {
    throw InvalidArgument(where + ": odometry pose " + poseText(odometry_pose) + " is not finite");
  }
  std::string why = poseProblem(pose);
  if (!why.empty()) throw InvalidArgument(where + ": pose: " + why);
  why = poseProblem(odometry_pose);
  if (!why.empty()) throw InvalidArgument(where + ": odometry pose: " + why);
  if (!isSymmetricPositiveSemiDefinite(odometry_covariance, &why)) {
    throw InvalidArgument(where + ": odometry covariance " + why);
  }
  why = semiDefiniteCovarianceProblem(odometry_covariance);
  if (!why.empty()) throw InvalidArgument(where + ": odometry covariance " + why);
  for (int p = 0; p < snapshot.size(); ++p) {
    if (!std::isfinite(snapshot[p])) {
      throw InvalidArgument(where + ": snapshot pixel " + std::to_string(p) + " is not finite");
    }
    if (snapshot[p] < 0.0 || snapshot[p] > 255.0) {
      throw InvalidArgument(where + ": snapshot pixel " + std::to_string(p) + " = " + formatNumber(snapshot[p]) +
                            " is outside the grey levels [0, 255]");
    }
  }
  if (!snapshot.values.empty()) {
    // All non-empty snapshots of a graph have the same resolution (they are compared with each other).
    for (const ViewNode& other : nodes_) {
      if (!other.snapshot.values.empty() && other.snapshot.size() != snapshot.size()) {
        throw InvalidArgument(where + ": snapshot has " + std::to_string(snapshot.size()) +
                              " pixels but node " + std::to_string(other.id) + "'s has " +
                              std::to_string(other.snapshot.size()));
      }
    }
  }
  ViewNode node;
  node.id = nodeCount();
  node.snapshot = snapshot;
  node.pose = {pose.x, pose.y, wrapAngle(pose.theta)};
  node.odometry_pose = {odometry_pose.x, odometry_pose.y, wrapAngle(odometry_pose.theta)};
  node.odometry_covariance = odometry_covariance;
  reserveOneMore(&nodes_);
  reserveOneMore(&adjacency_);
  reserveOneMore(&triplets_of_);
  reserveOneMore(&headings_of_);
  reserveOneMore(&relations_of_);
  // From here on nothing throws: the capacity is there and the moves are noexcept.
  nodes_.push_back(std::move(node));
  adjacency_.emplace_back();
  triplets_of_.emplace_back();
  headings_of_.emplace_back();
  relations_of_.emplace_back();
  return nodes_.back().id;
}

void ViewGraph::setEdge(NodeId a, NodeId b, EdgeKind kind) {
  requireNode(a, "setEdge");
  requireNode(b, "setEdge");
  if (a == b) {
    throw InvalidArgument("ViewGraph::setEdge: self edge " + std::to_string(a) + "-" + std::to_string(b));
  }
  if (kind != EdgeKind::kTraversable && kind != EdgeKind::kNonTraversable) {
    throw InvalidArgument("ViewGraph::setEdge(" + std::to_string(a) + "-" + std::to_string(b) +
                          "): invalid edge kind");
  }
  const NodeId lo = std::min(a, b);
  const NodeId hi = std::max(a, b);
  const auto found = edge_index_.find({lo, hi});
  if (found != edge_index_.end()) {
    edges_[static_cast<std::size_t>(found->second)].kind = kind;  // relabel
    return;
  }
  auto& adj_lo = adjacency_[static_cast<std::size_t>(lo)];
  auto& adj_hi = adjacency_[static_cast<std::size_t>(hi)];
  reserveOneMore(&edges_);
  reserveOneMore(&adj_lo);
  reserveOneMore(&adj_hi);
  edge_index_.emplace(std::make_pair(lo, hi), static_cast<int>(edges_.size()));  // may throw: nothing changed
  edges_.push_back(ViewEdge{lo, hi, kind});
  adj_lo.insert(std::lower_bound(adj_lo.begin(), adj_lo.end(), hi), hi);
  adj_hi.insert(std::lower_bound(adj_hi.begin(), adj_hi.end(), lo), lo);
}

void ViewGraph::addEdgeIfMissing(NodeId a, NodeId b) {
  if (findEdge(a, b) == nullptr) setEdge(a, b, EdgeKind::kTraversable);
}

void ViewGraph::addDeadEnd(NodeId node, double bearing_rad) {
  requireNode(node, "addDeadEnd");
  const std::string why = angleProblem(bearing_rad);
  if (!why.empty()) {
    throw InvalidArgument("ViewGraph::addDeadEnd(node " + std::to_string(node) + "): bearing: " + why);
  }
  nodes_[static_cast<std::size_t>(node)].dead_end_bearings_rad.push_back(wrapAngle(bearing_rad));
}

void ViewGraph::addPoseRelation(const PoseRelation& relation) {
  const std::string where = "ViewGraph::addPoseRelation(" + std::to_string(relation.from) + " -> " +
                            std::to_string(relation.to) + ")";
  if (!hasNode(relation.from) || !hasNode(relation.to)) {
    throw InvalidArgument(where + ": unknown node id (graph has " + std::to_string(nodeCount()) + " nodes)");
  }
  if (relation.from == relation.to) throw InvalidArgument(where + ": relation of a node to itself");
  if (!isFinitePose(relation.delta)) {
    throw InvalidArgument(where + ": delta " + poseText(relation.delta) + " is not finite");
  }
  std::string why = poseProblem(relation.delta);
  if (!why.empty()) throw InvalidArgument(where + ": delta: " + why);
  if (!isSymmetricPositiveDefinite(relation.covariance, &why)) {
    throw InvalidArgument(where + ": covariance " + why);
  }
  // The SE(2) baseline weights the relation by a square root of C⁻¹: the covariance must keep that
  // representable (graph/embedding_costs.h, upperSqrtInformation).
  why = covarianceProblem(relation.covariance);
  if (!why.empty()) throw InvalidArgument(where + ": covariance " + why);
  PoseRelation stored = relation;
  stored.delta.theta = wrapAngle(relation.delta.theta);
  // Reserve first, then the edge (setEdge is itself strongly safe), then the nothrow push.
  const int index = static_cast<int>(pose_relations_.size());
  auto& of_from = relations_of_[static_cast<std::size_t>(relation.from)];
  auto& of_to = relations_of_[static_cast<std::size_t>(relation.to)];
  reserveOneMore(&pose_relations_);
  reserveOneMore(&of_from);
  reserveOneMore(&of_to);
  addEdgeIfMissing(relation.from, relation.to);
  pose_relations_.push_back(stored);
  of_from.push_back(index);
  of_to.push_back(index);
}

void ViewGraph::addTriplet(const TripletMeasurement& triplet) {
  const std::string where = "ViewGraph::addTriplet(" + std::to_string(triplet.i) + ", " +
                            std::to_string(triplet.j) + ", " + std::to_string(triplet.k) + ")";
  if (!hasNode(triplet.i) || !hasNode(triplet.j) || !hasNode(triplet.k)) {
    throw InvalidArgument(where + ": unknown node id (graph has " + std::to_string(nodeCount()) + " nodes)");
  }
  if (triplet.i == triplet.j || triplet.j == triplet.k) {
    throw InvalidArgument(where + ": consecutive nodes must be distinct (only k == i is allowed)");
  }
  if (!triplet.x_j.allFinite() || !triplet.x_k.allFinite()) {
    throw InvalidArgument(where + ": position x_j or x_k is not finite");
  }
  for (double v : {triplet.x_j.x(), triplet.x_j.y(), triplet.x_k.x(), triplet.x_k.y()}) {
    const std::string bad = coordinateProblem(v);
    if (!bad.empty()) throw InvalidArgument(where + ": x_j/x_k: " + bad);
  }
  std::string why;
  if (!isSymmetricPositiveDefinite(triplet.covariance, &why)) {
    throw InvalidArgument(where + ": covariance " + why);
  }
  why = covarianceProblem(triplet.covariance);
  if (!why.empty()) throw InvalidArgument(where + ": covariance " + why);
  const bool go_and_return = triplet.k == triplet.i;
  // Reserve everything first; then the edges (each setEdge is strongly safe, and the edge i–j is the
  // same as j–k for a go-and-return triplet); then the nothrow pushes.
  const int index = static_cast<int>(triplets_.size());
  reserveOneMore(&triplets_);
  auto& of_i = triplets_of_[static_cast<std::size_t>(triplet.i)];
  auto& of_j = triplets_of_[static_cast<std::size_t>(triplet.j)];
  auto& of_k = triplets_of_[static_cast<std::size_t>(triplet.k)];
  reserveOneMore(&of_i);
  reserveOneMore(&of_j);
  reserveOneMore(&of_k);
  const bool had_ij = findEdge(triplet.i, triplet.j) != nullptr;
  addEdgeIfMissing(triplet.i, triplet.j);
  if (!go_and_return) {
    try {
      addEdgeIfMissing(triplet.j, triplet.k);
    } catch (...) {
      // Only bad_alloc can get here; undo the edge i–j if this call added it (it is the last edge).
      if (!had_ij) {
        const ViewEdge e = edges_.back();
        edges_.pop_back();
        edge_index_.erase({e.a, e.b});
        auto& adj_a = adjacency_[static_cast<std::size_t>(e.a)];
        auto& adj_b = adjacency_[static_cast<std::size_t>(e.b)];
        adj_a.erase(std::lower_bound(adj_a.begin(), adj_a.end(), e.b));
        adj_b.erase(std::lower_bound(adj_b.begin(), adj_b.end(), e.a));
      }
      throw;
    }
  }
  triplets_.push_back(triplet);
  of_i.push_back(index);
  of_j.push_back(index);
  if (!go_and_return) of_k.push_back(index);
}

void ViewGraph::addHeading(const HeadingMeasurement& heading) {
  const std::string where =
      "ViewGraph::addHeading(" + std::to_string(heading.from) + " -> " + std::to_string(heading.to) + ")";
  if (!hasNode(heading.from) || !hasNode(heading.to)) {
    throw InvalidArgument(where + ": unknown node id (graph has " + std::to_string(nodeCount()) + " nodes)");
  }
  if (heading.from == heading.to) throw InvalidArgument(where + ": heading change of a node to itself");
  if (!std::isfinite(heading.delta_rad)) throw InvalidArgument(where + ": delta_rad is not finite");
  if (!std::isfinite(heading.variance_rad2) || !(heading.variance_rad2 > 0.0)) {
    std::ostringstream s;
    s << where << ": variance_rad2 must be positive and finite, got " << heading.variance_rad2;
    throw InvalidArgument(s.str());
  }
  std::string why = angleProblem(heading.delta_rad);
  if (!why.empty()) throw InvalidArgument(where + ": delta_rad: " + why);
  why = varianceProblem(heading.variance_rad2);
  if (!why.empty()) throw InvalidArgument(where + ": variance_rad2: " + why);
  HeadingMeasurement stored = heading;
  stored.delta_rad = wrapAngle(heading.delta_rad);
  const int index = static_cast<int>(headings_.size());
  auto& of_from = headings_of_[static_cast<std::size_t>(heading.from)];
  auto& of_to = headings_of_[static_cast<std::size_t>(heading.to)];
  reserveOneMore(&headings_);
  reserveOneMore(&of_from);
  reserveOneMore(&of_to);
  headings_.push_back(stored);
  of_from.push_back(index);
  of_to.push_back(index);
}

void ViewGraph::setPose(NodeId node, const Pose2& pose) {
  requireNode(node, "setPose");
  if (!isFinitePose(pose)) {
    throw InvalidArgument("ViewGraph::setPose(node " + std::to_string(node) + "): pose " + poseText(pose) +
                          " is not finite");
  }
  nodes_[static_cast<std::size_t>(node)].pose = {pose.x, pose.y, wrapAngle(pose.theta)};
}

const ViewNode& ViewGraph::node(NodeId id) const {
  requireNode(id, "node");
  return nodes_[static_cast<std::size_t>(id)];
}

const ViewEdge* ViewGraph::findEdge(NodeId a, NodeId b) const {
  const auto found = edge_index_.find({std::min(a, b), std::max(a, b)});
  return found == edge_index_.end() ? nullptr : &edges_[static_cast<std::size_t>(found->second)];
}

std::vector<NodeId> ViewGraph::neighbours(NodeId id) const {
  requireNode(id, "neighbours");
  return adjacency_[static_cast<std::size_t>(id)];
}

std::vector<NodeId> ViewGraph::traversableNeighbours(NodeId id) const {
  requireNode(id, "traversableNeighbours");
  std::vector<NodeId> result;
  for (NodeId other : adjacency_[static_cast<std::size_t>(id)]) {
    if (findEdge(id, other)->kind == EdgeKind::kTraversable) result.push_back(other);
  }
  return result;
}

const std::vector<int>& ViewGraph::tripletsOf(NodeId id) const {
  requireNode(id, "tripletsOf");
  return triplets_of_[static_cast<std::size_t>(id)];
}

const std::vector<int>& ViewGraph::poseRelationsOf(NodeId id) const {
  requireNode(id, "poseRelationsOf");
  return relations_of_[static_cast<std::size_t>(id)];
}

const std::vector<int>& ViewGraph::headingsOf(NodeId id) const {
  requireNode(id, "headingsOf");
  return headings_of_[static_cast<std::size_t>(id)];
}

namespace {

bool samePose(const Pose2& a, const Pose2& b) { return a.x == b.x && a.y == b.y && a.theta == b.theta; }

template <typename M>
bool sameMatrix(const M& a, const M& b) {
  return (a.array() == b.array()).all();
}

}  // namespace

bool ViewGraph::operator==(const ViewGraph& other) const {
  if (nodes_.size() != other.nodes_.size() || edges_.size() != other.edges_.size() ||
      pose_relations_.size() != other.pose_relations_.size() || triplets_.size() != other.triplets_.size() ||
      headings_.size() != other.headings_.size()) {
    return false;
  }
  for (std::size_t n = 0; n < nodes_.size(); ++n) {
    const ViewNode& p = nodes_[n];
    const ViewNode& q = other.nodes_[n];
    if (p.id != q.id || p.snapshot.values != q.snapshot.values || !samePose(p.pose, q.pose) ||
        !samePose(p.odometry_pose, q.odometry_pose) ||
        !sameMatrix(p.odometry_covariance, q.odometry_covariance) ||
        p.dead_end_bearings_rad != q.dead_end_bearings_rad) {
      return false;
    }
  }
  for (std::size_t e = 0; e < edges_.size(); ++e) {
    const ViewEdge& p = edges_[e];
    const ViewEdge& q = other.edges_[e];
    if (p.a != q.a || p.b != q.b || p.kind != q.kind) return false;
  }
  for (std::size_t r = 0; r < pose_relations_.size(); ++r) {
    const PoseRelation& p = pose_relations_[r];
    const PoseRelation& q = other.pose_relations_[r];
    if (p.from != q.from || p.to != q.to || !samePose(p.delta, q.delta) ||
        !sameMatrix(p.covariance, q.covariance)) {
      return false;
    }
  }
  for (std::size_t t = 0; t < triplets_.size(); ++t) {
    const TripletMeasurement& p = triplets_[t];
    const TripletMeasurement& q = other.triplets_[t];
    if (p.i != q.i || p.j != q.j || p.k != q.k || !sameMatrix(p.x_j, q.x_j) || !sameMatrix(p.x_k, q.x_k) ||
        !sameMatrix(p.covariance, q.covariance)) {
      return false;
    }
  }
  for (std::size_t h = 0; h < headings_.size(); ++h) {
    const HeadingMeasurement& p = headings_[h];
    const HeadingMeasurement& q = other.headings_[h];
    if (p.from != q.from || p.to != q.to || p.delta_rad != q.delta_rad ||
        p.variance_rad2 != q.variance_rad2) {
      return false;
    }
  }
  return true;
}

}  // namespace vgn
