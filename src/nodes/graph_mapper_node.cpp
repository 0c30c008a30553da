// graph_mapper: the view graph and its metric embedding (see README).
#include <ros/ros.h>

#include "view_graph_nav/ros/graph_mapper_node.h"
#include "view_graph_nav/ros/param_loader.h"

int main(int argc, char** argv) {
  ros::init(argc, argv, "graph_mapper");
  ros::NodeHandle nh;
  ros::NodeHandle private_nh("~");
  try {
    const vgn::GraphMapperNodeOptions options = vgn::parseGraphMapperNodeOptions(
        vgn::privateParametersAsYaml(private_nh), vgn::parameterSource(private_nh));
    vgn::GraphMapperNode node(options, nh);
    ros::spin();
  } catch (const std::exception& e) {
    ROS_FATAL("graph_mapper: %s", e.what());
    return 1;
  }
  return 0;
}
