// The record of a spiral run (the demo of the foundation: Fig. 6 right) and its result folder.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "view_graph_nav/experiments/trajectory_io.h"
#include "view_graph_nav/sim/arena.h"
#include "view_graph_nav/vision/snapshot.h"

namespace vgn {

struct RecordedSnapshot {
  double t_s = 0.0;
  Snapshot snapshot;
  Pose2 true_pose;      // world frame
  Pose2 odometry_pose;  // odom frame
};

struct SpiralRunRecord {
  std::vector<StampedPose> ground_truth;  // world frame
  std::vector<StampedPose> odometry;      // odom frame
  std::vector<RecordedSnapshot> snapshots;
  Pose2 world_from_odom;                  // where odom's origin lies in the world (the start pose)
};

struct SpiralRunSummary {
  double duration_s = 0.0;
  double distance_m = 0.0;              // true path length
  double final_position_error_m = 0.0;  // odometry vs truth, in the odom frame
  double final_heading_error_rad = 0.0;
  double max_position_error_m = 0.0;
  std::size_t snapshots = 0;
};

SpiralRunSummary summarizeSpiralRun(const SpiralRunRecord& record);

// Writes into `folder` (created if missing): trajectories.png, panoramas.png, ground_truth.tum and
// odometry.tum (both in the world frame), snapshots.csv and summary.yaml (with `metadata` added).
// Every file is written atomically. Returns the summary.
SpiralRunSummary writeSpiralRunResults(const Arena& arena, const SpiralRunRecord& record, const std::string& folder,
                                       const std::map<std::string, std::string>& metadata);

}  // namespace vgn
