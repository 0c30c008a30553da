// arena_sim: the Box2D arena simulator (see README).
#include <ros/ros.h>

#include "view_graph_nav/ros/arena_sim_node.h"
#include "view_graph_nav/ros/param_loader.h"

int main(int argc, char** argv) {
  ros::init(argc, argv, "arena_sim");
  ros::NodeHandle nh;
  ros::NodeHandle private_nh("~");
  try {
    const vgn::ArenaSimOptions options =
        vgn::parseArenaSimOptions(vgn::privateParametersAsYaml(private_nh), vgn::parameterSource(private_nh));
    vgn::ArenaSimNode node(options, nh, private_nh);
    node.run();
  } catch (const std::exception& e) {
    ROS_FATAL("arena_sim: %s", e.what());
    return 1;
  }
  return 0;
}
