// Local relaxation of a view graph's embedding (paper eq. 19, notes §3): after a new measurement, small
// problems around its node instead of the full batch of graph/embedding.h.
#pragma once

#include <utility>
#include <vector>

#include "view_graph_nav/graph/embedding.h"
#include "view_graph_nav/graph/view_graph.h"

namespace vgn {

enum class RelaxationMethod {
  kNodeSweep,  // eq. 19 node by node (Gauss–Seidel), the 2×2 solver below
  kWindow,     // one Ceres problem over a k-hop window (relaxWindow)
};

// What a loop closure (a new edge whose ends were far apart in the graph) escalates to.
enum class LoopClosureAction {
  kLoopWindow,  // a Ceres window, headings first: the shortest other path between its ends plus window_hops
  kBatch,       // the batch of eqs 10 + 18 (solveTripletBatch) from the heading-first start
};

struct RelaxationOptions {
  EmbeddingOptions embedding;
  RelaxationMethod method = RelaxationMethod::kNodeSweep;
  int window_hops = 2;             // kWindow: nodes within this many edges of v are free
  int window_max_iterations = 20;  // kWindow: Levenberg–Marquardt iterations per problem
  // kWindow: when the position solve ends with a mean cost per residual block above this (≈ 1 or ½ for
  // consistent measurements), the error cannot be spread inside the window (a loop closure): the hops
  // double and the window is solved again, up to window_max_free_nodes free nodes. 0 disables it.
  double window_growth_cost = 5.0;
  int window_max_free_nodes = 5000;
  // kWindow, iSAM2's "wildfire": when the solve moved a node of the window's boundary layer (a free node
  // with a neighbour outside) by more than this, the correction has not died out inside the window —
  // as when a new loop closure adds information about a whole loop — and the hops double too. 0 disables.
  double window_wildfire_m = 0.0;
  double move_threshold_m = 1e-4;        // a node that moved more than this queues its neighbours
  double heading_threshold_rad = 1e-4;
  double total_move_threshold_m = 1e-5;  // stop when a full pass moved less than this in total
  int max_node_updates = 200;            // cap on single-node solves per call
  // Loop closures (either method; relaxLocally's new_edges): a small window with its ring held fixed
  // absorbs a loop closure by distorting itself, so a new edge whose ends were more than
  // loop_closure_hops edges apart before it (counted as hopsAvoidingEdge counts them: the loop it closes
  // is longer than that) escalates to loop_closure_action with at most loop_max_iterations iterations.
  // A new edge that is a bridge (no other path) closes no loop. The check is a breadth-first search
  // bounded by loop_closure_hops, so the common case stays independent of the graph's size. 0 disables it.
  int loop_closure_hops = 0;
  LoopClosureAction loop_closure_action = LoopClosureAction::kLoopWindow;
  int loop_max_iterations = 50;
};

struct RelaxationReport {
  int node_updates = 0;
  double total_move_m = 0.0;
  double time_s = 0.0;
  bool capped = false;
  int escalations = 0;  // loop closures handed to loop_closure_action
};

// The number of edges on the shortest path between a and b that does not use the edge {a, b}, searched
// breadth-first to max_hops edges: max_hops + 1 when it is longer, -1 when there is no such path (the
// edge is a bridge). Steps are edges with a pose relation or heading measurement (any edge of a node
// that has neither): an edge known only from a triplet, such as the two-hop triplets' link of nodes two
// edges apart, is not one.
int hopsAvoidingEdge(const ViewGraph& graph, NodeId a, NodeId b, int max_hops);

// Eq. 19: starting from node v (X_v = {v}), minimise Q over x_u only (a 2-variable problem with
// the triplets that contain u — and with EmbeddingOptions::leg_length_terms the leg lengths of u's pose
// relations — all other nodes fixed; Levenberg–Marquardt on the 2×2 normal equations
// with Ceres' autodiff of the same residual functors as the batch), then φ_u by its closed form (notes
// §3); queue the neighbours of a node that moved more than the threshold; stop when the queue is
// empty, a pass (the nodes queued by the previous pass) moved less than total_move_threshold_m in
// total and turned no node more than heading_threshold_rad, or the cap is hit. Node 0 is never moved,
// and node 1 only along x.
// With options.method == kWindow it calls relaxWindow instead.
// new_edges are the edges the measurement added (the pairs of nodes that had no edge before it); with
// options.loop_closure_hops > 0 each is checked first, and one that closes a loop longer than that
// escalates (RelaxationOptions): the loop window, then the local step as usual, or the batch alone.
// report.escalations counts them.
RelaxationReport relaxLocally(ViewGraph* graph, NodeId v, const RelaxationOptions& options = {},
                              const std::vector<std::pair<NodeId, NodeId>>& new_edges = {});

// The local subproblem as one Ceres problem: the nodes within window_hops edges of v are free, every
// other node that shares a triplet or heading measurement with a free node is held fixed (the ring
// around the window); the triplets (eq. 10) and the heading measurements (eq. 18) touching a free node
// are its residuals, with the batch's cost functions, solved by Levenberg–Marquardt with a dense
// Cholesky (the window is small) — positions, then headings. Node 0 stays fixed, node 1 moves only
// along x. node_updates counts the free nodes (summed over the growth steps); capped is set when a
// solve hit the iteration limit or the window could not grow further while its cost was still high.
// With EmbeddingOptions::leg_length_terms the pose relations touching a free node add their leg terms.
RelaxationReport relaxWindow(ViewGraph* graph, NodeId v, const RelaxationOptions& options = {});

}  // namespace vgn
