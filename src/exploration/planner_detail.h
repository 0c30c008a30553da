// Helpers shared by the exploration planner and the route follower (private to the exploration layer).
#pragma once

#include <cmath>
#include <limits>
#include <set>
#include <string>
#include <vector>

#include "view_graph_nav/core/geometry.h"
#include "view_graph_nav/graph/graph_mapper.h"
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

// Of the localisation candidates not in `excluded`, the node nearest to `from` by the embedding
// (−1 when there is none); its distance in *distance_m.
inline NodeId nearestCandidate(const ViewGraph& graph, const std::vector<LocalizeCandidate>& candidates,
                               const Eigen::Vector2d& from, const std::set<NodeId>& excluded, double* distance_m) {
  NodeId nearest = -1;
  double best = std::numeric_limits<double>::infinity();
  for (const LocalizeCandidate& c : candidates) {
    const double d = (graph.node(c.node).pose.position() - from).norm();
    if (excluded.count(c.node) == 0 && d < best) {
      best = d;
      nearest = c.node;
    }
  }
  *distance_m = best;
  return nearest;
}

// Re-localisation: of the candidates at least `min_similarity` alike (sorted best first, as localize
// answers) and not in `excluded`, the nearest to `from` (choice "nearest") or the most similar (any
// other choice); −1 when none is alike enough. Its similarity in *similarity.
inline NodeId similarCandidate(const ViewGraph& graph, const std::vector<LocalizeCandidate>& candidates,
                               double min_similarity, const std::set<NodeId>& excluded, const std::string& choice,
                               const Eigen::Vector2d& from, double* similarity) {
  std::vector<LocalizeCandidate> alike;
  for (const LocalizeCandidate& c : candidates) {
    if (c.similarity < min_similarity) break;
    if (excluded.count(c.node) == 0) alike.push_back(c);
  }
  if (alike.empty()) return -1;
  double distance = 0.0;
  const NodeId chosen = choice == "nearest" ? nearestCandidate(graph, alike, from, {}, &distance) : alike.front().node;
  for (const LocalizeCandidate& c : alike) *similarity = c.node == chosen ? c.similarity : *similarity;
  return chosen;
}

}  // namespace planner_detail
}  // namespace vgn
