// A hand-written reader for the layout viewGraphToString writes (see view_graph_io_detail.h): a cursor
// over the text, std::from_chars for the numbers, no YAML node tree. yaml-cpp takes 7–10 s for a
// Manhattan-sized graph; this takes a small fraction of a second, and falls back to yaml-cpp whenever
// the text is not in the writer's layout or fails a check, so every message stays the yaml reader's.
#include "view_graph_io_detail.h"

#include <charconv>
#include <climits>
#include <cmath>
#include <cstring>
#include <map>
#include <utility>
#include <vector>

#include "view_graph_nav/core/errors.h"
#include "view_graph_nav/graph/view_graph_io.h"

namespace vgn {
namespace view_graph_io_detail {
namespace {

struct Cursor {
  const char* p;
  const char* end;

  bool literal(const char* s) {
    const std::size_t n = std::strlen(s);
    if (static_cast<std::size_t>(end - p) < n || std::memcmp(p, s, n) != 0) return false;
    p += n;
    return true;
  }
  bool number(double* v) {
    const auto r = std::from_chars(p, end, *v);
    if (r.ec != std::errc() || !std::isfinite(*v)) return false;
    p = r.ptr;
    return true;
  }
  bool integer(long* v, long min, long max) {
    const auto r = std::from_chars(p, end, *v);
    if (r.ec != std::errc() || *v < min || *v > max) return false;
    p = r.ptr;
    return true;
  }
  bool id(int* v, int node_count) {
    long l = 0;
    if (!integer(&l, 0, node_count - 1L)) return false;
    *v = static_cast<int>(l);
    return true;
  }
  // [a, b, …] of any length.
  bool list(std::vector<double>* values) {
    values->clear();
    if (!literal("[")) return false;
    if (literal("]")) return true;
    for (;;) {
      double v = 0.0;
      if (!number(&v)) return false;
      values->push_back(v);
      if (literal("]")) return true;
      if (!literal(", ")) return false;
    }
  }
  bool fixed(double* values, int n) {
    if (!literal("[")) return false;
    for (int i = 0; i < n; ++i) {
      if ((i > 0 && !literal(", ")) || !number(&values[i])) return false;
    }
    return literal("]");
  }
  bool pose(Pose2* pose) {
    double v[3];
    if (!fixed(v, 3)) return false;
    *pose = {v[0], v[1], v[2]};
    return true;
  }
  template <int N>
  bool matrix(Eigen::Matrix<double, N, N>* m) {
    double v[N * N];
    if (!fixed(v, N * N)) return false;
    for (int r = 0; r < N; ++r) {
      for (int c = 0; c < N; ++c) (*m)(r, c) = v[r * N + c];  // row-major
    }
    return true;
  }
  bool vector2(Eigen::Vector2d* x) { return fixed(x->data(), 2); }
  // "NAME:" then " []\n" for an empty section (count must be 0) or "\n".
  bool section(const char* name, long count) {
    if (!literal(name)) return false;
    if (count == 0) return literal(" []\n");
    return literal("\n");
  }
};

std::optional<ViewGraph> parse(Cursor& c) {
  const std::string header = std::string("format: ") + kViewGraphFormat + "\nversion: " +
                             std::to_string(kViewGraphFormatVersion) + "\ncounts: {nodes: ";
  long n_nodes = 0, n_edges = 0, n_relations = 0, n_triplets = 0, n_headings = 0, pixels = 0;
  if (!c.literal(header.c_str()) || !c.integer(&n_nodes, 0, INT_MAX) || !c.literal(", edges: ") ||
      !c.integer(&n_edges, 0, INT_MAX) || !c.literal(", pose_relations: ") ||
      !c.integer(&n_relations, 0, INT_MAX) || !c.literal(", triplets: ") || !c.integer(&n_triplets, 0, INT_MAX) ||
      !c.literal(", headings: ") || !c.integer(&n_headings, 0, INT_MAX) || !c.literal("}\nsnapshot_pixels: ") ||
      !c.integer(&pixels, 0, INT_MAX) || !c.literal("\n")) {
    return std::nullopt;
  }
  ViewGraph graph;
  const int nodes = static_cast<int>(n_nodes);
  if (!c.section("nodes:", n_nodes)) return std::nullopt;
  std::vector<double> bearings;
  bool any_snapshot = false;
  for (int n = 0; n < nodes; ++n) {
    long id = 0;
    Pose2 pose, odometry_pose;
    Eigen::Matrix3d covariance;
    Snapshot snapshot;
    if (!c.literal("  - {id: ") || !c.integer(&id, n, n) || !c.literal(", pose: ") || !c.pose(&pose) ||
        !c.literal(", odometry_pose: ") || !c.pose(&odometry_pose) || !c.literal(", odometry_covariance: ") ||
        !c.matrix<3>(&covariance) || !c.literal(", dead_end_bearings_rad: ") || !c.list(&bearings) ||
        !c.literal(", snapshot: ") || !c.list(&snapshot.values) || !c.literal("}\n")) {
      return std::nullopt;
    }
    if (!snapshot.values.empty() && snapshot.size() != pixels) return std::nullopt;
    any_snapshot = any_snapshot || !snapshot.values.empty();
    graph.addNode(snapshot, pose, odometry_pose, covariance);
    for (double b : bearings) graph.addDeadEnd(n, b);
  }
  if (pixels > 0 && !any_snapshot) return std::nullopt;

  if (!c.section("edges:", n_edges)) return std::nullopt;
  for (long e = 0; e < n_edges; ++e) {
    int a = 0, b = 0;
    if (!c.literal("  - [") || !c.id(&a, nodes) || !c.literal(", ") || !c.id(&b, nodes) || !c.literal(", ")) {
      return std::nullopt;
    }
    EdgeKind kind = EdgeKind::kTraversable;
    if (c.literal("non_traversable]\n")) {
      kind = EdgeKind::kNonTraversable;
    } else if (!c.literal("traversable]\n")) {
      return std::nullopt;
    }
    if (a == b || graph.findEdge(a, b) != nullptr) return std::nullopt;  // self or duplicate edge
    graph.setEdge(a, b, kind);
  }
  auto listed = [&graph](int a, int b) { return graph.findEdge(a, b) != nullptr; };

  if (!c.section("pose_relations:", n_relations)) return std::nullopt;
  for (long r = 0; r < n_relations; ++r) {
    PoseRelation p;
    if (!c.literal("  - {from: ") || !c.id(&p.from, nodes) || !c.literal(", to: ") || !c.id(&p.to, nodes) ||
        !c.literal(", delta: ") || !c.pose(&p.delta) || !c.literal(", covariance: ") ||
        !c.matrix<3>(&p.covariance) || !c.literal("}\n")) {
      return std::nullopt;
    }
    if (p.from != p.to && !listed(p.from, p.to)) return std::nullopt;
    graph.addPoseRelation(p);
  }

  if (!c.section("triplets:", n_triplets)) return std::nullopt;
  for (long t = 0; t < n_triplets; ++t) {
    TripletMeasurement m;
    if (!c.literal("  - {i: ") || !c.id(&m.i, nodes) || !c.literal(", j: ") || !c.id(&m.j, nodes) ||
        !c.literal(", k: ") || !c.id(&m.k, nodes) || !c.literal(", x_j: ") || !c.vector2(&m.x_j) ||
        !c.literal(", x_k: ") || !c.vector2(&m.x_k) || !c.literal(", covariance: ") ||
        !c.matrix<4>(&m.covariance) || !c.literal("}\n")) {
      return std::nullopt;
    }
    if ((m.i != m.j && !listed(m.i, m.j)) || (m.j != m.k && !listed(m.j, m.k))) return std::nullopt;
    graph.addTriplet(m);
  }

  if (!c.section("headings:", n_headings)) return std::nullopt;
  for (long h = 0; h < n_headings; ++h) {
    HeadingMeasurement m;
    if (!c.literal("  - {from: ") || !c.id(&m.from, nodes) || !c.literal(", to: ") || !c.id(&m.to, nodes) ||
        !c.literal(", delta_rad: ") || !c.number(&m.delta_rad) || !c.literal(", variance_rad2: ") ||
        !c.number(&m.variance_rad2) || !c.literal("}\n")) {
      return std::nullopt;
    }
    graph.addHeading(m);
  }
  if (c.p != c.end) return std::nullopt;  // anything after the last section: let yaml-cpp judge it
  return graph;
}

}  // namespace

std::optional<ViewGraph> readWriterLayout(const std::string& text) {
  Cursor c{text.data(), text.data() + text.size()};
  try {
    return parse(c);
  } catch (const InvalidArgument&) {  // a ViewGraph check failed: the yaml reader says which, and where
    return std::nullopt;
  }
}

}  // namespace view_graph_io_detail
}  // namespace vgn
