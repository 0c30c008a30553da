// odometry: wheel odometry with covariance (see README).
#include <ros/ros.h>

#include "view_graph_nav/ros/odometry_node.h"
#include "view_graph_nav/ros/param_loader.h"

int main(int argc, char** argv) {
  ros::init(argc, argv, "odometry");
  ros::NodeHandle nh;
  ros::NodeHandle private_nh("~");
  try {
    const vgn::OdometryOptions options =
        vgn::parseOdometryOptions(vgn::privateParametersAsYaml(private_nh), vgn::parameterSource(private_nh));
    vgn::OdometryNode node(options, nh, private_nh);
    ros::spin();
  } catch (const std::exception& e) {
    ROS_FATAL("odometry: %s", e.what());
    return 1;
  }
  return 0;
}
