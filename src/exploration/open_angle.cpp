#include "view_graph_nav/exploration/open_angle.h"

#include <algorithm>
#include <cmath>

#include "view_graph_nav/core/errors.h"

namespace vgn {

OpenAngle largestOpenAngle(std::vector<double> bearings_rad, double fallback_rad) {
  for (double b : bearings_rad) {
    if (!std::isfinite(b)) throw InvalidArgument("largestOpenAngle: a bearing is not finite");
  }
  if (bearings_rad.empty()) return {kTwoPi, wrapAngle(fallback_rad)};
  for (double& b : bearings_rad) {
    b = wrapAngle(b);
    if (b < 0.0) b += kTwoPi;  // [0, 2π)
  }
  std::sort(bearings_rad.begin(), bearings_rad.end());
  OpenAngle best;
  best.gap_rad = -1.0;
  const std::size_t n = bearings_rad.size();
  for (std::size_t i = 0; i < n; ++i) {
    const double from = bearings_rad[i];
    const double to = i + 1 < n ? bearings_rad[i + 1] : bearings_rad[0] + kTwoPi;
    const double gap = to - from;
    if (gap > best.gap_rad) {
      best.gap_rad = gap;
      best.bisector_rad = wrapAngle(from + 0.5 * gap);
    }
  }
  return best;
}

std::vector<double> nodeBearings(const ViewGraph& graph, NodeId node) {
  const ViewNode& n = graph.node(node);
  std::vector<double> bearings;
  for (NodeId other : graph.neighbours(node)) {
    const Eigen::Vector2d d = graph.node(other).pose.position() - n.pose.position();
    if (d.norm() < 1e-3) continue;
    bearings.push_back(std::atan2(d.y(), d.x()));
  }
  bearings.insert(bearings.end(), n.dead_end_bearings_rad.begin(), n.dead_end_bearings_rad.end());
  return bearings;
}

OpenAngle nodeOpenAngle(const ViewGraph& graph, NodeId node) {
  return largestOpenAngle(nodeBearings(graph, node), graph.node(node).pose.theta);
}

}  // namespace vgn
