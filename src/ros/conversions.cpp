#include "view_graph_nav/ros/conversions.h"

#include <cmath>
#include <string>

#include "view_graph_nav/core/errors.h"
#include "view_graph_nav/core/physical_limits.h"

namespace vgn {

geometry_msgs::Pose toPoseMsg(const Pose2& pose) {
  geometry_msgs::Pose msg;
  msg.position.x = pose.x;
  msg.position.y = pose.y;
  msg.position.z = 0.0;
  msg.orientation.w = std::cos(pose.theta / 2.0);
  msg.orientation.z = std::sin(pose.theta / 2.0);
  return msg;
}

geometry_msgs::Transform toTransformMsg(const Pose2& pose) {
  const geometry_msgs::Pose p = toPoseMsg(pose);
  geometry_msgs::Transform t;
  t.translation.x = p.position.x;
  t.translation.y = p.position.y;
  t.translation.z = 0.0;
  t.rotation = p.orientation;
  return t;
}

bool fromPoseMsg(const geometry_msgs::Pose& msg, Pose2* pose) {
  const auto& q = msg.orientation;
  const double norm = std::sqrt(q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w);
  if (!std::isfinite(msg.position.x) || !std::isfinite(msg.position.y) || !std::isfinite(norm) || norm < 1e-9) {
    return false;
  }
  // Yaw of the rotation (ZYX convention).
  const double yaw = std::atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z) / (norm * norm));
  *pose = {msg.position.x, msg.position.y, wrapAngle(yaw)};
  return true;
}

bool fromPose2DMsg(const geometry_msgs::Pose2D& msg, Pose2* pose, std::string* why) {
  const std::string problem = poseProblem({msg.x, msg.y, msg.theta});
  if (!problem.empty()) {
    if (why != nullptr) *why = problem;
    return false;
  }
  *pose = {msg.x, msg.y, wrapAngle(msg.theta)};
  return true;
}

Pose2 requirePose2DMsg(const geometry_msgs::Pose2D& msg, const std::string& field) {
  Pose2 pose;
  std::string why;
  if (!fromPose2DMsg(msg, &pose, &why)) throw InvalidArgument(field + ": " + why);
  return pose;
}

geometry_msgs::Pose2D toPose2DMsg(const Pose2& pose) {
  geometry_msgs::Pose2D m;
  m.x = pose.x;
  m.y = pose.y;
  m.theta = pose.theta;
  return m;
}

boost::array<double, 9> toArray9(const Eigen::Matrix3d& m) {
  boost::array<double, 9> a{};
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) a[static_cast<std::size_t>(3 * r + c)] = m(r, c);
  }
  return a;
}

Eigen::Matrix3d fromArray9(const boost::array<double, 9>& a) {
  Eigen::Matrix3d m;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) m(r, c) = a[static_cast<std::size_t>(3 * r + c)];
  }
  return m;
}

Covariance6 toCovariance6(const Eigen::Matrix3d& covariance) {
  Covariance6 out{};
  const int index[3] = {0, 1, 5};
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) out[static_cast<std::size_t>(index[r] * 6 + index[c])] = covariance(r, c);
  }
  for (int axis : {2, 3, 4}) out[static_cast<std::size_t>(axis * 6 + axis)] = kUnestimatedVariance;
  return out;
}

Eigen::Matrix3d fromCovariance6(const Covariance6& covariance) {
  Eigen::Matrix3d out;
  const int index[3] = {0, 1, 5};
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) out(r, c) = covariance[static_cast<std::size_t>(index[r] * 6 + index[c])];
  }
  return out;
}

view_graph_nav::Snapshot toSnapshotMsg(const Snapshot& snapshot) {
  view_graph_nav::Snapshot msg;
  msg.intensities.assign(snapshot.values.begin(), snapshot.values.end());
  return msg;
}

Snapshot fromSnapshotMsg(const view_graph_nav::Snapshot& msg) {
  Snapshot s;
  s.values.assign(msg.intensities.begin(), msg.intensities.end());
  return s;
}

ViewGraph fromViewGraphMsg(const view_graph_nav::ViewGraph& msg, EdgeMeasurementCounts* measurements) {
  ViewGraph graph;
  for (std::size_t i = 0; i < msg.nodes.size(); ++i) {
    const auto& n = msg.nodes[i];
    if (n.id != static_cast<int>(i)) {
      throw InvalidArgument("view graph message: node " + std::to_string(i) + " has id " + std::to_string(n.id));
    }
    Pose2 pose;
    if (!fromPose2DMsg(n.pose, &pose)) throw InvalidArgument("view graph message: node " + std::to_string(i) + " pose");
    Snapshot snapshot;
    snapshot.values.assign(n.snapshot.begin(), n.snapshot.end());
    graph.addNode(snapshot, pose);
    for (double bearing : n.dead_end_bearings) graph.addDeadEnd(n.id, bearing);
  }
  if (measurements) measurements->clear();
  for (const auto& e : msg.edges) {
    graph.setEdge(e.a, e.b, e.kind == view_graph_nav::ViewGraphEdge::NON_TRAVERSABLE ? EdgeKind::kNonTraversable
                                                                                     : EdgeKind::kTraversable);
    if (measurements) (*measurements)[{std::min(e.a, e.b), std::max(e.a, e.b)}] = e.measurements;
  }
  return graph;
}

}  // namespace vgn
