// The graph_mapper node: the view graph behind services, its metric embedding, and the map → odom
// correction of REP-105. See the README for its interface.
#pragma once

#include <mutex>

#include <ros/ros.h>
#include <tf2_ros/transform_broadcaster.h>

#include "view_graph_nav/AddNode.h"
#include "view_graph_nav/AddRelation.h"
#include "view_graph_nav/GetGraph.h"
#include "view_graph_nav/GraphFile.h"
#include "view_graph_nav/Localize.h"
#include "view_graph_nav/MarkEdge.h"
#include "view_graph_nav/Optimize.h"
#include "view_graph_nav/Recalibrate.h"
#include "view_graph_nav/ViewGraph.h"
#include "view_graph_nav/graph/graph_mapper.h"
#include "view_graph_nav/graph/mapper_journal.h"
#include "view_graph_nav/ros/graph_mapper_options.h"

namespace vgn {

class GraphMapperNode {
 public:
  GraphMapperNode(const GraphMapperNodeOptions& options, ros::NodeHandle nh);

  // The whole graph as a message (also what get_graph answers).
  view_graph_nav::ViewGraph graphMessage() const;

 private:
  bool onAddNode(view_graph_nav::AddNode::Request& req, view_graph_nav::AddNode::Response& res);
  bool onAddRelation(view_graph_nav::AddRelation::Request& req, view_graph_nav::AddRelation::Response& res);
  bool onMarkEdge(view_graph_nav::MarkEdge::Request& req, view_graph_nav::MarkEdge::Response& res);
  bool onGetGraph(view_graph_nav::GetGraph::Request& req, view_graph_nav::GetGraph::Response& res);
  bool onLocalize(view_graph_nav::Localize::Request& req, view_graph_nav::Localize::Response& res);
  bool onSave(view_graph_nav::GraphFile::Request& req, view_graph_nav::GraphFile::Response& res);
  bool onLoad(view_graph_nav::GraphFile::Request& req, view_graph_nav::GraphFile::Response& res);
  bool onOptimize(view_graph_nav::Optimize::Request& req, view_graph_nav::Optimize::Response& res);
  bool onRecalibrate(view_graph_nav::Recalibrate::Request& req, view_graph_nav::Recalibrate::Response& res);
  void onTfTimer(const ros::TimerEvent& event);
  // Publishes view_graph, view_graph_markers and node_poses; `reloaded` clears old markers first.
  void publishGraph(bool reloaded);
  // Opens the journal (replaying it under options_.autoload); a journal that cannot be replayed is moved
  // aside (named in the log) and a new one started.
  void openJournal();

  GraphMapperNodeOptions options_;
  mutable std::mutex mutex_;
  GraphMapper mapper_;
  MapperJournal journal_;  // open when options_.journal is set
  ros::Publisher graph_pub_;
  ros::Publisher markers_pub_;
  ros::Publisher poses_pub_;
  std::vector<ros::ServiceServer> services_;
  ros::Timer tf_timer_;
  tf2_ros::TransformBroadcaster tf_;
  ros::Time last_tf_stamp_;  // of the last map -> odom sent (timer thread only)
};

}  // namespace vgn
