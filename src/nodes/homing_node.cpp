// homing: combined homing and the polar motion primitive as actions; the only cmd_vel publisher.
#include <ros/ros.h>

#include "view_graph_nav/ros/homing_node.h"
#include "view_graph_nav/ros/param_loader.h"

int main(int argc, char** argv) {
  ros::init(argc, argv, "homing");
  ros::NodeHandle nh;
  ros::NodeHandle private_nh("~");
  try {
    const vgn::HomingNodeOptions options =
        vgn::parseHomingNodeOptions(vgn::privateParametersAsYaml(private_nh), vgn::parameterSource(private_nh));
    vgn::HomingNode node(options, nh);
    ros::spin();
  } catch (const std::exception& e) {
    ROS_FATAL("homing: %s", e.what());
    return 1;
  }
  return 0;
}
