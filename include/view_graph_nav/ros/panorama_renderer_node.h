// The panorama_renderer node: renders the panoramic snapshot from the true pose at a fixed sim-time
// rate and publishes it as a Snapshot and as a mono8 image for rviz.
#pragma once

#include <memory>

#include <nav_msgs/Odometry.h>
#include <ros/ros.h>

#include "view_graph_nav/core/random.h"
#include "view_graph_nav/ros/panorama_renderer_options.h"
#include "view_graph_nav/sim/panorama_renderer.h"

namespace vgn {

class PanoramaRendererNode {
 public:
  // Throws ConfigError / InvalidArgument when the options, the arena or the robot file are invalid.
  PanoramaRendererNode(const PanoramaRendererOptions& options, ros::NodeHandle nh);

 private:
  void onGroundTruth(const nav_msgs::Odometry& msg);

  PanoramaRendererOptions options_;
  std::unique_ptr<PanoramaRenderer> renderer_;
  Random noise_;
  ros::Publisher snapshot_pub_;
  ros::Publisher image_pub_;
  ros::Subscriber ground_truth_sub_;
  ros::Time next_render_;
  bool started_ = false;
};

}  // namespace vgn
