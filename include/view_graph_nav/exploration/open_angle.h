// The open angle of a view-graph node (§4, Fig. 5; the paper's garbled "½ max arctan(…)", read as in
// the notes §5): the map-frame bearings of the node's neighbours (from the embedding, any edge kind)
// and of its dead-end edges, sorted; the largest circular gap between consecutive bearings is the open
// angle, its bisector the direction in which the node is extended. A node with no bearing at all is
// fully open (gap 2π).
#pragma once

#include <vector>

#include "view_graph_nav/graph/view_graph.h"

namespace vgn {

struct OpenAngle {
  double gap_rad = 0.0;        // in (0, 2π]
  double bisector_rad = 0.0;   // map-frame direction of the gap's middle, wrapped to (−π, π]
};

// The largest circular gap of `bearings_rad` (any angles; duplicates allowed). With no bearing the gap
// is 2π and the bisector `fallback_rad`; with one bearing b the gap is 2π and the bisector b + π.
// Throws InvalidArgument on a non-finite bearing.
OpenAngle largestOpenAngle(std::vector<double> bearings_rad, double fallback_rad = 0.0);

// The bearings that close a node's angle: neighbours through edges of any kind (map-frame bearing from
// the node's position to the neighbour's, skipped when the two coincide within 1 mm) and dead ends.
std::vector<double> nodeBearings(const ViewGraph& graph, NodeId node);

// largestOpenAngle of nodeBearings, with the node's own heading as the fallback direction.
OpenAngle nodeOpenAngle(const ViewGraph& graph, NodeId node);

}  // namespace vgn
