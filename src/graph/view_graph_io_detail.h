// The fast reader of the view-graph file format (view_graph_io_fast.cpp), used by viewGraphFromString
// (view_graph_io.cpp) before yaml-cpp. Private to the graph library: not installed.
#pragma once

#include <optional>
#include <string>

#include "view_graph_nav/graph/view_graph.h"

namespace vgn {
namespace view_graph_io_detail {

// Parses a text laid out exactly as viewGraphToString writes it (one item per line, the keys in the
// writer's order) and runs the same checks as the yaml-cpp reader. Returns nullopt on anything else —
// another layout of the same YAML, or any error — and the caller then reads the text with yaml-cpp,
// which accepts every layout and names what is wrong.
std::optional<ViewGraph> readWriterLayout(const std::string& text);

}  // namespace view_graph_io_detail
}  // namespace vgn
