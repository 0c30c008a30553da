// Panoramic horizon camera: ray casting through the arena from the robot's true pose (notes §7).
// Each pixel averages azimuth_subrays × elevation_samples rays; a ray at elevation e leaves the
// camera at height height_m, and a surface hit at distance d is seen when the ray's height
// height_m + d·tan(e) lies between 0 and the surface's height, otherwise the ray passes over it
// (or hits the floor first, or the sky above the wall). So near low obstacles fill the lower part of
// the band and far tall ones the upper part.
//
// Obstacles are seen as vertical walls (their outlines) only: a downward ray that passes over an
// obstacle's near edge is not stopped by its top face but continues to the next surface or the floor.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "view_graph_nav/core/geometry.h"
#include "view_graph_nav/core/random.h"
#include "view_graph_nav/robot/robot_description.h"
#include "view_graph_nav/sim/arena.h"
#include "view_graph_nav/sim/ray_caster.h"
#include "view_graph_nav/vision/snapshot.h"

namespace vgn {

class PanoramaRenderer {
 public:
  // Throws InvalidArgument on invalid options.
  PanoramaRenderer(const Arena& arena, const CameraOptions& options);

  // Renders the snapshot seen from `pose` (world frame). With `noise`, adds Gaussian image noise of
  // noise_stddev grey levels; values are clamped to [0, 255]. Throws InvalidArgument when the pose
  // is not finite or its position is not strictly inside the walls. Only obstacles whose angular
  // extent (bounding circle) covers a sub-ray are intersected with it; thread-safe (scratch buffers
  // are thread_local).
  Snapshot render(const Pose2& pose, Random* noise = nullptr) const;

  // The straightforward method: RayCaster::castAll against every obstacle for every sub-ray. Gives
  // the same snapshot as render() (to rounding); kept as the reference for tests and benchmarks.
  Snapshot renderReference(const Pose2& pose, Random* noise = nullptr) const;

  // Bearing of the centre of pixel n in the robot frame: n·2π/N, in [0, 2π) for n in [0, N).
  // Throws InvalidArgument for n outside [0, N).
  double pixelBearing(int n) const;
  // Whether the centre of pixel n lies inside the blind spot. Throws like pixelBearing.
  bool inBlindSpot(int n) const;
  // Replaces the blind-spot pixels of `values` (size N) by linear interpolation, circularly, between
  // the nearest pixels outside the spot on either side. Throws InvalidArgument on a wrong size.
  void fillBlindSpot(std::vector<double>* values) const;

  const CameraOptions& options() const { return options_; }

 private:
  // One blind pixel, filled as (1 − w)·values[lo] + w·values[hi].
  struct BlindFill {
    int pixel;
    int lo;
    int hi;
    double weight;
  };
  // Renderer-side geometry of obstacle i of caster_.arena(), precomputed for the fast path.
  struct ShapeGeometry {
    bool circle;
    Eigen::Vector2d center;
    double radius;        // circles
    double cull_radius;   // bounding radius, slightly inflated, for the angular culling
    int first_edge;       // polygons: edges_[first_edge, first_edge + edge_count)
    int edge_count;
    double height;
    Surface surface;      // a copy, so that copies of the renderer stay valid
  };
  struct EdgeGeometry {
    Eigen::Vector2d start;
    Eigen::Vector2d normal;  // outward, unnormalised: (e.y, −e.x) for the edge vector e
    double arc_start;        // arc length along the outline at `start`
    double arc_end;
  };

  void checkPose(const Pose2& pose) const;
  // Σ over the elevation samples of the reflectance seen along one sub-ray, given its hits sorted by
  // distance with the wall hit last.
  double shadeSubray(const RayHit* hits, int count) const;
  // Scales the per-pixel sums to grey levels, fills the blind spot, adds noise and clamps.
  void finish(std::vector<double>* values, Random* noise) const;
  // Entry distance of the ray into shape i (negative when it does not enter it ahead within max_t);
  // fills the reflectance at the entry point.
  double enterShape(int i, const Eigen::Vector2d& origin, const Eigen::Vector2d& dir, double max_t,
                    double* reflectance) const;
  double hitWall(const Eigen::Vector2d& origin, const Eigen::Vector2d& dir, double* reflectance) const;

  RayCaster caster_;
  CameraOptions options_;
  int subray_count_ = 0;                 // pixels × azimuth_subrays
  double subray_step_rad_ = 0.0;         // 2π / subray_count_
  std::vector<double> subray_bearing_;   // robot-frame bearing of sub-ray s = n·A + j
  std::vector<double> tan_elevation_;    // tan of each elevation sample
  std::vector<BlindFill> blind_fill_;
  std::vector<bool> blind_;
  std::vector<ShapeGeometry> shapes_;
  std::vector<EdgeGeometry> edges_;
};

}  // namespace vgn
