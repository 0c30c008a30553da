// spiral_demo: drives the spiral of Fig. 6 (right) and writes the demo's result folder (see README).
#include <ros/ros.h>

#include "view_graph_nav/ros/param_loader.h"
#include "view_graph_nav/ros/spiral_demo_node.h"

int main(int argc, char** argv) {
  ros::init(argc, argv, "spiral_demo");
  ros::NodeHandle nh;
  ros::NodeHandle private_nh("~");
  try {
    const vgn::SpiralDemoOptions options =
        vgn::parseSpiralDemoOptions(vgn::privateParametersAsYaml(private_nh), vgn::parameterSource(private_nh));
    vgn::SpiralDemoNode node(options, nh);
    ros::spin();
  } catch (const std::exception& e) {
    ROS_FATAL("spiral_demo: %s", e.what());
    return 1;
  }
  return 0;
}
