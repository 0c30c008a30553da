#include "view_graph_nav/experiments/figures.h"

#include <algorithm>
#include <cmath>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "view_graph_nav/core/atomic_file.h"
#include "view_graph_nav/core/errors.h"

namespace vgn {

namespace {

constexpr int kMargin = 40;
constexpr int kLegendWidth = 230;

struct Canvas {
  const Arena& arena;
  double ppm;
  int height;
  cv::Point toPixel(const Eigen::Vector2d& p) const {
    return {kMargin + static_cast<int>(std::lround((p.x() + arena.width_m / 2) * ppm)),
            height - kMargin - static_cast<int>(std::lround((p.y() + arena.height_m / 2) * ppm))};
  }
};

cv::Scalar greyOf(double reflectance) {
  const double g = 255.0 * (0.1 + 0.8 * reflectance);
  return {g, g, g};
}

}  // namespace

cv::Mat drawArenaFigure(const Arena& arena, const std::vector<FigurePolyline>& lines,
                        const std::vector<FigureMarkers>& markers, const std::string& title, double pixels_per_m) {
  const int w = 2 * kMargin + static_cast<int>(std::lround(arena.width_m * pixels_per_m));
  const int h = 2 * kMargin + static_cast<int>(std::lround(arena.height_m * pixels_per_m));
  // The legend column is as wide as its longest label needs (at least kLegendWidth).
  int legend_width = kLegendWidth;
  const auto widen = [&](const std::string& label) {
    if (label.empty()) return;
    int baseline = 0;
    const cv::Size size = cv::getTextSize(label, cv::FONT_HERSHEY_SIMPLEX, 0.45, 1, &baseline);
    legend_width = std::max(legend_width, 10 + 32 + size.width + 10);
  };
  for (const FigurePolyline& line : lines) widen(line.label);
  for (const FigureMarkers& m : markers) widen(m.label);
  cv::Mat image(h, w + legend_width, CV_8UC3, cv::Scalar(255, 255, 255));
  const Canvas canvas{arena, pixels_per_m, h};

  // Floor and a 50 cm grid.
  cv::rectangle(image, canvas.toPixel({-arena.width_m / 2, -arena.height_m / 2}),
                canvas.toPixel({arena.width_m / 2, arena.height_m / 2}), cv::Scalar(245, 240, 235), cv::FILLED);
  for (double x = -std::floor(arena.width_m / 2 / 0.5) * 0.5; x <= arena.width_m / 2 + 1e-9; x += 0.5) {
    cv::line(image, canvas.toPixel({x, -arena.height_m / 2}), canvas.toPixel({x, arena.height_m / 2}),
             cv::Scalar(225, 220, 215), 1);
  }
  for (double y = -std::floor(arena.height_m / 2 / 0.5) * 0.5; y <= arena.height_m / 2 + 1e-9; y += 0.5) {
    cv::line(image, canvas.toPixel({-arena.width_m / 2, y}), canvas.toPixel({arena.width_m / 2, y}),
             cv::Scalar(225, 220, 215), 1);
  }
  cv::rectangle(image, canvas.toPixel({-arena.width_m / 2, -arena.height_m / 2}),
                canvas.toPixel({arena.width_m / 2, arena.height_m / 2}), cv::Scalar(60, 60, 60), 2);

  for (const Obstacle& o : arena.obstacles) {
    const double r = o.surface.patterned() ? o.surface.stripes.front() : o.surface.reflectance;
    if (o.shape == ObstacleShape::kCircle) {
      const int radius = std::max(1, static_cast<int>(std::lround(o.radius_m * pixels_per_m)));
      cv::circle(image, canvas.toPixel(o.center_m), radius, greyOf(r), cv::FILLED, cv::LINE_AA);
      cv::circle(image, canvas.toPixel(o.center_m), radius, cv::Scalar(40, 40, 40), 1, cv::LINE_AA);
    } else {
      std::vector<cv::Point> poly;
      for (const auto& v : o.vertices_m) poly.push_back(canvas.toPixel(v));
      cv::fillConvexPoly(image, poly, greyOf(r), cv::LINE_AA);
      cv::polylines(image, poly, true, cv::Scalar(40, 40, 40), 1, cv::LINE_AA);
    }
  }

  int legend_y = kMargin + 10;
  const int legend_x = w + 10;
  auto legendLine = [&](const cv::Scalar& color, const std::string& label, bool dot) {
    if (dot) {
      cv::circle(image, {legend_x + 12, legend_y - 4}, 4, color, cv::FILLED, cv::LINE_AA);
    } else {
      cv::line(image, {legend_x, legend_y - 4}, {legend_x + 24, legend_y - 4}, color, 2, cv::LINE_AA);
    }
    cv::putText(image, label, {legend_x + 32, legend_y}, cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(20, 20, 20), 1,
                cv::LINE_AA);
    legend_y += 22;
  };

  for (const FigurePolyline& line : lines) {
    std::vector<cv::Point> pts;
    for (const auto& p : line.points_m) pts.push_back(canvas.toPixel(p));
    if (pts.size() >= 2) cv::polylines(image, pts, false, line.color, line.thickness, cv::LINE_AA);
    if (!line.label.empty()) legendLine(line.color, line.label, false);
  }
  for (const FigureMarkers& m : markers) {
    for (const auto& p : m.points_m) {
      cv::circle(image, canvas.toPixel(p), m.radius_px, m.color, cv::FILLED, cv::LINE_AA);
      cv::circle(image, canvas.toPixel(p), m.radius_px, cv::Scalar(30, 30, 30), 1, cv::LINE_AA);
    }
    if (!m.label.empty()) legendLine(m.color, m.label, true);
  }
  cv::putText(image, title, {kMargin, kMargin - 14}, cv::FONT_HERSHEY_SIMPLEX, 0.55, cv::Scalar(0, 0, 0), 1,
              cv::LINE_AA);
  char scale[64];
  std::snprintf(scale, sizeof(scale), "grid 50 cm, arena %.0f x %.0f cm", arena.width_m * 100, arena.height_m * 100);
  cv::putText(image, scale, {kMargin, h - 12}, cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(80, 80, 80), 1, cv::LINE_AA);
  return image;
}

cv::Mat drawPanoramaStrip(const std::vector<Snapshot>& snapshots, int pixel_px, int row_px) {
  int pixels = 0;
  for (const Snapshot& s : snapshots) pixels = std::max(pixels, s.size());
  const int label_w = 40;
  const int rows = static_cast<int>(snapshots.size());
  cv::Mat image(std::max(1, rows * row_px) + 20, label_w + std::max(1, pixels * pixel_px), CV_8UC3,
                cv::Scalar(255, 255, 255));
  for (int r = 0; r < rows; ++r) {
    const Snapshot& s = snapshots[static_cast<std::size_t>(r)];
    for (int c = 0; c < s.size(); ++c) {
      const double g = std::clamp(s[c], 0.0, 255.0);
      cv::rectangle(image, {label_w + c * pixel_px, 20 + r * row_px},
                    {label_w + (c + 1) * pixel_px - 1, 20 + (r + 1) * row_px - 1}, cv::Scalar(g, g, g), cv::FILLED);
    }
    if (r % 10 == 0) {
      cv::putText(image, std::to_string(r), {4, 20 + r * row_px + row_px}, cv::FONT_HERSHEY_PLAIN, 0.8,
                  cv::Scalar(0, 0, 0), 1);
    }
  }
  cv::putText(image, "bearing 0 (forward) ... 360 deg, counter-clockwise ->", {label_w, 14}, cv::FONT_HERSHEY_PLAIN,
              0.9, cv::Scalar(0, 0, 0), 1);
  return image;
}

void writePng(const std::string& path, const cv::Mat& image) {
  std::vector<unsigned char> buffer;
  if (!cv::imencode(".png", image, buffer)) throw IoError(path + ": PNG encoding failed");
  writeFileAtomically(path, std::string(buffer.begin(), buffer.end()));
}

}  // namespace vgn
