#include "view_graph_nav/experiments/figures.h"

#include <filesystem>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "view_graph_nav/core/atomic_file.h"

namespace vgn {
namespace {

Arena smallArena() {
  Arena a;
  a.name = "test";
  a.width_m = 1.0;
  a.height_m = 0.5;
  Obstacle o;
  o.shape = ObstacleShape::kCircle;
  o.center_m = {0.25, 0.0};
  o.radius_m = 0.05;
  o.surface.reflectance = 0.0;
  a.obstacles.push_back(o);
  return a;
}

TEST(Figures, ArenaFigureScaleAndContent) {
  const Arena arena = smallArena();
  FigurePolyline line{{{-0.4, -0.2}, {0.4, 0.2}}, cv::Scalar(0, 0, 255), "path", 3};
  const cv::Mat image = drawArenaFigure(arena, {line}, {}, "title", 100.0);
  // 1.0 × 0.5 m at 100 px/m plus margins and legend.
  EXPECT_EQ(image.rows, 50 + 2 * 40);
  EXPECT_GE(image.cols, 100 + 2 * 40);
  // The black obstacle's centre pixel is dark; the path's midpoint (the arena centre) is red.
  const cv::Vec3b obstacle = image.at<cv::Vec3b>(40 + 25, 40 + 75);
  EXPECT_LT(obstacle[1], 60);
  const cv::Vec3b mid = image.at<cv::Vec3b>(40 + 25, 40 + 50);
  EXPECT_GT(mid[2], 200);
  EXPECT_LT(mid[0], 80);
}

TEST(Figures, TheLegendColumnFitsItsLongestLabel) {
  // A long label (fig10a's "estimated node position (rigidly aligned)") is not cut at the image edge:
  // the column right of its last glyph stays white.
  const Arena arena = smallArena();
  const std::string label(60, 'M');
  const FigureMarkers m{{{0.0, 0.0}}, cv::Scalar(0, 0, 0), label, 3};
  const cv::Mat image = drawArenaFigure(arena, {}, {m}, "title", 100.0);
  int baseline = 0;
  const int text_width = cv::getTextSize(label, cv::FONT_HERSHEY_SIMPLEX, 0.45, 1, &baseline).width;
  EXPECT_GE(image.cols, 100 + 2 * 40 + 10 + 32 + text_width);
  for (int r = 0; r < image.rows; ++r) {
    EXPECT_EQ(image.at<cv::Vec3b>(r, image.cols - 1), cv::Vec3b(255, 255, 255)) << "row " << r;
  }
}

TEST(Figures, PanoramaStripRowsAreSnapshots) {
  Snapshot a;
  Snapshot b;
  for (int i = 0; i < 72; ++i) {
    a.values.push_back(i < 36 ? 0.0 : 255.0);
    b.values.push_back(128.0);
  }
  const cv::Mat strip = drawPanoramaStrip({a, b}, 2, 3);
  EXPECT_EQ(strip.cols, 40 + 72 * 2);
  EXPECT_EQ(strip.rows, 2 * 3 + 20);
  EXPECT_EQ(strip.at<cv::Vec3b>(21, 40 + 2 * 10)[0], 0);
  EXPECT_EQ(strip.at<cv::Vec3b>(21, 40 + 2 * 50)[0], 255);
  EXPECT_EQ(strip.at<cv::Vec3b>(24, 40 + 2 * 10)[0], 128);
}

TEST(Figures, WritePngDecodesToTheSameImage) {
  const std::string path = (std::filesystem::temp_directory_path() / "vgn_test_figure.png").string();
  cv::Mat image(7, 9, CV_8UC3, cv::Scalar(10, 20, 30));
  writePng(path, image);
  const cv::Mat back = cv::imread(path, cv::IMREAD_COLOR);
  ASSERT_FALSE(back.empty());
  EXPECT_EQ(cv::norm(back, image, cv::NORM_INF), 0.0);
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace vgn
