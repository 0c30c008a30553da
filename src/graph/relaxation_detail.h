// Shared by the Ceres window (relaxation_window.cpp) and the loop-closure escalation
// (relaxation_loop.cpp). Private to the graph library: not installed.
#pragma once

#include <utility>
#include <vector>

#include "view_graph_nav/graph/relaxation.h"

namespace vgn {
namespace relaxation_detail {

struct WindowResult {
  int free_nodes = 0;
  double move_m = 0.0;
  double cost_per_block = 0.0;
  bool capped = false;
};

enum class WindowOrder { kPositionsFirst, kHeadingsFirst };

// One Ceres problem with `free_nodes` free and every node sharing a measurement with one of them held
// fixed (the ring): positions, then headings; kHeadingsFirst: headings, the free positions restarted
// from the pose relations rotated by them (initialPositions with the ring as anchors), then positions.
// At most max_iterations Levenberg–Marquardt iterations each, dense Cholesky for a small window and
// sparse Cholesky for a large one. Writes the free nodes' poses back.
WindowResult solveWindow(ViewGraph* graph, const std::vector<NodeId>& free_nodes, const RelaxationOptions& options,
                         int max_iterations, WindowOrder order);

// The loop-closure check of relaxLocally: each new edge whose ends were more than
// options.loop_closure_hops apart escalates to options.loop_closure_action (counted in
// report->escalations, its node updates and time added). Returns whether any did.
bool escalateLoopClosures(ViewGraph* graph, const std::vector<std::pair<NodeId, NodeId>>& new_edges,
                          const RelaxationOptions& options, RelaxationReport* report);

// solveWindow over the nodes within `hops` of `sources`, the hops doubled while the window is strained
// (mean cost per residual block above options.window_growth_cost) or the correction reaches its
// boundary (options.window_wildfire_m), up to options.window_max_free_nodes. time_s is left 0.
RelaxationReport solveGrowingWindow(ViewGraph* graph, const std::vector<NodeId>& sources, int hops, int max_iterations,
                                    WindowOrder order, const RelaxationOptions& options);

// Nodes within `hops` edges of any of `sources`, breadth-first (sources first).
std::vector<NodeId> nodesWithinHops(const ViewGraph& graph, const std::vector<NodeId>& sources, int hops);

}  // namespace relaxation_detail
}  // namespace vgn
