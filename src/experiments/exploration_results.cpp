// Evaluation and result folder of an exploration run (summary.yaml, Figs 8, 9 and 10a, TUM files, graph).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include <opencv2/imgproc.hpp>
#include <yaml-cpp/yaml.h>

#include "view_graph_nav/core/atomic_file.h"
#include "view_graph_nav/core/errors.h"
#include "view_graph_nav/core/number_format.h"
#include "view_graph_nav/experiments/exploration_run.h"
#include "view_graph_nav/experiments/figures.h"
#include "view_graph_nav/experiments/metrics.h"
#include "view_graph_nav/graph/view_graph_io.h"

namespace vgn {

namespace {

double percentile(std::vector<double> values, double q) {
  if (values.empty()) return 0.0;
  std::sort(values.begin(), values.end());
  const double pos = q * static_cast<double>(values.size() - 1);
  const std::size_t lo = static_cast<std::size_t>(std::floor(pos));
  const std::size_t hi = std::min(values.size() - 1, lo + 1);
  return values[lo] + (pos - static_cast<double>(lo)) * (values[hi] - values[lo]);
}

// Estimated node poses (map frame) in the order of the truth, for the nodes that have one.
std::vector<Pose2> estimatedNodes(const ExplorationRecord& r) {
  std::vector<Pose2> out;
  const std::size_t n = std::min(r.node_truth.size(), static_cast<std::size_t>(r.graph.nodeCount()));
  for (std::size_t i = 0; i < n; ++i) out.push_back(r.graph.node(static_cast<NodeId>(i)).pose);
  return out;
}

std::vector<Pose2> truthNodes(const ExplorationRecord& r) {
  const std::size_t n = std::min(r.node_truth.size(), static_cast<std::size_t>(r.graph.nodeCount()));
  return {r.node_truth.begin(), r.node_truth.begin() + static_cast<long>(n)};
}

// Share of the reachable free area (cells whose centre keeps the robot's disc free, 4-connected to the
// start cell) within `radius` of a node's true position.
double coverageOf(const ExplorationRecord& r, double robot_radius_m, double cell_m, double radius_m) {
  const Arena& a = r.arena;
  const int nx = std::max(1, static_cast<int>(std::floor(a.width_m / cell_m)));
  const int ny = std::max(1, static_cast<int>(std::floor(a.height_m / cell_m)));
  auto centre = [&](int ix, int iy) {
    return Eigen::Vector2d(-a.width_m / 2 + (ix + 0.5) * cell_m, -a.height_m / 2 + (iy + 0.5) * cell_m);
  };
  std::vector<char> free(static_cast<std::size_t>(nx * ny), 0), seen(free.size(), 0);
  for (int iy = 0; iy < ny; ++iy) {
    for (int ix = 0; ix < nx; ++ix) free[static_cast<std::size_t>(iy * nx + ix)] = a.discIsFree(centre(ix, iy), robot_radius_m);
  }
  const Eigen::Vector2d s = r.world_from_map.position();
  int sx = std::clamp(static_cast<int>(std::floor((s.x() + a.width_m / 2) / cell_m)), 0, nx - 1);
  int sy = std::clamp(static_cast<int>(std::floor((s.y() + a.height_m / 2) / cell_m)), 0, ny - 1);
  std::vector<std::pair<int, int>> queue;
  if (free[static_cast<std::size_t>(sy * nx + sx)]) {
    queue.push_back({sx, sy});
    seen[static_cast<std::size_t>(sy * nx + sx)] = 1;
  }
  int reachable = 0, covered = 0;
  for (std::size_t q = 0; q < queue.size(); ++q) {
    const auto [ix, iy] = queue[q];
    ++reachable;
    const Eigen::Vector2d c = centre(ix, iy);
    for (const Pose2& p : r.node_truth) {
      if ((p.position() - c).norm() <= radius_m) {
        ++covered;
        break;
      }
    }
    const int dx[4] = {1, -1, 0, 0}, dy[4] = {0, 0, 1, -1};
    for (int k = 0; k < 4; ++k) {
      const int jx = ix + dx[k], jy = iy + dy[k];
      if (jx < 0 || jy < 0 || jx >= nx || jy >= ny) continue;
      const std::size_t idx = static_cast<std::size_t>(jy * nx + jx);
      if (!free[idx] || seen[idx]) continue;
      seen[idx] = 1;
      queue.push_back({jx, jy});
    }
  }
  return reachable > 0 ? static_cast<double>(covered) / reachable : 0.0;
}

std::vector<Eigen::Vector2d> positions(const std::vector<StampedPose>& poses, const Pose2& frame) {
  std::vector<Eigen::Vector2d> out;
  for (const StampedPose& p : poses) out.push_back(transformPoint(frame, p.pose.position()));
  return out;
}

std::vector<StampedPose> inWorld(const std::vector<StampedPose>& poses, const Pose2& world_from_map) {
  std::vector<StampedPose> out;
  for (const StampedPose& p : poses) out.push_back({p.t_s, compose(world_from_map, p.pose)});
  return out;
}

// Fig. 9: true (grey) and estimated (red) heading over time, in degrees; below, their difference with
// the paper's ±10° (over a long run the upper panel is a cloud, the lower one shows where the estimate
// went off, by how much and for how long).
cv::Mat drawHeadingFigure(const std::vector<StampedPose>& truth, const std::vector<StampedPose>& estimate) {
  const int w = 1000, upper_h = 420, lower_h = 260, left = 60, right = 20, top = 40, bottom = 50;
  const int h = upper_h + lower_h;
  cv::Mat image(h, w, CV_8UC3, cv::Scalar(255, 255, 255));
  const double t_max = truth.empty() ? 1.0 : std::max(1.0, truth.back().t_s);
  auto x_of = [&](double t) { return left + static_cast<int>(std::lround((w - left - right) * t / t_max)); };
  auto px = [&](double t, double deg) {
    return cv::Point(x_of(t), top + static_cast<int>(std::lround((upper_h - top - bottom) * (180.0 - deg) / 360.0)));
  };
  const cv::Scalar grid(225, 225, 225), ink(60, 60, 60), red(0, 0, 220);
  auto label = [&](const std::string& text, cv::Point at, double scale = 0.4) {
    cv::putText(image, text, at, cv::FONT_HERSHEY_SIMPLEX, scale, ink, 1, cv::LINE_AA);
  };
  for (int deg = -180; deg <= 180; deg += 90) {
    cv::line(image, px(0, deg), px(t_max, deg), grid, 1);
    label(std::to_string(deg), {8, px(0, deg).y + 4});
  }
  const double t_step = std::max(1.0, std::pow(10.0, std::floor(std::log10(t_max))) / 2.0);
  auto timeAxis = [&](int y_axis) {
    for (double t = 0.0; t <= t_max; t += t_step) {
      cv::line(image, {x_of(t), y_axis}, {x_of(t), y_axis + 5}, ink, 1);
      char text[32];
      std::snprintf(text, sizeof(text), "%.0f", t);
      label(text, {x_of(t) - 10, y_axis + 20});
    }
  };
  timeAxis(px(0, -180).y);
  for (const StampedPose& p : truth) cv::circle(image, px(p.t_s, radToDeg(p.pose.theta)), 2, cv::Scalar(150, 150, 150), cv::FILLED);
  for (const StampedPose& p : estimate) cv::circle(image, px(p.t_s, radToDeg(p.pose.theta)), 1, red, cv::FILLED);
  cv::putText(image, "Fig. 9: heading during exploration (grey: true, red: estimated with recalibration), deg over sim time s",
              {left, 25}, cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);

  // The difference: a range of at least ±20°, in steps of 10° up to the largest error.
  const std::vector<HeadingErrorSample> errors = headingErrors(truth, estimate);
  double largest = 0.0;
  for (const HeadingErrorSample& e : errors) largest = std::max(largest, std::abs(e.error_deg));
  const double range = std::min(180.0, std::max(20.0, 10.0 * std::ceil(largest / 10.0)));
  const int lower_top = upper_h + 30, lower_bottom = h - 40;
  auto py = [&](double deg) {
    return lower_top + static_cast<int>(std::lround((lower_bottom - lower_top) * (range - deg) / (2.0 * range)));
  };
  const double tick = range <= 40.0 ? 10.0 : range <= 90.0 ? 30.0 : 90.0;
  for (double deg = -tick * std::floor(range / tick); deg <= range + 1e-9; deg += tick) {  // through 0
    cv::line(image, {x_of(0), py(deg)}, {x_of(t_max), py(deg)}, grid, 1);
    label(formatNumber(deg), {8, py(deg) + 4});
  }
  for (double bound : {-10.0, 10.0}) cv::line(image, {x_of(0), py(bound)}, {x_of(t_max), py(bound)}, cv::Scalar(120, 120, 255), 1);
  timeAxis(py(-range));
  for (const HeadingErrorSample& e : errors) cv::circle(image, {x_of(e.t_s), py(e.error_deg)}, 1, red, cv::FILLED);
  char title[160];
  std::snprintf(title, sizeof(title), "estimated - true heading, deg (lines: +-10 deg, the paper's bound); largest |error| %.1f deg",
                largest);
  label(title, {left, upper_h + 18}, 0.5);
  return image;
}

}  // namespace

std::vector<HeadingErrorSample> headingErrors(const std::vector<StampedPose>& truth,
                                              const std::vector<StampedPose>& estimate_world) {
  std::vector<HeadingErrorSample> out;
  const std::size_t n = std::min(truth.size(), estimate_world.size());
  out.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    out.push_back({truth[i].t_s, radToDeg(wrapAngle(estimate_world[i].pose.theta - truth[i].pose.theta))});
  }
  return out;
}

ExplorationSummary summarizeExploration(const ExplorationRecord& r, double robot_radius_m, double cell_m,
                                        double coverage_radius_m) {
  ExplorationSummary s;
  s.nodes = r.graph.nodeCount();
  s.edges = static_cast<int>(r.graph.edges().size());
  for (const ViewNode& n : r.graph.nodes()) s.dead_ends += static_cast<int>(n.dead_end_bearings_rad.size());
  s.loop_closures = r.status.loop_closures;
  s.homing_trials = r.status.homing_trials;
  s.homing_successes = r.status.homing_successes;
  s.mean_degree = s.nodes > 0 ? 2.0 * s.edges / s.nodes : 0.0;
  s.coverage = coverageOf(r, robot_radius_m, cell_m, coverage_radius_m);
  const std::vector<Pose2> estimate = estimatedNodes(r), truth = truthNodes(r);
  if (estimate.size() >= 2) {
    s.node_rmse_rigid_cm = 100.0 * poseErrors(estimate, truth, false).position_rmse_m;
    const double similarity_scale = poseErrors(estimate, truth, true).alignment.scale;
    s.node_scale = similarity_scale > 0.0 ? 1.0 / similarity_scale : 0.0;
  }
  std::vector<double> heading, position, uncalibrated;
  const std::size_t n = std::min({r.trajectory_truth.size(), r.trajectory_estimated.size(),
                                  r.trajectory_uncalibrated.size()});
  for (std::size_t i = 0; i < n; ++i) {
    const Pose2& t = r.trajectory_truth[i].pose;
    const Pose2 e = compose(r.world_from_map, r.trajectory_estimated[i].pose);
    const Pose2 u = compose(r.world_from_map, r.trajectory_uncalibrated[i].pose);
    heading.push_back(std::abs(radToDeg(wrapAngle(e.theta - t.theta))));
    position.push_back(100.0 * (e.position() - t.position()).norm());
    uncalibrated.push_back(100.0 * (u.position() - t.position()).norm());
  }
  s.heading_error_max_deg = heading.empty() ? 0.0 : *std::max_element(heading.begin(), heading.end());
  s.heading_error_p95_deg = percentile(heading, 0.95);
  // Drift since the last anchoring: (odometry turn − true turn) since then, per trajectory sample.
  std::vector<double> drift;
  std::size_t k = 0;
  for (std::size_t i = 0; i < n && !r.anchorings.empty(); ++i) {
    const double t_s = r.trajectory_truth[i].t_s;
    if (t_s < r.anchorings.front().t_s) continue;
    while (k + 1 < r.anchorings.size() && r.anchorings[k + 1].t_s <= t_s) ++k;
    const AnchoringMark& m = r.anchorings[k];
    const double odometry_turn = wrapAngle(r.trajectory_uncalibrated[i].pose.theta - m.odometry_theta_rad);
    const double true_turn = wrapAngle(r.trajectory_truth[i].pose.theta - m.true_theta_rad);
    drift.push_back(std::abs(radToDeg(wrapAngle(odometry_turn - true_turn))));
  }
  s.heading_drift_max_deg = drift.empty() ? 0.0 : *std::max_element(drift.begin(), drift.end());
  s.heading_drift_p95_deg = percentile(drift, 0.95);
  s.trajectory_error_p95_cm = percentile(position, 0.95);
  s.uncalibrated_trajectory_error_p95_cm = percentile(uncalibrated, 0.95);
  s.distance_m = r.distance_m;
  s.sim_time_s = r.sim_time_s;
  s.wall_time_s = r.wall_time_s;
  s.end_reason = r.status.end_reason;
  return s;
}

void writeExplorationResults(const ExplorationRecord& r, const ExplorationSummary& s, const std::string& folder) {
  std::error_code ec;
  std::filesystem::create_directories(folder, ec);
  if (ec) throw IoError(folder + ": cannot create the folder: " + ec.message());

  YAML::Emitter y;
  y << YAML::BeginMap;
  y << YAML::Key << "experiment" << YAML::Value << "exploration (paper 4 and 5.2, Figs 8-10a)";
  y << YAML::Key << "arena" << YAML::Value << r.arena.name;
  y << YAML::Key << "seed" << YAML::Value << r.seed;
  y << YAML::Key << "nodes" << YAML::Value << s.nodes;
  y << YAML::Key << "edges" << YAML::Value << s.edges;
  y << YAML::Key << "dead_ends" << YAML::Value << s.dead_ends;
  y << YAML::Key << "loop_closures" << YAML::Value << s.loop_closures;
  y << YAML::Key << "mean_degree" << YAML::Value << s.mean_degree;
  y << YAML::Key << "homing_trials" << YAML::Value << s.homing_trials;
  y << YAML::Key << "homing_successes" << YAML::Value << s.homing_successes;
  y << YAML::Key << "coverage" << YAML::Value << s.coverage;
  y << YAML::Key << "node_rmse_rigid_cm" << YAML::Value << s.node_rmse_rigid_cm;
  y << YAML::Key << "node_scale" << YAML::Value << s.node_scale;
  y << YAML::Key << "heading_error_max_deg" << YAML::Value << s.heading_error_max_deg;
  y << YAML::Key << "heading_error_p95_deg" << YAML::Value << s.heading_error_p95_deg;
  if (!r.anchorings.empty()) {  // the in-process run knows its anchorings; the ROS client does not
    y << YAML::Key << "heading_drift_max_deg" << YAML::Value << s.heading_drift_max_deg;
    y << YAML::Key << "heading_drift_p95_deg" << YAML::Value << s.heading_drift_p95_deg;
  }
  y << YAML::Key << "trajectory_error_p95_cm" << YAML::Value << s.trajectory_error_p95_cm;
  y << YAML::Key << "uncalibrated_trajectory_error_p95_cm" << YAML::Value << s.uncalibrated_trajectory_error_p95_cm;
  y << YAML::Key << "distance_m" << YAML::Value << s.distance_m;
  y << YAML::Key << "sim_time_s" << YAML::Value << s.sim_time_s;
  y << YAML::Key << "wall_time_s" << YAML::Value << s.wall_time_s;
  y << YAML::Key << "relocalizations" << YAML::Value << r.status.relocalizations;
  y << YAML::Key << "anchor_loops" << YAML::Value << r.status.anchor_loops;
  y << YAML::Key << "lost_nodes" << YAML::Value << r.status.lost_nodes;
  y << YAML::Key << "extendable_left" << YAML::Value << r.status.extendable_left;
  y << YAML::Key << "implausible_recalibrations" << YAML::Value << r.status.implausible_recalibrations;
  y << YAML::Key << "refused_mapper_calls" << YAML::Value << r.status.refused_calls;
  y << YAML::Key << "end_reason" << YAML::Value << s.end_reason;
  y << YAML::EndMap;
  writeFileAtomically(folder + "/summary.yaml", std::string(y.c_str()) + "\n");

  // TUM files, world frame.
  const std::vector<Pose2> estimate = estimatedNodes(r), truth = truthNodes(r);
  std::vector<StampedPose> nodes_truth, nodes_estimated;
  for (std::size_t i = 0; i < truth.size(); ++i) {
    nodes_truth.push_back({static_cast<double>(i), truth[i]});
    nodes_estimated.push_back({static_cast<double>(i), compose(r.world_from_map, estimate[i])});
  }
  writeTum(folder + "/nodes_truth.tum", nodes_truth);
  writeTum(folder + "/nodes_estimated.tum", nodes_estimated);
  writeTum(folder + "/trajectory_truth.tum", r.trajectory_truth);
  const std::vector<StampedPose> estimated_world = inWorld(r.trajectory_estimated, r.world_from_map);
  writeTum(folder + "/trajectory_estimated.tum", estimated_world);
  writeTum(folder + "/trajectory_uncalibrated.tum", inWorld(r.trajectory_uncalibrated, r.world_from_map));
  saveViewGraph(r.graph, folder + "/graph.yaml");
  std::string events = "t_s,event,step,node,detail\n";
  for (const std::string& e : r.events) events += e + "\n";
  writeFileAtomically(folder + "/events.csv", events);

  // Fig. 8: the true trajectory with the path integrator, (a) without and (b) with recalibration.
  const Pose2 identity;
  const FigurePolyline true_line{positions(r.trajectory_truth, identity), cv::Scalar(0, 0, 0), "true trajectory", 1};
  const cv::Mat fig8a = drawArenaFigure(
      r.arena, {true_line, {positions(r.trajectory_uncalibrated, r.world_from_map), cv::Scalar(0, 0, 220),
                            "path integrator, no recalibration", 1}},
      {}, "Fig. 8a: without recalibration", 150.0);
  const cv::Mat fig8b = drawArenaFigure(
      r.arena, {true_line, {positions(r.trajectory_estimated, r.world_from_map), cv::Scalar(0, 0, 220),
                            "path integrator, recalibrated at nodes", 1}},
      {}, "Fig. 8b: with recalibration (graph embedding)", 150.0);
  cv::Mat fig8;
  cv::hconcat(fig8a, fig8b, fig8);
  writePng(folder + "/fig8.png", fig8);

  // Fig. 9: heading over time.
  writePng(folder + "/fig9.png", drawHeadingFigure(r.trajectory_truth, estimated_world));

  // Fig. 10a: the final graph, estimated positions rigidly aligned onto the true ones.
  Alignment align;
  if (estimate.size() >= 2) {
    std::vector<Eigen::Vector2d> e, t;
    for (std::size_t i = 0; i < estimate.size(); ++i) {
      e.push_back(estimate[i].position());
      t.push_back(truth[i].position());
    }
    align = alignPositions(e, t, false);
  }
  std::vector<FigurePolyline> lines;
  std::vector<Eigen::Vector2d> estimated_points, true_points;
  for (const ViewNode& node : r.graph.nodes()) estimated_points.push_back(align.apply(node.pose.position()));
  for (const Pose2& p : truth) true_points.push_back(p.position());
  bool labelled[2] = {false, false};
  for (const ViewEdge& e : r.graph.edges()) {
    const bool traversable = e.kind == EdgeKind::kTraversable;
    const int k = traversable ? 0 : 1;
    lines.push_back({{estimated_points[static_cast<std::size_t>(e.a)], estimated_points[static_cast<std::size_t>(e.b)]},
                     traversable ? cv::Scalar(200, 120, 40) : cv::Scalar(0, 140, 255),
                     labelled[k] ? "" : (traversable ? "edge" : "non-traversable edge"), 1});
    labelled[k] = true;
  }
  bool dead_labelled = false;
  for (const ViewNode& node : r.graph.nodes()) {
    for (double b : node.dead_end_bearings_rad) {
      const Eigen::Vector2d p = estimated_points[static_cast<std::size_t>(node.id)];
      const double world_b = b + align.rotation_rad;
      lines.push_back({{p, p + 0.06 * Eigen::Vector2d(std::cos(world_b), std::sin(world_b))}, cv::Scalar(0, 0, 0),
                       dead_labelled ? "" : "dead end", 2});
      dead_labelled = true;
    }
  }
  const cv::Mat fig10 = drawArenaFigure(
      r.arena, lines,
      {{estimated_points, cv::Scalar(120, 120, 120), "estimated node position (rigidly aligned)", 3},
       {true_points, cv::Scalar(0, 0, 220), "true recording position", 2}},
      "Fig. 10a: " + std::to_string(s.nodes) + " nodes, " + std::to_string(s.edges) + " edges, RMSE " +
          std::to_string(static_cast<int>(std::lround(s.node_rmse_rigid_cm * 10))) + " mm",
      200.0);
  writePng(folder + "/fig10a.png", fig10);
}

}  // namespace vgn
