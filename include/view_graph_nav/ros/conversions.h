// Conversions between core types and ROS messages.
#pragma once

#include <map>
#include <utility>

#include <Eigen/Core>
#include <boost/array.hpp>
#include <geometry_msgs/Pose.h>
#include <geometry_msgs/Pose2D.h>
#include <geometry_msgs/PoseWithCovariance.h>
#include <geometry_msgs/Transform.h>
#include <nav_msgs/Odometry.h>

#include "view_graph_nav/core/geometry.h"
#include "view_graph_nav/Snapshot.h"   // generated messages
#include "view_graph_nav/ViewGraph.h"
#include "view_graph_nav/graph/view_graph.h"
#include "view_graph_nav/vision/snapshot.h"

namespace vgn {

// Variance written for the degrees of freedom a planar robot does not estimate (z, roll, pitch).
constexpr double kUnestimatedVariance = 1e6;

// The row-major 6×6 covariance array of ROS messages.
using Covariance6 = geometry_msgs::PoseWithCovariance::_covariance_type;

geometry_msgs::Pose toPoseMsg(const Pose2& pose);
geometry_msgs::Transform toTransformMsg(const Pose2& pose);
// Planar pose of a 3-D pose (yaw from the quaternion). Returns false if the message holds NaN or an
// un-normalisable quaternion.
bool fromPoseMsg(const geometry_msgs::Pose& msg, Pose2* pose);
// The pose of a Pose2D message, θ wrapped to (-π, π]. False (with the reason in *why) unless the
// message is within the physical ranges of core/physical_limits.h: wrapping a 1e308 rad heading would
// give a number without meaning, so it is refused, not wrapped.
bool fromPose2DMsg(const geometry_msgs::Pose2D& msg, Pose2* pose, std::string* why = nullptr);
// The same for a request field: throws InvalidArgument("<field>: <reason>").
Pose2 requirePose2DMsg(const geometry_msgs::Pose2D& msg, const std::string& field);
geometry_msgs::Pose2D toPose2DMsg(const Pose2& pose);

// Row-major 3×3 arrays of the project's services and actions.
boost::array<double, 9> toArray9(const Eigen::Matrix3d& m);
Eigen::Matrix3d fromArray9(const boost::array<double, 9>& a);

// (x, y, yaw) covariance into a row-major 6×6 ROS covariance (x, y, z, roll, pitch, yaw); the
// unestimated axes get kUnestimatedVariance.
Covariance6 toCovariance6(const Eigen::Matrix3d& covariance);
Eigen::Matrix3d fromCovariance6(const Covariance6& covariance);

view_graph_nav::Snapshot toSnapshotMsg(const Snapshot& snapshot);
Snapshot fromSnapshotMsg(const view_graph_nav::Snapshot& msg);

// The core graph of a ViewGraph message: nodes (ids 0, 1, … in order, pose, snapshot, dead ends) and
// edges by kind. The message carries no measurements, only their number per edge, returned in
// *measurements keyed by (a, b), a < b, when given. Throws InvalidArgument on ids out of order or any
// value the core graph refuses.
using EdgeMeasurementCounts = std::map<std::pair<NodeId, NodeId>, int>;
ViewGraph fromViewGraphMsg(const view_graph_nav::ViewGraph& msg, EdgeMeasurementCounts* measurements = nullptr);

}  // namespace vgn
