// The exploration planner of the paper's §4 (Fig. 4): route learning, route integration and route
// following, as one decision-maker that is told each step's outcome. It never drives the robot itself:
// it asks an executor for one request at a time — a polar move p = (turn, distance), optionally
// watched (every new view is shown to the planner, which may stop the move), or a combined homing trial
// to a node (Fig. 2) with the metric vector from the embedding — and writes the measurements into the
// mapper (MapperClient). The in-process runner (experiments/exploration_run) and the explorer node drive
// the same class, so the two make the same decisions given the same outcomes; same seed, same outcomes →
// same decisions, bit for bit.
//
// Relative pose relations (DESIGN "Relative pose relations"): the planner keeps one relative path
// integrator, reset at every node the robot stands at and fed with the odometry poses it is shown (the
// single-arc increment between consecutive poses, as the homing node does); it spans a whole leg, moves
// and homing trials alike. At a node the robot's heading differs from the node's recording heading by υ
// (eq. 15, from the homing trial; 0 at a node just recorded): a leg from node i (offset υ_i) that ends at
// node j (offset υ_j) with relative motion (p, Δθ) gives
//     ΔP_ij = (R(υ_i)·p, υ_i + Δθ − υ_j),   Δω_ij = υ_i + Δθ − υ_j        (eqs 9 and 16, notes §5)
// with the covariance rotated by R(υ_i) and the heading variance increased by the variances of both υ;
// two consecutive legs h → i → j give the triplet (h, i, j) (tripletFromLegs), a leg that returns to
// where the previous one started the go-and-return triplet {h, i, h}.
//
// Route learning: from an extendable node the robot drives into the bisector of its largest open angle
// (open_angle.h) for at most d_max; a new node is recorded beyond d_min when the view's dissimilarity to
// the leg's start node, 1 − d_corr (eq. 4), exceeds a threshold, and always at d_max; then the robot turns
// by β = 85° and continues (always the same sign). An obstacle before the next node is recorded becomes a
// dead-end edge at the start node (map-frame bearing of the leg) and the robot homes back to it.
// Route integration: while a watched move runs, the view is compared with the snapshots of the nodes in
// the focus region (Mahalanobis distance² of the predicted position under the leg's covariance, plus a
// base radius); a similar one stops the move and starts a homing trial to that node: on success the two
// nodes are linked (loop closure) and the robot is recalibrated there; on failure the edge is marked
// non-traversable and the robot re-localises (the mapper's localize in a region that widens with every
// attempt; after max_localize_attempts it reports `lost` and ends).
// Route following: at a node that cannot be extended, an exploration step is drawn (close a loop /
// extend / verify a non-edge or dead end / refine, with the configured probabilities), a supporting node
// is drawn from the focus subgraph (nodes within focus_hops edges), and the route to it is planned by
// Dijkstra with the number of measurements on an edge as its weight (§4: measurements spread evenly);
// each hop is a homing trial with the metric vector from the embedding, and every arrival adds a
// measurement and recalibrates. Exploration ends when no extendable node is left in reach, or at the
// node or time budget.
#pragma once

#include <cstdint>
#include <limits>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "view_graph_nav/core/geometry.h"
#include "view_graph_nav/core/random.h"
#include "view_graph_nav/core/yaml_params.h"
#include "view_graph_nav/exploration/heading_fusion.h"
#include "view_graph_nav/exploration/mapper_client.h"
#include "view_graph_nav/exploration/open_angle.h"
#include "view_graph_nav/graph/view_graph.h"
#include "view_graph_nav/motion/path_integrator.h"
#include "view_graph_nav/vision/snapshot.h"

namespace vgn {

struct ExplorationOptions {
  // Route learning (§4; notes §6/§7).
  double min_node_distance_m = 0.12;         // d_min
  double max_node_distance_m = 0.30;         // d_max
  double dissimilarity_threshold = 0.15;     // 1 − d_corr to the leg's start node that records a node beyond d_min
  double turn_after_node_rad = degToRad(85.0);  // β of Fig. 5b, always counter-clockwise
  double extendable_angle_rad = degToRad(100.0);  // largest open angle that makes a node extendable
  double min_leg_gap_rad = degToRad(40.0);   // a β-turned leg must keep this much from the node's other bearings
  int max_extensions_per_node = 6;
  // Extends the paper: a node from which this many extension legs found nothing new (blocked, or
  // homing to a node already in the graph) is no longer extendable, whatever its open angle. 0 = off.
  int max_failed_extensions = 0;
  // Extends the paper (0 steps = off: a blocked leg is a dead end at once): a watched leg blocked before
  // it recorded a node steps aside by bypass_step_m at right angles to the leg (to one side, drawn once
  // per leg) and drives on in the leg's direction, up to max_bypass_steps times; only then is it a dead
  // end. The legs leave a node along open-angle bisectors, so an opening narrower than their spacing — a
  // doorway, a gap in a barrier — is found only by a leg that happens to point into it; stepping along
  // the obstacle probes its face for one.
  int max_bypass_steps = 0;
  double bypass_step_m = 0.08;
  // Route integration.
  double recognition_similarity = 0.92;      // d_corr to a focus node that starts a homing trial
  double recognition_margin = 0.01;          // and it must beat the start node's d_corr by this much
  double min_recognition_distance_m = 0.06;  // leg length before views are compared with other nodes
  double focus_mahalanobis2 = 5.99;          // 95 % region of the leg covariance (2 dof)
  double focus_base_radius_m = 0.20;
  // Re-localisation: one homing trial per attempt, to a node similar enough (localize_choice) in a region
  // whose radius doubles with every attempt (or, when none is similar enough, to the nearest node by the
  // estimate).
  double localize_similarity = 0.85;
  int max_localize_attempts = 6;
  // Extends the paper (0 = off): when max_localize_attempts trials have failed and no obstacle is
  // within max_record_proximity, record a node where the robot stands — linked to the node it last
  // stood at by the odometry since, with that path's covariance — and explore on from it, instead of
  // ending `lost`; at most this many times without a homing success between them. A robot that slipped
  // through an opening into unmapped space, whose every trial back runs into the obstacle between,
  // then maps that space (the relation is the path integrator's, as every leg's is).
  int max_lost_nodes = 0;
  // Extends the paper (0 = off): when max_lost_nodes would record a node but an obstacle is within
  // max_record_proximity, first move away from it — turn to the bearing opposite the IR readings
  // (setIrBearings), drive escape_distance_m — and look again, up to this many times before `lost`.
  int max_clearance_moves = 0;
  // Of the candidates at least localize_similarity alike: "similarity" homes to the most similar one,
  // "nearest" to the one nearest to the pose estimate (in a wide region the most similar view may be a
  // look-alike a metre away, beyond the homing's catchment; similarity falls with distance anyway).
  std::string localize_choice = "nearest";
  // After a trial ended by repeated avoidance: turn by escape_turn, drive escape_distance. The trial
  // ends after its last avoidance episode has turned the robot to face open space, so 0 drives on into
  // that space; 180° (the earlier behaviour) turns back towards the obstacle the episode turned away from.
  double escape_distance_m = 0.08;
  double escape_turn_rad = 0.0;
  // Each further trial in a row that ends by repeated avoidance (no homing success between them) drives
  // escape_distance_m farther, up to this: a robot in a pocket behind an obstacle, whose every trial
  // runs into it, gets out of the pocket instead of using up its re-localisation attempts there.
  // Equal to escape_distance_m: always that far.
  double max_escape_distance_m = 0.32;
  // An escape that an obstacle blocks turns a further 90° counter-clockwise and drives again, up to this
  // many times (0: off): a robot in a corner faces each way once before it re-localises from there.
  int escape_retry_turns = 0;
  double max_record_proximity = 60.0;  // raw IR counts (the avoidance's clear threshold)
  // Extends the paper (0 = off: every return after a blocked leg is a homing trial): a leg blocked within
  // this distance of its start node (by the leg's path integrator) goes back along the leg by odometry
  // alone and stands at the node again without a homing trial's steps: the heading offset υ of the view
  // there against the node's snapshot (eq. 15) recalibrates the robot as a trial's end would. Over a few
  // centimetres the integrator is far more precise than homing, whose steps near the obstacle that
  // blocked the leg (a node in a gap) end in repeated avoidance. A return move that is blocked itself
  // falls back to the homing trial.
  double odometry_return_m = 0.0;
  // Extends the paper (0 = off: a blocked β-turned leg is a dead end like any other): the β-turned leg of
  // a node just recorded that is blocked within this distance of the node drives on instead in the
  // direction of the leg that recorded the node — the way the robot was going, free up to the node — as
  // the same leg from the node (its integrator runs on), and the turn's direction becomes a dead end. A
  // node recorded inside a narrow passage (a doorway, a gap in a barrier) would otherwise turn into the
  // passage's side, and every homing trial to a node there tends to end in repeated avoidance.
  double straight_on_after_blocked_turn_m = 0.0;
  // Batch optimisation of the whole graph every this many new nodes (0 = never; relaxation only).
  int optimize_every_nodes = 10;
  std::string optimize_method = "se2";
  // Route following.
  // Extends the paper (false = off): when no extendable node is left over traversable edges, route to
  // the nearest one over the edges a trial failed on too, before the straight line of the metric vector
  // (an edge was driven once, and one failed trial may have been an avoidance detour); a successful
  // trial along a non-traversable edge makes it traversable again (off: only a verify step's does).
  bool retry_failed_edges = false;
  int focus_hops = 4;
  double p_close_loop = 0.3;
  double p_extend = 0.4;
  double p_verify = 0.1;
  double p_refine = 0.2;
  double loop_distance_m = 0.35;             // close-loop steps: unlinked nodes at most this far apart
  double refine_angle_rad = degToRad(70.0);  // refine steps: nodes with an open angle at least this large
  // Measurement noise beyond the path integrator.
  double heading_offset_variance_rad2 = degToRad(5.0) * degToRad(5.0) / 12.0;  // υ, pixel quantisation
  // Where a successful homing trial leaves the robot: within this (per axis) of the node's recording
  // place. A leg that starts or ends at a node reached by homing measures from or to the robot's place,
  // not the node's, so its pose relation and triplets carry this variance per homed end (0: not modelled).
  double homing_position_stddev_m = 0.01;
  // The robot's map heading after a successful homing trial to node n: "reset" sets it to φ_n + υ (the
  // paper, eq. 15); "fused" weighs φ_n + υ against the robot's own estimate by their variances
  // (exploration/heading_fusion.h; a node's heading variance is the robot's when it recorded the node).
  std::string recalibration = "reset";
  // A successful homing trial whose recalibration would turn the robot's map heading by more than this
  // (|φ_n + υ − the estimate|) is taken for a false recognition — the image matched a look-alike, or
  // the node's heading is broken — and handled as a failed trial: no link, no recalibration (an
  // extension of the paper; the odometry alone drifts a few degrees per leg). 0 = off.
  double max_recalibration_turn_rad = degToRad(90.0);
  // The same test against the expected error (0 = off; extends the paper): a turn larger than this many
  // standard deviations of φ_n + υ − the estimate, whose variance is the robot's heading variance
  // (robotHeadingVariance), the node's and υ's — the innovation gate of the fused recalibration.
  double recalibration_gate_sigma = 0.0;
  // Extends the paper (0 = off): a successful homing trial whose last view matched the target snapshot
  // with a similarity below this, and that ended farther than max_weak_success_offset_m from where the
  // robot's pose estimate puts the node, is taken for a look-alike and handled as a failed trial — the
  // view and the path integrator both doubt it. Either alone happens in right successes too (README).
  double weak_success_similarity = 0.0;
  double max_weak_success_offset_m = 0.15;
  // Extends the paper (0 = off): before the planner extends a node (route learning's next leg, or an
  // extension step) whose heading standard deviation in the heading network exceeds this
  // (heading_fusion.h: the marginal of eq. 18 over the planner's heading measurements), it first homes
  // from it to a node within loop_distance_m whose heading is known at least twice as well — the nearest
  // one below this bound, else the best — so that the loop measures the chain's drift before the chain
  // grows. Each pair is tried once; exploration goes on from the loop's end (the anchored node stays
  // extendable for a later step).
  double max_extension_heading_stddev_rad = 0.0;
  PathIntegratorOptions relative_integrator;  // the odometry node's motion model
  // Budgets (0 = none).
  int max_nodes = 0;
  double max_time_s = 0.0;                   // since start()

  // Throws InvalidArgument naming the first offending field (d_min > d_max, probabilities that do not
  // sum to 1, negative budgets, …).
  void validate() const;
};

// Keys as the fields above, angles in degrees (`…_deg` instead of `…_rad`); unknown keys refused. The
// relative integrator is not read here: callers set it from the odometry node's motion model. The result
// is validated (ConfigError naming the source and the field).
ExplorationOptions parseExplorationOptions(const YamlReader& reader);

enum class ExplorationStep { kNone, kStart, kExtend, kCloseLoop, kVerify, kRefine, kReturn, kFollow, kRelocalize };
const char* toString(ExplorationStep step);

// One request to the executor.
struct ExplorationRequest {
  // kWait: the mapper did not answer; wait (about a second) and call next() again.
  enum class Type { kMove, kHome, kWait, kFinished };
  Type type = Type::kFinished;
  PolarMotion move;    // kMove
  bool watch = false;  // kMove: show every new view to onView(), which may stop the move
  NodeId node = -1;    // kHome: the target node (its snapshot is in the graph)
  std::optional<Eigen::Vector2d> metric_goal_odom;  // kHome: the metric vector's goal, odom frame
  ExplorationStep step = ExplorationStep::kNone;
  std::string description;  // one line for logs and feedback
  std::string end_reason;   // kFinished: explored, node_budget, time_budget, lost, mapper_unavailable
};
const char* toString(ExplorationRequest::Type type);

enum class MoveResult { kReached, kBlocked, kStopped, kFailed };
const char* toString(MoveResult result);

struct HomeResult {
  bool success = false;
  double heading_offset_rad = 0.0;  // υ at the goal (eq. 15), on success
  std::string reason;               // the Home action's reason on failure
  int avoidance_episodes = 0;       // obstacle-avoidance episodes during the trial (0 when unknown)
  // Image similarity of the trial's last view to the target snapshot (the warping estimate's; NaN when
  // unknown, and then weak_success_similarity does not apply).
  double similarity = std::numeric_limits<double>::quiet_NaN();
};

struct ExplorationStatus {
  int nodes = 0;
  int edges = 0;
  int dead_ends = 0;
  int loop_closures = 0;
  int homing_trials = 0;
  int homing_successes = 0;
  int relocalizations = 0;
  int refused_calls = 0;  // mapper calls refused or unanswered (logged by the caller)
  int implausible_recalibrations = 0;  // homing successes refused: max_recalibration_turn, the gate, weak successes
  int anchor_loops = 0;  // loops homed for max_extension_heading_stddev before an extension
  int lost_nodes = 0;    // nodes recorded where re-localisation gave up (max_lost_nodes)
  // Nodes still extendable when the run finished: after `explored`, the ones no trial could reach (every
  // route and straight trial to them failed); 0 when the map's frontier was exhausted.
  int extendable_left = 0;
  NodeId current_node = -1;  // where the robot stands, −1 while between nodes
  NodeId target_node = -1;
  ExplorationStep step = ExplorationStep::kNone;
  std::string description;
  bool finished = false;
  std::string end_reason;
  std::string last_error;  // the last refused mapper call, for the caller's (throttled) log
};

class ExplorationPlanner {
 public:
  // `mapper` outlives the planner. Throws InvalidArgument on invalid options or a null mapper.
  ExplorationPlanner(const ExplorationOptions& options, MapperClient* mapper, std::uint64_t seed);

  // Starts (or resumes) at time t_s with the robot at odometry pose `odom_pose`. With an empty graph the
  // first request records the start node; otherwise the robot first re-localises on the graph.
  // `max_nodes` / `max_time_s` replace the options' budgets when given (≥ 0).
  void start(double t_s, const Pose2& odom_pose, const Eigen::Matrix3d& odom_covariance,
             std::optional<int> max_nodes = std::nullopt, std::optional<double> max_time_s = std::nullopt);

  // The robot's odometry (odom frame) at t_s; feed every odometry message, also while nothing runs.
  // Throws InvalidArgument on a non-finite pose (state unchanged).
  void onOdometry(double t_s, const Pose2& odom_pose, const Eigen::Matrix3d& odom_covariance);

  // The next request, given the current view (taken after the robot stopped). Call when nothing runs.
  ExplorationRequest next(double t_s, const Snapshot& view);

  // The latest IR proximity readings (optional): no node is recorded on a watched leg while any reads
  // more than max_record_proximity, so that nodes keep clear of obstacles (homing to a node whose
  // place is within the avoidance's trigger distance fails by repeated avoidance).
  void onProximity(const std::vector<std::uint16_t>& ir);
  // The bearings of the IR sensors in the robot frame (rad, REP-103: counter-clockwise from ahead), in
  // the order of onProximity's readings: they give the way away from an obstacle (max_clearance_moves).
  // Without them (or with readings of another count) no clearance move is made. Throws InvalidArgument
  // on a non-finite bearing.
  void setIrBearings(std::vector<double> bearings_rad);

  // During a watched move: a new view. true = stop the move (then report kStopped).
  bool onView(double t_s, const Snapshot& view);

  // Outcomes of the request next() returned, with the view after the robot stopped.
  void onMoveFinished(double t_s, MoveResult result, const Snapshot& view);
  void onHomeFinished(double t_s, const HomeResult& result, const Snapshot& view);

  const ExplorationStatus& status() const { return status_; }
  const ExplorationOptions& options() const { return options_; }
  // The leg's relative motion since the robot last stood at a node (frame of the robot at that node).
  Pose2 legPose() const { return relative_.pose(); }
  Eigen::Matrix3d legCovariance() const { return relative_.covariance(); }
  // The robot's map pose estimate (map → odom ⊕ odometry pose).
  Pose2 mapPose();
  // The planned route (node ids, current node first), empty when none.
  const std::vector<NodeId>& route() const { return route_; }
  // What each node of the graph is to the planner now, in id order (rviz colours nodes by it):
  // extendable (its largest open angle, with nearby unlinked nodes closing their directions, is at least
  // extendable_angle_deg and it has extensions left), a dead end (not extendable and at least one
  // dead-end edge recorded at it), or closed (neither).
  enum class NodeState { kExtendable, kDeadEnd, kClosed };
  std::vector<NodeState> nodeStates();
  // Focus region of the running leg (for rviz): centre, covariance (position), radius.
  Eigen::Vector2d focusCentre() { return mapPose().position(); }
  Eigen::Matrix2d focusCovariance() const { return relative_.covariance().topLeftCorner<2, 2>(); }

 private:
  struct Leg {  // the last leg between two nodes, for triplets
    NodeId from = -1;
    NodeId to = -1;
    Pose2 delta;
    Eigen::Matrix3d covariance = Eigen::Matrix3d::Identity();  // the path integrator's (no homing ends)
    bool from_homed = false;  // the leg started at a node reached by homing
    bool to_homed = false;    // and ended at one
  };

  ExplorationRequest issue(const ExplorationRequest& request);
  ExplorationRequest finish(const std::string& reason);
  ExplorationRequest decide(double t_s, const Snapshot& view);
  ExplorationRequest decideAtNode();
  // A watched move of d_max towards `direction_map_rad` (the shape of every leg out of a node).
  ExplorationRequest legMove(double direction_map_rad, ExplorationStep step);
  ExplorationRequest extendFrom(NodeId node, double direction_map_rad, ExplorationStep step);
  ExplorationRequest homeTo(NodeId node, ExplorationStep step, const std::string& description);
  ExplorationRequest relocalize(const Snapshot& view);
  // The bypass of a blocked leg (max_bypass_steps): the step aside (lateral) or the drive on along the leg.
  ExplorationRequest bypassMove(bool lateral, ExplorationStep step);
  // straight_on_after_blocked_turn_m: the leg of `node` on in the direction of the leg that recorded it.
  ExplorationRequest straightOnMove(NodeId node);
  void addDeadEndOnce(NodeId node, double bearing_map_rad);  // unless the node has one within 10° of it
  // The move that gets the robot clear after a trial ended by repeated avoidance (unwatched); `label`
  // opens its description.
  ExplorationRequest escapeMove(double distance_m, double turn_rad, const std::string& label = "escape") const;
  // The largest of the latest IR readings (onProximity; 0 before any).
  double proximity() const;
  // The turn that faces away from what the IR sensors see (minus the readings' weighted sum of their
  // bearings); none without bearings, readings of another count or nothing seen.
  std::optional<double> turnAwayFromObstacles() const;
  // Plans the route to `target` and returns its first hop (or the step itself when already there); a
  // default request (kFinished, not issued) when the target is unreachable.
  ExplorationRequest followRouteTo(NodeId target, ExplorationStep step, NodeId other = -1);
  ExplorationRequest routeHop();
  ExplorationRequest stepAtTarget(NodeId node);
  ExplorationRequest drawStep();
  // The loop of max_extension_heading_stddev before `node` is extended; none when the node's heading is
  // known well enough or no node qualifies (heading_fusion.cpp).
  std::optional<ExplorationRequest> anchorLoop(NodeId node);

  void recordNode(const Snapshot& view);
  // homed: the robot's place is the homing's end (false: where the node was recorded).
  void arriveAt(NodeId node, double heading_offset_rad, bool homed = true);
  // odometry_return_m: the robot is back at leg_start_ by the leg's integrator; υ from `view` (eq. 15)
  // re-anchors its heading there as a homing trial's end would, unless the match is unusable or would
  // turn the heading by more than max_recalibration_turn, or the mapper does not answer (then the
  // integrator's heading stands).
  void returnedByOdometry(const Snapshot& view);
  // The heading offset to recalibrate with at `node` (υ itself unless fused; heading_fusion.h), and
  // the robot's heading variance after it.
  double recalibrationOffset(NodeId node, double heading_offset_rad);
  // The variance of φ_n + υ as a measurement of the robot's heading at `node`: the node's heading
  // variance when the planner recorded it (0 for a node it did not record) plus υ's.
  double measuredHeadingVariance(NodeId node) const;
  // The variance of φ_n + υ − the robot's heading estimate at `node` (recalibration_gate_sigma): from
  // the leg start's relative variance to `node` in the heading network, not from the two absolute ones,
  // plus the largest squared turn the gate refused since the robot last stood at a node.
  double recalibrationTurnVariance(NodeId node);
  double robotHeadingVariance() const;
  // homed: the robot reached the node by homing (recordNode: it stands where it recorded it).
  void resetLegAt(NodeId node, double heading_offset_rad, double offset_variance_rad2, bool homed);
  void optimizeIfDue();
  // Adds the leg's pose relation, heading and (with the previous leg) triplet; false when there is
  // no leg to link (no start node, or the leg returned to it). end_homed: `to` was reached by homing.
  bool linkLeg(NodeId to, double end_offset_rad, double end_offset_variance_rad2, bool end_homed);

  // Nodes reachable over traversable edges within max_hops (−1: any), breadth-first, `from` first.
  std::vector<NodeId> reachable(NodeId from, int max_hops) const;
  std::vector<NodeId> planRoute(NodeId from, NodeId to);
  // Dijkstra from `from` (stopping once `to` is settled, when given) over the traversable edges, and over
  // the non-traversable ones too when non_traversable_weight is finite (each weighing that much more).
  struct RouteTree {
    std::vector<double> cost;
    std::vector<NodeId> parent;
  };
  // Non-traversable edges in `skip` are left out either way.
  RouteTree routeTree(NodeId from, NodeId to, double non_traversable_weight,
                      const std::set<std::pair<NodeId, NodeId>>* skip = nullptr) const;
  // The nearest extendable node over all edges (the failed ones as a last resort, kRetryEdgeWeight each,
  // each failed edge retried once) and the route to it; empty when none is left to try (failed_targets_,
  // direct_failures_, retried_edges_).
  std::vector<NodeId> retryRouteToExtendable(NodeId from);
  // Neither failed since the robot last stood at a node nor tried twice without a traversable route.
  bool untriedTarget(NodeId node) const;
  bool extendable(NodeId node);
  int extendableCount();  // nodes extendable now
  int extensionsOf(NodeId node) const;
  // The node's bearings (nodeBearings) plus the directions closed by the planner, and with_nearby the
  // bearings of unlinked nodes within d_max (extension only); and their open angle.
  std::vector<double> bearingsOf(NodeId node, bool with_nearby);
  OpenAngle openAngle(NodeId node, bool with_nearby);
  Eigen::Vector2d odomGoalOf(NodeId node);
  Eigen::Matrix3d legCovarianceInMap();
  void refreshStatus();
  void noteError(const std::exception& e);
  bool budgetExhausted(double t_s, std::string* reason);

  ExplorationOptions options_;
  MapperClient* mapper_;
  Random rng_;
  ExplorationStatus status_;
  PathIntegrator relative_;
  bool has_odometry_ = false;
  Pose2 last_odom_;
  Eigen::Matrix3d odom_covariance_ = Eigen::Matrix3d::Zero();
  double start_s_ = 0.0;
  int mapper_waits_ = 0;
  // Heading variances for the fused recalibration: the robot's when it last stood at a node (leg_start_;
  // the path integrator's heading variance since is added), and each node's when it was recorded.
  double anchor_heading_variance_ = 0.0;
  double refused_turn_variance_ = 0.0;  // the largest squared turn the gate refused since the last node
  std::map<NodeId, double> node_heading_variance_;
  HeadingNetwork headings_;  // the nodes the planner recorded and its heading measurements
  std::set<std::pair<NodeId, NodeId>> anchor_pairs_;  // pairs anchorLoop has tried

  // Where the leg started: the node and the robot's heading offset υ there (with its variance).
  NodeId leg_start_ = -1;
  double leg_start_offset_rad_ = 0.0;
  double leg_start_offset_variance_ = 0.0;
  bool leg_start_homed_ = false;  // the robot reached leg_start_ by homing (not where it recorded it)
  Snapshot leg_start_view_;
  double leg_direction_map_rad_ = 0.0;
  int bypass_steps_ = 0;         // steps aside the running leg has taken (max_bypass_steps)
  double bypass_side_ = 1.0;     // +1: to the left of the leg, −1: to the right
  bool bypass_lateral_ = false;  // the move in flight is a step aside
  bool odometry_return_ = false;  // the move in flight goes back to leg_start_ by odometry (odometry_return_m)
  std::optional<Leg> previous_leg_;
  ExplorationRequest pending_;                 // the request in flight
  std::optional<ExplorationRequest> queued_;   // decided by an outcome, returned by the next next()
  NodeId recognised_ = -1;       // the node a watched move stopped for
  bool recognised_leg_ = false;  // the running trial follows a watched leg that recognised its target
  bool record_pending_ = false;  // a watched move stopped to record a node
  bool chain_ = false;           // route learning: the next leg turns by β from the node just recorded
  bool beta_leg_ = false;        // the leg in flight is that β-turned leg (straight_on_after_blocked_turn_m)
  double chain_heading_map_rad_ = 0.0;
  int localize_attempts_ = 0;
  int lost_nodes_in_a_row_ = 0;  // max_lost_nodes: since the last homing success
  int clearance_moves_ = 0;      // max_clearance_moves: since the last node recorded or homed to
  std::vector<double> ir_bearings_rad_;
  std::vector<std::uint16_t> ir_;  // the latest readings (onProximity)
  int escape_turns_ = 0;         // escape_retry_turns: of the escape under way
  int avoidance_failures_in_a_row_ = 0;  // trials ended by repeated avoidance since the last success
  std::vector<NodeId> route_;    // remaining route (current node first)
  ExplorationStep route_step_ = ExplorationStep::kNone;
  NodeId route_other_ = -1;      // close-loop / verify steps: the node to try from the route's end
  std::map<NodeId, int> extensions_;
  std::map<NodeId, int> failed_extensions_;  // extension legs from a node that recorded no new node
  std::map<NodeId, std::vector<double>> closed_directions_;  // map-frame directions of legs that found a neighbour
  std::set<std::pair<NodeId, NodeId>> tried_pairs_;
  std::set<NodeId> tried_verify_;
  std::set<NodeId> tried_refine_;
  std::map<std::pair<NodeId, NodeId>, int> edge_failures_;
  std::set<std::pair<NodeId, NodeId>> retried_edges_;  // non-traversable edges a retry route has crossed
  std::map<NodeId, int> direct_failures_;  // trials to a node without a traversable route, until it is reached
  std::set<NodeId> failed_targets_;  // homing targets that failed since the robot last stood at a node
};

}  // namespace vgn
