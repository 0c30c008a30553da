// Panoramic horizon camera (notes §7): 1-D grey image by ray casting, each pixel the mean of
// azimuth_subrays × elevation_samples rays, optional blind spot filled by interpolation, image noise.
//
// Fast path: per render, each obstacle's angular extent as seen from the camera (its bounding circle,
// centre bearing ± asin(r/d)) selects the sub-rays it can hit, so a sub-ray is intersected only with
// the few obstacles in its direction. The ray/shape tests follow RayCaster's conventions exactly
// (entry points only, grazing counts, origin on an outline at distance 0) with the same sub-ray angles,
// so render() and the straightforward renderReference() agree (bit for bit in practice, since both do
// the same floating-point operations on the rays they share; the tests allow 1e-9).
#include "view_graph_nav/sim/panorama_renderer.h"

#include "view_graph_nav/sim/ray_clip.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <string>

#include "view_graph_nav/core/errors.h"

namespace vgn {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
// Entry points up to this far behind the origin (an origin on an outline) count as 0, as in RayCaster.
constexpr double kBehindTolerance_m = 1e-12;
// Widening of each obstacle's angular interval against rounding (the floor/ceil to whole sub-rays
// adds up to one more sub-ray on each side).
constexpr double kCullMargin_rad = 1e-9;

std::string num(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

// Floor modulo for a possibly negative index.
int wrapIndex(long long i, int m) {
  long long r = i % m;
  if (r < 0) r += m;
  return static_cast<int>(r);
}

struct Scratch {
  std::vector<int> offset;   // CSR: candidates of sub-ray s are entries[offset[s], offset[s+1])
  std::vector<int> cursor;
  std::vector<int> entries;
  std::vector<int> span_start;
  std::vector<int> span_len;
  std::vector<RayHit> hits;
  std::vector<RayHit> ref_hits;
};

Scratch& scratch() {
  static thread_local Scratch s;
  return s;
}

}  // namespace

PanoramaRenderer::PanoramaRenderer(const Arena& arena, const CameraOptions& options)
    : caster_(arena), options_(options) {
  options_.validate();
  const int n_px = options_.pixels;
  const int n_az = options_.azimuth_subrays;
  const int n_el = options_.elevation_samples;
  const double pixel_width = kTwoPi / n_px;

  // Sub-rays spread evenly across the pixel: centres of A equal parts of [β_n − w/2, β_n + w/2].
  subray_count_ = n_px * n_az;
  subray_step_rad_ = kTwoPi / subray_count_;
  subray_bearing_.resize(static_cast<std::size_t>(subray_count_));
  for (int n = 0; n < n_px; ++n) {
    for (int j = 0; j < n_az; ++j) {
      subray_bearing_[n * n_az + j] = n * pixel_width + ((j + 0.5) / n_az - 0.5) * pixel_width;
    }
  }
  // Elevation samples: centres of E equal parts of [elevation_min, elevation_max].
  tan_elevation_.resize(static_cast<std::size_t>(n_el));
  const double el_step = (options_.elevation_max_rad - options_.elevation_min_rad) / n_el;
  for (int k = 0; k < n_el; ++k) {
    tan_elevation_[k] = std::tan(options_.elevation_min_rad + (k + 0.5) * el_step);
  }

  // Blind spot: each blind pixel interpolates linearly between the nearest valid pixels either side.
  blind_.assign(static_cast<std::size_t>(n_px), false);
  for (int n = 0; n < n_px; ++n) {
    const double d = wrapAngle(n * pixel_width - options_.blind_spot_center_rad);
    blind_[n] = std::abs(d) < 0.5 * options_.blind_spot_width_rad - 1e-9;
  }
  for (int n = 0; n < n_px; ++n) {
    if (!blind_[n]) continue;
    int a = 1;
    while (blind_[wrapIndex(n - a, n_px)]) ++a;
    int b = 1;
    while (blind_[wrapIndex(n + b, n_px)]) ++b;
    blind_fill_.push_back({n, wrapIndex(n - a, n_px), wrapIndex(n + b, n_px),
                           static_cast<double>(a) / static_cast<double>(a + b)});
  }

  // Obstacle geometry from the caster's copy (box corners recomputed there).
  const Arena& ar = caster_.arena();
  for (std::size_t i = 0; i < ar.obstacles.size(); ++i) {
    const Obstacle& o = ar.obstacles[i];
    ShapeGeometry g;
    g.circle = o.shape == ObstacleShape::kCircle;
    g.center = o.center_m;
    g.radius = o.radius_m;
    g.height = o.height_m;
    g.surface = o.surface;
    g.first_edge = static_cast<int>(edges_.size());
    g.edge_count = 0;
    double bound = g.circle ? o.radius_m : 0.0;
    if (!g.circle) {
      const std::vector<Eigen::Vector2d>& v = o.vertices_m;
      if (v.size() < 3) {
        throw InvalidArgument("PanoramaRenderer: obstacles[" + std::to_string(i) +
                              "]: expected at least 3 vertices, got " + std::to_string(v.size()));
      }
      double arc = 0.0;
      for (std::size_t k = 0; k < v.size(); ++k) {
        const Eigen::Vector2d e = v[(k + 1) % v.size()] - v[k];
        EdgeGeometry edge;
        edge.start = v[k];
        edge.normal = Eigen::Vector2d(e.y(), -e.x());
        edge.arc_start = arc;
        arc += e.norm();
        edge.arc_end = arc;
        edges_.push_back(edge);
        bound = std::max(bound, (v[k] - o.center_m).norm());
      }
      g.edge_count = static_cast<int>(v.size());
    }
    g.cull_radius = bound * (1.0 + 1e-9) + 1e-12;
    shapes_.push_back(g);
  }
}

double PanoramaRenderer::pixelBearing(int n) const {
  if (n < 0 || n >= options_.pixels) {
    throw InvalidArgument("PanoramaRenderer::pixelBearing: pixel " + std::to_string(n) + " outside [0, " +
                          std::to_string(options_.pixels) + ")");
  }
  return n * (kTwoPi / options_.pixels);
}

bool PanoramaRenderer::inBlindSpot(int n) const {
  if (n < 0 || n >= options_.pixels) {
    throw InvalidArgument("PanoramaRenderer::inBlindSpot: pixel " + std::to_string(n) + " outside [0, " +
                          std::to_string(options_.pixels) + ")");
  }
  return blind_[n];
}

void PanoramaRenderer::fillBlindSpot(std::vector<double>* values) const {
  if (static_cast<int>(values->size()) != options_.pixels) {
    throw InvalidArgument("PanoramaRenderer::fillBlindSpot: expected " + std::to_string(options_.pixels) +
                          " values, got " + std::to_string(values->size()));
  }
  std::vector<double>& v = *values;
  for (const BlindFill& f : blind_fill_) {  // lo and hi are never blind, so order does not matter
    const double lo = v[f.lo];
    const double hi = v[f.hi];
    v[f.pixel] = lo + f.weight * (hi - lo);
  }
}

void PanoramaRenderer::checkPose(const Pose2& pose) const {
  if (!std::isfinite(pose.x) || !std::isfinite(pose.y) || !std::isfinite(pose.theta)) {
    throw InvalidArgument("PanoramaRenderer::render: pose (" + num(pose.x) + ", " + num(pose.y) + ", " +
                          num(pose.theta) + ") is not finite");
  }
  const Arena& ar = caster_.arena();
  if (std::abs(pose.x) >= 0.5 * ar.width_m || std::abs(pose.y) >= 0.5 * ar.height_m) {
    throw InvalidArgument("PanoramaRenderer::render: position (" + num(pose.x) + ", " + num(pose.y) +
                          ") is not inside the arena walls");
  }
}

double PanoramaRenderer::shadeSubray(const RayHit* hits, int count) const {
  const Arena& ar = caster_.arena();
  const double h = options_.height_m;
  double sum = 0.0;
  for (const double t : tan_elevation_) {
    double r = ar.sky_reflectance;  // passed over everything, the wall included
    for (int i = 0; i < count; ++i) {
      const double z = h + hits[i].distance_m * t;  // ray height at the surface
      if (z < 0.0) {  // reached the floor before this surface
        r = ar.floor_reflectance;
        break;
      }
      if (z <= hits[i].height_m) {
        r = hits[i].reflectance;
        break;
      }
    }
    sum += r;
  }
  return sum;
}

void PanoramaRenderer::finish(std::vector<double>* values, Random* noise) const {
  const double rays = static_cast<double>(options_.azimuth_subrays) * options_.elevation_samples;
  for (double& v : *values) v = 255.0 * v / rays;
  fillBlindSpot(values);
  if (noise != nullptr) {
    for (double& v : *values) v += noise->gaussian(options_.noise_stddev);
  }
  for (double& v : *values) v = std::clamp(v, 0.0, 255.0);
}

double PanoramaRenderer::hitWall(const Eigen::Vector2d& origin, const Eigen::Vector2d& dir,
                                 double* reflectance) const {
  // The origin is strictly inside (checkPose): the ray leaves through the nearer of the x and y sides.
  const Arena& ar = caster_.arena();
  const double hw = 0.5 * ar.width_m;
  const double hh = 0.5 * ar.height_m;
  double tx = kInf;
  double ty = kInf;
  if (dir.x() != 0.0) tx = ((dir.x() > 0.0 ? hw : -hw) - origin.x()) / dir.x();
  if (dir.y() != 0.0) ty = ((dir.y() > 0.0 ? hh : -hh) - origin.y()) / dir.y();
  const double t = std::min(tx, ty);
  if (!ar.wall.patterned()) {
    *reflectance = ar.wall.reflectance;
    return t;
  }
  // Arc length from the corner (−w/2, −h/2), counter-clockwise (arena.h).
  const double w = ar.width_m;
  const double h = ar.height_m;
  const Eigen::Vector2d p = origin + t * dir;
  double arc;
  if (tx <= ty) {
    const double y = std::clamp(p.y(), -hh, hh);
    arc = dir.x() > 0.0 ? w + (y + hh) : 2.0 * w + h + (hh - y);
  } else {
    const double x = std::clamp(p.x(), -hw, hw);
    arc = dir.y() > 0.0 ? w + h + (hw - x) : x + hw;
  }
  const double perimeter = 2.0 * (w + h);
  if (arc >= perimeter) arc -= perimeter;
  *reflectance = ar.wall.reflectanceAt(arc);
  return t;
}

double PanoramaRenderer::enterShape(int i, const Eigen::Vector2d& origin, const Eigen::Vector2d& dir,
                                    double max_t, double* reflectance) const {
  const ShapeGeometry& g = shapes_[i];
  double t;
  double arc = 0.0;
  if (g.circle) {
    // Smaller root of |o + t·d − c|² = r², in the cancellation-free form.
    const Eigen::Vector2d f = origin - g.center;
    const double b = f.dot(dir);
    const double cc = f.squaredNorm() - g.radius * g.radius;
    const double disc = b * b - cc;
    if (disc < 0.0) return -1.0;
    const double root = std::sqrt(disc);
    t = b < 0.0 ? cc / (-b + root) : -(b + root);
    if (t < -kBehindTolerance_m) return -1.0;  // origin inside, or the disc behind
    t = std::max(t, 0.0);
    if (t > max_t) return -1.0;
    if (g.surface.patterned()) {
      const Eigen::Vector2d q = origin + t * dir - g.center;
      double angle = std::atan2(q.y(), q.x());  // from +x, counter-clockwise
      if (angle < 0.0) angle += kTwoPi;
      arc = g.radius * angle;
    }
  } else {
    // Cyrus–Beck clipping against the outward normals of the counter-clockwise outline.
    int enter_edge = 0;
    t = clipRayConvex(
        origin, dir, g.edge_count,
        [&](int k, Eigen::Vector2d* start, Eigen::Vector2d* normal) {
          const EdgeGeometry& e = edges_[g.first_edge + k];
          *start = e.start;
          *normal = e.normal;
        },
        max_t, kBehindTolerance_m, &enter_edge);
    if (t < 0.0) return -1.0;
    if (g.surface.patterned()) {
      const EdgeGeometry& e = edges_[g.first_edge + enter_edge];
      arc = std::min(e.arc_start + (origin + t * dir - e.start).norm(), e.arc_end);
    }
  }
  *reflectance = g.surface.patterned() ? g.surface.reflectanceAt(arc) : g.surface.reflectance;
  return t;
}

Snapshot PanoramaRenderer::render(const Pose2& pose, Random* noise) const {
  checkPose(pose);
  const int m = subray_count_;
  const int n_shapes = static_cast<int>(shapes_.size());
  const Eigen::Vector2d origin = pose.position();
  Scratch& s = scratch();

  // Angular culling: obstacle i can only be hit by the sub-rays within its bounding circle's
  // angular interval, centre bearing ± asin(r/d); collected as CSR lists per sub-ray, in index order.
  s.span_start.resize(n_shapes);
  s.span_len.resize(n_shapes);
  s.offset.assign(m + 1, 0);
  const double first_bearing = subray_bearing_[0];
  for (int i = 0; i < n_shapes; ++i) {
    const ShapeGeometry& g = shapes_[i];
    const Eigen::Vector2d v = g.center - origin;
    const double d = v.norm();
    int start = 0;
    int len = m;
    if (d > g.cull_radius) {
      const double half = std::asin(g.cull_radius / d) + kCullMargin_rad;
      const double rel = wrapAngle(std::atan2(v.y(), v.x()) - pose.theta) - first_bearing;
      const long long lo = static_cast<long long>(std::floor((rel - half) / subray_step_rad_));
      const long long hi = static_cast<long long>(std::ceil((rel + half) / subray_step_rad_));
      if (hi - lo + 1 < m) {
        start = wrapIndex(lo, m);
        len = static_cast<int>(hi - lo + 1);
      }
    }
    s.span_start[i] = start;
    s.span_len[i] = len;
    int idx = start;
    for (int k = 0; k < len; ++k) {
      ++s.offset[idx + 1];
      if (++idx == m) idx = 0;
    }
  }
  for (int k = 0; k < m; ++k) s.offset[k + 1] += s.offset[k];
  s.entries.resize(static_cast<std::size_t>(s.offset[m]));
  s.cursor.assign(s.offset.begin(), s.offset.end() - 1);
  for (int i = 0; i < n_shapes; ++i) {
    int idx = s.span_start[i];
    for (int k = 0; k < s.span_len[i]; ++k) {
      s.entries[s.cursor[idx]++] = i;
      if (++idx == m) idx = 0;
    }
  }
  s.hits.resize(n_shapes + 1);

  Snapshot snap;
  snap.values.assign(static_cast<std::size_t>(options_.pixels), 0.0);
  const int n_az = options_.azimuth_subrays;
  for (int sr = 0; sr < m; ++sr) {
    const double angle = pose.theta + subray_bearing_[sr];
    const Eigen::Vector2d dir(std::cos(angle), std::sin(angle));
    RayHit wall;
    wall.obstacle = -1;
    wall.height_m = caster_.arena().wall_height_m;
    wall.distance_m = hitWall(origin, dir, &wall.reflectance);
    // Entry points sorted by distance (ties by obstacle index: candidates come in index order).
    int count = 0;
    for (int c = s.offset[sr]; c < s.offset[sr + 1]; ++c) {
      const int i = s.entries[c];
      double refl = 0.0;
      const double t = enterShape(i, origin, dir, wall.distance_m, &refl);
      if (t < 0.0) continue;
      int pos = count++;
      while (pos > 0 && s.hits[pos - 1].distance_m > t) {
        s.hits[pos] = s.hits[pos - 1];
        --pos;
      }
      RayHit& h = s.hits[pos];
      h.distance_m = t;
      h.reflectance = refl;
      h.height_m = shapes_[i].height;
      h.obstacle = i;
    }
    s.hits[count] = wall;
    snap.values[sr / n_az] += shadeSubray(s.hits.data(), count + 1);
  }
  finish(&snap.values, noise);
  return snap;
}

Snapshot PanoramaRenderer::renderReference(const Pose2& pose, Random* noise) const {
  checkPose(pose);
  std::vector<RayHit>& hits = scratch().ref_hits;
  Snapshot snap;
  snap.values.assign(static_cast<std::size_t>(options_.pixels), 0.0);
  const int n_az = options_.azimuth_subrays;
  for (int sr = 0; sr < subray_count_; ++sr) {
    caster_.castAll(pose.position(), pose.theta + subray_bearing_[sr], &hits);
    snap.values[sr / n_az] += shadeSubray(hits.data(), static_cast<int>(hits.size()));
  }
  finish(&snap.values, noise);
  return snap;
}

}  // namespace vgn
