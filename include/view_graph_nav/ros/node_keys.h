// Keys every node's private parameters may carry without the node reading them itself (set by
// roslaunch or shared launch args). No ROS include here.
#pragma once

#include "view_graph_nav/core/yaml_params.h"

namespace vgn {

// Marks the keys every node may carry (use_sim_time) read, so that YamlReader::finish() accepts them.
inline void markNodeKeys(const YamlReader& reader) { reader.markRead("use_sim_time"); }

}  // namespace vgn
