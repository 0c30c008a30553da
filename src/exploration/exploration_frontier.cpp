// The exploration planner's frontier (§4, notes §5): which nodes are extendable — the largest open angle
// between a node's edges, dead ends and the directions its legs found closed, with the extension limits
// — and the bearings and open angle the next leg is chosen from. Route learning is in
// exploration_planner.cpp, exploration_legs.cpp and exploration_moves.cpp, route following in
// exploration_route_following.cpp.
#include <algorithm>
#include <cmath>

#include "view_graph_nav/exploration/exploration_planner.h"
#include "view_graph_nav/exploration/open_angle.h"

namespace vgn {

bool ExplorationPlanner::extendable(NodeId node) {
  if (extensionsOf(node) >= options_.max_extensions_per_node) return false;
  if (options_.max_failed_extensions > 0) {
    const auto it = failed_extensions_.find(node);
    if (it != failed_extensions_.end() && it->second >= options_.max_failed_extensions) return false;
  }
  return openAngle(node, true).gap_rad >= options_.extendable_angle_rad;
}

int ExplorationPlanner::extendableCount() {
  const std::vector<NodeState> states = nodeStates();
  return static_cast<int>(std::count(states.begin(), states.end(), NodeState::kExtendable));
}

std::vector<ExplorationPlanner::NodeState> ExplorationPlanner::nodeStates() {
  std::vector<NodeState> out;
  for (const ViewNode& n : mapper_->graph().nodes()) {
    out.push_back(extendable(n.id)              ? NodeState::kExtendable
                  : !n.dead_end_bearings_rad.empty() ? NodeState::kDeadEnd
                                                     : NodeState::kClosed);
  }
  return out;
}

std::vector<double> ExplorationPlanner::bearingsOf(NodeId node, bool with_nearby) {
  const ViewGraph& g = mapper_->graph();
  std::vector<double> b = nodeBearings(g, node);
  const auto it = closed_directions_.find(node);
  if (it != closed_directions_.end()) b.insert(b.end(), it->second.begin(), it->second.end());
  if (with_nearby) {
    // For extension, space that other nodes already cover is not unknown: unlinked nodes within d_max
    // close their direction as well.
    const Eigen::Vector2d p = g.node(node).pose.position();
    for (const ViewNode& other : g.nodes()) {
      const Eigen::Vector2d d = other.pose.position() - p;
      const double r = d.norm();
      if (other.id == node || r < 1e-3 || r > options_.max_node_distance_m) continue;
      if (g.findEdge(node, other.id) == nullptr) b.push_back(std::atan2(d.y(), d.x()));
    }
  }
  return b;
}

OpenAngle ExplorationPlanner::openAngle(NodeId node, bool with_nearby) {
  return largestOpenAngle(bearingsOf(node, with_nearby), mapper_->graph().node(node).pose.theta);
}

int ExplorationPlanner::extensionsOf(NodeId node) const {
  const auto it = extensions_.find(node);
  return it == extensions_.end() ? 0 : it->second;
}

}  // namespace vgn
