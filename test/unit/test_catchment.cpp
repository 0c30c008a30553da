#include "view_graph_nav/experiments/catchment.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <yaml-cpp/yaml.h>

#include "view_graph_nav/core/atomic_file.h"
#include "view_graph_nav/core/errors.h"

namespace vgn {
namespace {

const std::string kConfig = std::string(VGN_SOURCE_DIR) + "/config";

std::vector<std::string> splitCsv(const std::string& line) {
  std::vector<std::string> cells;
  std::istringstream in(line);
  std::string cell;
  while (std::getline(in, cell, ',')) cells.push_back(cell);
  return cells;
}

int countLines(const std::string& text) {
  int n = 0;
  for (char c : text) n += c == '\n' ? 1 : 0;
  return n;
}

class CatchmentTest : public ::testing::Test {
 protected:
  static CatchmentOptions smallOptions(const Pose2& place) {
    CatchmentOptions o;
    o.place = place;
    o.grid_spacing_m = 0.10;
    o.grid_radius_m = 0.20;  // 13 starts: the place, 4 at 10 cm, 4 at 14 cm, 4 at 20 cm
    o.homing_range_spacing_m = 0.10;
    o.uncertainty_spacing_m = 0.01;
    o.uncertainty_radius_m = 0.06;
    return o;
  }

  static void SetUpTestSuite() {
    arena_ = new Arena(loadArena(kConfig + "/arenas/cluttered_300x300.yaml"));
    robot_ = new RobotDescription(loadRobotDescription(kConfig + "/robot.yaml"));
    centre_ = new CatchmentResult(measureCatchment(*arena_, *robot_, smallOptions({0.0, 0.0, 0.3}), 7));
  }
  static void TearDownTestSuite() {
    delete centre_;
    delete robot_;
    delete arena_;
  }

  static Arena* arena_;
  static RobotDescription* robot_;
  static CatchmentResult* centre_;  // the open centre of the arena (a 60 cm free disc)
};

Arena* CatchmentTest::arena_ = nullptr;
RobotDescription* CatchmentTest::robot_ = nullptr;
CatchmentResult* CatchmentTest::centre_ = nullptr;

TEST_F(CatchmentTest, SmallGridInOpenSpaceGivesAPlausibleCatchmentArea) {
  const CatchmentResult& r = *centre_;
  ASSERT_EQ(r.starts.size(), 13u);
  EXPECT_EQ(r.skipped_starts, 0);
  // The home cell: a trial started on the place ends there.
  const CatchmentStart& home = r.starts[6];
  EXPECT_NEAR(home.distance_m, 0.0, 1e-12);
  EXPECT_TRUE(home.in_catchment) << home.trial.message;
  EXPECT_GT(home.d_corr, 0.9);  // the same place, another heading and noise draw
  EXPECT_TRUE(home.in_homing_range);
  // In the open centre every start within 20 cm homes (the trial tests show it for 20 cm): C holds
  // the whole small grid, so its area is 13 cells of 10 × 10 cm.
  EXPECT_EQ(r.catchment_count, 13);
  EXPECT_NEAR(r.catchment_area_m2, 13 * 0.01, 1e-12);
  EXPECT_EQ(r.successes, 13);
  EXPECT_DOUBLE_EQ(r.success_rate, 1.0);
  // d_corr falls with distance (eq. 4): H (d_corr > 0.6) is a small neighbourhood, inside C here.
  EXPECT_GE(r.homing_range_count, 1);
  EXPECT_LT(r.homing_range_count, 13);
  EXPECT_DOUBLE_EQ(r.share_of_h_in_c, 1.0);
  for (const CatchmentStart& s : r.starts) {
    EXPECT_EQ(s.in_homing_range, s.d_corr > 0.6);
    if (s.distance_m > 0.15) {
      EXPECT_LT(s.d_corr, home.d_corr);
    }
    EXPECT_LE(s.trial.final_error_m, r.options.success_radius_m);
  }
  // U: a few centimetres (the trial tests measure 2 cm at this place).
  EXPECT_GT(r.uncertainty_count, 0);
  EXPECT_NEAR(r.uncertainty_area_m2, r.uncertainty_count * 1e-4, 1e-12);
  EXPECT_NEAR(r.uncertainty_radius_m, std::sqrt(r.uncertainty_area_m2 / kPi), 1e-12);
  EXPECT_GT(r.uncertainty_radius_m, 0.005);
  EXPECT_LT(r.uncertainty_radius_m, 0.05);
  EXPECT_LE(r.uncertainty_max_distance_m, 0.06 + 1e-9);
  EXPECT_GT(r.liv, 0.0);
  // Final errors: the median no larger than the worst, both within ε.
  EXPECT_GT(r.final_error_worst_m, 0.0);
  EXPECT_LE(r.final_error_median_m, r.final_error_worst_m);
  EXPECT_LE(r.final_error_worst_m, r.options.success_radius_m);
  // Bins: every 10 cm up to the grid radius; every start in one bin.
  ASSERT_EQ(r.bins.size(), 2u);
  EXPECT_EQ(r.bins[0].trials + r.bins[1].trials, 13);
  EXPECT_EQ(r.bins[0].trials, 1);  // [0, 10 cm): the place; 10 cm falls in [10, 20], the last bin closed
  EXPECT_EQ(r.bins[1].trials, 12);
}

TEST_F(CatchmentTest, DeterministicForASeed) {
  const CatchmentResult again = measureCatchment(*arena_, *robot_, smallOptions({0.0, 0.0, 0.3}), 7);
  ASSERT_EQ(again.starts.size(), centre_->starts.size());
  for (std::size_t i = 0; i < again.starts.size(); ++i) {
    EXPECT_EQ(again.starts[i].start.theta, centre_->starts[i].start.theta);
    EXPECT_EQ(again.starts[i].trial.final_pose.x, centre_->starts[i].trial.final_pose.x);
    EXPECT_EQ(again.starts[i].d_corr, centre_->starts[i].d_corr);
  }
  EXPECT_EQ(again.uncertainty_count, centre_->uncertainty_count);
  EXPECT_EQ(again.liv, centre_->liv);
}

TEST_F(CatchmentTest, WritesTheResultFolder) {
  const std::string folder = ::testing::TempDir() + "vgn_catchment_test";
  writeCatchmentResults(*centre_, folder);
  const cv::Mat map = cv::imread(folder + "/catchment.png");
  ASSERT_FALSE(map.empty());
  EXPECT_GT(map.cols, 900);
  EXPECT_EQ(countLines(readFile(folder + "/starts.csv")), 14);  // header + 13 starts
  EXPECT_EQ(countLines(readFile(folder + "/uncertainty.csv")),
            1 + static_cast<int>(centre_->uncertainty_grid.size()));
  EXPECT_EQ(countLines(readFile(folder + "/homing_range.csv")),
            1 + static_cast<int>(centre_->homing_range_grid.size()));
  const YAML::Node summary = YAML::LoadFile(folder + "/summary.yaml");
  EXPECT_EQ(summary["arena"].as<std::string>(), "cluttered_300x300");
  EXPECT_NEAR(summary["catchment_area_cm2"].as<double>(), 1300.0, 1e-6);
  EXPECT_EQ(summary["starts"].as<int>(), 13);
  EXPECT_NEAR(summary["uncertainty_radius_cm"].as<double>(), 100.0 * centre_->uncertainty_radius_m, 1e-6);
  EXPECT_EQ(summary["success_rate_by_distance"].size(), 2u);
  EXPECT_EQ(summary["seed"].as<std::uint64_t>(), 7u);
  // The starts file: its in_catchment column counts C.
  std::istringstream csv(readFile(folder + "/starts.csv"));
  std::string line;
  std::getline(csv, line);
  EXPECT_EQ(line.rfind("start_x_m,start_y_m,start_theta_rad,distance_m,d_corr", 0), 0u);
  const std::vector<std::string> header = splitCsv(line);
  const auto column = std::find(header.begin(), header.end(), "in_catchment") - header.begin();
  ASSERT_LT(column, static_cast<long>(header.size()));
  int in_c = 0;
  while (std::getline(csv, line)) {
    const std::vector<std::string> cells = splitCsv(line);
    ASSERT_EQ(cells.size(), header.size());
    in_c += cells[static_cast<std::size_t>(column)] == "1" ? 1 : 0;
  }
  EXPECT_EQ(in_c, centre_->catchment_count);
}

TEST_F(CatchmentTest, SkipsStartsThatAreNotFree) {
  // Next to an obstacle: some lattice cells fall into it or too close to it.
  const Obstacle& o = arena_->obstacles[7];  // the 29 × 12 cm box at (−0.71, 0.27)
  CatchmentOptions options = smallOptions({o.center_m.x() + 0.15, o.center_m.y() - 0.12, 0.0});
  options.uncertainty_radius_m = 0.02;
  const CatchmentResult r = measureCatchment(*arena_, *robot_, options, 3);
  EXPECT_GT(r.skipped_starts, 0);
  EXPECT_EQ(r.starts.size() + static_cast<std::size_t>(r.skipped_starts), 13u);
  for (const CatchmentStart& s : r.starts) {
    EXPECT_TRUE(
        arena_->discIsFree(s.start.position(), robot_->drive.body_radius_m + options.start_clearance_m));
  }
  EXPECT_LE(r.catchment_count, static_cast<int>(r.starts.size()));
}

TEST_F(CatchmentTest, RefusesBadInput) {
  const Obstacle& o = arena_->obstacles.front();
  EXPECT_THROW(measureCatchment(*arena_, *robot_, smallOptions({o.center_m.x(), o.center_m.y(), 0.0}), 1),
               InvalidArgument);
  CatchmentOptions bad = smallOptions({});
  bad.grid_spacing_m = 0.0;
  EXPECT_THROW(bad.validate(), InvalidArgument);
  bad = smallOptions({});
  bad.distance_bin_edges_m = {0.0, 0.2, 0.1};
  EXPECT_THROW(bad.validate(), InvalidArgument);
  bad.distance_bin_edges_m = {0.3};
  EXPECT_THROW(bad.validate(), InvalidArgument);
  bad = smallOptions({});
  bad.homing_range_threshold = 1.5;
  EXPECT_THROW(bad.validate(), InvalidArgument);
  bad = smallOptions({});
  bad.trial.homing.max_step_m = 0.0;
  EXPECT_THROW(bad.validate(), InvalidArgument);
  bad = smallOptions({std::nan(""), 0.0, 0.0});
  EXPECT_THROW(bad.validate(), InvalidArgument);
}

TEST_F(CatchmentTest, RandomFreePlaces) {
  const std::vector<Pose2> a = randomFreePlaces(*arena_, 12, 0.05, 9);
  const std::vector<Pose2> b = randomFreePlaces(*arena_, 12, 0.05, 9);
  ASSERT_EQ(a.size(), 12u);
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].x, b[i].x);
    EXPECT_EQ(a[i].theta, b[i].theta);
    EXPECT_TRUE(arena_->discIsFree(a[i].position(), kDefaultRobotRadius_m + 0.05));
    EXPECT_TRUE(arena_->containsWithMargin(a[i].position(), kDefaultRobotRadius_m + 0.05));
  }
  EXPECT_NE(randomFreePlaces(*arena_, 1, 0.05, 10).front().x, a.front().x);
  EXPECT_TRUE(randomFreePlaces(*arena_, 0, 0.05, 9).empty());
  EXPECT_THROW(randomFreePlaces(*arena_, 1, 2.0, 9), InvalidArgument);  // no room for a 4 m disc
  EXPECT_THROW(randomFreePlaces(*arena_, -1, 0.05, 9), InvalidArgument);
}

TEST_F(CatchmentTest, TableHasOneRowPerPlace) {
  const std::vector<CatchmentResult> results = {*centre_, *centre_};
  const std::string csv = catchmentTableCsv(results);
  EXPECT_EQ(countLines(csv), 3);
  EXPECT_EQ(csv.rfind("place,x_m,y_m,starts,C_area_cm2,H_share_in_C,U_radius_cm", 0), 0u);
  EXPECT_NE(csv.find("C_rate_0-10cm"), std::string::npos);
  EXPECT_NE(csv.find(",1300,"), std::string::npos);
  const std::string md = catchmentTableMarkdown(results);
  EXPECT_EQ(countLines(md), 4);  // header, rule, two rows
  EXPECT_EQ(md.rfind("| place |", 0), 0u);
}

}  // namespace
}  // namespace vgn
