#include "view_graph_nav/experiments/catchment.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <utility>

#include <opencv2/imgproc.hpp>
#include <yaml-cpp/yaml.h>

#include "view_graph_nav/core/atomic_file.h"
#include "view_graph_nav/core/errors.h"
#include "view_graph_nav/core/validation.h"
#include "view_graph_nav/core/random.h"
#include "view_graph_nav/experiments/figures.h"
#include "view_graph_nav/vision/snapshot_ops.h"

namespace vgn {

namespace {

// Lattice points place + (i, j)·spacing within `radius` of the place, row by row.
std::vector<Eigen::Vector2d> latticeDisc(const Eigen::Vector2d& centre, double spacing, double radius) {
  std::vector<Eigen::Vector2d> points;
  const int n = static_cast<int>(std::floor(radius / spacing + 1e-9));
  for (int j = -n; j <= n; ++j) {
    for (int i = -n; i <= n; ++i) {
      const Eigen::Vector2d offset(i * spacing, j * spacing);
      if (offset.norm() <= radius + 1e-9) points.push_back(centre + offset);
    }
  }
  return points;
}

// Whether the robot (body radius + margin) fits at p.
bool poseFree(const Arena& arena, const Eigen::Vector2d& p, double radius) {
  return arena.containsWithMargin(p, radius) && arena.discIsFree(p, radius);
}

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t m = v.size() / 2;
  return v.size() % 2 == 1 ? v[m] : 0.5 * (v[m - 1] + v[m]);
}

std::string fixed(double v, int digits) {
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "%.*f", digits, v);
  return buffer;
}

std::string binLabel(const DistanceBin& b) {
  return fixed(100.0 * b.from_m, 0) + "-" + fixed(100.0 * b.to_m, 0) + "cm";
}

}  // namespace

void CatchmentOptions::validate() const {
  if (!std::isfinite(place.x) || !std::isfinite(place.y) || !std::isfinite(place.theta)) {
    throw InvalidArgument("CatchmentOptions: place: expected a finite pose");
  }
  trial.validate();
  requirePositive("CatchmentOptions", "grid_spacing_m", grid_spacing_m);
  requireNonNegative("CatchmentOptions", "grid_radius_m", grid_radius_m);
  requireNonNegative("CatchmentOptions", "start_clearance_m", start_clearance_m);
  requirePositive("CatchmentOptions", "success_radius_m", success_radius_m);
  if (!std::isfinite(homing_range_threshold) || homing_range_threshold < -1.0 ||
      homing_range_threshold > 1.0) {
    throw InvalidArgument("CatchmentOptions: homing_range_threshold: expected an NCC in [-1, 1], got " +
                          formatNumber(homing_range_threshold));
  }
  requireNonNegative("CatchmentOptions", "homing_range_spacing_m", homing_range_spacing_m);
  requirePositive("CatchmentOptions", "uncertainty_spacing_m", uncertainty_spacing_m);
  requireNonNegative("CatchmentOptions", "uncertainty_radius_m", uncertainty_radius_m);
  requirePositive("CatchmentOptions", "liv_step_m", liv_step_m);
  if (distance_bin_edges_m.size() == 1) {
    throw InvalidArgument(
        "CatchmentOptions: distance_bin_edges_m: expected none (the default) or at least two "
        "edges, got one");
  }
  for (std::size_t i = 0; i < distance_bin_edges_m.size(); ++i) {
    const double e = distance_bin_edges_m[i];
    if (!std::isfinite(e) || e < 0.0 || (i > 0 && !(e > distance_bin_edges_m[i - 1]))) {
      throw InvalidArgument("CatchmentOptions: distance_bin_edges_m[" + std::to_string(i) +
                            "]: expected non-negative, strictly increasing edges, got " + formatNumber(e));
    }
  }
}

CatchmentResult measureCatchment(const Arena& arena, const RobotDescription& robot,
                                 const CatchmentOptions& options, std::uint64_t seed) {
  const auto wall_start = std::chrono::steady_clock::now();
  options.validate();
  const double body = robot.drive.body_radius_m;
  if (!poseFree(arena, options.place.position(), body)) {
    throw InvalidArgument("measureCatchment: place (" + formatNumber(options.place.x) + ", " +
                          formatNumber(options.place.y) + ") is not free for the robot's disc");
  }
  const HomingTrialRunner runner(arena, robot, options.trial);
  const double rho_zero = options.trial.homing.success_distance_ratio + 1e-12;
  Random rng(seed);

  CatchmentResult r;
  r.arena = arena;
  r.options = options;
  r.seed = seed;
  r.snapshot = runner.recordSnapshot(options.place, rng.childSeed());
  const HomingTarget target{options.place, r.snapshot};

  // Trials from the start grid (eq. 2) and d_corr at each start (eq. 5). Every cell draws its heading
  // and seeds, free or not, so that the streams do not depend on which cells are skipped.
  for (const Eigen::Vector2d& p :
       latticeDisc(options.place.position(), options.grid_spacing_m, options.grid_radius_m)) {
    const double heading = rng.uniform(-kPi, kPi);
    const std::uint64_t view_seed = rng.childSeed();
    const std::uint64_t trial_seed = rng.childSeed();
    if (!poseFree(arena, p, body + options.start_clearance_m)) {
      ++r.skipped_starts;
      continue;
    }
    CatchmentStart s;
    s.start = {p.x(), p.y(), heading};
    s.distance_m = (p - options.place.position()).norm();
    s.d_corr = dCorr(r.snapshot, runner.recordSnapshot(s.start, view_seed));
    s.in_homing_range = s.d_corr > options.homing_range_threshold;
    s.trial = runner.run(target, s.start, trial_seed);
    s.in_catchment = s.trial.success && s.trial.final_error_m <= options.success_radius_m;
    r.starts.push_back(std::move(s));
  }

  // H on the finer grid, over the square that holds the start disc.
  if (options.homing_range_spacing_m > 0.0) {
    const double half = options.grid_radius_m + 0.5 * options.grid_spacing_m;
    for (const Eigen::Vector2d& p :
         latticeDisc(options.place.position(), options.homing_range_spacing_m, half * std::sqrt(2.0))) {
      const Eigen::Vector2d d = p - options.place.position();
      const double heading = rng.uniform(-kPi, kPi);
      const std::uint64_t view_seed = rng.childSeed();
      if (std::max(std::abs(d.x()), std::abs(d.y())) > half + 1e-9 || !poseFree(arena, p, body)) continue;
      r.homing_range_grid.push_back(
          {p, dCorr(r.snapshot, runner.recordSnapshot({p.x(), p.y(), heading}, view_seed))});
    }
  }

  // U (eq. 6): ρ* of the warping against the snapshot on the fine grid.
  for (const Eigen::Vector2d& p :
       latticeDisc(options.place.position(), options.uncertainty_spacing_m, options.uncertainty_radius_m)) {
    const double heading = rng.uniform(-kPi, kPi);
    const std::uint64_t view_seed = rng.childSeed();
    if (!poseFree(arena, p, body)) continue;
    const HomingEstimate e =
        runner.homing()->estimate(r.snapshot, runner.recordSnapshot({p.x(), p.y(), heading}, view_seed));
    r.uncertainty_grid.push_back({p, e.distance_ratio});
    if (e.distance_ratio <= rho_zero) {
      ++r.uncertainty_count;
      r.uncertainty_max_distance_m =
          std::max(r.uncertainty_max_distance_m, (p - options.place.position()).norm());
    }
  }
  const double u_cell = options.uncertainty_spacing_m * options.uncertainty_spacing_m;
  r.uncertainty_area_m2 = r.uncertainty_count * u_cell;
  r.uncertainty_radius_m = std::sqrt(r.uncertainty_area_m2 / kPi);

  // liv (eq. 7) at the place, noise-free, same heading.
  const double h = options.liv_step_m;
  const Pose2& q = options.place;
  r.liv = localImageVariation(
      runner.renderClean({q.x + h, q.y, q.theta}), runner.renderClean({q.x - h, q.y, q.theta}),
      runner.renderClean({q.x, q.y + h, q.theta}), runner.renderClean({q.x, q.y - h, q.theta}), h);

  // Statistics.
  std::vector<double> edges = options.distance_bin_edges_m;
  if (edges.empty()) {
    const int count = std::max(1, static_cast<int>(std::ceil(options.grid_radius_m / 0.1 - 1e-9)));
    for (int i = 0; i <= count; ++i) edges.push_back(static_cast<double>(i) / 10.0);
  }
  for (std::size_t i = 0; i + 1 < edges.size(); ++i) r.bins.push_back({edges[i], edges[i + 1], 0, 0});
  std::vector<double> errors;
  for (const CatchmentStart& s : r.starts) {
    if (s.trial.success) {
      ++r.successes;
      r.success_max_distance_m = std::max(r.success_max_distance_m, s.trial.final_error_m);
    }
    if (s.in_catchment) {
      ++r.catchment_count;
      errors.push_back(s.trial.final_error_m);
    }
    if (s.in_homing_range) {
      ++r.homing_range_count;
      if (s.in_catchment) ++r.homing_range_in_catchment;
    }
    for (std::size_t b = 0; b < r.bins.size(); ++b) {
      const bool last = b + 1 == r.bins.size();
      if (s.distance_m >= r.bins[b].from_m - 1e-9 &&
          (s.distance_m < r.bins[b].to_m - 1e-9 || (last && s.distance_m <= r.bins[b].to_m + 1e-9))) {
        ++r.bins[b].trials;
        if (s.in_catchment) ++r.bins[b].in_catchment;
        break;
      }
    }
  }
  r.catchment_area_m2 = r.catchment_count * options.grid_spacing_m * options.grid_spacing_m;
  r.share_of_h_in_c = r.homing_range_count > 0
                          ? static_cast<double>(r.homing_range_in_catchment) / r.homing_range_count
                          : 0.0;
  r.success_rate =
      r.starts.empty() ? 0.0 : static_cast<double>(r.successes) / static_cast<double>(r.starts.size());
  r.final_error_median_m = median(errors);
  r.final_error_worst_m = errors.empty() ? 0.0 : *std::max_element(errors.begin(), errors.end());
  r.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  return r;
}

cv::Mat drawCatchmentMap(const CatchmentResult& r) {
  const Arena& arena = r.arena;
  const CatchmentOptions& o = r.options;
  const Eigen::Vector2d place = o.place.position();
  std::vector<FigurePolyline> lines;
  std::vector<FigureMarkers> markers;

  auto circle = [&](double radius, const cv::Scalar& color, const std::string& label, int thickness) {
    FigurePolyline c{{}, color, label, thickness};
    for (int k = 0; k <= 72; ++k) {
      const double a = k * kTwoPi / 72;
      c.points_m.push_back(place + radius * Eigen::Vector2d(std::cos(a), std::sin(a)));
    }
    lines.push_back(std::move(c));
  };

  // Trial paths (thin, light), by outcome.
  bool path_labelled = false;
  for (const CatchmentStart& s : r.starts) {
    FigurePolyline path{{},
                        s.in_catchment ? cv::Scalar(170, 215, 170) : cv::Scalar(170, 170, 225),
                        path_labelled ? "" : "trial paths",
                        1};
    path_labelled = true;
    for (const StampedPose& p : s.trial.path) path.points_m.push_back(p.pose.position());
    lines.push_back(std::move(path));
  }

  // Boundary of H on its grid: the edges between a member cell and a non-member (or unmeasured) one.
  if (!r.homing_range_grid.empty() && o.homing_range_spacing_m > 0.0) {
    const double g = o.homing_range_spacing_m;
    std::map<std::pair<int, int>, bool> member;
    for (const GridValue& v : r.homing_range_grid) {
      const Eigen::Vector2d d = (v.position - place) / g;
      member[{static_cast<int>(std::lround(d.x())), static_cast<int>(std::lround(d.y()))}] =
          v.value > o.homing_range_threshold;
    }
    bool labelled = false;
    const int di[4] = {1, -1, 0, 0};
    const int dj[4] = {0, 0, 1, -1};
    for (const auto& [cell, inside] : member) {
      if (!inside) continue;
      for (int k = 0; k < 4; ++k) {
        const auto it = member.find({cell.first + di[k], cell.second + dj[k]});
        if (it != member.end() && it->second) continue;
        const Eigen::Vector2d c =
            place + g * Eigen::Vector2d(cell.first + 0.5 * di[k], cell.second + 0.5 * dj[k]);
        const Eigen::Vector2d along = 0.5 * g * Eigen::Vector2d(dj[k], di[k]);
        lines.push_back({{c - along, c + along},
                         cv::Scalar(200, 0, 200),
                         labelled ? "" : "H: d_corr > " + fixed(o.homing_range_threshold, 2),
                         2});
        labelled = true;
      }
    }
  }
  circle(o.success_radius_m, cv::Scalar(0, 140, 0),
         "eps of eq. 2, " + fixed(100 * o.success_radius_m, 0) + " cm", 1);
  if (r.uncertainty_radius_m > 0.0) {
    circle(r.uncertainty_radius_m, cv::Scalar(200, 160, 0), "U, disc of equal area", 2);
  }

  FigureMarkers in_c{{}, cv::Scalar(60, 180, 60), "start in C", 4};
  FigureMarkers claimed{{}, cv::Scalar(0, 165, 255), "success, but beyond eps", 4};
  FigureMarkers failed{{}, cv::Scalar(40, 40, 220), "start, homing failed", 4};
  FigureMarkers ends{{}, cv::Scalar(30, 30, 30), "end points", 2};
  for (const CatchmentStart& s : r.starts) {
    (s.in_catchment ? in_c : s.trial.success ? claimed : failed).points_m.push_back(s.start.position());
    ends.points_m.push_back(s.trial.final_pose.position());
  }
  markers.push_back(in_c);
  if (!claimed.points_m.empty()) markers.push_back(claimed);
  markers.push_back(failed);
  markers.push_back(ends);
  markers.push_back({{place}, cv::Scalar(220, 120, 0), "snapshot place", 6});

  char title[200];
  std::snprintf(title, sizeof(title),
                "%s, place (%.2f, %.2f): C %.0f cm2, H in C %.0f %%, U radius %.1f cm, liv %.3g",
                arena.name.c_str(), place.x(), place.y(), 1e4 * r.catchment_area_m2,
                100.0 * r.share_of_h_in_c, 100.0 * r.uncertainty_radius_m, r.liv);
  const double ppm = std::min(300.0, 1200.0 / std::max(arena.width_m, arena.height_m));
  return drawArenaFigure(arena, lines, markers, title, ppm);
}

void writeCatchmentResults(const CatchmentResult& r, const std::string& folder) {
  makeDirectories(folder);
  writePng(folder + "/catchment.png", drawCatchmentMap(r));

  std::string csv =
      "start_x_m,start_y_m,start_theta_rad,distance_m,d_corr,in_homing_range,success,reason,timed_out,"
      "iterations,"
      "avoidance_episodes,duration_s,final_x_m,final_y_m,final_theta_rad,final_error_m,in_catchment,"
      "heading_offset_rad,final_heading_error_rad,last_similarity\n";
  char line[512];
  for (const CatchmentStart& s : r.starts) {
    const HomingTrialResult& t = s.trial;
    std::snprintf(line, sizeof(line),
                  "%.4f,%.4f,%.5f,%.4f,%.5f,%d,%d,%s,%d,%d,%d,%.2f,%.5f,%.5f,%.5f,%.5f,%d,%.5f,%.5f,%.5f\n",
                  s.start.x, s.start.y, s.start.theta, s.distance_m, s.d_corr, s.in_homing_range ? 1 : 0,
                  t.success ? 1 : 0, t.success ? "none" : toString(t.reason), t.timed_out ? 1 : 0,
                  t.iterations, t.avoidance_episodes, t.duration_s, t.final_pose.x, t.final_pose.y,
                  t.final_pose.theta, t.final_error_m, s.in_catchment ? 1 : 0, t.heading_offset_rad,
                  t.final_heading_error_rad, t.last_similarity);
    csv += line;
  }
  writeFileAtomically(folder + "/starts.csv", csv);

  std::string h = "x_m,y_m,d_corr\n";
  for (const GridValue& v : r.homing_range_grid) {
    std::snprintf(line, sizeof(line), "%.4f,%.4f,%.5f\n", v.position.x(), v.position.y(), v.value);
    h += line;
  }
  writeFileAtomically(folder + "/homing_range.csv", h);
  std::string u = "x_m,y_m,distance_ratio\n";
  for (const GridValue& v : r.uncertainty_grid) {
    std::snprintf(line, sizeof(line), "%.4f,%.4f,%.4f\n", v.position.x(), v.position.y(), v.value);
    u += line;
  }
  writeFileAtomically(folder + "/uncertainty.csv", u);

  const CatchmentOptions& o = r.options;
  YAML::Emitter out;
  out.SetDoublePrecision(9);
  out << YAML::BeginMap;
  out << YAML::Key << "arena" << YAML::Value << r.arena.name;
  out << YAML::Key << "seed" << YAML::Value << r.seed;
  out << YAML::Key << "place" << YAML::Value << YAML::Flow << YAML::BeginMap << YAML::Key << "x_m"
      << YAML::Value << o.place.x << YAML::Key << "y_m" << YAML::Value << o.place.y << YAML::Key
      << "theta_rad" << YAML::Value << o.place.theta << YAML::EndMap;
  out << YAML::Key << "method" << YAML::Value << o.trial.method;
  out << YAML::Key << "grid_spacing_m" << YAML::Value << o.grid_spacing_m;
  out << YAML::Key << "grid_radius_m" << YAML::Value << o.grid_radius_m;
  out << YAML::Key << "success_radius_m" << YAML::Value << o.success_radius_m;
  out << YAML::Key << "homing_range_threshold" << YAML::Value << o.homing_range_threshold;
  out << YAML::Key << "landmark_distance_m" << YAML::Value << o.trial.homing.landmark_distance_m;
  out << YAML::Key << "starts" << YAML::Value << r.starts.size();
  out << YAML::Key << "skipped_starts" << YAML::Value << r.skipped_starts;
  out << YAML::Key << "successes" << YAML::Value << r.successes;
  out << YAML::Key << "success_rate" << YAML::Value << r.success_rate;
  out << YAML::Key << "catchment_count" << YAML::Value << r.catchment_count;
  out << YAML::Key << "catchment_area_cm2" << YAML::Value << 1e4 * r.catchment_area_m2;
  out << YAML::Key << "homing_range_count" << YAML::Value << r.homing_range_count;
  out << YAML::Key << "share_of_h_in_c" << YAML::Value << r.share_of_h_in_c;
  out << YAML::Key << "uncertainty_area_cm2" << YAML::Value << 1e4 * r.uncertainty_area_m2;
  out << YAML::Key << "uncertainty_radius_cm" << YAML::Value << 100.0 * r.uncertainty_radius_m;
  out << YAML::Key << "uncertainty_max_distance_cm" << YAML::Value << 100.0 * r.uncertainty_max_distance_m;
  out << YAML::Key << "success_max_distance_cm" << YAML::Value << 100.0 * r.success_max_distance_m;
  out << YAML::Key << "liv" << YAML::Value << r.liv;
  out << YAML::Key << "final_error_median_cm" << YAML::Value << 100.0 * r.final_error_median_m;
  out << YAML::Key << "final_error_worst_cm" << YAML::Value << 100.0 * r.final_error_worst_m;
  out << YAML::Key << "success_rate_by_distance" << YAML::Value << YAML::BeginSeq;
  for (const DistanceBin& b : r.bins) {
    out << YAML::Flow << YAML::BeginMap << YAML::Key << "from_cm" << YAML::Value << 100.0 * b.from_m
        << YAML::Key << "to_cm" << YAML::Value << 100.0 * b.to_m << YAML::Key << "trials" << YAML::Value
        << b.trials << YAML::Key << "in_catchment" << YAML::Value << b.in_catchment << YAML::Key << "rate"
        << YAML::Value << b.rate() << YAML::EndMap;
  }
  out << YAML::EndSeq;
  out << YAML::Key << "wall_time_s" << YAML::Value << r.wall_time_s;
  out << YAML::Key << "files" << YAML::Value << YAML::Flow << YAML::BeginSeq << "catchment.png"
      << "starts.csv"
      << "homing_range.csv" << "uncertainty.csv" << YAML::EndSeq;
  out << YAML::EndMap;
  writeFileAtomically(folder + "/summary.yaml", std::string(out.c_str()) + "\n");
}

std::vector<Pose2> randomFreePlaces(const Arena& arena, int count, double clearance_m, std::uint64_t seed,
                                    double robot_radius_m) {
  if (count < 0)
    throw InvalidArgument("randomFreePlaces: count: expected >= 0, got " + std::to_string(count));
  if (!std::isfinite(clearance_m) || clearance_m < 0.0 || !std::isfinite(robot_radius_m) ||
      robot_radius_m <= 0.0) {
    throw InvalidArgument("randomFreePlaces: expected a non-negative clearance and a positive robot radius");
  }
  Random rng(seed);
  std::vector<Pose2> places;
  const long max_draws = 10000L * std::max(1, count);
  for (long draw = 0; draw < max_draws && static_cast<int>(places.size()) < count; ++draw) {
    const Eigen::Vector2d p(rng.uniform(-arena.width_m / 2, arena.width_m / 2),
                            rng.uniform(-arena.height_m / 2, arena.height_m / 2));
    const double heading = rng.uniform(-kPi, kPi);
    if (poseFree(arena, p, robot_radius_m + clearance_m)) places.push_back({p.x(), p.y(), heading});
  }
  if (static_cast<int>(places.size()) < count) {
    throw InvalidArgument("randomFreePlaces: found only " + std::to_string(places.size()) + " of " +
                          std::to_string(count) + " free places with clearance " + formatNumber(clearance_m) +
                          " m");
  }
  return places;
}

namespace {

std::vector<std::string> tableHeader(const std::vector<CatchmentResult>& results) {
  std::vector<std::string> h = {"place",        "x_m",         "y_m",      "starts",      "C_area_cm2",
                                "H_share_in_C", "U_radius_cm", "U_max_cm", "success_rate"};
  if (!results.empty()) {
    for (const DistanceBin& b : results.front().bins) h.push_back("C_rate_" + binLabel(b));
  }
  for (const char* s : {"final_err_median_cm", "final_err_worst_cm", "liv", "wall_s"}) h.push_back(s);
  return h;
}

std::vector<std::vector<std::string>> tableRows(const std::vector<CatchmentResult>& results) {
  std::vector<std::vector<std::string>> rows;
  for (std::size_t i = 0; i < results.size(); ++i) {
    const CatchmentResult& r = results[i];
    std::vector<std::string> row = {std::to_string(i),
                                    fixed(r.options.place.x, 3),
                                    fixed(r.options.place.y, 3),
                                    std::to_string(r.starts.size()),
                                    fixed(1e4 * r.catchment_area_m2, 0),
                                    r.homing_range_count > 0 ? fixed(r.share_of_h_in_c, 2) : "n/a",
                                    fixed(100.0 * r.uncertainty_radius_m, 1),
                                    fixed(100.0 * r.uncertainty_max_distance_m, 1),
                                    fixed(r.success_rate, 2)};
    for (const DistanceBin& b : r.bins) {
      row.push_back(b.trials > 0 ? fixed(b.rate(), 2) + " (" + std::to_string(b.trials) + ")" : "-");
    }
    row.push_back(fixed(100.0 * r.final_error_median_m, 1));
    row.push_back(fixed(100.0 * r.final_error_worst_m, 1));
    row.push_back(fixed(r.liv, 1));
    row.push_back(fixed(r.wall_time_s, 1));
    rows.push_back(std::move(row));
  }
  return rows;
}

}  // namespace

std::string catchmentTableCsv(const std::vector<CatchmentResult>& results) {
  std::string out;
  auto emit = [&](const std::vector<std::string>& cells) {
    for (std::size_t i = 0; i < cells.size(); ++i) out += (i ? "," : "") + cells[i];
    out += "\n";
  };
  emit(tableHeader(results));
  for (const auto& row : tableRows(results)) emit(row);
  return out;
}

std::string catchmentTableMarkdown(const std::vector<CatchmentResult>& results) {
  std::string out;
  auto emit = [&](const std::vector<std::string>& cells) {
    out += "|";
    for (const std::string& c : cells) out += " " + c + " |";
    out += "\n";
  };
  const std::vector<std::string> header = tableHeader(results);
  emit(header);
  emit(std::vector<std::string>(header.size(), "---"));
  for (const auto& row : tableRows(results)) emit(row);
  return out;
}

}  // namespace vgn
