// Synthetic grid view graphs with known truth (see synthetic_graph.h).
#include "view_graph_nav/graph/synthetic_graph.h"

#include <algorithm>
#include <cmath>
#include <string>

#include <Eigen/Cholesky>

#include "view_graph_nav/core/errors.h"

namespace vgn {
namespace {

Eigen::Vector2d perpendicular(const Eigen::Vector2d& v) { return {-v.y(), v.x()}; }

// Unit vector of v, or x when v is (numerically) zero.
Eigen::Vector2d unitOr(const Eigen::Vector2d& v) {
  const double n = v.norm();
  return n > 1e-12 ? Eigen::Vector2d(v / n) : Eigen::Vector2d::UnitX();
}

}  // namespace

Eigen::VectorXd sampleGaussian(const Eigen::MatrixXd& covariance, Random* rng) {
  // Pivoted LDLᵀ: C = Pᵀ L D Lᵀ P, so x = Pᵀ L √D z has covariance C (D ≥ 0 for a PSD C).
  const Eigen::LDLT<Eigen::MatrixXd> ldlt(0.5 * (covariance + covariance.transpose()));
  if (ldlt.info() != Eigen::Success) throw InvalidArgument("sampleGaussian: covariance is not PSD");
  Eigen::VectorXd z(covariance.rows());
  for (Eigen::Index r = 0; r < z.size(); ++r) {
    z[r] = rng->gaussian(std::sqrt(std::max(ldlt.vectorD()[r], 0.0)));
  }
  const Eigen::VectorXd lz = ldlt.matrixL() * z;
  return ldlt.transpositionsP().transpose() * lz;
}

TripletMeasurement modelTriplet(const Pose2& pose_i, const Pose2& pose_j, const Pose2& pose_k, NodeId i,
                                NodeId j, NodeId k, const GridGraphOptions& options) {
  TripletMeasurement m;
  m.i = i;
  m.j = j;
  m.k = k;
  m.x_j = between(pose_i, pose_j).position();
  m.x_k = k == i ? Eigen::Vector2d::Zero() : Eigen::Vector2d(between(pose_i, pose_k).position());
  const Eigen::Vector2d leg1 = m.x_j, leg2 = m.x_k - m.x_j;
  const double d1 = leg1.norm(), d2 = leg2.norm();
  const Eigen::Vector2d u1 = unitOr(leg1), u2 = unitOr(leg2);
  // Independent noises (along₁, cross₁, heading₁, along₂, cross₂) and their map A onto (x_j, x_k).
  Eigen::Matrix<double, 4, 5> a = Eigen::Matrix<double, 4, 5>::Zero();
  a.block<2, 1>(0, 0) = u1;
  a.block<2, 1>(0, 1) = perpendicular(u1);
  a.block<2, 1>(2, 0) = u1;
  a.block<2, 1>(2, 1) = perpendicular(u1);
  a.block<2, 1>(2, 2) = perpendicular(leg2);  // a heading error δθ₁ at j rotates leg 2: δθ₁·J·leg2
  a.block<2, 1>(2, 3) = u2;
  a.block<2, 1>(2, 4) = perpendicular(u2);
  Eigen::Matrix<double, 5, 1> variances;
  const double sa = options.along_sigma_per_m, sc = options.cross_sigma_per_m;
  const double st2 = options.heading_sigma_per_sqrt_m * options.heading_sigma_per_sqrt_m;
  variances << sa * sa * d1 * d1, sc * sc * d1 * d1, st2 * d1, sa * sa * d2 * d2, sc * sc * d2 * d2;
  m.covariance = a * variances.asDiagonal() * a.transpose();
  m.covariance = 0.5 * (m.covariance + m.covariance.transpose()).eval();
  return m;
}

ViewGraph SyntheticViewGraph::makeGraph(const std::vector<Pose2>& initial) const {
  if (initial.size() != truth.size()) {
    throw InvalidArgument("SyntheticViewGraph::makeGraph: " + std::to_string(initial.size()) +
                          " initial poses for " + std::to_string(truth.size()) + " nodes");
  }
  ViewGraph graph;
  for (const Pose2& p : initial) graph.addNode(Snapshot{}, p);
  for (const PoseRelation& r : relations) graph.addPoseRelation(r);
  for (const TripletMeasurement& t : triplets) graph.addTriplet(t);
  for (const HeadingMeasurement& h : headings) graph.addHeading(h);
  return graph;
}

SyntheticViewGraph makeGridViewGraph(const GridGraphOptions& options) {
  if (options.rows < 2 || options.cols < 2 || !(options.spacing_m > 0.0) || !(options.jitter_m >= 0.0) ||
      !(options.along_sigma_per_m > 0.0) || !(options.cross_sigma_per_m > 0.0) ||
      !(options.heading_sigma_per_sqrt_m > 0.0) || !(options.visual_heading_variance_rad2 >= 0.0) ||
      options.jitter_m >= 0.5 * options.spacing_m) {
    throw InvalidArgument("makeGridViewGraph: need rows, cols >= 2, spacing > 0, 0 <= jitter < spacing/2 "
                          "and positive noise sigmas");
  }
  Random rng(options.seed);
  SyntheticViewGraph g;
  const int n = options.rows * options.cols;
  g.truth.reserve(static_cast<std::size_t>(n));
  for (int r = 0; r < options.rows; ++r) {
    for (int c = 0; c < options.cols; ++c) {
      const double x = c * options.spacing_m + rng.uniform(-options.jitter_m, options.jitter_m);
      const double y = r * options.spacing_m + rng.uniform(-options.jitter_m, options.jitter_m);
      g.truth.push_back({x, y, rng.uniform(-kPi, kPi)});
    }
  }
  const auto id = [&](int r, int c) { return r * options.cols + c; };
  std::vector<std::vector<NodeId>> adjacent(static_cast<std::size_t>(n));
  for (int r = 0; r < options.rows; ++r) {
    for (int c = 0; c < options.cols; ++c) {
      if (c + 1 < options.cols) g.edges.emplace_back(id(r, c), id(r, c + 1));
      if (r + 1 < options.rows) g.edges.emplace_back(id(r, c), id(r + 1, c));
    }
  }
  for (const auto& e : g.edges) {
    adjacent[static_cast<std::size_t>(e.first)].push_back(e.second);
    adjacent[static_cast<std::size_t>(e.second)].push_back(e.first);
  }
  const auto truthOf = [&](NodeId v) -> const Pose2& { return g.truth[static_cast<std::size_t>(v)]; };
  const double st2 = options.heading_sigma_per_sqrt_m * options.heading_sigma_per_sqrt_m;
  const auto addTriplet = [&](NodeId i, NodeId j, NodeId k) {
    TripletMeasurement m = modelTriplet(truthOf(i), truthOf(j), truthOf(k), i, j, k, options);
    if (options.noise) {
      const Eigen::VectorXd e = sampleGaussian(m.covariance, &rng);
      m.x_j += e.head<2>();
      m.x_k += e.tail<2>();
    }
    g.triplets.push_back(m);
  };

  for (const auto& e : g.edges) {
    const NodeId a = e.first, b = e.second;
    const Pose2 delta = between(truthOf(a), truthOf(b));
    const double d = delta.position().norm();
    // Pose relation ΔP_ab (eq. 9): along/cross-track position noise, heading variance σ_θ²·d.
    PoseRelation rel;
    rel.from = a;
    rel.to = b;
    const Eigen::Vector2d u = unitOr(delta.position());
    Eigen::Matrix2d frame;
    frame << u, perpendicular(u);
    rel.covariance.setZero();
    const Eigen::Vector2d along_cross(std::pow(options.along_sigma_per_m * d, 2),
                                      std::pow(options.cross_sigma_per_m * d, 2));
    rel.covariance.topLeftCorner<2, 2>() = frame * along_cross.asDiagonal() * frame.transpose();
    rel.covariance(2, 2) = st2 * d;
    rel.delta = delta;
    if (options.noise) {
      const Eigen::VectorXd n3 = sampleGaussian(rel.covariance, &rng);
      rel.delta = {delta.x + n3[0], delta.y + n3[1], wrapAngle(delta.theta + n3[2])};
    }
    g.relations.push_back(rel);
    // Heading change Δω_ab = φ_b − φ_a (eq. 16, notes §5).
    HeadingMeasurement h;
    h.from = a;
    h.to = b;
    h.variance_rad2 = st2 * d + options.visual_heading_variance_rad2;
    h.delta_rad = wrapAngle(truthOf(b).theta - truthOf(a).theta +
                            (options.noise ? rng.gaussian(std::sqrt(h.variance_rad2)) : 0.0));
    g.headings.push_back(h);
    // Go-and-return triplets along the edge, both ways (the paper's {i, j, i}).
    addTriplet(a, b, a);
    addTriplet(b, a, b);
  }
  // Triplets over consecutive edges i – j – k.
  for (NodeId j = 0; j < n; ++j) {
    const std::vector<NodeId>& adj = adjacent[static_cast<std::size_t>(j)];
    for (NodeId i : adj) {
      for (NodeId k : adj) {
        if (i == k || (!options.both_directions && i > k)) continue;
        addTriplet(i, j, k);
      }
    }
  }
  return g;
}

double maxPositionError(const ViewGraph& graph, const std::vector<Pose2>& truth) {
  double e = 0.0;
  for (int v = 0; v < graph.nodeCount(); ++v) {
    e = std::max(e, (graph.node(v).pose.position() - truth[static_cast<std::size_t>(v)].position()).norm());
  }
  return e;
}

double maxHeadingError(const ViewGraph& graph, const std::vector<Pose2>& truth) {
  double e = 0.0;
  for (int v = 0; v < graph.nodeCount(); ++v) {
    e = std::max(e, std::abs(wrapAngle(graph.node(v).pose.theta - truth[static_cast<std::size_t>(v)].theta)));
  }
  return e;
}

std::vector<Pose2> perturbedPoses(const std::vector<Pose2>& truth, double sigma_p, double sigma_theta,
                                  std::uint64_t seed) {
  Random rng(seed);
  std::vector<Pose2> out = truth;
  for (std::size_t v = 1; v < out.size(); ++v) {
    out[v].x += rng.gaussian(sigma_p);
    if (v > 1) out[v].y += rng.gaussian(sigma_p);
    out[v].theta = wrapAngle(out[v].theta + rng.gaussian(sigma_theta));
  }
  return out;
}

}  // namespace vgn
