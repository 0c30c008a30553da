// Helpers shared by the pose-graph model (pose_graph.cpp) and its file I/O (pose_graph_io.cpp).
// Private to the graph library: not installed.
#pragma once

#include "view_graph_nav/graph/pose_graph.h"

namespace vgn {
namespace pose_graph_detail {

// Throws InvalidArgument naming `where` when original_ids does not match the poses, a pose, measurement
// or information is not finite, an edge index is out of range or a self edge, or a fixed vertex is out
// of range.
void requireConsistent(const PoseGraph2D& graph, const char* where);

}  // namespace pose_graph_detail
}  // namespace vgn
