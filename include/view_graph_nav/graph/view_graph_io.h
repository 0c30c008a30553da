// A versioned file format for a whole view graph: nodes (snapshot, pose, odometry pose and covariance,
// dead-end bearings), edges with their kind, pose relations, triplets and heading measurements.
//
// The file is YAML with one item per line and flow sequences:
//   format: view_graph_nav/view_graph
//   version: 1
//   counts: {nodes: 2, edges: 1, pose_relations: 1, triplets: 0, headings: 1}
//   snapshot_pixels: 72          # length of every non-empty snapshot (0: no node has one)
//   nodes:
//     - {id: 0, pose: [x, y, θ], odometry_pose: [x, y, θ], odometry_covariance: [9 values, row-major],
//        dead_end_bearings_rad: [...], snapshot: [...]}      (one line per node)
//   edges:
//     - [0, 1, traversable]                                  (or non_traversable)
//   pose_relations:
//     - {from: 0, to: 1, delta: [x, y, θ], covariance: [9 values, row-major]}
//   triplets:
//     - {i: 0, j: 1, k: 0, x_j: [x, y], x_k: [x, y], covariance: [16 values, row-major]}
//   headings:
//     - {from: 0, to: 1, delta_rad: 0.1, variance_rad2: 0.0001}
// Doubles are written in the shortest form that reads back to the same value, so save → load → save
// is byte-identical and load(save(g)) == g. The counts make a file truncated at a line boundary
// detectable. Edges are listed in the graph's order; every measurement's edges must be listed.
#pragma once

#include <string>

#include "view_graph_nav/graph/view_graph.h"

namespace vgn {

constexpr const char* kViewGraphFormat = "view_graph_nav/view_graph";
constexpr int kViewGraphFormatVersion = 1;

// The file text of a graph.
std::string viewGraphToString(const ViewGraph& graph);
// Parses and validates a file text; the graph is built through the ViewGraph API so its validation
// applies. Throws ConfigError "SOURCE: KEY: expected WHAT, got VALUE (line N)" (core/yaml_params.h) on
// a syntax error, a foreign format string, an unsupported version, a missing, unknown or duplicate key,
// a value of the wrong type, a non-finite number, a count that does not match (truncated file), an
// unknown node id, a self or duplicate edge, a measurement whose edge is not listed, a non-SPD
// covariance, or a snapshot whose length is not snapshot_pixels.
ViewGraph viewGraphFromString(const std::string& text, const std::string& source = "<string>");

// Writes the graph atomically (writeFileAtomically). Throws IoError on failure.
void saveViewGraph(const ViewGraph& graph, const std::string& path);
// Reads and validates a file (see viewGraphFromString; messages name the path). Throws IoError when
// the file cannot be read.
ViewGraph loadViewGraph(const std::string& path);

}  // namespace vgn
