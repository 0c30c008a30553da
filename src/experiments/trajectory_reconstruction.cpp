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
#include "view_graph_nav/core/validation.h"
#include "view_graph_nav/core/yaml_params.h"
#include "view_graph_nav/experiments/figures.h"
#include "view_graph_nav/experiments/spiral.h"
#include "view_graph_nav/experiments/trajectory_io.h"
#include "view_graph_nav/motion/diff_drive.h"
#include "view_graph_nav/sim/panorama_renderer.h"

namespace vgn {
namespace {

constexpr const char* kOptions = "ReconstructionOptions";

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
  // The extension's leg-length terms and heading-first start read the pose relations; the paper's
  // objective does not, so they are added only then.
  const EmbeddingOptions& embedding = record.options.embedding;
  if (embedding.leg_length_terms || embedding.initialise_from_headings) {
    for (const PoseRelation& r : relations) graph.addPoseRelation(r);
  }
  *report = solveTripletBatch(&graph, embedding);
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

VisionRelationNoise ReconstructionOptions::visionNoise() const {
  VisionRelationNoise noise;
  noise.bearing_sigma_deg = bearing_sigma_deg;
  noise.distance_sigma_fraction = distance_sigma_fraction;
  noise.rotation_sigma_deg = rotation_sigma_deg;
  noise.min_position_sigma_m = min_position_sigma_m;
  return noise;
}

void ReconstructionOptions::validate() const {
  requirePositive(kOptions, "start_radius_m", start_radius_m);
  requirePositive(kOptions, "turn_spacing_m", turn_spacing_m);
  requirePositive(kOptions, "max_radius_m", max_radius_m);
  if (!(max_radius_m > start_radius_m)) {
    throwExpected(kOptions, "max_radius_m", "more than start_radius_m (" + formatNumber(start_radius_m) + ")",
                  formatNumber(max_radius_m));
  }
  requirePositive(kOptions, "speed_m_per_s", speed_m_per_s);
  requirePositive(kOptions, "lookahead_m", lookahead_m);
  requirePositive(kOptions, "control_rate_hz", control_rate_hz);
  requirePositive(kOptions, "node_spacing_m", node_spacing_m);
  requirePositive(kOptions, "max_duration_s", max_duration_s);
  simulation.validate();
  integrator.validate();
  requireNonNegative(kOptions, "odometry_noise_fraction", odometry_noise_fraction);
  warping.validate();
  requirePositive(kOptions, "max_link_distance_m", max_link_distance_m);
  requirePositive(kOptions, "landmark_radius_m", landmark_radius_m);
  requirePositive(kOptions, "bearing_sigma_deg", bearing_sigma_deg);
  requirePositive(kOptions, "distance_sigma_fraction", distance_sigma_fraction);
  requirePositive(kOptions, "rotation_sigma_deg", rotation_sigma_deg);
  requirePositive(kOptions, "min_position_sigma_m", min_position_sigma_m);
  requirePositive(kOptions, "min_lambda", min_lambda);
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

void parseReconstructionOptions(const YamlReader& r, ReconstructionOptions* options) {
  ReconstructionOptions& e = *options;
  e.start_radius_m = r.positiveDouble("start_radius_m", e.start_radius_m);
  e.turn_spacing_m = r.positiveDouble("turn_spacing_m", e.turn_spacing_m);
  e.max_radius_m = r.positiveDouble("max_radius_m", e.max_radius_m);
  e.node_spacing_m = r.positiveDouble("node_spacing_m", e.node_spacing_m);
  e.odometry_noise_fraction = r.nonNegativeDouble("odometry_noise_fraction", e.odometry_noise_fraction);
  e.landmark_radius_m = r.positiveDouble("landmark_radius_m", e.landmark_radius_m);
  e.max_link_distance_m = r.positiveDouble("max_link_distance_m", e.max_link_distance_m);
  if (r.has("motion_model")) parseMotionModelSection(r.child("motion_model"), &e.integrator);
  rethrowAsConfigError(r.source(), [&] { e.validate(); });
}

}  // namespace vgn
