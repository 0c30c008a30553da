// A mapper client shared by the planner's and the route follower's tests (test_exploration_planner,
// test_route_follower): the in-process mapper until `down` is set, then recalibrate, graph, mapFromOdom
// and localize throw MapperUnavailable, as the ROS client does when graph_mapper is down and its cached
// graph is stale.
#pragma once

#include <vector>

#include "view_graph_nav/exploration/mapper_client.h"

namespace vgn {
namespace mapper_test {

class MapperGoingDown : public InProcessMapper {
 public:
  using InProcessMapper::InProcessMapper;
  void recalibrate(NodeId node, const Pose2& odometry_pose, double heading_offset_rad) override {
    if (down) throw MapperUnavailable("graph_mapper: recalibrate did not answer");
    InProcessMapper::recalibrate(node, odometry_pose, heading_offset_rad);
  }
  const ViewGraph& graph() override {
    if (down) throw MapperUnavailable("graph_mapper: get_graph did not answer");
    return InProcessMapper::graph();
  }
  Pose2 mapFromOdom() override {
    if (down) throw MapperUnavailable("graph_mapper: get_graph did not answer");
    return InProcessMapper::mapFromOdom();
  }
  std::vector<LocalizeCandidate> localize(const Snapshot& snapshot, const Pose2& map_pose,
                                          const Eigen::Matrix3d& covariance, double mahalanobis2,
                                          double radius_m) override {
    if (down) throw MapperUnavailable("graph_mapper: localize did not answer");
    return InProcessMapper::localize(snapshot, map_pose, covariance, mahalanobis2, radius_m);
  }
  bool down = false;
};

}  // namespace mapper_test
}  // namespace vgn
