// One homing trial in process (paper §2, the S^h of eq. 2): the simulated robot (Box2D world,
// encoders, IR), the panorama renderer at the true pose, wheel odometry and the combined homing
// controller, wired as the ROS nodes wire them — the controller sees only odometry poses, IR readings
// and stamped snapshots — and stepped on one clock. Same options and seed → the same trial, bit for
// bit.
//
// Timing, as in the node graph: physics at 1/simulation.step_s, encoders and IR at their simulation
// rates, the controller at control_rate_hz, snapshots at snapshot_rate_hz (every one rendered, or with
// render_on_demand only those the controller is waiting for — it ignores the others, so the trial is
// the same apart from the image-noise draws, and much cheaper).
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "view_graph_nav/core/geometry.h"
#include "view_graph_nav/experiments/trajectory_io.h"
#include "view_graph_nav/motion/combined_homing.h"
#include "view_graph_nav/motion/path_integrator.h"
#include "view_graph_nav/sim/arena.h"
#include "view_graph_nav/robot/robot_description.h"
#include "view_graph_nav/sim/simulation.h"
#include "view_graph_nav/sim/panorama_renderer.h"
#include "view_graph_nav/vision/warping.h"

namespace vgn {

struct HomingTrialOptions {
  CombinedHomingOptions homing;
  SimulationOptions simulation;    // its seed is replaced by one derived from the trial seed
  PathIntegratorOptions odometry;  // the odometry node's motion model (config/odometry.yaml)
  std::string method = "warping";  // or "min-warping"
  WarpingOptions warping;
  double control_rate_hz = 20.0;
  double snapshot_rate_hz = 10.0;
  bool render_on_demand = true;
  bool image_noise = true;        // the camera's noise_stddev on every snapshot
  double max_duration_s = 400.0;  // sim-time safety net (the controller ends earlier by itself)
  double path_sample_s = 0.1;     // sampling of the recorded true path (0: no path)

  // Throws InvalidArgument naming the first offending field.
  void validate() const;
};

// The place to home to: its snapshot and, for the evaluation only, its true pose.
struct HomingTarget {
  Pose2 pose;  // world frame
  Snapshot snapshot;
};

struct HomingTrialResult {
  bool success = false;  // the controller's own verdict (ρ* = 0 twice)
  HomingFailure reason = HomingFailure::kNone;
  bool timed_out = false;  // ended by max_duration_s (the controller was still running)
  std::string message;
  int iterations = 0;
  int avoidance_episodes = 0;
  int snapshots_rendered = 0;
  int contact_steps = 0;                 // physics steps with the robot touching a wall or an obstacle
  double duration_s = 0.0;               // sim time
  Pose2 start_pose;                      // world frame
  Pose2 final_pose;                      // true, world frame
  Pose2 final_odometry_pose;             // odometry frame (origin at the start pose)
  double final_error_m = 0.0;            // |final − target| in the plane
  double final_heading_error_rad = 0.0;  // wrap(θ_final − θ_target)
  // Relative path integrator of the controller, and the true pose change (start frame).
  Pose2 pose_change;
  Eigen::Matrix3d pose_change_covariance = Eigen::Matrix3d::Zero();
  Pose2 true_pose_change;
  bool has_heading_offset = false;
  double heading_offset_rad = 0.0;  // υ (eq. 15) estimated at success
  double last_similarity = 0.0;
  std::vector<StampedPose> path;  // true poses, world frame
};

// Runs trials against one arena, robot and option set. Holds the renderer and the homing method (its
// precomputed tables), so many trials (a catchment map) share them. run() is const and does not
// share mutable state between calls.
class HomingTrialRunner {
 public:
  // Throws InvalidArgument on invalid options or an unknown homing method. The arena is assumed valid.
  HomingTrialRunner(const Arena& arena, const RobotDescription& robot, const HomingTrialOptions& options);

  // The snapshot the robot records at `pose`: rendered with image noise drawn from `seed` (unless
  // image_noise is false). Throws InvalidArgument for a pose outside the arena.
  Snapshot recordSnapshot(const Pose2& pose, std::uint64_t seed) const;
  // A noise-free rendering (for d_corr maps and liv).
  Snapshot renderClean(const Pose2& pose) const;

  // Teleports the robot to `start` and homes to `target`. With a metric goal (world frame; converted
  // into the odometry frame, whose origin is the start pose) the metric-vector phase comes first.
  // Throws InvalidArgument when the start pose is not free (the reason from the world).
  HomingTrialResult run(const HomingTarget& target, const Pose2& start, std::uint64_t seed,
                        const std::optional<Eigen::Vector2d>& metric_goal_world = std::nullopt) const;

  const Arena& arena() const { return arena_; }
  const RobotDescription& robot() const { return robot_; }
  const HomingTrialOptions& options() const { return options_; }
  const PanoramaRenderer& renderer() const { return renderer_; }
  std::shared_ptr<const SnapshotHoming> homing() const { return homing_; }

 private:
  Arena arena_;
  RobotDescription robot_;
  HomingTrialOptions options_;
  PanoramaRenderer renderer_;
  std::shared_ptr<const SnapshotHoming> homing_;
};

// Convenience: records the home snapshot at `home_pose` (noise from the seed) and runs one trial.
HomingTrialResult runHomingTrial(const Arena& arena, const RobotDescription& robot, const Pose2& home_pose,
                                 const Pose2& start, const HomingTrialOptions& options, std::uint64_t seed);

}  // namespace vgn
