// reconstruction_driver: the §5.1 trajectory-reconstruction experiment through the nodes (see README).
#include <ros/ros.h>

#include "view_graph_nav/ros/param_loader.h"
#include "view_graph_nav/ros/reconstruction_driver_node.h"

int main(int argc, char** argv) {
  ros::init(argc, argv, "reconstruction_driver");
  ros::NodeHandle nh;
  ros::NodeHandle private_nh("~");
  int status = 0;
  try {
    const vgn::ReconstructionDriverOptions options = vgn::parseReconstructionDriverOptions(
        vgn::privateParametersAsYaml(private_nh), vgn::parameterSource(private_nh));
    ros::AsyncSpinner spinner(2);
    spinner.start();
    vgn::ReconstructionDriver driver(options, nh);
    status = driver.run() ? 0 : 1;
  } catch (const std::exception& e) {
    ROS_FATAL("reconstruction_driver: %s", e.what());
    status = 1;
  }
  ros::shutdown();
  return status;
}
