// The result folder of the trajectory-reconstruction experiment: per condition a TUM trajectory, the
// figure panels (Fig. 7), table.csv and results.yaml. See trajectory_reconstruction.cpp.
#include <algorithm>
#include <sstream>
#include <string>
#include <vector>

#include <opencv2/imgproc.hpp>
#include <yaml-cpp/yaml.h>

#include "view_graph_nav/core/atomic_file.h"
#include "view_graph_nav/core/errors.h"
#include "view_graph_nav/core/validation.h"
#include "view_graph_nav/experiments/figures.h"
#include "view_graph_nav/experiments/trajectory_io.h"
#include "view_graph_nav/experiments/trajectory_reconstruction.h"

namespace vgn {

void writeReconstructionResults(const ReconstructionRecord& record, const std::vector<ReconstructionResult>& results,
                                const std::string& folder) {
  makeDirectories(folder);
  const int n = static_cast<int>(record.nodes.size());
  std::vector<Eigen::Vector2d> truth_points;
  std::vector<StampedPose> truth_tum;
  for (const ReconstructionNode& node : record.nodes) {
    truth_points.push_back(node.true_pose.position());
    truth_tum.push_back({node.t_s, node.true_pose});
  }
  writeTum(folder + "/nodes_truth.tum", truth_tum);

  // Fig. 7: one panel per condition; estimates rigidly aligned to the truth (scale errors stay visible).
  const char* letters = "abcd";
  std::vector<cv::Mat> panels;
  std::ostringstream table;
  table << "condition,rmse_rigid_cm,rmse_similarity_cm,scale,heading_rmse_deg,heading_max_deg\n";
  YAML::Emitter y;
  y << YAML::BeginMap;
  y << YAML::Key << "experiment" << YAML::Value << "trajectory_reconstruction (paper 5.1, Fig. 7)";
  y << YAML::Key << "arena" << YAML::Value << record.arena.name;
  y << YAML::Key << "seed" << YAML::Value << record.seed;
  y << YAML::Key << "nodes" << YAML::Value << n;
  y << YAML::Key << "links" << YAML::Value << static_cast<int>(record.links.size());
  y << YAML::Key << "duration_s" << YAML::Value << record.duration_s;
  y << YAML::Key << "true_path_m" << YAML::Value << record.true_path_m;
  y << YAML::Key << "node_spacing_m" << YAML::Value << record.options.node_spacing_m;
  y << YAML::Key << "odometry_noise_fraction" << YAML::Value << record.options.odometry_noise_fraction;
  y << YAML::Key << "landmark_radius_m" << YAML::Value << record.options.landmark_radius_m;
  y << YAML::Key << "link_selection" << YAML::Value << "nearest node of the previous turn by true position";
  y << YAML::Key << "conditions" << YAML::Value << YAML::BeginMap;
  for (std::size_t r = 0; r < results.size(); ++r) {
    const ReconstructionResult& res = results[r];
    const std::string name = conditionName(res.condition);
    if (static_cast<int>(res.estimate.size()) != n) {
      throw InvalidArgument("writeReconstructionResults: condition " + name + " has " +
                            std::to_string(res.estimate.size()) + " poses for " + std::to_string(n) + " nodes");
    }
    std::vector<Eigen::Vector2d> aligned;
    std::vector<StampedPose> tum;
    for (int i = 0; i < n; ++i) {
      const Eigen::Vector2d p = res.rigid.alignment.apply(res.estimate[i].position());
      aligned.push_back(p);
      tum.push_back({record.nodes[i].t_s,
                     Pose2{p.x(), p.y(), wrapAngle(res.estimate[i].theta + res.rigid.alignment.rotation_rad)}});
    }
    writeTum(folder + "/nodes_" + name + ".tum", tum);
    const std::string letter(1, letters[static_cast<int>(res.condition)]);
    const std::string title = letter + ") " + name + ": rigid " +
                              formatSignificant(100.0 * res.rigid.position_rmse_m, 3) + " cm, similarity " +
                              formatSignificant(100.0 * res.similarity.position_rmse_m, 3) + " cm, scale " +
                              formatSignificant(res.scale, 3);
    FigureMarkers true_markers{truth_points, cv::Scalar(150, 150, 150), "true nodes", 4};
    FigureMarkers estimate_markers{aligned, cv::Scalar(0, 215, 255), "estimate (rigid alignment)", 3};
    FigurePolyline estimate_line{aligned, cv::Scalar(0, 160, 200), "", 1};
    panels.push_back(drawArenaFigure(record.arena, {estimate_line}, {true_markers, estimate_markers}, title, 400.0));

    table << name << "," << formatSignificant(100.0 * res.rigid.position_rmse_m, 6) << ","
          << formatSignificant(100.0 * res.similarity.position_rmse_m, 6) << ","
          << formatSignificant(res.scale, 6) << "," << formatSignificant(radToDeg(res.rigid.heading_rmse_rad), 6)
          << "," << formatSignificant(radToDeg(res.rigid.max_heading_error_rad), 6) << "\n";
    y << YAML::Key << name << YAML::Value << YAML::BeginMap;
    y << YAML::Key << "rmse_rigid_cm" << YAML::Value << 100.0 * res.rigid.position_rmse_m;
    y << YAML::Key << "rmse_similarity_cm" << YAML::Value << 100.0 * res.similarity.position_rmse_m;
    y << YAML::Key << "max_error_rigid_cm" << YAML::Value << 100.0 * res.rigid.max_position_error_m;
    y << YAML::Key << "scale" << YAML::Value << res.scale;
    y << YAML::Key << "heading_rmse_deg" << YAML::Value << radToDeg(res.rigid.heading_rmse_rad);
    y << YAML::Key << "heading_max_deg" << YAML::Value << radToDeg(res.rigid.max_heading_error_rad);
    y << YAML::Key << "triplets" << YAML::Value << res.triplets;
    y << YAML::Key << "headings" << YAML::Value << res.headings;
    if (res.condition == ReconstructionCondition::kVisionOptimised ||
        res.condition == ReconstructionCondition::kCombinedOptimised) {
      y << YAML::Key << "converged" << YAML::Value << res.report.converged;
      y << YAML::Key << "iterations" << YAML::Value << res.report.iterations;
    }
    if (!res.link_landmark_radii_m.empty()) {
      const auto [lo, hi] = std::minmax_element(res.link_landmark_radii_m.begin(), res.link_landmark_radii_m.end());
      double mean = 0.0;
      for (double v : res.link_landmark_radii_m) mean += v;
      mean /= static_cast<double>(res.link_landmark_radii_m.size());
      y << YAML::Key << "link_landmark_radius_m" << YAML::Value << YAML::Flow << YAML::BeginMap << YAML::Key
        << "mean" << YAML::Value << mean << YAML::Key << "min" << YAML::Value << *lo << YAML::Key << "max"
        << YAML::Value << *hi << YAML::EndMap;
    }
    y << YAML::EndMap;
  }
  y << YAML::EndMap << YAML::EndMap;
  writeFileAtomically(folder + "/table.csv", table.str());
  writeFileAtomically(folder + "/summary.yaml", std::string(y.c_str()) + "\n");

  if (!panels.empty()) {
    int w = 0, h = 0;
    for (const cv::Mat& p : panels) {
      w = std::max(w, p.cols);
      h = std::max(h, p.rows);
    }
    const int cols = panels.size() > 1 ? 2 : 1;
    const int rows = static_cast<int>((panels.size() + 1) / 2);
    cv::Mat figure(rows * h, cols * w, panels[0].type(), cv::Scalar(255, 255, 255));
    for (std::size_t p = 0; p < panels.size(); ++p) {
      const int r = static_cast<int>(p) / 2, c = static_cast<int>(p) % 2;
      panels[p].copyTo(figure(cv::Rect(c * w, r * h, panels[p].cols, panels[p].rows)));
    }
    writePng(folder + "/fig7.png", figure);
  }
}

}  // namespace vgn
