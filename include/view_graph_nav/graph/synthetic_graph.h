// Synthetic view graphs with known truth, for tests and benchmarks of the embedding: nodes on a jittered
// grid with random recording headings, edges to the 4 grid neighbours, and along them the measurements
// of the paper's §3 — triplets (i, j, k) over consecutive edges, go-and-return triplets {i, j, i},
// heading changes Δω and SE(2) pose relations ΔP — with covariances from a simple odometry-like model
// and noise drawn from exactly those covariances (vgn::Random, seeded).
//
// Odometry-like model for a drive i → j → k measured in i's frame: each leg of length d adds independent
// along-track noise σ_a·d, cross-track noise σ_c·d and a heading error of variance σ_θ²·d that rotates
// every later leg, so x_k inherits x_j's error (the cross-covariance C_jk of notes §3).
#pragma once

#include <cstdint>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "view_graph_nav/core/random.h"
#include "view_graph_nav/graph/view_graph.h"

namespace vgn {

struct GridGraphOptions {
  int rows = 4;
  int cols = 4;
  double spacing_m = 1.0;
  double jitter_m = 0.2;                  // uniform ± jitter of the true positions
  double along_sigma_per_m = 0.03;        // σ_a
  double cross_sigma_per_m = 0.03;        // σ_c
  double heading_sigma_per_sqrt_m = 0.03; // σ_θ [rad/√m]
  double visual_heading_variance_rad2 = 0.0;  // added to every Δω variance (e.g. (5°)²/12)
  bool noise = true;                      // false: measurements equal the truth exactly
  bool both_directions = false;           // triplets (i, j, k) and (k, j, i); else i < k only
  std::uint64_t seed = 1;
};

// A drive i → j → k (k == i: go and return) measured in i's frame: the noise-free relative positions
// and the model's 4×4 covariance of (x_j, y_j, x_k, y_k).
TripletMeasurement modelTriplet(const Pose2& pose_i, const Pose2& pose_j, const Pose2& pose_k, NodeId i,
                                NodeId j, NodeId k, const GridGraphOptions& options);

struct SyntheticViewGraph {
  std::vector<Pose2> truth;
  std::vector<std::pair<NodeId, NodeId>> edges;  // grid edges (a < b)
  std::vector<PoseRelation> relations;           // one per edge, a → b
  std::vector<TripletMeasurement> triplets;
  std::vector<HeadingMeasurement> headings;      // one per edge, a → b

  // A view graph with every node (at the given initial poses) and every measurement.
  ViewGraph makeGraph(const std::vector<Pose2>& initial) const;
};

// Throws InvalidArgument for rows or cols < 2, a non-positive spacing or negative noise parameters.
SyntheticViewGraph makeGridViewGraph(const GridGraphOptions& options);

// The largest position and heading differences between the graph's node poses and `truth` (same
// gauge), for tests and benchmarks that compare a solved embedding with its known configuration.
double maxPositionError(const ViewGraph& graph, const std::vector<Pose2>& truth);
double maxHeadingError(const ViewGraph& graph, const std::vector<Pose2>& truth);

// The truth perturbed by σ_p in position and σ_θ in heading (seeded), except the gauge: P_0 (with φ_0)
// and y_1 stay at the truth. An initial guess for solver tests.
std::vector<Pose2> perturbedPoses(const std::vector<Pose2>& truth, double sigma_p, double sigma_theta,
                                  std::uint64_t seed);

// Draws a zero-mean sample with the given covariance (symmetric positive semi-definite).
Eigen::VectorXd sampleGaussian(const Eigen::MatrixXd& covariance, Random* rng);

}  // namespace vgn
