// The trajectory-reconstruction experiment of the paper's §5.1 (Figs 6–7, eq. 20; notes §5 and §6):
// the robot drives a spiral outward from the arena centre, records a node (snapshot, odometry) every
// node_spacing_m of path, and the node positions are reconstructed offline from one record under four
// conditions:
//   a. vision only, chained: the warping relations between consecutive nodes, one global landmark radius R;
//   b. vision only, optimised: triplets and headings from the vision relations of (a) plus the links
//      between spiral turns, eqs 10 and 18 (solveTripletBatch);
//   c. vision and odometry, chained: vision links do not change a chain, so this is odometry dead reckoning;
//   d. vision and odometry, optimised: odometry along the spiral, vision on the links with R adapted
//      locally from odometry (eqs 20a/20b, notes §5).
// Vision links are chosen offline by TRUE node positions (each node to the nearest node of the previous
// spiral turn), as the paper's data set was: it is data selection, not part of the estimate.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "view_graph_nav/core/geometry.h"
#include "view_graph_nav/core/random.h"
#include "view_graph_nav/experiments/metrics.h"
#include "view_graph_nav/graph/embedding.h"
#include "view_graph_nav/graph/measurements.h"
#include "view_graph_nav/graph/view_graph.h"
#include "view_graph_nav/motion/path_integrator.h"
#include "view_graph_nav/sim/arena.h"
#include "view_graph_nav/robot/robot_description.h"
#include "view_graph_nav/sim/simulation.h"
#include "view_graph_nav/vision/snapshot.h"
#include "view_graph_nav/vision/warping.h"

namespace vgn {

class YamlReader;  // core/yaml_params.h

struct ReconstructionOptions {
  // The spiral (experiments/spiral.h), centred on the start pose, followed by pure pursuit on odometry.
  double start_radius_m = 0.05;
  double turn_spacing_m = 0.10;
  double max_radius_m = 0.40;
  double speed_m_per_s = 0.04;
  double lookahead_m = 0.05;
  double control_rate_hz = 20.0;
  double node_spacing_m = 0.09;    // odometry path length between nodes
  double max_duration_s = 900.0;   // sim time
  SimulationOptions simulation;    // its seed is replaced by one drawn from recordSpiral's seed
  bool image_noise = true;         // camera noise of the robot description

  // Odometry: the relative path integrator's motion model (config/odometry.yaml) and the paper's extra
  // noise (footnote 6): each recorded relation gets zero-mean Gaussian noise of standard deviation
  // fraction·d on x and y (d its length) and fraction·|Δθ| on the heading; its covariance is inflated by
  // exactly that noise.
  PathIntegratorOptions integrator = defaultIntegrator();
  double odometry_noise_fraction = 0.1;

  // Vision: the warping search (a finer ρ grid than the default, for distance ratios of 0.1–0.3).
  WarpingOptions warping = defaultWarping();
  double max_link_distance_m = 0.16;   // links to the previous turn only when closer (true distance)
  double landmark_radius_m = 0.5;      // the global R of conditions a and b
  double bearing_sigma_deg = 7.0;      // σ_β of a vision relation's direction
  double distance_sigma_fraction = 0.3;  // σ_d / d of a vision relation's distance
  double rotation_sigma_deg = 5.0;     // σ of a vision relation's rotation ψ
  double min_position_sigma_m = 0.005; // floor on the position standard deviations of a vision relation
  // true (default): σ_d and the cross-track σ scale with the mean measured distance of the condition's
  // vision relations; false: with each relation's own measured distance λR (the paper's "σ_d ≈ 30 %"
  // taken literally). Weights computed from the noisy measurement itself give a relation measured short
  // more weight than one measured long, which biases the map small (over 30 seeds the median scale of
  // condition d is 0.965 with false, 0.971 with true).
  bool vision_sigma_from_mean_distance = true;
  double min_lambda = 0.01;            // eq. 20: edges with a smaller λ do not give an R

  EmbeddingOptions embedding;

  // Throws InvalidArgument naming the field.
  void validate() const;
  // The vision-relation noise of the fields above.
  VisionRelationNoise visionNoise() const;

  static PathIntegratorOptions defaultIntegrator();
  static WarpingOptions defaultWarping();
};

// Reads the experiment keys start_radius_m, turn_spacing_m, max_radius_m, node_spacing_m,
// odometry_noise_fraction, landmark_radius_m, max_link_distance_m and the section
// motion_model: {alpha1..alpha4, segment_length_m, segment_angle_deg} (other keys there are ignored) of r
// over *options; other keys of r are the caller's. Validates; throws ConfigError "SOURCE: …".
void parseReconstructionOptions(const YamlReader& r, ReconstructionOptions* options);

struct ReconstructionNode {
  double t_s = 0.0;
  double path_m = 0.0;     // odometry path length from the start
  Pose2 true_pose;         // world frame
  Pose2 odometry_pose;     // odom frame (the start pose is its origin)
  Snapshot snapshot;       // rendered from the true pose
};

struct ReconstructionRecord {
  Arena arena;
  ReconstructionOptions options;
  std::uint64_t seed = 0;
  Pose2 world_from_odom;                      // the start pose
  std::vector<ReconstructionNode> nodes;
  std::vector<OdometryLeg> odometry;          // (i, i+1), i = 0 … n−2
  // (i, i+1, i+2) from the relative integrator reset at i: Cov(P_j, P_k) = C_j Φᵀ; built from the noisy
  // legs, covariance inflated by the added noise propagated through the composition.
  std::vector<TripletMeasurement> odometry_triplets;
  std::vector<VisionMeasurement> consecutive_vision;  // (i, i+1)
  std::vector<VisionMeasurement> links;               // (a, b), a on the previous turn, a < b
  double duration_s = 0.0;
  double true_path_m = 0.0;
};

// Records the spiral run. The same inputs give the same record. Throws InvalidArgument on invalid options
// or when fewer than 3 nodes were recorded.
ReconstructionRecord recordSpiral(const Arena& arena, const RobotDescription& robot,
                                  const ReconstructionOptions& options, std::uint64_t seed);

// The vision part of a record from its nodes' snapshots: the warping between consecutive nodes and the
// links to the previous turn (replaces record->consecutive_vision and record->links).
void measureVision(ReconstructionRecord* record, int pixels);

// visionRelation (graph/measurements.h) with the noise of the experiment's options.
inline PoseRelation visionRelation(const VisionMeasurement& m, double landmark_radius_m,
                                   const ReconstructionOptions& options, double reference_distance_m = -1.0) {
  return visionRelation(m, landmark_radius_m, options.visionNoise(), reference_distance_m);
}


// Chains relations i → i+1 from `start`; relations[k] must go from k to k+1.
std::vector<Pose2> chainRelations(const Pose2& start, const std::vector<PoseRelation>& relations);

enum class ReconstructionCondition { kVisionChained, kVisionOptimised, kCombinedChained, kCombinedOptimised };
// "vision_chained", "vision_optimised", "combined_chained", "combined_optimised".
std::string conditionName(ReconstructionCondition condition);
const std::vector<ReconstructionCondition>& allConditions();

struct ReconstructionResult {
  ReconstructionCondition condition = ReconstructionCondition::kVisionChained;
  std::vector<Pose2> estimate;  // odom frame, node 0 held at its odometry pose
  PoseErrors rigid;             // after a rigid alignment (scale errors count)
  PoseErrors similarity;        // after a similarity alignment
  double scale = 1.0;           // estimate size / true size = 1 / s of the similarity alignment
  int triplets = 0;
  int headings = 0;
  SolveReport report;           // optimised conditions only
  std::vector<double> link_landmark_radii_m;  // condition d: R_ab per link (record.links order)
};

// The measurements of condition d beyond the record's odometry triplets: the relations (odometry legs,
// then the links with d_ab = λ_ab·R_ab of eq. 20b), the triplets that involve a link, the headings of all
// relations, and R_ab per link (record.links order).
struct CombinedMeasurements {
  std::vector<PoseRelation> relations;
  std::vector<TripletMeasurement> link_triplets;
  std::vector<HeadingMeasurement> headings;
  std::vector<double> link_landmark_radii_m;
};
CombinedMeasurements combinedOptimisedMeasurements(const ReconstructionRecord& record);

// Builds and solves one condition from the record. Throws InvalidArgument on a malformed record.
ReconstructionResult reconstruct(const ReconstructionRecord& record, ReconstructionCondition condition);
std::vector<ReconstructionResult> reconstructAll(const ReconstructionRecord& record);

// Writes into `folder` (created if missing), atomically: fig7.png (four panels: true node positions grey,
// rigidly aligned estimates yellow), table.csv (condition, rmse_rigid_cm, rmse_similarity_cm, scale,
// heading_rmse_deg), summary.yaml, nodes_truth.tum and nodes_<condition>.tum (world frame, rigidly aligned
// positions).
void writeReconstructionResults(const ReconstructionRecord& record, const std::vector<ReconstructionResult>& results,
                                const std::string& folder);

}  // namespace vgn
