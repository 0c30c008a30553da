#include "view_graph_nav/ros/graph_mapper_node.h"

#include <cmath>
#include <cstdio>

#include <geometry_msgs/PoseArray.h>
#include <geometry_msgs/TransformStamped.h>
#include <visualization_msgs/MarkerArray.h>

#include "view_graph_nav/core/errors.h"
#include "view_graph_nav/core/physical_limits.h"
#include "view_graph_nav/ros/conversions.h"

namespace vgn {

namespace {

GraphMapperOptions mapperOptions(const GraphMapperNodeOptions& o) {
  GraphMapperOptions m = o.solver;
  m.snapshot_pixels = o.snapshot_pixels;
  return m;
}

// Runs `f`, turning core exceptions into success = false and the message.
template <typename Response, typename F>
bool answer(Response& res, const char* service, F f) {
  try {
    f();
    res.success = true;
  } catch (const std::exception& e) {
    res.success = false;
    res.message = escapedForMessage(e.what(), 1000);  // the core escapes what it quotes; this is the last guard
    ROS_WARN("graph_mapper: %s refused: %s", service, res.message.c_str());
  }
  return true;
}

// The answer to a call that repeats the last accepted record (see MapperJournal::repeatsLast).
constexpr const char* kRetryNote =
    " (the same request as the last one accepted: a retry after a lost answer, not applied again)";

geometry_msgs::Point point(const Eigen::Vector2d& p, double z = 0.0) {
  geometry_msgs::Point q;
  q.x = p.x();
  q.y = p.y();
  q.z = z;
  return q;
}

}  // namespace

GraphMapperNode::GraphMapperNode(const GraphMapperNodeOptions& options, ros::NodeHandle nh)
    : options_(options), mapper_(mapperOptions(options)) {
  graph_pub_ = nh.advertise<view_graph_nav::ViewGraph>("view_graph", 1, /*latch=*/true);
  markers_pub_ = nh.advertise<visualization_msgs::MarkerArray>("view_graph_markers", 1, /*latch=*/true);
  poses_pub_ = nh.advertise<geometry_msgs::PoseArray>("node_poses", 1, /*latch=*/true);
  openJournal();  // before the services: nothing is accepted before the old graph is back
  // ~graph_file seeds a fresh start; a respawned mapper has it (and everything since) in its journal.
  if (!options_.graph_file.empty() && mapper_.graph().nodeCount() == 0) {
    mapper_.load(options_.graph_file);  // ConfigError / IoError end the node with the reason
    if (journal_.isOpen()) journal_.restartFrom(mapper_);
    ROS_INFO("graph_mapper: loaded %d nodes from %s", mapper_.graph().nodeCount(), options_.graph_file.c_str());
  }
  services_.push_back(nh.advertiseService("add_node", &GraphMapperNode::onAddNode, this));
  services_.push_back(nh.advertiseService("add_relation", &GraphMapperNode::onAddRelation, this));
  services_.push_back(nh.advertiseService("mark_edge", &GraphMapperNode::onMarkEdge, this));
  services_.push_back(nh.advertiseService("get_graph", &GraphMapperNode::onGetGraph, this));
  services_.push_back(nh.advertiseService("localize", &GraphMapperNode::onLocalize, this));
  services_.push_back(nh.advertiseService("save_graph", &GraphMapperNode::onSave, this));
  services_.push_back(nh.advertiseService("load_graph", &GraphMapperNode::onLoad, this));
  services_.push_back(nh.advertiseService("optimize", &GraphMapperNode::onOptimize, this));
  services_.push_back(nh.advertiseService("recalibrate", &GraphMapperNode::onRecalibrate, this));
  tf_timer_ = nh.createTimer(ros::Duration(1.0 / options_.tf_rate_hz), &GraphMapperNode::onTfTimer, this);
  publishGraph(true);
  ROS_INFO("graph_mapper: ready (map frame '%s', odom frame '%s')", options_.map_frame.c_str(),
           options_.odom_frame.c_str());
}

bool GraphMapperNode::onAddNode(view_graph_nav::AddNode::Request& req, view_graph_nav::AddNode::Response& res) {
  std::lock_guard<std::mutex> lock(mutex_);
  res.id = -1;
  answer(res, "add_node", [&] {
    const Pose2 pose = requirePose2DMsg(req.odometry_pose, "odometry_pose");
    const Snapshot snapshot = fromSnapshotMsg(req.snapshot);
    const Eigen::Matrix3d covariance = fromArray9(req.odometry_covariance);
    const std::string record = MapperJournal::nodeRecord(snapshot, pose, covariance);
    if (journal_.repeatsLast(record)) {  // the answer to this very call was lost: answer it again
      res.id = mapper_.graph().nodeCount() - 1;
      res.message = "node " + std::to_string(res.id) + kRetryNote;
      return;
    }
    res.id = mapper_.addNode(snapshot, pose, covariance);
    journal_.append(record);
    res.message = "node " + std::to_string(res.id);
  });
  if (res.success) publishGraph(false);
  return true;
}

bool GraphMapperNode::onAddRelation(view_graph_nav::AddRelation::Request& req,
                                    view_graph_nav::AddRelation::Response& res) {
  std::lock_guard<std::mutex> lock(mutex_);
  answer(res, "add_relation", [&] {
    RelaxationReport report;
    // Applies a measurement unless it repeats the last record (a retry whose answer was lost).
    const auto apply = [&](const std::string& record, const auto& add) {
      if (journal_.repeatsLast(record)) {
        res.message = std::string("added") + kRetryNote;
        return false;
      }
      report = add();
      journal_.append(record);
      return true;
    };
    bool applied = true;
    if (req.type == view_graph_nav::AddRelation::Request::POSE_RELATION) {
      const auto& m = req.pose_relation;
      PoseRelation r;
      r.from = m.from;
      r.to = m.to;
      r.delta = requirePose2DMsg(m.delta, "pose relation: delta");
      r.covariance = fromArray9(m.covariance);
      applied = apply(MapperJournal::poseRelationRecord(r), [&] { return mapper_.addPoseRelation(r); });
    } else if (req.type == view_graph_nav::AddRelation::Request::TRIPLET) {
      const auto& m = req.triplet;
      TripletMeasurement t;
      t.i = m.i;
      t.j = m.j;
      t.k = m.k;
      t.x_j = {m.x_j[0], m.x_j[1]};
      t.x_k = {m.x_k[0], m.x_k[1]};
      for (int r = 0; r < 4; ++r) {
        for (int c = 0; c < 4; ++c) t.covariance(r, c) = m.covariance[static_cast<std::size_t>(4 * r + c)];
      }
      applied = apply(MapperJournal::tripletRecord(t), [&] { return mapper_.addTriplet(t); });
    } else if (req.type == view_graph_nav::AddRelation::Request::HEADING) {
      HeadingMeasurement h;
      h.from = req.heading.from;
      h.to = req.heading.to;
      h.delta_rad = req.heading.delta_rad;
      h.variance_rad2 = req.heading.variance_rad2;
      applied = apply(MapperJournal::headingRecord(h), [&] { return mapper_.addHeading(h); });
    } else {
      throw InvalidArgument("unknown relation type " + std::to_string(req.type) +
                            " (expected POSE_RELATION=0, TRIPLET=1 or HEADING=2)");
    }
    res.relaxation_updates = report.node_updates;
    if (!applied) return;
    char buffer[128];
    std::snprintf(buffer, sizeof(buffer), "added; relaxation: %d node updates, %.2e m moved in %.2f ms%s",
                  report.node_updates, report.total_move_m, 1e3 * report.time_s, report.capped ? " (capped)" : "");
    res.message = buffer;
  });
  if (res.success) publishGraph(false);
  return true;
}

bool GraphMapperNode::onMarkEdge(view_graph_nav::MarkEdge::Request& req, view_graph_nav::MarkEdge::Response& res) {
  std::lock_guard<std::mutex> lock(mutex_);
  answer(res, "mark_edge", [&] {
    switch (req.kind) {
      case view_graph_nav::MarkEdge::Request::TRAVERSABLE:
        mapper_.markEdge(req.a, req.b, EdgeKind::kTraversable);
        journal_.markEdge(req.a, req.b, EdgeKind::kTraversable);
        break;
      case view_graph_nav::MarkEdge::Request::NON_TRAVERSABLE:
        mapper_.markEdge(req.a, req.b, EdgeKind::kNonTraversable);
        journal_.markEdge(req.a, req.b, EdgeKind::kNonTraversable);
        break;
      case view_graph_nav::MarkEdge::Request::DEAD_END: {
        const std::string record = MapperJournal::deadEndRecord(req.a, req.bearing_rad);
        if (journal_.repeatsLast(record)) {  // marking an edge twice is harmless; a dead end would double
          res.message = std::string("marked") + kRetryNote;
          return;
        }
        mapper_.addDeadEnd(req.a, req.bearing_rad);
        journal_.append(record);
        break;
      }
      default:
        throw InvalidArgument("unknown edge kind " + std::to_string(req.kind));
    }
    res.message = "marked";
  });
  if (res.success) publishGraph(false);
  return true;
}

bool GraphMapperNode::onGetGraph(view_graph_nav::GetGraph::Request&, view_graph_nav::GetGraph::Response& res) {
  std::lock_guard<std::mutex> lock(mutex_);
  res.graph = graphMessage();
  res.map_from_odom = toPose2DMsg(mapper_.mapFromOdom());
  res.success = true;
  res.message = std::to_string(res.graph.nodes.size()) + " nodes, " + std::to_string(res.graph.edges.size()) + " edges";
  return true;
}

bool GraphMapperNode::onLocalize(view_graph_nav::Localize::Request& req, view_graph_nav::Localize::Response& res) {
  std::lock_guard<std::mutex> lock(mutex_);
  return answer(res, "localize", [&] {
    const Pose2 pose = requirePose2DMsg(req.pose, "pose");
    const auto ranked = mapper_.localize(fromSnapshotMsg(req.snapshot), pose, fromArray9(req.covariance),
                                         req.mahalanobis2, req.radius_m);
    for (const auto& c : ranked) {
      res.node_ids.push_back(c.node);
      res.similarities.push_back(c.similarity);
    }
    res.message = std::to_string(ranked.size()) + " candidates";
  });
}

bool GraphMapperNode::onSave(view_graph_nav::GraphFile::Request& req, view_graph_nav::GraphFile::Response& res) {
  std::lock_guard<std::mutex> lock(mutex_);
  return answer(res, "save_graph", [&] {
    mapper_.save(req.path);
    res.message = "saved " + std::to_string(mapper_.graph().nodeCount()) + " nodes to " + req.path;
    if (journal_.isOpen()) res.message += " (journal: " + std::to_string(journal_.records()) + " records)";
  });
}

bool GraphMapperNode::onLoad(view_graph_nav::GraphFile::Request& req, view_graph_nav::GraphFile::Response& res) {
  std::lock_guard<std::mutex> lock(mutex_);
  answer(res, "load_graph", [&] {
    mapper_.load(req.path);
    journal_.restartFrom(mapper_);
    res.message = "loaded " + std::to_string(mapper_.graph().nodeCount()) + " nodes from " + req.path;
  });
  if (res.success) publishGraph(true);
  return true;
}

bool GraphMapperNode::onOptimize(view_graph_nav::Optimize::Request& req, view_graph_nav::Optimize::Response& res) {
  std::lock_guard<std::mutex> lock(mutex_);
  answer(res, "optimize", [&] {
    const SolveReport r = mapper_.optimize(req.method);
    journal_.optimize(req.method);
    res.iterations = r.iterations;
    res.final_cost = r.final_cost;
    res.time_s = r.time_s;
    res.message = r.message;
  });
  if (res.success) publishGraph(false);
  return true;
}

bool GraphMapperNode::onRecalibrate(view_graph_nav::Recalibrate::Request& req,
                                    view_graph_nav::Recalibrate::Response& res) {
  std::lock_guard<std::mutex> lock(mutex_);
  return answer(res, "recalibrate", [&] {
    const Pose2 pose = requirePose2DMsg(req.odometry_pose, "odometry_pose");
    mapper_.recalibrate(req.node_id, pose, req.heading_offset_rad);
    journal_.recalibrate(req.node_id, pose, req.heading_offset_rad);
    res.message = "recalibrated at node " + std::to_string(req.node_id);
  });
}

void GraphMapperNode::openJournal() {
  if (options_.journal.empty()) {
    ROS_INFO("graph_mapper: no journal (~journal is empty): the graph is lost with the process");
    return;
  }
  try {
    const JournalReplay r = journal_.open(options_.journal, options_.autoload, &mapper_);
    if (!r.warning.empty()) ROS_WARN("graph_mapper: %s", r.warning.c_str());
    if (options_.autoload) {
      ROS_INFO("graph_mapper: reloaded %d nodes (%d records) from the journal %s", mapper_.graph().nodeCount(),
               r.records, options_.journal.c_str());
    } else {
      ROS_INFO("graph_mapper: ~autoload is false: started a new journal %s", options_.journal.c_str());
    }
  } catch (const ConfigError& e) {
    const std::string aside = options_.journal + ".unreadable-" + std::to_string(ros::WallTime::now().sec);
    std::rename(options_.journal.c_str(), aside.c_str());
    ROS_ERROR("graph_mapper: cannot replay the journal (%s); moved it to %s and started an empty graph",
              e.what(), aside.c_str());
    mapper_ = GraphMapper(mapperOptions(options_));
    journal_.open(options_.journal, false, &mapper_);
  }
}

void GraphMapperNode::onTfTimer(const ros::TimerEvent&) {
  Pose2 map_from_odom;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    map_from_odom = mapper_.mapFromOdom();
  }
  geometry_msgs::TransformStamped t;
  t.header.stamp = ros::Time::now() + ros::Duration(options_.tf_future_s);
  // A sim-time timer catches up in bursts when /clock jumps: one transform per stamp (tf2 warns about
  // TF_REPEATED_DATA otherwise).
  if (t.header.stamp <= last_tf_stamp_) return;
  last_tf_stamp_ = t.header.stamp;
  t.header.frame_id = options_.map_frame;
  t.child_frame_id = options_.odom_frame;
  t.transform = toTransformMsg(map_from_odom);
  tf_.sendTransform(t);
}

view_graph_nav::ViewGraph GraphMapperNode::graphMessage() const {
  view_graph_nav::ViewGraph msg;
  msg.header.stamp = ros::Time::now();
  msg.header.frame_id = options_.map_frame;
  const ViewGraph& g = mapper_.graph();
  for (const ViewNode& n : g.nodes()) {
    view_graph_nav::ViewGraphNode m;
    m.id = n.id;
    m.pose.x = n.pose.x;
    m.pose.y = n.pose.y;
    m.pose.theta = n.pose.theta;
    m.snapshot.assign(n.snapshot.values.begin(), n.snapshot.values.end());
    m.dead_end_bearings = n.dead_end_bearings_rad;
    msg.nodes.push_back(m);
  }
  for (const ViewEdge& e : g.edges()) {
    view_graph_nav::ViewGraphEdge m;
    m.a = e.a;
    m.b = e.b;
    m.kind = e.kind == EdgeKind::kTraversable ? view_graph_nav::ViewGraphEdge::TRAVERSABLE
                                              : view_graph_nav::ViewGraphEdge::NON_TRAVERSABLE;
    m.measurements = mapper_.measurementsOn(e.a, e.b);
    msg.edges.push_back(m);
  }
  return msg;
}

void GraphMapperNode::publishGraph(bool reloaded) {
  const view_graph_nav::ViewGraph msg = graphMessage();
  graph_pub_.publish(msg);

  geometry_msgs::PoseArray poses;
  poses.header = msg.header;
  for (const ViewNode& n : mapper_.graph().nodes()) poses.poses.push_back(toPoseMsg(n.pose));
  poses_pub_.publish(poses);

  visualization_msgs::MarkerArray markers;
  auto base = [&](const std::string& ns, int type) {
    visualization_msgs::Marker m;
    m.header = msg.header;
    m.ns = ns;
    m.id = 0;
    m.type = type;
    m.action = visualization_msgs::Marker::ADD;
    m.pose.orientation.w = 1.0;
    m.color.a = 1.0f;
    return m;
  };
  if (reloaded) {
    visualization_msgs::Marker clear;
    clear.header = msg.header;
    clear.action = visualization_msgs::Marker::DELETEALL;
    markers.markers.push_back(clear);
  }
  const ViewGraph& g = mapper_.graph();
  visualization_msgs::Marker nodes = base("nodes", visualization_msgs::Marker::SPHERE_LIST);
  nodes.scale.x = nodes.scale.y = nodes.scale.z = options_.node_marker_size_m;
  nodes.color.r = 1.0f;
  nodes.color.g = 0.8f;
  nodes.color.b = 0.0f;
  for (const ViewNode& n : g.nodes()) nodes.points.push_back(point(n.pose.position(), 0.01));
  visualization_msgs::Marker traversable = base("edges_traversable", visualization_msgs::Marker::LINE_LIST);
  traversable.scale.x = 0.006;
  traversable.color.r = traversable.color.g = traversable.color.b = 0.9f;
  visualization_msgs::Marker blocked = base("edges_non_traversable", visualization_msgs::Marker::LINE_LIST);
  blocked.scale.x = 0.004;
  blocked.color.r = 0.9f;
  blocked.color.g = blocked.color.b = 0.2f;
  for (const ViewEdge& e : g.edges()) {
    auto& m = e.kind == EdgeKind::kTraversable ? traversable : blocked;
    m.points.push_back(point(g.node(e.a).pose.position(), 0.005));
    m.points.push_back(point(g.node(e.b).pose.position(), 0.005));
  }
  visualization_msgs::Marker dead_ends = base("dead_ends", visualization_msgs::Marker::LINE_LIST);
  dead_ends.scale.x = 0.006;
  dead_ends.color.r = 1.0f;
  dead_ends.color.g = 0.4f;
  dead_ends.color.b = 0.0f;
  for (const ViewNode& n : g.nodes()) {
    for (double bearing : n.dead_end_bearings_rad) {
      dead_ends.points.push_back(point(n.pose.position(), 0.005));
      dead_ends.points.push_back(
          point(n.pose.position() + 0.06 * Eigen::Vector2d(std::cos(bearing), std::sin(bearing)), 0.005));
    }
  }
  // An empty list goes out as DELETE, so that rviz drops what it showed before (an ADD without points
  // is an error in rviz).
  for (auto* m : {&nodes, &traversable, &blocked, &dead_ends}) {
    if (m->points.empty()) m->action = visualization_msgs::Marker::DELETE;
    markers.markers.push_back(*m);
  }
  markers_pub_.publish(markers);
}

}  // namespace vgn
