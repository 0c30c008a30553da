// Conversions between core types and ROS messages.
#pragma once

#include <Eigen/Core>
#include <geometry_msgs/Pose.h>
#include <geometry_msgs/Pose2D.h>
#include <geometry_msgs/PoseWithCovariance.h>
#include <geometry_msgs/Transform.h>
#include <nav_msgs/Odometry.h>

#include "view_graph_nav/core/geometry.h"
#include "view_graph_nav/Snapshot.h"  // generated message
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
bool fromPose2DMsg(const geometry_msgs::Pose2D& msg, Pose2* pose);

// (x, y, yaw) covariance into a row-major 6×6 ROS covariance (x, y, z, roll, pitch, yaw); the
// unestimated axes get kUnestimatedVariance.
Covariance6 toCovariance6(const Eigen::Matrix3d& covariance);
Eigen::Matrix3d fromCovariance6(const Covariance6& covariance);

view_graph_nav::Snapshot toSnapshotMsg(const Snapshot& snapshot);
Snapshot fromSnapshotMsg(const view_graph_nav::Snapshot& msg);

}  // namespace vgn
