// panorama_renderer: the simulated 72-pixel panoramic camera (see README).
#include <ros/ros.h>

#include "view_graph_nav/ros/panorama_renderer_node.h"
#include "view_graph_nav/ros/param_loader.h"

int main(int argc, char** argv) {
  ros::init(argc, argv, "panorama_renderer");
  ros::NodeHandle nh;
  ros::NodeHandle private_nh("~");
  try {
    const vgn::PanoramaRendererOptions options = vgn::parsePanoramaRendererOptions(
        vgn::privateParametersAsYaml(private_nh), vgn::parameterSource(private_nh));
    vgn::PanoramaRendererNode node(options, nh);
    ros::spin();
  } catch (const std::exception& e) {
    ROS_FATAL("panorama_renderer: %s", e.what());
    return 1;
  }
  return 0;
}
