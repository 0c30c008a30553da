#include "view_graph_nav/exploration/exploration_planner.h"

#include <algorithm>
#include <cmath>
#include <map>

#include "planner_detail.h"

#include "view_graph_nav/core/errors.h"
#include "view_graph_nav/core/number_format.h"
#include "view_graph_nav/core/validation.h"
#include "view_graph_nav/exploration/open_angle.h"
#include "view_graph_nav/motion/combined_homing.h"
#include "view_graph_nav/vision/snapshot_ops.h"

namespace vgn {

namespace {

constexpr int kMaxMapperWaits = 120;           // consecutive kWait answers before giving up
constexpr double kNegligibleReturnM = 0.005;    // odometry_return_m: a leg this short needs no move back

}  // namespace

using planner_detail::directionOpen;
using planner_detail::kCovarianceFloor;
using planner_detail::nodeName;

const char* toString(ExplorationStep step) {
  switch (step) {
    case ExplorationStep::kNone: return "none";
    case ExplorationStep::kStart: return "start";
    case ExplorationStep::kExtend: return "extend";
    case ExplorationStep::kCloseLoop: return "close_loop";
    case ExplorationStep::kVerify: return "verify";
    case ExplorationStep::kRefine: return "refine";
    case ExplorationStep::kReturn: return "return";
    case ExplorationStep::kFollow: return "follow";
    case ExplorationStep::kRelocalize: return "relocalize";
  }
  return "unknown";
}

const char* toString(ExplorationRequest::Type type) {
  switch (type) {
    case ExplorationRequest::Type::kMove: return "move";
    case ExplorationRequest::Type::kHome: return "home";
    case ExplorationRequest::Type::kWait: return "wait";
    case ExplorationRequest::Type::kFinished: return "finished";
  }
  return "unknown";
}

const char* toString(MoveResult result) {
  switch (result) {
    case MoveResult::kReached: return "reached";
    case MoveResult::kBlocked: return "blocked";
    case MoveResult::kStopped: return "stopped";
    case MoveResult::kFailed: return "failed";
  }
  return "unknown";
}

ExplorationPlanner::ExplorationPlanner(const ExplorationOptions& options, MapperClient* mapper, std::uint64_t seed)
    : options_((options.validate(), options)), mapper_(mapper), rng_(seed), relative_(options.relative_integrator) {
  if (mapper_ == nullptr) throw InvalidArgument("ExplorationPlanner: mapper is null");
}

void ExplorationPlanner::start(double t_s, const Pose2& odom_pose, const Eigen::Matrix3d& odom_covariance,
                               std::optional<int> max_nodes, std::optional<double> max_time_s) {
  if (max_nodes && *max_nodes < 0) throw InvalidArgument("ExplorationPlanner::start: max_nodes must be >= 0");
  if (max_time_s && !(*max_time_s >= 0.0 && std::isfinite(*max_time_s))) {
    throw InvalidArgument("ExplorationPlanner::start: max_time_s must be a finite number >= 0");
  }
  if (!std::isfinite(odom_pose.x) || !std::isfinite(odom_pose.y) || !std::isfinite(odom_pose.theta)) {
    throw InvalidArgument("ExplorationPlanner::start: the odometry pose is not finite");
  }
  if (max_nodes) options_.max_nodes = *max_nodes;
  if (max_time_s) options_.max_time_s = *max_time_s;
  start_s_ = t_s;
  last_odom_ = odom_pose;
  odom_covariance_ = odom_covariance;
  has_odometry_ = true;
  relative_.reset();
  anchor_heading_variance_ = kPi * kPi;  // unknown until the robot stands at a node (or records the first)
  leg_start_ = -1;
  leg_start_homed_ = false;
  previous_leg_.reset();
  queued_.reset();
  pending_ = {};
  recognised_ = -1;
  record_pending_ = false;
  odometry_return_ = false;
  chain_ = false;
  beta_leg_ = false;
  route_.clear();
  localize_attempts_ = 0;
  lost_nodes_in_a_row_ = 0;
  clearance_moves_ = 0;
  refused_turn_variance_ = 0.0;
  avoidance_failures_in_a_row_ = 0;
  mapper_waits_ = 0;
  status_.finished = false;
  status_.end_reason.clear();
  status_.current_node = -1;
  status_.target_node = -1;
}

void ExplorationPlanner::onOdometry(double /*t_s*/, const Pose2& odom_pose, const Eigen::Matrix3d& odom_covariance) {
  if (!std::isfinite(odom_pose.x) || !std::isfinite(odom_pose.y) || !std::isfinite(odom_pose.theta)) {
    throw InvalidArgument("ExplorationPlanner::onOdometry: the pose is not finite");
  }
  if (has_odometry_) relative_.addIncrement(arcIncrementBetween(last_odom_, odom_pose));
  last_odom_ = odom_pose;
  odom_covariance_ = odom_covariance;
  has_odometry_ = true;
}

Pose2 ExplorationPlanner::mapPose() { return compose(mapper_->mapFromOdom(), last_odom_); }

Eigen::Matrix3d ExplorationPlanner::legCovarianceInMap() {
  // The relative integrator's covariance is in the frame of the robot at the leg's start; rotate it into
  // the map by the robot's map heading there.
  double heading = mapPose().theta - relative_.pose().theta;
  Eigen::Matrix3d j = Eigen::Matrix3d::Identity();
  j.topLeftCorner<2, 2>() = rotation(heading);
  return j * relative_.covariance() * j.transpose();
}

void ExplorationPlanner::noteError(const std::exception& e) {
  ++status_.refused_calls;
  status_.last_error = e.what();
}

void ExplorationPlanner::refreshStatus() {
  const ViewGraph& g = mapper_->graph();
  status_.nodes = g.nodeCount();
  status_.edges = static_cast<int>(g.edges().size());
  int dead_ends = 0;
  for (const ViewNode& n : g.nodes()) dead_ends += static_cast<int>(n.dead_end_bearings_rad.size());
  status_.dead_ends = dead_ends;
}

bool ExplorationPlanner::budgetExhausted(double t_s, std::string* reason) {
  if (options_.max_nodes > 0 && mapper_->graph().nodeCount() >= options_.max_nodes) {
    *reason = "node_budget";
    return true;
  }
  if (options_.max_time_s > 0.0 && t_s - start_s_ >= options_.max_time_s) {
    *reason = "time_budget";
    return true;
  }
  return false;
}

ExplorationRequest ExplorationPlanner::finish(const std::string& reason) {
  ExplorationRequest r;
  r.type = ExplorationRequest::Type::kFinished;
  r.end_reason = reason;
  r.description = "finished: " + reason;
  status_.finished = true;
  status_.end_reason = reason;
  try {
    status_.extendable_left = extendableCount();
  } catch (const MapperUnavailable&) {
    // A mapper that is down (mapper_unavailable): the graph is not known, the count stays as it was.
  }
  status_.step = ExplorationStep::kNone;
  status_.description = r.description;
  route_.clear();
  return issue(r);
}

ExplorationRequest ExplorationPlanner::issue(const ExplorationRequest& request) {
  pending_ = request;
  status_.step = request.step;
  status_.description = request.description;
  status_.target_node = request.type == ExplorationRequest::Type::kHome ? request.node : -1;
  return request;
}

ExplorationRequest ExplorationPlanner::next(double t_s, const Snapshot& view) {
  if (status_.finished) return pending_;
  try {
    ExplorationRequest r = decide(t_s, view);
    mapper_waits_ = 0;
    refreshStatus();
    return r;
  } catch (const MapperUnavailable& e) {
    noteError(e);
    if (++mapper_waits_ > kMaxMapperWaits) return finish("mapper_unavailable");
    ExplorationRequest r;
    r.type = ExplorationRequest::Type::kWait;
    r.step = status_.step;
    r.description = std::string("waiting for the mapper: ") + e.what();
    return issue(r);
  }
}

ExplorationRequest ExplorationPlanner::decide(double t_s, const Snapshot& view) {
  std::string reason;
  if (budgetExhausted(t_s, &reason)) return finish(reason);
  if (queued_) {
    const ExplorationRequest r = *queued_;
    queued_.reset();
    return issue(r);
  }
  const ViewGraph& g = mapper_->graph();
  if (g.nodeCount() == 0) {
    const NodeId id = mapper_->addNode(view, last_odom_, odom_covariance_);
    node_heading_variance_[id] = anchor_heading_variance_ = 0.0;  // the map's frame
    resetLegAt(id, 0.0, 0.0, false);
    status_.current_node = id;
    if (budgetExhausted(t_s, &reason)) return finish(reason);
  }
  if (status_.current_node < 0) return relocalize(view);
  return decideAtNode();
}

ExplorationRequest ExplorationPlanner::decideAtNode() {
  const NodeId n = status_.current_node;
  if (route_.size() > 1 && route_.front() == n) return routeHop();
  if (route_.size() == 1 && route_.front() == n) {
    route_.clear();
    return stepAtTarget(n);
  }
  route_.clear();
  if (chain_ || extendable(n)) {
    if (auto anchor = anchorLoop(n)) {
      chain_ = false;
      return *anchor;
    }
  }
  if (chain_) {
    // Route learning: turn by β from the direction of the leg that recorded this node.
    chain_ = false;
    const double direction = wrapAngle(chain_heading_map_rad_ + options_.turn_after_node_rad);
    if (extensionsOf(n) < options_.max_extensions_per_node &&
        directionOpen(bearingsOf(n, false), direction, options_.min_leg_gap_rad)) {
      const ExplorationRequest r = extendFrom(n, direction, ExplorationStep::kExtend);
      beta_leg_ = true;
      return r;
    }
  }
  if (extendable(n)) return extendFrom(n, openAngle(n, true).bisector_rad, ExplorationStep::kExtend);
  return drawStep();
}

void ExplorationPlanner::onProximity(const std::vector<std::uint16_t>& ir) { ir_ = ir; }

double ExplorationPlanner::proximity() const {
  return ir_.empty() ? 0.0 : static_cast<double>(*std::max_element(ir_.begin(), ir_.end()));
}

void ExplorationPlanner::setIrBearings(std::vector<double> bearings_rad) {
  for (std::size_t i = 0; i < bearings_rad.size(); ++i) {
    if (!std::isfinite(bearings_rad[i])) {
      throw InvalidArgument("ExplorationPlanner::setIrBearings: bearing of sensor " + std::to_string(i) +
                            " is not finite");
    }
  }
  ir_bearings_rad_ = std::move(bearings_rad);
}

std::optional<double> ExplorationPlanner::turnAwayFromObstacles() const {
  if (ir_bearings_rad_.empty() || ir_.size() != ir_bearings_rad_.size()) return std::nullopt;
  Eigen::Vector2d seen = Eigen::Vector2d::Zero();
  for (std::size_t i = 0; i < ir_.size(); ++i) {
    seen += static_cast<double>(ir_[i]) * Eigen::Vector2d(std::cos(ir_bearings_rad_[i]), std::sin(ir_bearings_rad_[i]));
  }
  if (seen.norm() <= 0.0) return std::nullopt;
  return std::atan2(-seen.y(), -seen.x());
}

bool ExplorationPlanner::onView(double /*t_s*/, const Snapshot& view) {
  if (pending_.type != ExplorationRequest::Type::kMove || !pending_.watch || leg_start_ < 0) return false;
  if (view.values.size() != leg_start_view_.values.size() || view.values.empty()) return false;
  const double d = relative_.pose().position().norm();
  double start_similarity = 0.0;
  try {
    start_similarity = dCorr(view, leg_start_view_);
  } catch (const InvalidArgument&) {
    return false;  // an unusable view: wait for the next one
  }
  // Route integration: a view similar to a stored one in the focus region starts a homing trial.
  if (d >= options_.min_recognition_distance_m) {
    try {
      const std::vector<LocalizeCandidate> candidates =
          mapper_->localize(view, mapPose(), legCovarianceInMap() + kCovarianceFloor * Eigen::Matrix3d::Identity(),
                            options_.focus_mahalanobis2, options_.focus_base_radius_m);
      for (const LocalizeCandidate& c : candidates) {
        if (c.node == leg_start_) continue;
        if (c.similarity >= options_.recognition_similarity &&
            c.similarity >= start_similarity + options_.recognition_margin) {
          recognised_ = c.node;
          return true;
        }
        break;  // best first: the best other node is not similar enough
      }
    } catch (const std::exception& e) {
      noteError(e);
    }
  }
  // Route learning: beyond d_min a dissimilar view is recorded as a new node — unless the estimate says
  // the place is mapped already (a node closer than d_min): then the robot homes to that node instead
  // (§4: at a global scope distinctiveness comes from the pose estimates), which keeps the node density
  // bounded and closes the loop.
  if (d >= options_.min_node_distance_m && 1.0 - start_similarity > options_.dissimilarity_threshold &&
      proximity() <= options_.max_record_proximity) {
    NodeId nearest = -1;
    try {
      const Eigen::Vector2d here = mapPose().position();
      double best = options_.min_node_distance_m;
      for (const ViewNode& n : mapper_->graph().nodes()) {
        const double dn = (n.pose.position() - here).norm();
        if (n.id != leg_start_ && dn < best) {
          best = dn;
          nearest = n.id;
        }
      }
    } catch (const MapperUnavailable& e) {
      noteError(e);  // the graph is not known: drive on (at d_max the node is recorded, or the call refused)
      return false;
    }
    if (nearest >= 0) {
      recognised_ = nearest;
    } else {
      record_pending_ = true;
    }
    return true;
  }
  return false;
}

void ExplorationPlanner::onMoveFinished(double /*t_s*/, MoveResult result, const Snapshot& view) {
  if (pending_.type != ExplorationRequest::Type::kMove) return;
  const NodeId recognised = recognised_;
  const bool record = record_pending_;
  recognised_ = -1;
  record_pending_ = false;
  const bool escape = !pending_.watch;
  const ExplorationStep step = pending_.step;
  const bool lateral = bypass_lateral_;
  bypass_lateral_ = false;
  pending_.type = ExplorationRequest::Type::kWait;  // consumed
  const bool odometry_return = odometry_return_;
  odometry_return_ = false;
  const bool beta_leg = beta_leg_;
  beta_leg_ = false;
  if (escape) {
    if (odometry_return && result == MoveResult::kReached && leg_start_ >= 0) {
      returnedByOdometry(view);  // back where the leg started, by the leg's own integrator
      return;
    }
    status_.current_node = -1;  // re-localise next
    if (step == ExplorationStep::kRelocalize && result == MoveResult::kBlocked &&
        escape_turns_ < options_.escape_retry_turns) {
      ++escape_turns_;
      ExplorationRequest r = escapeMove(pending_.move.distance_m, 0.5 * kPi);
      r.description += " (blocked: turned " + std::to_string(90 * escape_turns_) + " deg in all)";
      queued_ = r;
      return;
    }
    if (step == ExplorationStep::kReturn && leg_start_ >= 0) {
      try {
        queued_ = homeTo(leg_start_, ExplorationStep::kReturn, "return to " + nodeName(leg_start_) + " after an obstacle");
      } catch (const MapperUnavailable& e) {
        noteError(e);  // no metric goal without the graph: re-localise once the mapper answers
      }
    }
    return;
  }
  try {
    if (result == MoveResult::kStopped && recognised >= 0) {
      if (leg_start_ >= 0) ++failed_extensions_[leg_start_];
      status_.current_node = -1;
      recognised_leg_ = true;
      queued_ = homeTo(recognised, ExplorationStep::kCloseLoop,
                       "route integration: home to " + nodeName(recognised) + " from the leg of " + nodeName(leg_start_));
      pending_.type = ExplorationRequest::Type::kWait;
      return;
    }
    // A step aside that ended where it should: drive on along the leg.
    if (lateral && result == MoveResult::kReached && leg_start_ >= 0) {
      queued_ = bypassMove(false, step);
      return;
    }
    // At d_max a node is recorded, unless an obstacle is within the IR's reach there: a node that close
    // to an obstacle could not be homed to (avoidance would end every trial), so the leg counts as a
    // dead end like a blocked one.
    if ((result == MoveResult::kStopped && record) ||
        (result == MoveResult::kReached && proximity() <= options_.max_record_proximity)) {
      recordNode(view);
      return;
    }
    if (result == MoveResult::kStopped) {  // stopped from outside (pause): off the map until re-localised
      status_.current_node = -1;
      return;
    }
    // Blocked (or failed) before a new node was recorded: step aside and on (max_bypass_steps) …
    const NodeId start = leg_start_;
    if (start < 0) {
      status_.current_node = -1;
      return;
    }
    if (result == MoveResult::kBlocked && !lateral && bypass_steps_ < options_.max_bypass_steps) {
      if (bypass_steps_ == 0) bypass_side_ = rng_.uniform(0.0, 1.0) < 0.5 ? 1.0 : -1.0;
      ++bypass_steps_;
      bypass_lateral_ = true;
      queued_ = bypassMove(true, step);
      return;
    }
    // … or a dead-end edge at the start node: a β-turned leg blocked at once drives on the way the robot
    // came (straight_on_after_blocked_turn_m), any other goes back.
    addDeadEndOnce(start, leg_direction_map_rad_);
    const double out = relative_.pose().position().norm();
    if (beta_leg && result == MoveResult::kBlocked && options_.straight_on_after_blocked_turn_m > 0.0 &&
        out <= options_.straight_on_after_blocked_turn_m) {
      queued_ = straightOnMove(start);
      return;
    }
    ++failed_extensions_[start];
    status_.current_node = -1;
    // Back along the leg first (the way is known to be free; a homing trial that starts in front of the
    // obstacle would begin with an avoidance episode), then home to the node — or, within
    // odometry_return_m of it, all the way back by odometry and no trial.
    const bool by_odometry = options_.odometry_return_m > 0.0 && out <= options_.odometry_return_m;
    if (by_odometry && out < kNegligibleReturnM) {
      returnedByOdometry(view);  // the leg never left the node
      return;
    }
    const double back = by_odometry ? out : out - options_.min_recognition_distance_m;
    if (back > 0.0) {
      ExplorationRequest r;
      r.type = ExplorationRequest::Type::kMove;
      const Pose2 leg = relative_.pose();  // in the frame of the robot at the node
      r.move.turn_rad = wrapAngle(std::atan2(-leg.y, -leg.x) - leg.theta);
      r.move.distance_m = back;
      r.watch = false;
      r.step = ExplorationStep::kReturn;
      r.description = "back along the leg to " + nodeName(start) + (by_odometry ? " by odometry" : "") +
                      " after an obstacle";
      odometry_return_ = by_odometry;
      queued_ = r;
    } else {
      queued_ = homeTo(start, ExplorationStep::kReturn, "return to " + nodeName(start) + " after an obstacle");
    }
    pending_.type = ExplorationRequest::Type::kWait;
  } catch (const MapperUnavailable& e) {
    noteError(e);
    status_.current_node = -1;
  } catch (const InvalidArgument& e) {
    noteError(e);
    status_.current_node = -1;
  }
}

void ExplorationPlanner::onHomeFinished(double /*t_s*/, const HomeResult& result, const Snapshot& /*view*/) {
  if (pending_.type != ExplorationRequest::Type::kHome) return;
  const NodeId target = pending_.node;
  pending_.type = ExplorationRequest::Type::kWait;  // consumed
  ++status_.homing_trials;
  if (!result.success) recognised_leg_ = false;
  try {
    bool implausible = false;
    if (result.success && mapper_->graph().hasNode(target)) {
      const Pose2 node = mapper_->graph().node(target).pose;
      const Pose2 robot = mapPose();
      const double turn = wrapAngle(node.theta + result.heading_offset_rad - robot.theta);
      const double gate = options_.recalibration_gate_sigma * std::sqrt(recalibrationTurnVariance(target));
      const bool too_far = options_.max_recalibration_turn_rad > 0.0 && std::abs(turn) > options_.max_recalibration_turn_rad;
      // A weak match far from where the path integrator puts the node: a look-alike (both doubt it).
      const double offset = (node.position() - robot.position()).norm();
      const bool weak = std::isfinite(result.similarity) && result.similarity < options_.weak_success_similarity &&
                        offset > options_.max_weak_success_offset_m;
      const bool turn_refused = too_far || (gate > 0.0 && std::abs(turn) > gate);
      implausible = turn_refused || weak;
      if (implausible) ++status_.implausible_recalibrations;
      if (turn_refused) {
        // A refused turn is also evidence against the robot's own heading: the next trial's gate
        // allows for it, so that two successes agreeing on a turn are taken even when the first is not.
        if (!too_far) refused_turn_variance_ = std::max(refused_turn_variance_, turn * turn);
        status_.last_error = "homing trial to " + nodeName(target) + " refused: its recalibration would turn the "
                             "heading by " + formatNumber(std::round(radToDeg(turn))) + " deg" +
                             (too_far ? "" : " (gate " + formatNumber(std::round(radToDeg(gate))) + " deg)");
      } else if (weak) {
        status_.last_error = "homing trial to " + nodeName(target) + " refused: its last view matched with similarity " +
                             formatSignificant(result.similarity, 3) + " only, " +
                             formatNumber(std::round(100.0 * offset)) + " cm from where the pose estimate puts the node";
      }
    }
    if (result.success && mapper_->graph().hasNode(target) && !implausible) {
      ++status_.homing_successes;
      direct_failures_.erase(target);
      arriveAt(target, result.heading_offset_rad);
      if (route_.size() > 1 && route_[1] == target) route_.erase(route_.begin());
      return;
    }
    // §4: a failed trial marks the edge non-traversable and the robot re-localises. An edge the robot
    // has traversed before is marked only after a second failure: one trial forced off by obstacle
    // avoidance does not cut a learned route (nor strand the robot at a node with one edge).
    failed_targets_.insert(target);
    if (leg_start_ >= 0 && leg_start_ != target && mapper_->graph().hasNode(target)) {
      const ViewEdge* e = mapper_->graph().findEdge(leg_start_, target);
      const std::pair<NodeId, NodeId> key{std::min(leg_start_, target), std::max(leg_start_, target)};
      const bool learned = e != nullptr && e->kind == EdgeKind::kTraversable;
      if (!learned || ++edge_failures_[key] >= 2) mapper_->markEdge(leg_start_, target, EdgeKind::kNonTraversable);
    }
  } catch (const MapperUnavailable& e) {
    noteError(e);
  } catch (const InvalidArgument& e) {
    noteError(e);
  }
  route_.clear();
  status_.current_node = -1;
  if (result.reason == "repeated_avoidance") {
    // Forced off repeatedly by obstacles: first get clear a little (unwatched, the move stops at an
    // obstacle ahead), then re-localise from there; farther with each such trial in a row.
    ++avoidance_failures_in_a_row_;
    escape_turns_ = 0;
    queued_ = escapeMove(std::min(options_.max_escape_distance_m,
                                  options_.escape_distance_m * static_cast<double>(avoidance_failures_in_a_row_)),
                         options_.escape_turn_rad);
  }
}

}  // namespace vgn
