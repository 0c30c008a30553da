// The heading-first initial guess of the embedding (issue 12; the paper already solves headings apart,
// eq. 18): headings by linear least squares on the unwrapped heading measurements, then positions by
// weighted linear least squares from the pose relations rotated into the world by their start node's
// heading. It starts the triplet batch, and optionally the SE(2) baseline, away from the local minima the
// odometry chain leads them into.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "view_graph_nav/graph/embedding.h"
#include "view_graph_nav/graph/view_graph.h"

namespace vgn {

struct HeadingInitReport {
  int unwrap_rounds = 0;        // linear solves until the wrap counts stopped changing
  bool unwrap_stable = false;   // false when the round cap was hit
  int refine_iterations = 0;    // Gauss–Newton (Ceres) iterations on the unit-vector form, eq. 18
};

// Headings: every heading measurement Δω (from → to, variance σ²) is the equation
// φ_to − φ_from = Δω + 2πk with an integer wrap count k. The counts start from a breadth-first spanning
// tree of the measurements (k = 0 on the tree), the weighted linear least-squares problem is solved, the
// counts are recomputed from the solution, and so on until they stop changing (at most max_rounds);
// then up to refine_iterations Gauss–Newton steps on eq. 18 itself. Gauge: the lowest node of every
// connected component keeps its heading in `phi`. Nodes without heading measurements keep theirs.
// `phi` holds the current headings on entry and the result on return (size = node count).
HeadingInitReport initialHeadings(const ViewGraph& graph, const EmbeddingOptions& options, std::vector<double>* phi,
                                  int max_rounds = 20, int refine_iterations = 5);

// Positions: every pose relation (from → to, translation t, translation covariance Σ) is the linear
// equation x_to − x_from = R(φ_from) t with weight (R Σ Rᵀ)⁻¹. Gauge: the lowest node of every connected
// component (of the pose relations) keeps its position in `x`; nodes without relations keep theirs.
void initialPositions(const ViewGraph& graph, const std::vector<double>& phi, std::vector<Eigen::Vector2d>* x);
// The same with only `free_nodes` unknown (those without pose relations keep their x) and every other
// node an anchor at its x: the positions of a window whose ring is held fixed. Throws InvalidArgument
// when a group of free nodes is tied to no anchor (singular normal equations).
void initialPositions(const ViewGraph& graph, const std::vector<double>& phi, const std::vector<NodeId>& free_nodes,
                      std::vector<Eigen::Vector2d>* x);

// Both, written into the graph's poses (refine_iterations as for initialHeadings).
HeadingInitReport initialiseFromHeadings(ViewGraph* graph, const EmbeddingOptions& options = {},
                                         int refine_iterations = 5);

}  // namespace vgn
