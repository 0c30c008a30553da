// Catchment maps (paper §2, eqs 2, 5, 6, 7): for a snapshot recorded at one place, homing trials
// from a grid of start poses around it, and the three quantities that characterise the homing method
// there.
//   C, catchment area (eq. 2): the starts whose trial succeeds (ρ* = 0 twice, the paper's p ≈ (ρ, 0))
//      and ends within ε = success_radius_m of the place; area = count × cell area.
//   H, homing range (eq. 5): the places where d_corr(I^h, I(P)) (eq. 4) exceeds
//      homing_range_threshold; measured at the start poses (for the share of H inside C) and on a
//      finer grid (for the boundary in the map).
//   U, region of uncertainty (eq. 6): the places where the warping against I^h gives ρ* = 0 (at most
//      the controller's success_distance_ratio), on a fine grid near the place; its radius is that of
//      the disc of equal area. The largest distance of a successful trial's end point is reported too
//      (the radius a homing trial actually ends within).
//   liv (eq. 7) at the place, from noise-free views at ±liv_step_m.
// Start headings are drawn at random (seeded); only starts where the robot's disc is free by
// start_clearance_m are used. Every view is rendered with the camera noise like the trials' views.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "view_graph_nav/core/geometry.h"
#include "view_graph_nav/experiments/homing_trial.h"
#include "view_graph_nav/sim/arena.h"
#include "view_graph_nav/robot/robot_description.h"
#include "view_graph_nav/vision/snapshot.h"

namespace vgn {

struct CatchmentOptions {
  Pose2 place;  // where the snapshot is recorded (world frame)
  HomingTrialOptions trial;
  // Start grid: a square lattice through the place within grid_radius_m of it (the place included).
  // The default (90–180 free starts) takes 2–9 s per place on one core (-O2): a failing trial costs its 40
  // warping estimates, a successful one 10–20.
  double grid_spacing_m = 0.10;
  double grid_radius_m = 0.80;
  double start_clearance_m = 0.01;       // free margin around the robot's disc at a start
  double success_radius_m = 0.10;        // ε of eq. 2
  double homing_range_threshold = 0.6;   // d_corr threshold of eq. 5 (an NCC)
  double homing_range_spacing_m = 0.05;  // the finer grid for the H boundary (0: none)
  double uncertainty_spacing_m = 0.005;  // the fine grid for U (U can be ~1 cm across) ...
  double uncertainty_radius_m = 0.10;    // ... within this distance of the place
  double liv_step_m = 0.01;
  // Success rate by start distance: bin edges, increasing; empty = every 10 cm up to grid_radius_m.
  std::vector<double> distance_bin_edges_m;

  // Throws InvalidArgument naming the first offending field.
  void validate() const;
};

struct CatchmentStart {
  Pose2 start;
  double distance_m = 0.0;       // from the place
  double d_corr = 0.0;           // eq. 4 between the place's snapshot and the view at the start
  bool in_homing_range = false;  // eq. 5
  bool in_catchment = false;     // eq. 2: success and final error ≤ ε
  HomingTrialResult trial;
};

struct GridValue {
  Eigen::Vector2d position = Eigen::Vector2d::Zero();
  double value = 0.0;
};

struct DistanceBin {
  double from_m = 0.0;
  double to_m = 0.0;
  int trials = 0;
  int in_catchment = 0;
  double rate() const { return trials > 0 ? static_cast<double>(in_catchment) / trials : 0.0; }
};

struct CatchmentResult {
  Arena arena;
  CatchmentOptions options;
  std::uint64_t seed = 0;
  Snapshot snapshot;  // recorded at options.place
  std::vector<CatchmentStart> starts;
  int skipped_starts = 0;  // grid cells whose pose is not free
  // C (eq. 2)
  int catchment_count = 0;
  double catchment_area_m2 = 0.0;
  // H (eq. 5) at the starts, and d_corr on the finer grid
  int homing_range_count = 0;
  int homing_range_in_catchment = 0;
  double share_of_h_in_c = 0.0;  // |H ∩ C| / |H| over the starts (0 when H is empty)
  std::vector<GridValue> homing_range_grid;
  // U (eq. 6): distance ratio ρ* on the fine grid
  std::vector<GridValue> uncertainty_grid;
  int uncertainty_count = 0;
  double uncertainty_area_m2 = 0.0;
  double uncertainty_radius_m = 0.0;  // radius of the disc of equal area
  double uncertainty_max_distance_m = 0.0;
  // liv (eq. 7) at the place
  double liv = 0.0;
  // Trials
  int successes = 0;  // the controller's verdict
  double success_rate = 0.0;
  std::vector<DistanceBin> bins;
  double final_error_median_m = 0.0;  // over the trials in C
  double final_error_worst_m = 0.0;
  double success_max_distance_m = 0.0;  // the farthest end point of a successful trial
  double wall_time_s = 0.0;
};

// Runs the whole measurement. Deterministic for a seed. Throws InvalidArgument on invalid options or
// a place that is not free.
CatchmentResult measureCatchment(const Arena& arena, const RobotDescription& robot,
                                 const CatchmentOptions& options, std::uint64_t seed);

// Writes into `folder` (created if missing), each atomically: catchment.png (the map), starts.csv (one
// row per start), homing_range.csv, uncertainty.csv and summary.yaml.
void writeCatchmentResults(const CatchmentResult& result, const std::string& folder);

// The map: arena, the place, starts coloured by outcome, end points, the boundary of H, the U disc
// and the ε circle.
cv::Mat drawCatchmentMap(const CatchmentResult& result);

// `count` snapshot places with random positions and headings (seeded) where the robot's disc is free
// by `clearance_m`. Throws InvalidArgument when the arena has no room after many draws.
std::vector<Pose2> randomFreePlaces(const Arena& arena, int count, double clearance_m, std::uint64_t seed,
                                    double robot_radius_m = kDefaultRobotRadius_m);

// One row per place: C area (cm²), share of H inside C, U radius (cm), success rate per distance
// bin, final error median and worst (cm). As CSV, and as a Markdown table for reports.
std::string catchmentTableCsv(const std::vector<CatchmentResult>& results);
std::string catchmentTableMarkdown(const std::vector<CatchmentResult>& results);

}  // namespace vgn
