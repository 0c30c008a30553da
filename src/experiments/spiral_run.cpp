#include "view_graph_nav/experiments/spiral_run.h"

#include <cmath>
#include <cstdio>

#include <yaml-cpp/yaml.h>

#include "view_graph_nav/core/atomic_file.h"
#include "view_graph_nav/experiments/figures.h"

namespace vgn {

namespace {

// The odometry pose nearest in time to t (both trajectories are sorted by time).
Pose2 odometryAt(const std::vector<StampedPose>& odometry, double t, std::size_t* cursor) {
  while (*cursor + 1 < odometry.size() && odometry[*cursor + 1].t_s <= t) ++*cursor;
  return odometry[*cursor].pose;
}

}  // namespace

SpiralRunSummary summarizeSpiralRun(const SpiralRunRecord& record) {
  SpiralRunSummary s;
  s.snapshots = record.snapshots.size();
  const auto& gt = record.ground_truth;
  if (gt.size() < 2 || record.odometry.empty()) return s;
  s.duration_s = gt.back().t_s - gt.front().t_s;
  for (std::size_t i = 1; i < gt.size(); ++i) s.distance_m += (gt[i].pose.position() - gt[i - 1].pose.position()).norm();
  const Pose2 odom_from_world = inverse(record.world_from_odom);
  std::size_t cursor = 0;
  for (const StampedPose& g : gt) {
    const Pose2 truth = compose(odom_from_world, g.pose);
    const Pose2 estimate = odometryAt(record.odometry, g.t_s, &cursor);
    s.max_position_error_m = std::max(s.max_position_error_m, (truth.position() - estimate.position()).norm());
  }
  const Pose2 truth = compose(odom_from_world, gt.back().pose);
  const Pose2 estimate = odometryAt(record.odometry, gt.back().t_s, &cursor);
  s.final_position_error_m = (truth.position() - estimate.position()).norm();
  s.final_heading_error_rad = std::abs(wrapAngle(truth.theta - estimate.theta));
  return s;
}

SpiralRunSummary writeSpiralRunResults(const Arena& arena, const SpiralRunRecord& record, const std::string& folder,
                                       const std::map<std::string, std::string>& metadata) {
  makeDirectories(folder);
  const SpiralRunSummary summary = summarizeSpiralRun(record);

  std::vector<StampedPose> odometry_world;
  for (const StampedPose& p : record.odometry) odometry_world.push_back({p.t_s, compose(record.world_from_odom, p.pose)});
  writeTum(folder + "/ground_truth.tum", record.ground_truth);
  writeTum(folder + "/odometry.tum", odometry_world);

  FigurePolyline truth{{}, cv::Scalar(40, 40, 40), "true trajectory", 2};
  for (const auto& p : record.ground_truth) truth.points_m.push_back(p.pose.position());
  FigurePolyline odom{{}, cv::Scalar(40, 40, 220), "odometry estimate", 2};
  for (const auto& p : odometry_world) odom.points_m.push_back(p.pose.position());
  FigureMarkers places{{}, cv::Scalar(0, 200, 255), "snapshot places (true)", 4};
  for (const auto& s : record.snapshots) places.points_m.push_back(s.true_pose.position());
  char title[160];
  std::snprintf(title, sizeof(title), "%s: %.2f m driven, final odometry error %.1f cm / %.1f deg", arena.name.c_str(),
                summary.distance_m, 100.0 * summary.final_position_error_m, radToDeg(summary.final_heading_error_rad));
  const double ppm = std::min(800.0 / arena.width_m, 800.0 / arena.height_m);
  writePng(folder + "/trajectories.png", drawArenaFigure(arena, {truth, odom}, {places}, title, ppm));

  std::vector<Snapshot> snaps;
  for (const auto& s : record.snapshots) snaps.push_back(s.snapshot);
  writePng(folder + "/panoramas.png", drawPanoramaStrip(snaps));

  std::string csv = "t_s,true_x_m,true_y_m,true_theta_rad,odom_x_m,odom_y_m,odom_theta_rad";
  const int pixels = snaps.empty() ? 0 : snaps.front().size();
  for (int i = 0; i < pixels; ++i) csv += ",px" + std::to_string(i);
  csv += "\n";
  char buf[64];
  for (const auto& s : record.snapshots) {
    std::snprintf(buf, sizeof(buf), "%.3f", s.t_s);
    csv += buf;
    for (double v : {s.true_pose.x, s.true_pose.y, s.true_pose.theta, s.odometry_pose.x, s.odometry_pose.y,
                     s.odometry_pose.theta}) {
      std::snprintf(buf, sizeof(buf), ",%.6f", v);
      csv += buf;
    }
    for (double v : s.snapshot.values) {
      std::snprintf(buf, sizeof(buf), ",%.2f", v);
      csv += buf;
    }
    csv += "\n";
  }
  writeFileAtomically(folder + "/snapshots.csv", csv);

  YAML::Emitter out;
  out << YAML::BeginMap;
  out << YAML::Key << "arena" << YAML::Value << arena.name;
  for (const auto& kv : metadata) out << YAML::Key << kv.first << YAML::Value << kv.second;
  out << YAML::Key << "duration_s" << YAML::Value << summary.duration_s;
  out << YAML::Key << "distance_driven_m" << YAML::Value << summary.distance_m;
  out << YAML::Key << "snapshots" << YAML::Value << summary.snapshots;
  out << YAML::Key << "final_odometry_position_error_m" << YAML::Value << summary.final_position_error_m;
  out << YAML::Key << "final_odometry_heading_error_deg" << YAML::Value << radToDeg(summary.final_heading_error_rad);
  out << YAML::Key << "max_odometry_position_error_m" << YAML::Value << summary.max_position_error_m;
  out << YAML::Key << "files" << YAML::Value << YAML::BeginSeq << "trajectories.png" << "panoramas.png"
      << "ground_truth.tum" << "odometry.tum" << "snapshots.csv" << YAML::EndSeq;
  out << YAML::EndMap;
  writeFileAtomically(folder + "/summary.yaml", std::string(out.c_str()) + "\n");
  return summary;
}

}  // namespace vgn
