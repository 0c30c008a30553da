// A panoramic snapshot: a circular 1-D grey image. Pixel n covers the bearing n·360°/N in the robot
// frame, counter-clockwise from the forward axis (REP-103); values are grey levels in [0, 255].
#pragma once

#include <vector>

namespace vgn {

struct Snapshot {
  std::vector<double> values;

  int size() const { return static_cast<int>(values.size()); }
  double operator[](int i) const { return values[static_cast<std::size_t>(i)]; }
};

}  // namespace vgn
