// The metric embedding of a view graph (paper §3, notes §3–4): three solvers on the same measurements.
//   1. local relaxation (eq. 19, graph/relaxation.h): small problems around the node with a new measurement;
//   2. the full batch of eqs 10 (positions from triplet dot/cross products) and 18 (headings), in Ceres
//      with SPARSE_NORMAL_CHOLESKY (Eigen's sparse Cholesky; the relaxation's grown windows use SuiteSparse);
//   3. the standard SE(2) pose-graph objective of eq. 9 (Lu–Milios), the baseline, weighted by a correct
//      square root of the information matrix.
// Gauge: P_0 = (0, 0, 0) and y_1 = 0 for the triplet objective (positions are invariant to translation
// and rotation; the extension's far_node_rotation_gauge holds the node farthest from x_0 on its line
// instead), φ_0 = 0 for the heading objective, P_0 fixed for the SE(2) objective.
#pragma once

#include <string>

#include "view_graph_nav/graph/view_graph.h"

namespace vgn {

struct EmbeddingOptions {
  double dot_variance_floor = 1e-10;      // σ²_s floor [m⁴]
  double cross_variance_floor = 1e-10;    // σ²_d floor [m⁴]
  double heading_variance_floor = 1e-8;   // σ²_Δω floor [rad²]
  // Add the second-order term 2 tr((A C)²) to σ²_s and σ²_d, which makes them the exact variances of
  // the quadratic forms s = zᵀA_s z, d = zᵀA_d z for Gaussian z = (x_j, x_k). The first-order variance
  // (eqs 12/14) vanishes for a short leg (|x_j| → 0 or |x_k − x_j| → 0), giving such triplets a weight
  // set only by the floor; the exact variance does not.
  bool second_order_variance = false;
  // Floor σ²_s and σ²_d at the exact variance of the quadratic form (4μᵀACAμ + 2 tr((AC)²), computed
  // once from the measured vectors and their covariance) instead of only the constant floors above.
  // The first-order variance never exceeds it, so with the floor every triplet is weighted by its exact
  // variance; a short leg (or a zero-length loop closure) no longer gets a weight of ~1/floor.
  bool measurement_variance_floor = false;
  // Extension of the paper (not in eq. 10): one leg-length residual per pose relation,
  // |x_to − x_from|² against |t|² of its measurement, variance 4tᵀΣt + 2 tr(Σ²) (Σ the translation
  // covariance). A dot and a cross product of consecutive legs fix only |a||b| and the angle, so
  // without it stretching legs alternately by α and 1/α along a chain costs almost nothing.
  bool leg_length_terms = false;
  // Before the position solve: headings by linear least squares on unwrapped edge angles (then
  // Gauss–Newton on eq. 18), positions by weighted linear least squares from the pose relations
  // rotated by their start heading (graph/embedding_init.h). Without it the solve starts at the
  // graph's current poses.
  bool initialise_from_headings = false;
  // The rotation gauge of the position solve. False: y_1 held (the paper's y_1 = 0), which fixes the
  // rotation through the lever |x_1 − x_0| — on intel 0.14 m, leaving a near-free rotation of the whole
  // map (smallest Gauss–Newton eigenvalue 2e-9 against a median diagonal of 1.1e3). True: the node
  // farthest from x_0 at the start may move only along its line through x_0 (the same optimum up to a
  // rotation about x_0, fixed through the longest lever the graph has).
  bool far_node_rotation_gauge = false;
  int max_iterations = 200;
  double function_tolerance = 1e-12;
  double gradient_tolerance = 1e-12;
  double parameter_tolerance = 1e-12;
  int threads = 1;
};

// Graphs imported from SE(2) pose graphs (vgn optimize on g2o/TORO files, the pose-graph benchmarks)
// are solved by every method to |Δcost| ≤ 1e-9·cost (Ceres' function tolerance) instead of the default
// 1e-12. At 1e-12 the triplet batch's last four steps on intel change its cost by < 2e-8 of itself
// and the SE(2) baseline's last one by 6e-11; stopping at 1e-9 moves the solutions by 0.25 mm RMS
// (triplet batch) and 0.29 mm (SE(2)) on intel, 0.54 and 0.13 mm on manhattan.
EmbeddingOptions poseGraphSe2Options();
// The options for graphs imported from SE(2) pose graphs: poseGraphSe2Options() with the paper's
// objective plus leg-length terms, the measurement variance floor and the heading-first start.
EmbeddingOptions poseGraphEmbeddingOptions();

struct SolveReport {
  bool converged = false;
  bool usable = true;         // every solve returned a usable solution (Ceres IsSolutionUsable)
  int iterations = 0;
  double initial_cost = 0.0;  // ½ Σ r² as Ceres reports it
  double final_cost = 0.0;
  double time_s = 0.0;
  std::string message;
};

// The observed dot and cross products of a triplet and their first-order variances (notes §3, with
// the cross-covariance between j and k), floored.
struct TripletObservables {
  double dot = 0.0;        // s^m = a·b, a = x_i − x_j = −x_j, b = x_k − x_j
  double cross = 0.0;      // d^m = det(a, b)
  double dot_variance = 0.0;
  double cross_variance = 0.0;
};
TripletObservables tripletObservables(const TripletMeasurement& m, const EmbeddingOptions& options = {});

// Q_p of eq. 10 (plus the leg-length terms when options.leg_length_terms) and Q_r of eq. 18 (weighted by 1/σ², notes §3) at the graph's current poses.
double positionObjective(const ViewGraph& graph, const EmbeddingOptions& options = {});
double headingObjective(const ViewGraph& graph, const EmbeddingOptions& options = {});

// Batch solve of eqs 10 and 18, starting from the graph's current poses; writes the result back.
SolveReport solveTripletBatch(ViewGraph* graph, const EmbeddingOptions& options = {});
// Batch solve of eq. 9 over the graph's pose relations (g2o's error convention
// toVector(Z⁻¹(X_i⁻¹ X_j)), information = covariance⁻¹); writes the result back.
SolveReport solveSe2Batch(ViewGraph* graph, const EmbeddingOptions& options = {});

}  // namespace vgn
