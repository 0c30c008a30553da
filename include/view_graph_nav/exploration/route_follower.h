// Route following on a learned view graph (§5.2, Figs 10c and 11): plan with the route planner
// (skeleton + shortcuts grown from where the robot stands, route_planner.h), then drive leg by leg —
// each leg is a combined homing trial (Fig. 2) to the next node's snapshot, started with the metric
// vector from the embedding — and recalibrate the path integrator at every node reached. After a leg
// with an obstacle-avoidance episode (it still reached its node) or a failed leg (its link and the
// shortcuts from its start in about the same direction are blocked from then on) the robot re-localises on the map where needed and replans from where it is (Fig. 11b);
// after max_replans replans it gives up with `replan_limit`, after max_localize_attempts failed
// localisation trials with `lost`. The route ends with `arrived` when the homing trial to the target
// node succeeds.
//
// Executor style as the exploration planner (exploration_planner.h): the follower never drives the
// robot itself; it returns one ExplorationRequest at a time (kHome, or kFinished) and is told each
// outcome, so the in-process run (experiments/route_run) and the explorer node's `navigate` action make
// the same decisions given the same outcomes.
#pragma once

#include <set>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "view_graph_nav/core/geometry.h"
#include "view_graph_nav/exploration/exploration_planner.h"
#include "view_graph_nav/exploration/mapper_client.h"
#include "view_graph_nav/exploration/route_planner.h"
#include "view_graph_nav/vision/snapshot.h"

namespace vgn {

struct RouteFollowerStatus {
  bool finished = false;
  bool success = false;
  // arrived; or the refusal of the goal (empty_graph, unknown_node, off_map, invalid_goal), unreachable,
  // replan_limit, lost, mapper_unavailable
  std::string end_reason;
  NodeId target_node = -1;
  NodeId current_node = -1;  // where the robot stands (−1 between nodes or before localisation)
  NodeId next_node = -1;     // the leg's (or localisation trial's) target
  std::vector<NodeId> planned_route;   // the first plan (start first)
  std::vector<NodeId> route;           // the current plan from where it was made (start first)
  std::vector<bool> route_shortcut;    // per leg of `route`
  int route_index = 0;                 // route[route_index] is the node last reached on `route`
  std::vector<std::vector<NodeId>> replanned_routes;  // every replan's route, in order
  std::vector<NodeId> visited;         // nodes reached, in order (start first when known)
  int legs = 0;
  int failed_legs = 0;
  int avoidance_legs = 0;              // legs that reached their node after avoiding an obstacle
  int replans = 0;
  int localizations = 0;               // localisation trials
  int refused_calls = 0;               // mapper calls refused or unanswered (recalibrations)
  std::string last_error;
  std::string description;             // the request in flight
};

class RouteFollower {
 public:
  // `mapper` outlives the follower. Throws InvalidArgument on invalid options or a null mapper.
  RouteFollower(const RoutePlannerOptions& options, MapperClient* mapper);

  // A new route to `goal` (the previous one is dropped). `current_node` is the node the robot stands at,
  // recalibrated there (−1: unknown, the robot re-localises first). A refused goal finishes at once
  // (status().end_reason says why).
  void start(double t_s, const NavigationGoal& goal, NodeId current_node, const Pose2& odom_pose);

  void onOdometry(double t_s, const Pose2& odom_pose, const Eigen::Matrix3d& odom_covariance);
  void onProximity(const std::vector<std::uint16_t>& /*ir*/) {}
  bool onView(double /*t_s*/, const Snapshot& /*view*/) { return false; }  // no watched moves

  // The next request, given the current view (taken at rest): kHome or kFinished.
  ExplorationRequest next(double t_s, const Snapshot& view);
  void onHomeFinished(double t_s, const HomeResult& result, const Snapshot& view);
  // Never requested; ends the route (`error`) if it happens.
  void onMoveFinished(double t_s, MoveResult result, const Snapshot& view);

  const RouteFollowerStatus& status() const { return status_; }
  const RoutePlannerOptions& options() const { return options_; }
  Pose2 mapPose();

 private:
  enum class Phase { kPlan, kLeg, kLocalize, kDone };
  ExplorationRequest finish(bool success, const std::string& reason);
  ExplorationRequest plan();
  ExplorationRequest leg();
  ExplorationRequest localize(const Snapshot& view);
  ExplorationRequest homeTo(NodeId node, const std::string& description);
  void arriveAt(NodeId node, double heading_offset_rad);
  // A failed leg from → to: its link, and every shortcut from `from` within failed_leg_sector_rad of its
  // bearing (the obstacle it met likely blocks them too), are left out from now on; learned edges stay.
  void blockSector(NodeId from, NodeId to);

  RoutePlannerOptions options_;
  MapperClient* mapper_;
  RouteFollowerStatus status_;
  Phase phase_ = Phase::kDone;
  bool replanning_ = false;
  Pose2 odom_pose_;
  std::set<NodePair> blocked_;
  std::set<NodeId> failed_localize_;
  NodeId last_node_ = -1;  // the node the robot last stood at
  int localize_attempts_ = 0;
};

}  // namespace vgn
