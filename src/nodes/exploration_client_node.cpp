// exploration_client: sends the explore goal and writes the result folder of `vgn explore` (see README).
#include <ros/ros.h>

#include "view_graph_nav/ros/exploration_client_node.h"
#include "view_graph_nav/ros/param_loader.h"

int main(int argc, char** argv) {
  ros::init(argc, argv, "exploration_client");
  ros::NodeHandle nh;
  ros::NodeHandle private_nh("~");
  int status = 0;
  try {
    const vgn::ExplorationClientOptions options = vgn::parseExplorationClientOptions(
        vgn::privateParametersAsYaml(private_nh), vgn::parameterSource(private_nh));
    ros::AsyncSpinner spinner(2);
    spinner.start();
    vgn::ExplorationClient client(options, nh);
    status = client.run() ? 0 : 1;
    spinner.stop();  // no callback may run into the client while it is destroyed
  } catch (const std::exception& e) {
    ROS_FATAL("exploration_client: %s", e.what());
    status = 1;
  }
  ros::shutdown();
  return status;
}
