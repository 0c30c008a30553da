#include "view_graph_nav/graph/measurements.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <string>

#include "view_graph_nav/core/errors.h"
#include "view_graph_nav/core/validation.h"

namespace vgn {
namespace {

// A pose relation's delta seen from node `from_node`: the relation itself or its inverse.
Pose2 relationFrom(const PoseRelation& r, const Eigen::Vector3d& v, NodeId from_node) {
  const Pose2 delta = Pose2::fromVector(v);
  return r.from == from_node ? delta : inverse(delta);
}

// The 4×6 Jacobian of tripletPositions with respect to (v_ij, v_jk), by central differences.
Eigen::Matrix<double, 4, 6> tripletJacobian(const PoseRelation& r_ij, const PoseRelation& r_jk, NodeId i, NodeId j) {
  Eigen::Matrix<double, 4, 6> J;
  const double h = 1e-6;
  const Eigen::Vector3d v1 = r_ij.delta.vector();
  const Eigen::Vector3d v2 = r_jk.delta.vector();
  for (int c = 0; c < 6; ++c) {
    Eigen::Vector3d p1 = v1, m1 = v1, p2 = v2, m2 = v2;
    if (c < 3) {
      p1[c] += h;
      m1[c] -= h;
    } else {
      p2[c - 3] += h;
      m2[c - 3] -= h;
    }
    J.col(c) = (tripletPositions(r_ij, p1, r_jk, p2, i, j) - tripletPositions(r_ij, m1, r_jk, m2, i, j)) / (2.0 * h);
  }
  return J;
}

}  // namespace

Eigen::Vector4d tripletPositions(const PoseRelation& r_ij, const Eigen::Vector3d& v_ij, const PoseRelation& r_jk,
                                 const Eigen::Vector3d& v_jk, NodeId i, NodeId j) {
  const Pose2 t_ij = relationFrom(r_ij, v_ij, i);
  const Pose2 t_jk = relationFrom(r_jk, v_jk, j);
  const Pose2 t_ik = compose(t_ij, t_jk);
  return {t_ij.x, t_ij.y, t_ik.x, t_ik.y};
}

Eigen::Matrix4d propagateTripletCovariance(const PoseRelation& r_ij, const Eigen::Matrix3d& c_ij,
                                           const PoseRelation& r_jk, const Eigen::Matrix3d& c_jk, NodeId i, NodeId j) {
  const Eigen::Matrix<double, 4, 6> J = tripletJacobian(r_ij, r_jk, i, j);
  Eigen::Matrix<double, 6, 6> C = Eigen::Matrix<double, 6, 6>::Zero();
  C.topLeftCorner<3, 3>() = c_ij;
  C.bottomRightCorner<3, 3>() = c_jk;
  Eigen::Matrix4d out = J * C * J.transpose();
  return 0.5 * (out + out.transpose());
}

PoseRelation legRelation(const OdometryLeg& leg) {
  PoseRelation r;
  r.from = leg.from;
  r.to = leg.to;
  r.delta = leg.delta;
  r.covariance = leg.covariance;
  return r;
}

OdometryLeg noisyLeg(NodeId from, NodeId to, const Pose2& raw, const Eigen::Matrix3d& raw_covariance,
                     double noise_fraction, Random& rng) {
  OdometryLeg leg;
  leg.from = from;
  leg.to = to;
  const double d = raw.position().norm();
  const Eigen::Vector3d sigma(noise_fraction * d, noise_fraction * d, noise_fraction * std::abs(raw.theta));
  leg.noise_covariance = sigma.cwiseAbs2().asDiagonal();
  leg.delta = {raw.x + rng.gaussian(sigma.x()), raw.y + rng.gaussian(sigma.y()),
               wrapAngle(raw.theta + rng.gaussian(sigma.z()))};
  leg.covariance = raw_covariance + leg.noise_covariance + 1e-10 * Eigen::Matrix3d::Identity();
  leg.covariance = 0.5 * (leg.covariance + leg.covariance.transpose());
  return leg;
}

TripletMeasurement tripletFromLegs(const OdometryLeg& first, const OdometryLeg& second) {
  if (first.to != second.from) throw InvalidArgument("tripletFromLegs: the legs do not share a node");
  const PoseRelation r1 = legRelation(first), r2 = legRelation(second);
  TripletMeasurement t;
  t.i = first.from;
  t.j = first.to;
  t.k = second.to;
  const Eigen::Vector4d x = tripletPositions(r1, r1.delta.vector(), r2, r2.delta.vector(), t.i, t.j);
  t.x_j = x.head<2>();
  t.x_k = x.tail<2>();
  const Eigen::Matrix4d c =
      propagateTripletCovariance(r1, first.covariance, r2, second.covariance, t.i, t.j) +
      1e-10 * Eigen::Matrix4d::Identity();
  t.covariance = 0.5 * (c + c.transpose());
  return t;
}

// Eq. 20a.
double landmarkRadiusFromOdometry(double odometry_distance_m, double lambda) {
  if (!(odometry_distance_m >= 0.0) || !std::isfinite(odometry_distance_m) || !(lambda > 0.0) ||
      !std::isfinite(lambda)) {
    throw InvalidArgument("landmarkRadiusFromOdometry: expected d_odo >= 0 and lambda > 0, got d = " +
                          formatSignificant(odometry_distance_m, 4) + ", lambda = " + formatSignificant(lambda, 4));
  }
  return odometry_distance_m / lambda;
}

// Eq. 20b as corrected in notes §5: the mean of R_e over the odometry edges incident to a or b, not ab.
std::optional<double> linkLandmarkRadius(const std::vector<ScaledEdge>& edges, NodeId a, NodeId b,
                                         double min_lambda) {
  double sum = 0.0;
  int count = 0;
  for (const ScaledEdge& e : edges) {
    const bool is_ab = (e.a == a && e.b == b) || (e.a == b && e.b == a);
    const bool incident = e.a == a || e.b == a || e.a == b || e.b == b;
    if (is_ab || !incident || !(e.lambda >= min_lambda)) continue;
    sum += landmarkRadiusFromOdometry(e.odometry_distance_m, e.lambda);
    ++count;
  }
  if (count == 0) return std::nullopt;
  return sum / count;
}

PoseRelation visionRelation(const VisionMeasurement& m, double landmark_radius_m, const VisionRelationNoise& noise,
                            double reference_distance_m) {
  if (!(landmark_radius_m > 0.0) || !std::isfinite(landmark_radius_m)) {
    throw InvalidArgument("visionRelation: landmark radius must be positive, got " + formatSignificant(landmark_radius_m, 4) +
                          " for link (" + std::to_string(m.a) + ", " + std::to_string(m.b) + ")");
  }
  const double d = m.lambda * landmark_radius_m;  // d^h = λR
  PoseRelation r;
  r.from = m.a;
  r.to = m.b;
  r.delta = {d * std::cos(m.alpha_rad), d * std::sin(m.alpha_rad), wrapAngle(m.psi_rad)};
  const double d_sigma = reference_distance_m > 0.0 ? reference_distance_m : d;
  const double sigma_along = std::max(noise.distance_sigma_fraction * d_sigma, noise.min_position_sigma_m);
  const double sigma_across = std::max(d_sigma * degToRad(noise.bearing_sigma_deg), noise.min_position_sigma_m);
  const Eigen::Matrix2d rot = rotation(m.alpha_rad);
  const Eigen::Matrix2d polar = Eigen::Vector2d(sigma_along * sigma_along, sigma_across * sigma_across).asDiagonal();
  r.covariance = Eigen::Matrix3d::Zero();
  r.covariance.topLeftCorner<2, 2>() = rot * polar * rot.transpose();
  r.covariance(2, 2) = std::pow(degToRad(noise.rotation_sigma_deg), 2);
  r.covariance = 0.5 * (r.covariance + r.covariance.transpose());
  return r;
}

std::vector<TripletMeasurement> tripletsFromRelations(const std::vector<PoseRelation>& relations,
                                                      const std::function<bool(NodeId, NodeId, NodeId)>& skip) {
  std::map<NodeId, std::vector<int>> incident;
  for (int r = 0; r < static_cast<int>(relations.size()); ++r) {
    incident[relations[r].from].push_back(r);
    incident[relations[r].to].push_back(r);
  }
  std::vector<TripletMeasurement> out;
  for (const auto& [j, list] : incident) {
    for (std::size_t p = 0; p < list.size(); ++p) {
      for (std::size_t q = 0; q < list.size(); ++q) {
        if (p == q) continue;
        const PoseRelation& r1 = relations[list[p]];
        const PoseRelation& r2 = relations[list[q]];
        const NodeId i = r1.from == j ? r1.to : r1.from;
        const NodeId k = r2.from == j ? r2.to : r2.from;
        if (!(i < k)) continue;
        if (skip && skip(i, j, k)) continue;
        TripletMeasurement t;
        t.i = i;
        t.j = j;
        t.k = k;
        const Eigen::Vector4d x = tripletPositions(r1, r1.delta.vector(), r2, r2.delta.vector(), i, j);
        t.x_j = x.head<2>();
        t.x_k = x.tail<2>();
        t.covariance = propagateTripletCovariance(r1, r1.covariance, r2, r2.covariance, i, j);
        out.push_back(t);
      }
    }
  }
  return out;
}

}  // namespace vgn
