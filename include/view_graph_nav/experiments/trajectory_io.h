// Trajectories in TUM format ("t x y z qx qy qz qw" per line, the format the `evo` tools read).
#pragma once

#include <string>
#include <vector>

#include "view_graph_nav/core/geometry.h"

namespace vgn {

struct StampedPose {
  double t_s = 0.0;
  Pose2 pose;
};

std::string toTum(const std::vector<StampedPose>& trajectory);
// Parses TUM text; throws ConfigError naming `source` and the line of a malformed entry.
std::vector<StampedPose> parseTum(const std::string& text, const std::string& source);
// Writes atomically.
void writeTum(const std::string& path, const std::vector<StampedPose>& trajectory);

}  // namespace vgn
