// explorer: the exploration planner of section 4 behind the `explore` action (see README).
#include <ros/ros.h>

#include "view_graph_nav/ros/explorer_node.h"
#include "view_graph_nav/ros/param_loader.h"

int main(int argc, char** argv) {
  ros::init(argc, argv, "explorer");
  ros::NodeHandle nh;
  ros::NodeHandle private_nh("~");
  try {
    const vgn::ExplorerNodeOptions options =
        vgn::parseExplorerNodeOptions(vgn::privateParametersAsYaml(private_nh), vgn::parameterSource(private_nh));
    // The exploration loop runs in the action's own thread and blocks on service calls and actions;
    // the spinner serves odom and snapshot meanwhile.
    ros::AsyncSpinner spinner(2);
    spinner.start();
    vgn::ExplorerNode node(options, nh, private_nh);
    ros::waitForShutdown();
    spinner.stop();
  } catch (const std::exception& e) {
    ROS_FATAL("explorer: %s", e.what());
    return 1;
  }
  return 0;
}
