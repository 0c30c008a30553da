// The mapper's solver keys of config/graph_mapper.yaml, read once for the graph_mapper node and the
// in-process runs (`vgn explore`), so both relax the same way.
#pragma once

#include "view_graph_nav/core/yaml_params.h"
#include "view_graph_nav/graph/graph_mapper.h"

namespace vgn {

// Reads move_threshold_m, total_move_threshold_m, max_node_updates, max_iterations, relaxation
// (sweep | window), window_hops, loop_closure_hops (0 = off), loop_closure_action (loop_window | batch),
// loop_max_iterations and leg_length_terms (relaxation and batch) into *options (absent keys keep its
// values). Throws ConfigError naming the key and its line.
void parseMapperSolverKeys(const YamlReader& reader, GraphMapperOptions* options);

}  // namespace vgn
