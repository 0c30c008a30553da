#include "view_graph_nav/experiments/trajectory_io.h"

#include <cmath>
#include <cstdio>
#include <sstream>

#include "view_graph_nav/core/atomic_file.h"
#include "view_graph_nav/core/errors.h"

namespace vgn {

std::string toTum(const std::vector<StampedPose>& trajectory) {
  std::string out = "# timestamp tx ty tz qx qy qz qw\n";
  char line[256];
  for (const StampedPose& s : trajectory) {
    std::snprintf(line, sizeof(line), "%.6f %.9g %.9g 0 0 0 %.9g %.9g\n", s.t_s, s.pose.x, s.pose.y,
                  std::sin(s.pose.theta / 2.0), std::cos(s.pose.theta / 2.0));
    out += line;
  }
  return out;
}

std::vector<StampedPose> parseTum(const std::string& text, const std::string& source) {
  std::vector<StampedPose> out;
  std::istringstream in(text);
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    if (line.empty() || line[0] == '#') continue;
    std::istringstream fields(line);
    double v[8];
    for (double& x : v) {
      if (!(fields >> x) || !std::isfinite(x)) {
        throw ConfigError(source + ": line " + std::to_string(number) + ": expected 8 finite numbers");
      }
    }
    // Yaw of the quaternion (qx qy qz qw) = v[4..7].
    const double yaw = std::atan2(2.0 * (v[7] * v[6] + v[4] * v[5]), 1.0 - 2.0 * (v[5] * v[5] + v[6] * v[6]));
    out.push_back({v[0], {v[1], v[2], wrapAngle(yaw)}});
  }
  return out;
}

void writeTum(const std::string& path, const std::vector<StampedPose>& trajectory) {
  writeFileAtomically(path, toTum(trajectory));
}

}  // namespace vgn
