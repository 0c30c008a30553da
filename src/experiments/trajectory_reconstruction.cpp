#include "view_graph_nav/experiments/trajectory_reconstruction.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <sstream>

#include <opencv2/imgproc.hpp>
#include <yaml-cpp/yaml.h>

#include "view_graph_nav/core/atomic_file.h"
#include "view_graph_nav/core/errors.h"
#include "view_graph_nav/core/random.h"
#include "view_graph_nav/core/yaml_params.h"
#include "view_graph_nav/experiments/figures.h"
#include "view_graph_nav/experiments/spiral.h"
#include "view_graph_nav/experiments/trajectory_io.h"
#include "view_graph_nav/motion/diff_drive.h"
#include "view_graph_nav/sim/panorama_renderer.h"

namespace vgn {
namespace {

void requirePositive(double value, const char* field) {
  if (!(value > 0.0) || !std::isfinite(value)) {
    throw InvalidArgument(std::string("ReconstructionOptions: ") + field + " must be positive and finite");
  }
}

void requireNonNegative(double value, const char* field) {
  if (!(value >= 0.0) || !std::isfinite(value)) {
    throw InvalidArgument(std::string("ReconstructionOptions: ") + field + " must be non-negative and finite");
  }
}

std::string num(double v, int precision = 4) {
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "%.*g", precision, v);
  return buffer;
}

// A pose relation's delta seen from node `from_node`: the relation itself or its inverse.
Pose2 relationFrom(const PoseRelation& r, const Eigen::Vector3d& v, NodeId from_node) {
  const Pose2 delta = Pose2::fromVector(v);
  return r.from == from_node ? delta : inverse(delta);
}

// Positions of j and k in i's frame from the relation joining i and j and the one joining j and k.
Eigen::Vector4d tripletPositions(const PoseRelation& r_ij, const Eigen::Vector3d& v_ij, const PoseRelation& r_jk,
                                 const Eigen::Vector3d& v_jk, NodeId i, NodeId j) {
  const Pose2 t_ij = relationFrom(r_ij, v_ij, i);
  const Pose2 t_jk = relationFrom(r_jk, v_jk, j);
  const Pose2 t_ik = compose(t_ij, t_jk);
  return {t_ij.x, t_ij.y, t_ik.x, t_ik.y};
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

Eigen::Matrix4d propagateTripletCovariance(const PoseRelation& r_ij, const Eigen::Matrix3d& c_ij,
                                           const PoseRelation& r_jk, const Eigen::Matrix3d& c_jk, NodeId i, NodeId j) {
  const Eigen::Matrix<double, 4, 6> J = tripletJacobian(r_ij, r_jk, i, j);
  Eigen::Matrix<double, 6, 6> C = Eigen::Matrix<double, 6, 6>::Zero();
  C.topLeftCorner<3, 3>() = c_ij;
  C.bottomRightCorner<3, 3>() = c_jk;
  Eigen::Matrix4d out = J * C * J.transpose();
  return 0.5 * (out + out.transpose());
}

long stepsPer(double rate_hz, double step_s) {
  return std::max(1L, std::lround(1.0 / (rate_hz * step_s)));
}

// Unwrapped polar angle of each position around `centre` (consecutive differences wrapped).
std::vector<double> unwrappedPolarAngles(const std::vector<ReconstructionNode>& nodes, const Eigen::Vector2d& centre) {
  std::vector<double> phi;
  double previous = 0.0;
  for (const ReconstructionNode& n : nodes) {
    const Eigen::Vector2d d = n.true_pose.position() - centre;
    const double raw = d.norm() > 1e-9 ? std::atan2(d.y(), d.x()) : 0.0;
    if (phi.empty()) {
      phi.push_back(raw);
    } else {
      phi.push_back(phi.back() + wrapAngle(raw - previous));
    }
    previous = raw;
  }
  return phi;
}

PoseRelation legRelation(const OdometryLeg& leg) {
  PoseRelation r;
  r.from = leg.from;
  r.to = leg.to;
  r.delta = leg.delta;
  r.covariance = leg.covariance;
  return r;
}

std::vector<HeadingMeasurement> headingsFromRelations(const std::vector<PoseRelation>& relations) {
  std::vector<HeadingMeasurement> out;
  for (const PoseRelation& r : relations) {
    HeadingMeasurement h;
    h.from = r.from;
    h.to = r.to;
    h.delta_rad = r.delta.theta;
    h.variance_rad2 = r.covariance(2, 2);
    out.push_back(h);
  }
  return out;
}

void requireRecord(const ReconstructionRecord& record) {
  const int n = static_cast<int>(record.nodes.size());
  if (n < 3) throw InvalidArgument("reconstruct: the record has " + std::to_string(n) + " nodes, need at least 3");
  if (static_cast<int>(record.odometry.size()) != n - 1 ||
      static_cast<int>(record.consecutive_vision.size()) != n - 1) {
    throw InvalidArgument("reconstruct: the record needs n-1 odometry legs and consecutive vision measurements");
  }
  for (int i = 0; i + 1 < n; ++i) {
    if (record.odometry[i].from != i || record.odometry[i].to != i + 1 || record.consecutive_vision[i].a != i ||
        record.consecutive_vision[i].b != i + 1) {
      throw InvalidArgument("reconstruct: consecutive relation " + std::to_string(i) + " does not join " +
                            std::to_string(i) + " and " + std::to_string(i + 1));
    }
  }
  for (const VisionMeasurement& m : record.links) {
    if (m.a < 0 || m.b < 0 || m.a >= n || m.b >= n || m.a == m.b) {
      throw InvalidArgument("reconstruct: link (" + std::to_string(m.a) + ", " + std::to_string(m.b) +
                            ") names an unknown node");
    }
  }
}

// The position objective (eq. 10) is invariant to rotation, its gauge (x_0 and y_1 held) is not the heading
// gauge (φ_0 held, eq. 18): rotate the positions about node 0 by the angle that best agrees with the measured
// relation directions in the frame of the solved headings, δ = arg Σ |Δx| exp(i(φ_from + ∠Δx − ∠(x_to − x_from))).
void alignPositionGauge(const std::vector<PoseRelation>& relations, std::vector<Pose2>* poses) {
  double c = 0.0, s = 0.0;
  for (const PoseRelation& r : relations) {
    const Eigen::Vector2d t = r.delta.position();
    const Eigen::Vector2d e = (*poses)[r.to].position() - (*poses)[r.from].position();
    if (t.norm() < 1e-9 || e.norm() < 1e-9) continue;
    const double diff = wrapAngle((*poses)[r.from].theta + std::atan2(t.y(), t.x()) - std::atan2(e.y(), e.x()));
    c += t.norm() * std::cos(diff);
    s += t.norm() * std::sin(diff);
  }
  if (std::hypot(c, s) < 1e-12) return;
  const Eigen::Matrix2d rot = rotation(std::atan2(s, c));
  const Eigen::Vector2d origin = (*poses)[0].position();
  for (Pose2& p : *poses) {
    const Eigen::Vector2d q = origin + rot * (p.position() - origin);
    p.x = q.x();
    p.y = q.y();
  }
}

// Mean of λ·R over vision measurements (−1 when there are none or it is 0: no reference).
double meanDistance(const std::vector<VisionMeasurement>& measurements, const std::vector<double>& radii) {
  double sum = 0.0;
  for (std::size_t i = 0; i < measurements.size(); ++i) sum += measurements[i].lambda * radii[i];
  return measurements.empty() || !(sum > 0.0) ? -1.0 : sum / static_cast<double>(measurements.size());
}

// Builds a view graph at the initial poses, adds the measurements, solves eqs 10 and 18.
std::vector<Pose2> solveOptimised(const ReconstructionRecord& record, const std::vector<Pose2>& initial,
                                  const std::vector<TripletMeasurement>& triplets,
                                  const std::vector<HeadingMeasurement>& headings,
                                  const std::vector<PoseRelation>& relations, SolveReport* report) {
  ViewGraph graph;
  for (std::size_t i = 0; i < record.nodes.size(); ++i) {
    graph.addNode(Snapshot{}, initial[i], record.nodes[i].odometry_pose);
  }
  for (const TripletMeasurement& t : triplets) graph.addTriplet(t);
  for (const HeadingMeasurement& h : headings) graph.addHeading(h);
  *report = solveTripletBatch(&graph, record.options.embedding);
  std::vector<Pose2> out;
  for (const ViewNode& node : graph.nodes()) out.push_back(node.pose);
  alignPositionGauge(relations, &out);
  return out;
}

}  // namespace

PathIntegratorOptions ReconstructionOptions::defaultIntegrator() {
  // config/odometry.yaml: the motion model matched to the simulated encoders.
  PathIntegratorOptions o;
  o.model.alpha1 = 5.4e-4;
  o.model.alpha2 = 0.0712;
  o.model.alpha3 = 1.0e-4;
  o.model.alpha4 = 3.8e-7;
  o.segment_length_m = 0.05;
  o.segment_angle_rad = degToRad(20.0);
  return o;
}

WarpingOptions ReconstructionOptions::defaultWarping() {
  WarpingOptions o;
  o.rho_max = 0.5;
  o.rho_steps = 26;  // ρ step 0.02
  return o;
}

void ReconstructionOptions::validate() const {
  requirePositive(start_radius_m, "start_radius_m");
  requirePositive(turn_spacing_m, "turn_spacing_m");
  requirePositive(max_radius_m, "max_radius_m");
  if (!(max_radius_m > start_radius_m)) {
    throw InvalidArgument("ReconstructionOptions: max_radius_m must exceed start_radius_m");
  }
  requirePositive(speed_m_per_s, "speed_m_per_s");
  requirePositive(lookahead_m, "lookahead_m");
  requirePositive(control_rate_hz, "control_rate_hz");
  requirePositive(node_spacing_m, "node_spacing_m");
  requirePositive(max_duration_s, "max_duration_s");
  simulation.validate();
  integrator.validate();
  requireNonNegative(odometry_noise_fraction, "odometry_noise_fraction");
  warping.validate();
  requirePositive(max_link_distance_m, "max_link_distance_m");
  requirePositive(landmark_radius_m, "landmark_radius_m");
  requirePositive(bearing_sigma_deg, "bearing_sigma_deg");
  requirePositive(distance_sigma_fraction, "distance_sigma_fraction");
  requirePositive(rotation_sigma_deg, "rotation_sigma_deg");
  requirePositive(min_position_sigma_m, "min_position_sigma_m");
  requirePositive(min_lambda, "min_lambda");
}

ReconstructionRecord recordSpiral(const Arena& arena, const RobotDescription& robot,
                                  const ReconstructionOptions& options, std::uint64_t seed) {
  options.validate();
  Random rng(seed);
  SimulationOptions sim_options = options.simulation;
  sim_options.seed = rng.childSeed();
  Random image_noise(rng.childSeed());
  Random odometry_noise(rng.childSeed());

  ReconstructionRecord record;
  record.arena = arena;
  record.options = options;
  record.seed = seed;

  Simulation sim(arena, robot, sim_options);
  const PanoramaRenderer renderer(arena, robot.camera);
  record.world_from_odom = sim.pose();

  // The spiral around the start pose, in the odometry frame (whose origin is the start pose).
  const SpiralPath spiral(options.start_radius_m, options.turn_spacing_m, options.max_radius_m);
  std::vector<Eigen::Vector2d> path{Eigen::Vector2d::Zero()};
  path.insert(path.end(), spiral.points().begin(), spiral.points().end());
  PurePursuit pursuit(path, options.lookahead_m, options.speed_m_per_s);

  PathIntegrator odometry(options.integrator);     // global odometry
  PathIntegrator from_previous(options.integrator);  // reset at the last node j
  PathIntegrator from_second(options.integrator);    // reset at node j−1, marked at j
  bool has_second = false;
  Eigen::Matrix3d covariance_at_mark = Eigen::Matrix3d::Zero();

  const double f = options.odometry_noise_fraction;
  auto addNode = [&]() {
    ReconstructionNode node;
    node.t_s = sim.time_s();
    node.path_m = odometry.distanceTravelled_m();
    node.true_pose = sim.pose();
    node.odometry_pose = odometry.pose();
    node.snapshot = renderer.render(node.true_pose, options.image_noise ? &image_noise : nullptr);
    const NodeId j = static_cast<NodeId>(record.nodes.size());
    record.nodes.push_back(node);
    if (j == 0) return;

    // The leg j−1 → j with the paper's extra noise (footnote 6).
    const OdometryLeg leg = noisyLeg(j - 1, j, from_previous.pose(), from_previous.covariance(), f, odometry_noise);
    record.odometry.push_back(leg);

    if (has_second) {
      // Triplet (j−2, j−1, j) from the integrator reset at j−2: Cov(P_{j−1}, P_j) = C_{j−1} Φᵀ.
      const Eigen::Matrix3d c_k = from_second.covariance();
      const Eigen::Matrix3d cross = covariance_at_mark * from_second.transitionSinceMark().transpose();
      Eigen::Matrix4d joint;
      joint.topLeftCorner<2, 2>() = covariance_at_mark.topLeftCorner<2, 2>();
      joint.topRightCorner<2, 2>() = cross.topLeftCorner<2, 2>();
      joint.bottomLeftCorner<2, 2>() = cross.topLeftCorner<2, 2>().transpose();
      joint.bottomRightCorner<2, 2>() = c_k.topLeftCorner<2, 2>();
      const OdometryLeg& first = record.odometry[record.odometry.size() - 2];
      const PoseRelation r1 = legRelation(first), r2 = legRelation(leg);
      joint += propagateTripletCovariance(r1, first.noise_covariance, r2, leg.noise_covariance, j - 2, j - 1);
      joint += 1e-10 * Eigen::Matrix4d::Identity();
      TripletMeasurement t;
      t.i = j - 2;
      t.j = j - 1;
      t.k = j;
      const Eigen::Vector4d x = tripletPositions(r1, r1.delta.vector(), r2, r2.delta.vector(), j - 2, j - 1);
      t.x_j = x.head<2>();
      t.x_k = x.tail<2>();
      t.covariance = 0.5 * (joint + joint.transpose());
      record.odometry_triplets.push_back(t);
    }
    from_second = from_previous;
    from_second.mark();
    covariance_at_mark = from_second.covariance();
    has_second = true;
    from_previous.reset();
  };

  const double step_s = sim_options.step_s;
  const long control_every = stepsPer(options.control_rate_hz, step_s);
  const long encoder_every = stepsPer(sim_options.encoder_rate_hz, step_s);
  (void)encoder_every;
  const long max_steps = std::lround(options.max_duration_s / step_s);
  addNode();
  double next_node_m = options.node_spacing_m;
  SimulationStep out;
  Pose2 previous_true = sim.pose();
  while (!pursuit.done() && sim.steps() < max_steps) {
    if (sim.steps() % control_every == 0) {
      const Twist2 command = pursuit.command(odometry.pose());
      sim.setCommand(command.v_m_per_s, command.omega_rad_per_s);
    }
    sim.step(&out);
    record.true_path_m += (sim.pose().position() - previous_true.position()).norm();
    previous_true = sim.pose();
    if (out.encoders_due) {
      const BodyIncrement inc = bodyIncrementFromWheels(out.ticks.left / robot.drive.ticks_per_m,
                                                        out.ticks.right / robot.drive.ticks_per_m,
                                                        robot.drive.wheel_base_m);
      odometry.addIncrement(inc);
      from_previous.addIncrement(inc);
      if (has_second) from_second.addIncrement(inc);
      if (odometry.distanceTravelled_m() >= next_node_m) {
        addNode();
        next_node_m += options.node_spacing_m;
      }
    }
  }
  record.duration_s = sim.time_s();
  if (record.nodes.size() < 3) {
    throw InvalidArgument("recordSpiral: only " + std::to_string(record.nodes.size()) +
                          " nodes were recorded (spiral too short for node_spacing_m?)");
  }

  measureVision(&record, robot.camera.pixels);
  return record;
}

void measureVision(ReconstructionRecord* record_ptr, int pixels) {
  ReconstructionRecord& record = *record_ptr;
  const ReconstructionOptions& options = record.options;
  record.consecutive_vision.clear();
  record.links.clear();
  // Vision: warping between stored snapshots, home = a, current = b.
  const ImageWarping warping(pixels, options.warping);
  auto measure = [&](NodeId a, NodeId b) {
    const HomingEstimate e = warping.estimate(record.nodes[a].snapshot, record.nodes[b].snapshot);
    VisionMeasurement m;
    m.a = a;
    m.b = b;
    m.alpha_rad = e.alpha_rad;
    m.psi_rad = e.psi_rad;
    m.lambda = e.distance_ratio;
    m.similarity = e.similarity;
    return m;
  };
  const int n = static_cast<int>(record.nodes.size());
  for (int i = 0; i + 1 < n; ++i) record.consecutive_vision.push_back(measure(i, i + 1));

  // Links (dashed lines of Fig. 6b): each node to the nearest node of the previous turn, by TRUE position
  // (offline data selection). "Previous turn": unwrapped polar angle between φ_b − 3π and φ_b − π.
  const std::vector<double> phi = unwrappedPolarAngles(record.nodes, record.world_from_odom.position());
  for (int b = 0; b < n; ++b) {
    int best = -1;
    double best_distance = std::numeric_limits<double>::infinity();
    for (int a = 0; a + 1 < b; ++a) {
      if (phi[a] > phi[b] - kPi || phi[a] < phi[b] - 3.0 * kPi) continue;
      const double dist = (record.nodes[a].true_pose.position() - record.nodes[b].true_pose.position()).norm();
      if (dist < best_distance) {
        best_distance = dist;
        best = a;
      }
    }
    if (best >= 0 && best_distance < options.max_link_distance_m) record.links.push_back(measure(best, b));
  }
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
                          num(odometry_distance_m) + ", lambda = " + num(lambda));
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

PoseRelation visionRelation(const VisionMeasurement& m, double landmark_radius_m, const ReconstructionOptions& options,
                            double reference_distance_m) {
  if (!(landmark_radius_m > 0.0) || !std::isfinite(landmark_radius_m)) {
    throw InvalidArgument("visionRelation: landmark radius must be positive, got " + num(landmark_radius_m) +
                          " for link (" + std::to_string(m.a) + ", " + std::to_string(m.b) + ")");
  }
  const double d = m.lambda * landmark_radius_m;  // d^h = λR
  PoseRelation r;
  r.from = m.a;
  r.to = m.b;
  r.delta = {d * std::cos(m.alpha_rad), d * std::sin(m.alpha_rad), wrapAngle(m.psi_rad)};
  const double d_sigma = reference_distance_m > 0.0 ? reference_distance_m : d;
  const double sigma_along = std::max(options.distance_sigma_fraction * d_sigma, options.min_position_sigma_m);
  const double sigma_across = std::max(d_sigma * degToRad(options.bearing_sigma_deg), options.min_position_sigma_m);
  const Eigen::Matrix2d rot = rotation(m.alpha_rad);
  const Eigen::Matrix2d polar = Eigen::Vector2d(sigma_along * sigma_along, sigma_across * sigma_across).asDiagonal();
  r.covariance = Eigen::Matrix3d::Zero();
  r.covariance.topLeftCorner<2, 2>() = rot * polar * rot.transpose();
  r.covariance(2, 2) = std::pow(degToRad(options.rotation_sigma_deg), 2);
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

std::vector<Pose2> chainRelations(const Pose2& start, const std::vector<PoseRelation>& relations) {
  std::vector<Pose2> out{start};
  for (std::size_t k = 0; k < relations.size(); ++k) {
    if (relations[k].from != static_cast<NodeId>(k) || relations[k].to != static_cast<NodeId>(k + 1)) {
      throw InvalidArgument("chainRelations: relation " + std::to_string(k) + " must go from " +
                            std::to_string(k) + " to " + std::to_string(k + 1));
    }
    out.push_back(compose(out.back(), relations[k].delta));
  }
  return out;
}

std::string conditionName(ReconstructionCondition condition) {
  switch (condition) {
    case ReconstructionCondition::kVisionChained:
      return "vision_chained";
    case ReconstructionCondition::kVisionOptimised:
      return "vision_optimised";
    case ReconstructionCondition::kCombinedChained:
      return "combined_chained";
    case ReconstructionCondition::kCombinedOptimised:
      return "combined_optimised";
  }
  return "unknown";
}

const std::vector<ReconstructionCondition>& allConditions() {
  static const std::vector<ReconstructionCondition> all{
      ReconstructionCondition::kVisionChained, ReconstructionCondition::kVisionOptimised,
      ReconstructionCondition::kCombinedChained, ReconstructionCondition::kCombinedOptimised};
  return all;
}

CombinedMeasurements combinedOptimisedMeasurements(const ReconstructionRecord& record) {
  requireRecord(record);
  const ReconstructionOptions& o = record.options;
  const int n = static_cast<int>(record.nodes.size());
  CombinedMeasurements out;
  std::vector<ScaledEdge> scaled;
  for (int i = 0; i + 1 < n; ++i) {
    scaled.push_back({i, i + 1, record.odometry[i].distance_m(), record.consecutive_vision[i].lambda});
    out.relations.push_back(legRelation(record.odometry[i]));
  }
  for (const VisionMeasurement& m : record.links) {
    out.link_landmark_radii_m.push_back(linkLandmarkRadius(scaled, m.a, m.b, o.min_lambda).value_or(o.landmark_radius_m));
  }
  const double reference_d =
      o.vision_sigma_from_mean_distance ? meanDistance(record.links, out.link_landmark_radii_m) : -1.0;
  for (std::size_t l = 0; l < record.links.size(); ++l) {  // d_ab = λ_ab · R_ab
    out.relations.push_back(visionRelation(record.links[l], out.link_landmark_radii_m[l], o, reference_d));
  }
  // Pure-odometry triplets (i, i+1, i+2) come from the record, with the integrator's cross-covariance.
  // Links never join consecutive nodes, so a pair of consecutive relations is a pair of odometry legs.
  out.link_triplets = tripletsFromRelations(
      out.relations, [](NodeId i, NodeId j, NodeId k) { return std::abs(i - j) == 1 && std::abs(k - j) == 1; });
  out.headings = headingsFromRelations(out.relations);
  return out;
}

ReconstructionResult reconstruct(const ReconstructionRecord& record, ReconstructionCondition condition) {
  requireRecord(record);
  const ReconstructionOptions& o = record.options;
  const int n = static_cast<int>(record.nodes.size());
  const Pose2 start = record.nodes[0].odometry_pose;

  std::vector<PoseRelation> vision_chain, odometry_chain;
  for (int i = 0; i + 1 < n; ++i) {
    vision_chain.push_back(visionRelation(record.consecutive_vision[i], o.landmark_radius_m, o));
    odometry_chain.push_back(legRelation(record.odometry[i]));
  }

  ReconstructionResult result;
  result.condition = condition;
  switch (condition) {
    case ReconstructionCondition::kVisionChained:  // a: dead reckoning with vision relations, global R
      result.estimate = chainRelations(start, vision_chain);
      break;
    case ReconstructionCondition::kCombinedChained:  // c: links do not change a chain: odometry dead reckoning
      result.estimate = chainRelations(start, odometry_chain);
      break;
    case ReconstructionCondition::kVisionOptimised: {  // b: eqs 10/18 on vision relations, global R
      std::vector<PoseRelation> relations = vision_chain;
      for (const VisionMeasurement& m : record.links) relations.push_back(visionRelation(m, o.landmark_radius_m, o));
      if (o.vision_sigma_from_mean_distance) {
        std::vector<VisionMeasurement> all = record.consecutive_vision;
        all.insert(all.end(), record.links.begin(), record.links.end());
        std::vector<double> radii(all.size(), o.landmark_radius_m);
        const double mean_d = meanDistance(all, radii);
        for (std::size_t r = 0; r < all.size(); ++r) relations[r] = visionRelation(all[r], o.landmark_radius_m, o, mean_d);
      }
      const std::vector<TripletMeasurement> triplets = tripletsFromRelations(relations);
      const std::vector<HeadingMeasurement> headings = headingsFromRelations(relations);
      result.triplets = static_cast<int>(triplets.size());
      result.headings = static_cast<int>(headings.size());
      result.estimate =
          solveOptimised(record, chainRelations(start, vision_chain), triplets, headings, relations, &result.report);
      break;
    }
    case ReconstructionCondition::kCombinedOptimised: {  // d: odometry + vision links with local R (eq. 20)
      const CombinedMeasurements m = combinedOptimisedMeasurements(record);
      result.link_landmark_radii_m = m.link_landmark_radii_m;
      std::vector<TripletMeasurement> triplets = m.link_triplets;
      triplets.insert(triplets.end(), record.odometry_triplets.begin(), record.odometry_triplets.end());
      result.triplets = static_cast<int>(triplets.size());
      result.headings = static_cast<int>(m.headings.size());
      result.estimate = solveOptimised(record, chainRelations(start, odometry_chain), triplets, m.headings,
                                       m.relations, &result.report);
      break;
    }
  }

  std::vector<Pose2> truth;
  for (const ReconstructionNode& node : record.nodes) truth.push_back(node.true_pose);
  result.rigid = poseErrors(result.estimate, truth, false);
  result.similarity = poseErrors(result.estimate, truth, true);
  result.scale = 1.0 / result.similarity.alignment.scale;
  return result;
}

std::vector<ReconstructionResult> reconstructAll(const ReconstructionRecord& record) {
  std::vector<ReconstructionResult> out;
  for (ReconstructionCondition c : allConditions()) out.push_back(reconstruct(record, c));
  return out;
}

void writeReconstructionResults(const ReconstructionRecord& record, const std::vector<ReconstructionResult>& results,
                                const std::string& folder) {
  makeDirectories(folder);
  const int n = static_cast<int>(record.nodes.size());
  std::vector<Eigen::Vector2d> truth_points;
  std::vector<StampedPose> truth_tum;
  for (const ReconstructionNode& node : record.nodes) {
    truth_points.push_back(node.true_pose.position());
    truth_tum.push_back({node.t_s, node.true_pose});
  }
  writeTum(folder + "/nodes_truth.tum", truth_tum);

  // Fig. 7: one panel per condition; estimates rigidly aligned to the truth (scale errors stay visible).
  const char* letters = "abcd";
  std::vector<cv::Mat> panels;
  std::ostringstream table;
  table << "condition,rmse_rigid_cm,rmse_similarity_cm,scale,heading_rmse_deg\n";
  YAML::Emitter y;
  y << YAML::BeginMap;
  y << YAML::Key << "experiment" << YAML::Value << "trajectory_reconstruction (paper 5.1, Fig. 7)";
  y << YAML::Key << "arena" << YAML::Value << record.arena.name;
  y << YAML::Key << "seed" << YAML::Value << record.seed;
  y << YAML::Key << "nodes" << YAML::Value << n;
  y << YAML::Key << "links" << YAML::Value << static_cast<int>(record.links.size());
  y << YAML::Key << "duration_s" << YAML::Value << record.duration_s;
  y << YAML::Key << "true_path_m" << YAML::Value << record.true_path_m;
  y << YAML::Key << "node_spacing_m" << YAML::Value << record.options.node_spacing_m;
  y << YAML::Key << "odometry_noise_fraction" << YAML::Value << record.options.odometry_noise_fraction;
  y << YAML::Key << "landmark_radius_m" << YAML::Value << record.options.landmark_radius_m;
  y << YAML::Key << "link_selection" << YAML::Value << "nearest node of the previous turn by true position";
  y << YAML::Key << "conditions" << YAML::Value << YAML::BeginMap;
  for (std::size_t r = 0; r < results.size(); ++r) {
    const ReconstructionResult& res = results[r];
    const std::string name = conditionName(res.condition);
    if (static_cast<int>(res.estimate.size()) != n) {
      throw InvalidArgument("writeReconstructionResults: condition " + name + " has " +
                            std::to_string(res.estimate.size()) + " poses for " + std::to_string(n) + " nodes");
    }
    std::vector<Eigen::Vector2d> aligned;
    std::vector<StampedPose> tum;
    for (int i = 0; i < n; ++i) {
      const Eigen::Vector2d p = res.rigid.alignment.apply(res.estimate[i].position());
      aligned.push_back(p);
      tum.push_back({record.nodes[i].t_s,
                     Pose2{p.x(), p.y(), wrapAngle(res.estimate[i].theta + res.rigid.alignment.rotation_rad)}});
    }
    writeTum(folder + "/nodes_" + name + ".tum", tum);
    const std::string letter(1, letters[static_cast<int>(res.condition)]);
    const std::string title = letter + ") " + name + ": rigid " + num(100.0 * res.rigid.position_rmse_m, 3) +
                              " cm, similarity " + num(100.0 * res.similarity.position_rmse_m, 3) + " cm, scale " +
                              num(res.scale, 3);
    FigureMarkers true_markers{truth_points, cv::Scalar(150, 150, 150), "true nodes", 4};
    FigureMarkers estimate_markers{aligned, cv::Scalar(0, 215, 255), "estimate (rigid alignment)", 3};
    FigurePolyline estimate_line{aligned, cv::Scalar(0, 160, 200), "", 1};
    panels.push_back(drawArenaFigure(record.arena, {estimate_line}, {true_markers, estimate_markers}, title, 400.0));

    table << name << "," << num(100.0 * res.rigid.position_rmse_m, 6) << ","
          << num(100.0 * res.similarity.position_rmse_m, 6) << "," << num(res.scale, 6) << ","
          << num(radToDeg(res.rigid.heading_rmse_rad), 6) << "\n";
    y << YAML::Key << name << YAML::Value << YAML::BeginMap;
    y << YAML::Key << "rmse_rigid_cm" << YAML::Value << 100.0 * res.rigid.position_rmse_m;
    y << YAML::Key << "rmse_similarity_cm" << YAML::Value << 100.0 * res.similarity.position_rmse_m;
    y << YAML::Key << "max_error_rigid_cm" << YAML::Value << 100.0 * res.rigid.max_position_error_m;
    y << YAML::Key << "scale" << YAML::Value << res.scale;
    y << YAML::Key << "heading_rmse_deg" << YAML::Value << radToDeg(res.rigid.heading_rmse_rad);
    y << YAML::Key << "triplets" << YAML::Value << res.triplets;
    y << YAML::Key << "headings" << YAML::Value << res.headings;
    if (res.condition == ReconstructionCondition::kVisionOptimised ||
        res.condition == ReconstructionCondition::kCombinedOptimised) {
      y << YAML::Key << "converged" << YAML::Value << res.report.converged;
      y << YAML::Key << "iterations" << YAML::Value << res.report.iterations;
    }
    if (!res.link_landmark_radii_m.empty()) {
      const auto [lo, hi] = std::minmax_element(res.link_landmark_radii_m.begin(), res.link_landmark_radii_m.end());
      double mean = 0.0;
      for (double v : res.link_landmark_radii_m) mean += v;
      mean /= static_cast<double>(res.link_landmark_radii_m.size());
      y << YAML::Key << "link_landmark_radius_m" << YAML::Value << YAML::Flow << YAML::BeginMap << YAML::Key
        << "mean" << YAML::Value << mean << YAML::Key << "min" << YAML::Value << *lo << YAML::Key << "max"
        << YAML::Value << *hi << YAML::EndMap;
    }
    y << YAML::EndMap;
  }
  y << YAML::EndMap << YAML::EndMap;
  writeFileAtomically(folder + "/table.csv", table.str());
  writeFileAtomically(folder + "/summary.yaml", std::string(y.c_str()) + "\n");

  if (!panels.empty()) {
    int w = 0, h = 0;
    for (const cv::Mat& p : panels) {
      w = std::max(w, p.cols);
      h = std::max(h, p.rows);
    }
    const int cols = panels.size() > 1 ? 2 : 1;
    const int rows = static_cast<int>((panels.size() + 1) / 2);
    cv::Mat figure(rows * h, cols * w, panels[0].type(), cv::Scalar(255, 255, 255));
    for (std::size_t p = 0; p < panels.size(); ++p) {
      const int r = static_cast<int>(p) / 2, c = static_cast<int>(p) % 2;
      panels[p].copyTo(figure(cv::Rect(c * w, r * h, panels[p].cols, panels[p].rows)));
    }
    writePng(folder + "/fig7.png", figure);
  }
}

void parseReconstructionOptions(const YamlReader& r, ReconstructionOptions* options) {
  ReconstructionOptions& e = *options;
  e.start_radius_m = r.positiveDouble("start_radius_m", e.start_radius_m);
  e.turn_spacing_m = r.positiveDouble("turn_spacing_m", e.turn_spacing_m);
  e.max_radius_m = r.positiveDouble("max_radius_m", e.max_radius_m);
  e.node_spacing_m = r.positiveDouble("node_spacing_m", e.node_spacing_m);
  e.odometry_noise_fraction = r.nonNegativeDouble("odometry_noise_fraction", e.odometry_noise_fraction);
  e.landmark_radius_m = r.positiveDouble("landmark_radius_m", e.landmark_radius_m);
  e.max_link_distance_m = r.positiveDouble("max_link_distance_m", e.max_link_distance_m);
  if (r.has("motion_model")) parseMotionModelKeys(r.child("motion_model"), &e.integrator);
  try {
    e.validate();
  } catch (const InvalidArgument& ex) {
    throw ConfigError(r.source() + ": " + ex.what());
  }
}

}  // namespace vgn
