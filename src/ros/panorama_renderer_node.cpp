#include "view_graph_nav/ros/panorama_renderer_node.h"

#include <algorithm>
#include <cmath>

#include <sensor_msgs/Image.h>

#include "view_graph_nav/Snapshot.h"
#include "view_graph_nav/ros/conversions.h"
#include "view_graph_nav/robot/robot_description.h"

namespace vgn {

PanoramaRendererNode::PanoramaRendererNode(const PanoramaRendererOptions& options, ros::NodeHandle nh)
    : options_(options), noise_(options.seed) {
  const Arena arena = loadArena(options_.arena_file);
  const RobotDescription robot = loadRobotDescription(options_.robot_file);
  renderer_ = std::make_unique<PanoramaRenderer>(arena, robot.camera);
  snapshot_pub_ = nh.advertise<view_graph_nav::Snapshot>("snapshot", 10);
  image_pub_ = nh.advertise<sensor_msgs::Image>("snapshot_image", 2);
  ground_truth_sub_ = nh.subscribe("base_pose_ground_truth", 200, &PanoramaRendererNode::onGroundTruth, this);
  ROS_INFO("panorama_renderer: %d pixels at %.1f Hz (sim time) in arena '%s'", robot.camera.pixels, options_.rate_hz,
           arena.name.c_str());
}

void PanoramaRendererNode::onGroundTruth(const nav_msgs::Odometry& msg) {
  const ros::Time stamp = msg.header.stamp;
  const ros::Duration period(1.0 / options_.rate_hz);
  if (!started_ || stamp < next_render_ - period) {  // first message, or sim time went backwards
    next_render_ = stamp;
    started_ = true;
  }
  if (stamp < next_render_) return;
  Pose2 pose;
  if (!fromPoseMsg(msg.pose.pose, &pose)) {
    ROS_WARN_THROTTLE(1.0, "panorama_renderer: ignoring a ground-truth pose with non-finite values");
    return;
  }
  next_render_ += period;
  if (next_render_ <= stamp) next_render_ = stamp + period;  // fell behind: skip, do not burst

  const Snapshot snapshot = renderer_->render(pose, &noise_);
  view_graph_nav::Snapshot out = toSnapshotMsg(snapshot);
  out.header.stamp = stamp;
  out.header.frame_id = options_.frame_id;
  snapshot_pub_.publish(out);

  if (image_pub_.getNumSubscribers() > 0) {
    sensor_msgs::Image image;
    image.header = out.header;
    image.height = static_cast<std::uint32_t>(options_.image_rows);
    image.width = static_cast<std::uint32_t>(snapshot.size());
    image.encoding = "mono8";
    image.step = image.width;
    image.data.resize(static_cast<std::size_t>(image.height) * image.width);
    for (int r = 0; r < options_.image_rows; ++r) {
      for (int c = 0; c < snapshot.size(); ++c) {
        const double v = std::clamp(std::round(snapshot[c]), 0.0, 255.0);
        image.data[static_cast<std::size_t>(r) * image.width + static_cast<std::size_t>(c)] =
            static_cast<std::uint8_t>(v);
      }
    }
    image_pub_.publish(image);
  }
}

}  // namespace vgn
