// Helpers shared by the two files of the exploration planner (private to the exploration layer).
#pragma once

#include <cmath>
#include <string>
#include <vector>

#include "view_graph_nav/core/geometry.h"
#include "view_graph_nav/graph/view_graph.h"

namespace vgn {
namespace planner_detail {

constexpr double kCovarianceFloor = 1e-8;  // keeps the covariance of a very short leg positive-definite

inline double angularDistance(double a, double b) { return std::abs(wrapAngle(a - b)); }

// Whether `direction` keeps at least `gap` from every bearing.
inline bool directionOpen(const std::vector<double>& bearings, double direction, double gap) {
  for (double b : bearings) {
    if (angularDistance(b, direction) < gap) return false;
  }
  return true;
}

inline std::string nodeName(NodeId id) { return "node " + std::to_string(id); }

}  // namespace planner_detail
}  // namespace vgn
