// PNG figures a person would rather look at than read: the arena with trajectories and places, and a
// strip of recorded panoramas. Drawn with OpenCV.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "view_graph_nav/sim/arena.h"
#include "view_graph_nav/vision/snapshot.h"

namespace vgn {

struct FigurePolyline {
  std::vector<Eigen::Vector2d> points_m;  // world frame
  cv::Scalar color;                       // BGR
  std::string label;
  int thickness = 2;
};

struct FigureMarkers {
  std::vector<Eigen::Vector2d> points_m;
  cv::Scalar color;
  std::string label;
  int radius_px = 4;
};

// The arena (wall, obstacles in their grey level, a 50 cm grid), polylines and markers, a legend and
// a title. `pixels_per_m` sets the scale.
cv::Mat drawArenaFigure(const Arena& arena, const std::vector<FigurePolyline>& lines,
                        const std::vector<FigureMarkers>& markers, const std::string& title, double pixels_per_m = 200.0);

// One row per snapshot (pixel 0 = forward at the left, bearing increasing to the right), each pixel
// `pixel_px` wide and each row `row_px` high, with the row index every 10 rows.
cv::Mat drawPanoramaStrip(const std::vector<Snapshot>& snapshots, int pixel_px = 6, int row_px = 6);

// Encodes as PNG and writes atomically. Throws IoError.
void writePng(const std::string& path, const cv::Mat& image);

}  // namespace vgn
