// The view-graph file format (see view_graph_io.h). Writing is done by hand (one item per line, exact
// doubles); reading tries the writer's exact layout first (view_graph_io_fast.cpp); any other layout or
// any error goes through the core YamlReader (yaml-cpp for the syntax, line numbers, duplicate and
// unread keys), validates every value here, then builds the graph through the ViewGraph API so that its
// own validation applies too.
#include "view_graph_nav/graph/view_graph_io.h"

#include <algorithm>
#include <charconv>
#include <climits>
#include <limits>
#include <map>
#include <optional>
#include <type_traits>
#include <utility>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "view_graph_io_detail.h"

#include "view_graph_nav/core/atomic_file.h"
#include "view_graph_nav/core/errors.h"
#include "view_graph_nav/core/number_format.h"
#include "view_graph_nav/core/yaml_params.h"

namespace vgn {

namespace {

// ---------------------------------------------------------------------------------------------------
// Writing: appends to one string (std::ostringstream took ~0.3 s for a 10 000-node graph).

class TextOut {
 public:
  TextOut& operator<<(const char* text) {
    text_ += text;
    return *this;
  }
  TextOut& operator<<(const std::string& text) {
    text_ += text;
    return *this;
  }
  TextOut& operator<<(char c) {
    text_ += c;
    return *this;
  }
  template <typename I, typename = std::enable_if_t<std::is_integral_v<I>>>
  TextOut& operator<<(I value) {
    char buffer[24];
    const auto result = std::to_chars(buffer, buffer + sizeof(buffer), value);
    text_.append(buffer, result.ptr);
    return *this;
  }
  // The shortest exact form (core/number_format.h; finite values only).
  void exact(double value) { appendDoubleExact(text_, value); }
  std::string str() && { return std::move(text_); }

 private:
  std::string text_;
};

void appendList(TextOut& out, const double* values, int n) {
  out << '[';
  for (int i = 0; i < n; ++i) {
    if (i > 0) out << ", ";
    out.exact(values[i]);
  }
  out << ']';
}

void appendList(TextOut& out, const std::vector<double>& values) {
  appendList(out, values.data(), static_cast<int>(values.size()));
}

void appendPose(TextOut& out, const Pose2& p) {
  const double v[3] = {p.x, p.y, p.theta};
  appendList(out, v, 3);
}

template <int N>
void appendMatrix(TextOut& out, const Eigen::Matrix<double, N, N>& m) {
  double v[N * N];
  for (int r = 0; r < N; ++r) {
    for (int c = 0; c < N; ++c) v[r * N + c] = m(r, c);  // row-major
  }
  appendList(out, v, N * N);
}

const char* kindName(EdgeKind kind) {
  return kind == EdgeKind::kTraversable ? "traversable" : "non_traversable";
}

// ---------------------------------------------------------------------------------------------------
// Reading (through the core YamlReader)

Pose2 readPose(const YamlReader& in, const std::string& key) {
  const std::vector<double> v = in.doubleList(key, 3);
  return {v[0], v[1], v[2]};
}

template <int N>
Eigen::Matrix<double, N, N> readMatrix(const YamlReader& in, const std::string& key) {
  const std::vector<double> v = in.doubleList(key, N * N);
  Eigen::Matrix<double, N, N> m;
  for (int r = 0; r < N; ++r) {
    for (int c = 0; c < N; ++c) m(r, c) = v[static_cast<std::size_t>(r * N + c)];  // row-major
  }
  return m;
}

Eigen::Vector2d readVector2(const YamlReader& in, const std::string& key) {
  const std::vector<double> v = in.doubleList(key, 2);
  return {v[0], v[1]};
}

std::vector<double> readNumbers(const YamlReader& in, const std::string& key) {
  return in.list(key, "a list of numbers").numbers(YamlRange::kFinite);
}

// Runs a ViewGraph mutator and turns its InvalidArgument into a ConfigError naming the file and item.
template <typename F>
void apply(const YamlReader& in, const std::string& key, F&& mutate) {
  try {
    mutate();
  } catch (const InvalidArgument& e) {
    in.fail(key, "an item the view graph accepts", e.what());
  }
}

std::string edgeName(NodeId a, NodeId b) {
  return std::to_string(std::min(a, b)) + "-" + std::to_string(std::max(a, b));
}

}  // namespace

std::string viewGraphToString(const ViewGraph& graph) {
  int snapshot_pixels = 0;
  for (const ViewNode& n : graph.nodes()) {
    if (n.snapshot.size() > 0) {
      snapshot_pixels = n.snapshot.size();
      break;
    }
  }
  TextOut out;
  out << "format: " << kViewGraphFormat << "\n";
  out << "version: " << kViewGraphFormatVersion << "\n";
  out << "counts: {nodes: " << graph.nodeCount() << ", edges: " << graph.edges().size()
      << ", pose_relations: " << graph.poseRelations().size() << ", triplets: " << graph.triplets().size()
      << ", headings: " << graph.headings().size() << "}\n";
  out << "snapshot_pixels: " << snapshot_pixels << "\n";

  out << "nodes:" << (graph.nodes().empty() ? " []" : "") << "\n";
  for (const ViewNode& n : graph.nodes()) {
    out << "  - {id: " << n.id << ", pose: ";
    appendPose(out, n.pose);
    out << ", odometry_pose: ";
    appendPose(out, n.odometry_pose);
    out << ", odometry_covariance: ";
    appendMatrix<3>(out, n.odometry_covariance);
    out << ", dead_end_bearings_rad: ";
    appendList(out, n.dead_end_bearings_rad);
    out << ", snapshot: ";
    appendList(out, n.snapshot.values);
    out << "}\n";
  }
  out << "edges:" << (graph.edges().empty() ? " []" : "") << "\n";
  for (const ViewEdge& e : graph.edges()) {
    out << "  - [" << e.a << ", " << e.b << ", " << kindName(e.kind) << "]\n";
  }
  out << "pose_relations:" << (graph.poseRelations().empty() ? " []" : "") << "\n";
  for (const PoseRelation& r : graph.poseRelations()) {
    out << "  - {from: " << r.from << ", to: " << r.to << ", delta: ";
    appendPose(out, r.delta);
    out << ", covariance: ";
    appendMatrix<3>(out, r.covariance);
    out << "}\n";
  }
  out << "triplets:" << (graph.triplets().empty() ? " []" : "") << "\n";
  for (const TripletMeasurement& t : graph.triplets()) {
    out << "  - {i: " << t.i << ", j: " << t.j << ", k: " << t.k << ", x_j: ";
    appendList(out, t.x_j.data(), 2);
    out << ", x_k: ";
    appendList(out, t.x_k.data(), 2);
    out << ", covariance: ";
    appendMatrix<4>(out, t.covariance);
    out << "}\n";
  }
  out << "headings:" << (graph.headings().empty() ? " []" : "") << "\n";
  for (const HeadingMeasurement& h : graph.headings()) {
    out << "  - {from: " << h.from << ", to: " << h.to << ", delta_rad: ";
    out.exact(h.delta_rad);
    out << ", variance_rad2: ";
    out.exact(h.variance_rad2);
    out << "}\n";
  }
  return std::move(out).str();
}

ViewGraph viewGraphFromString(const std::string& text, const std::string& source) {
  // The writer's own layout first (fast, no YAML tree); anything else, or any error, through yaml-cpp.
  if (std::optional<ViewGraph> fast = view_graph_io_detail::readWriterLayout(text)) return std::move(*fast);
  const YAML::Node root = parseYaml(text, source);
  const std::string expected_format = std::string("a view graph file (a map with format: ") + kViewGraphFormat + ")";
  if (!root.IsMap()) throwConfigError(source, "(document)", expected_format, describeYaml(root), yamlLine(root));
  const YamlReader in(root, source);
  // The format string and version first, so a foreign file is refused as such.
  const YAML::Node format = in.get("format");
  if (!format.IsDefined() || !format.IsScalar() || format.Scalar() != kViewGraphFormat) {
    in.fail("format", std::string(kViewGraphFormat) + " (a view graph file)", describeYaml(format));
  }
  const YAML::Node version = in.get("version");
  if (!version.IsDefined() || !version.IsScalar() || version.Scalar() != std::to_string(kViewGraphFormatVersion)) {
    in.fail("version", std::to_string(kViewGraphFormatVersion) + " (the version this build reads)",
            describeYaml(version));
  }
  const char* const sections[] = {"nodes", "edges", "pose_relations", "triplets", "headings"};
  const YamlReader counts = in.child("counts", "a map of the item counts");
  for (const char* section : sections) {
    const YamlList list = in.list(section, "a list");
    const long expected = counts.integer(section, 0, INT_MAX);
    if (static_cast<long>(list.size()) != expected) {
      list.fail(std::to_string(expected) + " items as counts." + section + " says (truncated or edited file?)",
                std::to_string(list.size()));
    }
  }
  counts.finish();
  const int snapshot_pixels = static_cast<int>(in.integer("snapshot_pixels", 0, INT_MAX));

  ViewGraph graph;
  const YamlList nodes = in.list("nodes", "a list");
  bool any_snapshot = false;
  for (std::size_t n = 0; n < nodes.size(); ++n) {
    const YamlReader node = nodes.map(n);
    const long id = node.integer("id", 0, INT_MAX);
    if (id != static_cast<long>(n)) {
      node.fail("id", std::to_string(n) + " (ids are 0..n-1 in order)", std::to_string(id));
    }
    const Pose2 pose = readPose(node, "pose");
    const Pose2 odometry_pose = readPose(node, "odometry_pose");
    const Eigen::Matrix3d covariance = readMatrix<3>(node, "odometry_covariance");
    const std::vector<double> bearings = readNumbers(node, "dead_end_bearings_rad");
    Snapshot snapshot;
    snapshot.values = readNumbers(node, "snapshot");
    if (!snapshot.values.empty() && snapshot.size() != snapshot_pixels) {
      node.fail("snapshot", std::to_string(snapshot_pixels) + " pixels (snapshot_pixels)",
                std::to_string(snapshot.size()));
    }
    node.finish();
    any_snapshot = any_snapshot || !snapshot.values.empty();
    apply(node, "", [&] { graph.addNode(snapshot, pose, odometry_pose, covariance); });
    for (std::size_t b = 0; b < bearings.size(); ++b) {
      apply(node, "dead_end_bearings_rad", [&] { graph.addDeadEnd(static_cast<NodeId>(n), bearings[b]); });
    }
  }
  if (snapshot_pixels > 0 && !any_snapshot) {
    in.fail("snapshot_pixels", "0 (no node has a snapshot)", std::to_string(snapshot_pixels));
  }
  const int node_count = graph.nodeCount();
  const std::string id_what = "the id of one of the " + std::to_string(node_count) + " nodes of the file";
  auto requireId = [&](const YamlReader& item, const std::string& key) {
    const long id = item.integer(key);
    if (id < 0 || id >= node_count) item.fail(key, id_what, std::to_string(id));
    return static_cast<NodeId>(id);
  };

  const YamlList edges = in.list("edges", "a list");
  std::map<std::pair<NodeId, NodeId>, std::size_t> listed;
  for (std::size_t e = 0; e < edges.size(); ++e) {
    const YamlList edge = edges.list(e, "[a, b, traversable|non_traversable]", 3, 3);
    NodeId ends[2] = {0, 0};
    for (std::size_t k = 0; k < 2; ++k) {
      const long id = edge.integer(k, std::numeric_limits<long>::min(), std::numeric_limits<long>::max());
      if (id < 0 || id >= node_count) edge.failElement(k, id_what, std::to_string(id));
      ends[k] = static_cast<NodeId>(id);
    }
    const NodeId a = ends[0];
    const NodeId b = ends[1];
    const std::string kind_name = edge.string(2, "traversable or non_traversable");
    EdgeKind kind = EdgeKind::kTraversable;
    if (kind_name == "traversable") {
      kind = EdgeKind::kTraversable;
    } else if (kind_name == "non_traversable") {
      kind = EdgeKind::kNonTraversable;
    } else {
      edge.failElement(2, "traversable or non_traversable", describeYaml(edge.node()[2]));
    }
    if (a == b) edge.fail("two different nodes", "the self edge " + edgeName(a, b));
    const auto pair = std::make_pair(std::min(a, b), std::max(a, b));
    const auto previous = listed.find(pair);
    if (previous != listed.end()) {
      edge.fail("each edge once",
                "the duplicate edge " + edgeName(a, b) + " (also edges[" + std::to_string(previous->second) + "])");
    }
    listed.emplace(pair, e);
    try {
      graph.setEdge(a, b, kind);
    } catch (const InvalidArgument& error) {
      edge.fail("an item the view graph accepts", error.what());
    }
  }
  auto requireEdge = [&](const YamlReader& item, NodeId a, NodeId b) {
    if (graph.findEdge(a, b) == nullptr) {
      item.fail("", "a measurement along a listed edge", "the edge " + edgeName(a, b) + ", which edges does not list");
    }
  };

  const YamlList relations = in.list("pose_relations", "a list");
  for (std::size_t r = 0; r < relations.size(); ++r) {
    const YamlReader item = relations.map(r);
    PoseRelation relation;
    relation.from = requireId(item, "from");
    relation.to = requireId(item, "to");
    relation.delta = readPose(item, "delta");
    relation.covariance = readMatrix<3>(item, "covariance");
    item.finish();
    if (relation.from != relation.to) requireEdge(item, relation.from, relation.to);
    apply(item, "", [&] { graph.addPoseRelation(relation); });
  }

  const YamlList triplets = in.list("triplets", "a list");
  for (std::size_t t = 0; t < triplets.size(); ++t) {
    const YamlReader item = triplets.map(t);
    TripletMeasurement triplet;
    triplet.i = requireId(item, "i");
    triplet.j = requireId(item, "j");
    triplet.k = requireId(item, "k");
    triplet.x_j = readVector2(item, "x_j");
    triplet.x_k = readVector2(item, "x_k");
    triplet.covariance = readMatrix<4>(item, "covariance");
    item.finish();
    if (triplet.i != triplet.j) requireEdge(item, triplet.i, triplet.j);
    if (triplet.j != triplet.k) requireEdge(item, triplet.j, triplet.k);
    apply(item, "", [&] { graph.addTriplet(triplet); });
  }

  const YamlList headings = in.list("headings", "a list");
  for (std::size_t h = 0; h < headings.size(); ++h) {
    const YamlReader item = headings.map(h);
    HeadingMeasurement heading;
    heading.from = requireId(item, "from");
    heading.to = requireId(item, "to");
    heading.delta_rad = item.number("delta_rad", YamlRange::kFinite);
    heading.variance_rad2 = item.number("variance_rad2", YamlRange::kFinite);
    item.finish();
    apply(item, "", [&] { graph.addHeading(heading); });
  }
  in.finish();
  return graph;
}

void saveViewGraph(const ViewGraph& graph, const std::string& path) {
  writeFileAtomically(path, viewGraphToString(graph));
}

ViewGraph loadViewGraph(const std::string& path) { return viewGraphFromString(readFile(path), path); }

}  // namespace vgn
