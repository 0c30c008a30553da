// Variance-weighted recalibration of the heading at a node (the planner's `recalibration: fused`).
//
// At a successful homing trial the paper (eq. 15) sets the robot's map heading to φ_n + υ: the node's
// recording heading in the map plus the visual heading offset. υ itself is accurate (0.2–0.3° median at
// the snapshot's place, about 1° 3 cm from it, in the simulated arenas), but φ_n is only as good as the
// robot's heading was when node n was recorded: a node recorded at the end of a chain of route-learning
// legs inherits the chain's odometry drift (≈ 5°/√m of wheel travel for the simulated encoders) until a
// loop to older nodes reaches the embedding. Resetting to such a node copies its error into the robot.
//
// The fused recalibration treats φ_n + υ as a measurement of the heading with variance
// var(φ_n) + var(υ), var(φ_n) being the robot's heading variance when the node was recorded, and the
// robot's own estimate as the prior with the variance it has accumulated since its anchor (the node it
// last stood at, whose variance it inherited, plus the path integrator's heading variance since). When
// the anchor is the target node itself, the two errors are the same error and the measurement replaces
// the prior (the paper's reset).
//
// The heading network (HeadingNetwork below) tells how well the headings of the map's nodes are known
// from the heading measurements the planner has made (eq. 18 is a linear least-squares problem in the
// headings): route learning extends a chain of nodes whose headings each inherit one more leg's drift
// until a loop to an older node measures it, and the planner closes such a loop before it extends a
// node whose heading is too uncertain (ExplorationOptions::max_extension_heading_stddev_rad).
#pragma once

#include <map>
#include <memory>
#include <vector>

#include "view_graph_nav/graph/view_graph.h"

namespace vgn {

struct FusedHeading {
  double heading_rad = 0.0;    // wrapped to (−π, π]
  double variance_rad2 = 0.0;
  double gain = 1.0;           // weight of the measurement, in [0, 1]
};

// The variance-weighted mean of `prior_rad` (variance `prior_variance_rad2`) and `measured_rad`
// (variance `measured_variance_rad2`) on the circle: prior + K·wrap(measured − prior) with
// K = prior_var / (prior_var + measured_var), variance (1 − K)·prior_var. Both variances zero gives the
// measurement. Throws InvalidArgument on a non-finite angle or a negative or non-finite variance.
FusedHeading fuseHeading(double prior_rad, double prior_variance_rad2, double measured_rad,
                         double measured_variance_rad2);

// The information matrix of eq. 18 over the nodes the planner recorded ("free" nodes): every heading
// measurement Δω_ab with variance σ² adds (e_a − e_b)(e_a − e_b)ᵀ / σ², and every free node a weak prior
// of variance π² (a heading known to be somewhere on the circle), so that a node no measurement links
// to an anchor has a variance near π² instead of a singular matrix. Nodes not added as free are anchors
// with an exact heading: the start node (the map's frame) and the nodes of a graph the planner did not
// record (the convention of the fused recalibration). variance(n) is the marginal variance of node n's
// heading in the least-squares estimate, (A⁻¹)_nn — the effective resistance between n and the anchors
// in the network whose conductances are the measurements' inverse variances. Sparse Cholesky
// (Eigen's SimplicialLDLT), factorised again only after the network changed.
class HeadingNetwork {
 public:
  HeadingNetwork();
  ~HeadingNetwork();
  HeadingNetwork(HeadingNetwork&&) noexcept;
  HeadingNetwork& operator=(HeadingNetwork&&) noexcept;

  // A node whose heading is estimated (not an anchor); adding it again is a no-op.
  void addFreeNode(NodeId node);
  bool isFree(NodeId node) const { return index_.count(node) != 0; }
  // Throws InvalidArgument on a = b, a negative id, or a variance that is not finite and > 0.
  void addMeasurement(NodeId a, NodeId b, double variance_rad2);
  // 0 for an anchor; throws InvalidArgument on a negative id.
  double variance(NodeId node);
  // The variance of the difference of two nodes' headings (their effective resistance): what a new
  // measurement between them is predicted with; 0 for a = b or two anchors. Throws on a negative id.
  double relativeVariance(NodeId a, NodeId b);
  int measurementCount() const { return static_cast<int>(measurements_.size()); }

 private:
  struct Measurement {
    NodeId a;
    NodeId b;
    double weight;
  };
  struct Factor;
  void factorise();
  // (e_a − e_b)ᵀ Σ (e_a − e_b) over rows of free nodes; -1 stands for an anchor (a zero entry).
  double resistance(int row_a, int row_b);

  std::map<NodeId, int> index_;  // free node → row
  std::vector<Measurement> measurements_;
  std::unique_ptr<Factor> factor_;  // null until factorised, reset when the network changes
};

}  // namespace vgn
