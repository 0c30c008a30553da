// Local relaxation of a view graph's embedding (paper eq. 19, notes §3): after a new measurement, small
// problems around its node instead of the full batch of graph/embedding.h.
#pragma once

#include "view_graph_nav/graph/embedding.h"
#include "view_graph_nav/graph/view_graph.h"

namespace vgn {

struct RelaxationOptions {
  EmbeddingOptions embedding;
  double move_threshold_m = 1e-4;        // a node that moved more than this queues its neighbours
  double heading_threshold_rad = 1e-4;
  double total_move_threshold_m = 1e-5;  // stop when a full pass moved less than this in total
  int max_node_updates = 200;            // cap on single-node solves per call
};

struct RelaxationReport {
  int node_updates = 0;
  double total_move_m = 0.0;
  double time_s = 0.0;
  bool capped = false;
};

// Eq. 19: starting from node v (X_v = {v}), minimise Q over x_u only (a 2-variable problem with
// the triplets that contain u, all other nodes fixed; Levenberg–Marquardt on the 2×2 normal equations
// with Ceres' autodiff of the same residual functors as the batch), then φ_u by its closed form (notes
// §3); queue the neighbours of a node that moved more than the threshold; stop when the queue is
// empty, a pass (the nodes queued by the previous pass) moved less than total_move_threshold_m in
// total and turned no node more than heading_threshold_rad, or the cap is hit. Node 0 is never moved,
// and node 1 only along x.
RelaxationReport relaxLocally(ViewGraph* graph, NodeId v, const RelaxationOptions& options = {});

}  // namespace vgn
