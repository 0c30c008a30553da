// Keys every node's private parameters may carry without the node reading them itself (set by
// roslaunch or shared launch args). No ROS include here.
#pragma once

#include <set>
#include <string>

namespace vgn {

// `keys` plus the keys every node may carry (use_sim_time), for YamlReader::rejectUnknownKeys.
inline std::set<std::string> withNodeKeys(std::set<std::string> keys) {
  keys.insert("use_sim_time");
  return keys;
}

}  // namespace vgn
