// The view-graph file format (see view_graph_io.h). Writing is done by hand (one item per line, exact
// doubles); reading tries the writer's exact layout first (view_graph_io_fast.cpp); any other layout or
// any error goes through yaml-cpp for the syntax, validates every value here, then builds the graph
// through the ViewGraph API so that its own validation applies too.
#include "view_graph_nav/graph/view_graph_io.h"

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <climits>
#include <cmath>
#include <cstdlib>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <type_traits>
#include <utility>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "view_graph_io_detail.h"

#include "view_graph_nav/core/atomic_file.h"
#include "view_graph_nav/core/errors.h"
#include "view_graph_nav/core/physical_limits.h"

namespace vgn {

std::string formatDoubleExact(double value) {
  if (!std::isfinite(value)) throw InvalidArgument("formatDoubleExact: value is not finite");
  char buffer[64];
  // std::to_chars without a precision gives the shortest representation that round-trips exactly.
  const auto result = std::to_chars(buffer, buffer + sizeof(buffer), value);
  return std::string(buffer, result.ptr);
}

namespace {

constexpr std::size_t kMessageBytes = 400;  // a message quotes at most this much of a damaged file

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
  // The shortest exact form, as formatDoubleExact (finite values only).
  void exact(double value) {
    if (!std::isfinite(value)) throw InvalidArgument("formatDoubleExact: value is not finite");
    char buffer[64];
    const auto result = std::to_chars(buffer, buffer + sizeof(buffer), value);
    text_.append(buffer, result.ptr);
  }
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
// Reading

class Reader {
 public:
  explicit Reader(std::string source) : source_(std::move(source)) {}

  [[noreturn]] void fail(const std::string& key, const std::string& what) const {
    throw ConfigError(escapedForMessage(source_ + ": " + key + ": " + what, kMessageBytes));
  }

  static std::string describe(const YAML::Node& n) {
    if (!n.IsDefined() || n.IsNull()) return "nothing";
    if (n.IsScalar()) return "'" + n.Scalar() + "'";
    if (n.IsSequence()) return "a list";
    return "a mapping";
  }

  // A mapping with exactly the keys `required` (none missing, none unknown).
  void requireMapping(const YAML::Node& n, const std::string& key,
                      const std::vector<std::string>& required) const {
    if (!n.IsMap()) fail(key, "expected a mapping, got " + describe(n));
    std::vector<int> seen(required.size(), 0);
    for (const auto& entry : n) {
      const std::string name = entry.first.IsScalar() ? entry.first.Scalar() : "?";
      const auto found = std::find(required.begin(), required.end(), name);
      if (found == required.end()) fail(key, "unknown key '" + name + "'");
      if (++seen[static_cast<std::size_t>(found - required.begin())] > 1) {
        fail(key, "duplicate key '" + name + "'");
      }
    }
    for (std::size_t r = 0; r < required.size(); ++r) {
      if (seen[r] == 0) fail(key, "missing key '" + required[r] + "'");
    }
  }

  double number(const YAML::Node& n, const std::string& key) const {
    if (!n.IsScalar()) fail(key, "expected a number, got " + describe(n));
    const std::string& text = n.Scalar();
    errno = 0;
    char* end = nullptr;
    const double value = std::strtod(text.c_str(), &end);
    if (text.empty() || end != text.c_str() + text.size()) fail(key, "expected a number, got '" + text + "'");
    if (!std::isfinite(value)) fail(key, "expected a finite number, got '" + text + "'");
    return value;
  }

  long integer(const YAML::Node& n, const std::string& key, long min, long max) const {
    if (!n.IsScalar()) fail(key, "expected an integer, got " + describe(n));
    const std::string& text = n.Scalar();
    errno = 0;
    char* end = nullptr;
    const long value = std::strtol(text.c_str(), &end, 10);
    if (text.empty() || end != text.c_str() + text.size() || errno == ERANGE) {
      fail(key, "expected an integer, got '" + text + "'");
    }
    if (value < min || value > max) {
      fail(key, "expected an integer in [" + std::to_string(min) + ", " + std::to_string(max) + "], got " +
                    text);
    }
    return value;
  }

  std::string string(const YAML::Node& n, const std::string& key) const {
    if (!n.IsScalar()) fail(key, "expected a string, got " + describe(n));
    return n.Scalar();
  }

  // A list of numbers; `size` < 0 accepts any length.
  std::vector<double> numbers(const YAML::Node& n, const std::string& key, int size) const {
    if (!n.IsSequence()) fail(key, "expected a list of numbers, got " + describe(n));
    if (size >= 0 && static_cast<int>(n.size()) != size) {
      fail(key, "expected a list of " + std::to_string(size) + " numbers, got " + std::to_string(n.size()));
    }
    std::vector<double> values;
    values.reserve(n.size());
    for (const YAML::Node& element : n) {
      if (element.IsScalar()) {
        // Fast path; the full check (with the element's name in the message) only on failure.
        const std::string& text = element.Scalar();
        char* end = nullptr;
        const double value = std::strtod(text.c_str(), &end);
        if (!text.empty() && end == text.c_str() + text.size() && std::isfinite(value)) {
          values.push_back(value);
          continue;
        }
      }
      values.push_back(number(element, key + "[" + std::to_string(values.size()) + "]"));
    }
    return values;
  }

  Pose2 pose(const YAML::Node& n, const std::string& key) const {
    const std::vector<double> v = numbers(n, key, 3);
    return {v[0], v[1], v[2]};
  }

  template <int N>
  Eigen::Matrix<double, N, N> matrix(const YAML::Node& n, const std::string& key) const {
    const std::vector<double> v = numbers(n, key, N * N);
    Eigen::Matrix<double, N, N> m;
    for (int r = 0; r < N; ++r) {
      for (int c = 0; c < N; ++c) m(r, c) = v[static_cast<std::size_t>(r * N + c)];
    }
    return m;
  }

  Eigen::Vector2d vector2(const YAML::Node& n, const std::string& key) const {
    const std::vector<double> v = numbers(n, key, 2);
    return {v[0], v[1]};
  }

  const YAML::Node sequence(const YAML::Node& n, const std::string& key) const {
    if (!n.IsSequence()) fail(key, "expected a list, got " + describe(n));
    return n;
  }

  const std::string& source() const { return source_; }

 private:
  std::string source_;
};

std::string item(const char* list, std::size_t index) {
  return std::string(list) + "[" + std::to_string(index) + "]";
}

// Runs a ViewGraph mutator and turns its InvalidArgument into a ConfigError naming the file and item.
template <typename F>
void apply(const Reader& reader, const std::string& key, F&& mutate) {
  try {
    mutate();
  } catch (const InvalidArgument& e) {
    reader.fail(key, e.what());
  }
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
  const Reader reader(source);
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw ConfigError(escapedForMessage(source + ": line " + std::to_string(e.mark.line + 1) +
                                            ": YAML syntax error: " + e.msg + " (damaged or truncated file?)",
                                        kMessageBytes));
  }
  if (!root.IsMap()) {
    throw ConfigError(source + ": not a view graph file (expected a mapping with 'format: " +
                      kViewGraphFormat + "', got " + Reader::describe(root) + ")");
  }
  // The format string and version first, so a foreign file is refused as such.
  if (!root["format"].IsDefined()) {
    throw ConfigError(source + ": not a view graph file (no 'format' key; expected '" + kViewGraphFormat +
                      "')");
  }
  const std::string format = reader.string(root["format"], "format");
  if (format != kViewGraphFormat) {
    reader.fail("format", "not a view graph file: expected '" + std::string(kViewGraphFormat) + "', got '" +
                              format + "'");
  }
  if (!root["version"].IsDefined()) reader.fail("version", "missing key 'version'");
  const long version = reader.integer(root["version"], "version", LONG_MIN, LONG_MAX);
  if (version != kViewGraphFormatVersion) {
    reader.fail("version", "unsupported version " + std::to_string(version) + " (this build reads version " +
                               std::to_string(kViewGraphFormatVersion) + ")");
  }
  const std::vector<std::string> sections = {"nodes", "edges", "pose_relations", "triplets", "headings"};
  {
    std::vector<std::string> top = {"format", "version", "counts", "snapshot_pixels"};
    top.insert(top.end(), sections.begin(), sections.end());
    reader.requireMapping(root, "(top level)", top);
  }
  const YAML::Node counts = root["counts"];
  reader.requireMapping(counts, "counts", sections);
  for (const std::string& section : sections) {
    const YAML::Node list = reader.sequence(root[section], section);
    const long expected = reader.integer(counts[section], "counts." + section, 0, INT_MAX);
    if (static_cast<long>(list.size()) != expected) {
      reader.fail(section, "the file lists " + std::to_string(list.size()) + " items but counts." + section +
                               " is " + std::to_string(expected) + " (truncated or edited file?)");
    }
  }
  const int snapshot_pixels =
      static_cast<int>(reader.integer(root["snapshot_pixels"], "snapshot_pixels", 0, INT_MAX));

  ViewGraph graph;
  const YAML::Node nodes = root["nodes"];
  bool any_snapshot = false;
  for (std::size_t n = 0; n < nodes.size(); ++n) {
    const std::string key = item("nodes", n);
    const YAML::Node node = nodes[n];
    reader.requireMapping(node, key, {"id", "pose", "odometry_pose", "odometry_covariance",
                                      "dead_end_bearings_rad", "snapshot"});
    const long id = reader.integer(node["id"], key + ".id", 0, INT_MAX);
    if (id != static_cast<long>(n)) {
      reader.fail(key + ".id", "expected " + std::to_string(n) + " (ids are 0..n-1 in order), got " +
                                   std::to_string(id));
    }
    const Pose2 pose = reader.pose(node["pose"], key + ".pose");
    const Pose2 odometry_pose = reader.pose(node["odometry_pose"], key + ".odometry_pose");
    const Eigen::Matrix3d covariance =
        reader.matrix<3>(node["odometry_covariance"], key + ".odometry_covariance");
    const std::vector<double> bearings =
        reader.numbers(node["dead_end_bearings_rad"], key + ".dead_end_bearings_rad", -1);
    Snapshot snapshot;
    snapshot.values = reader.numbers(node["snapshot"], key + ".snapshot", -1);
    if (!snapshot.values.empty() && snapshot.size() != snapshot_pixels) {
      reader.fail(key + ".snapshot", "has " + std::to_string(snapshot.size()) +
                                         " pixels but snapshot_pixels is " + std::to_string(snapshot_pixels));
    }
    any_snapshot = any_snapshot || !snapshot.values.empty();
    apply(reader, key, [&] { graph.addNode(snapshot, pose, odometry_pose, covariance); });
    for (std::size_t b = 0; b < bearings.size(); ++b) {
      apply(reader, key + ".dead_end_bearings_rad",
            [&] { graph.addDeadEnd(static_cast<NodeId>(n), bearings[b]); });
    }
  }
  if (snapshot_pixels > 0 && !any_snapshot) {
    reader.fail("snapshot_pixels", "is " + std::to_string(snapshot_pixels) + " but no node has a snapshot");
  }
  const int node_count = graph.nodeCount();
  auto requireId = [&](const YAML::Node& n, const std::string& key) {
    const long id = reader.integer(n, key, LONG_MIN, LONG_MAX);
    if (id < 0 || id >= node_count) {
      reader.fail(key, "unknown node id " + std::to_string(id) + " (the file has " +
                           std::to_string(node_count) + " nodes)");
    }
    return static_cast<NodeId>(id);
  };

  const YAML::Node edges = root["edges"];
  std::map<std::pair<NodeId, NodeId>, std::size_t> listed;
  for (std::size_t e = 0; e < edges.size(); ++e) {
    const std::string key = item("edges", e);
    const YAML::Node edge = edges[e];
    if (!edge.IsSequence() || edge.size() != 3) {
      reader.fail(key, "expected [a, b, traversable|non_traversable], got " + Reader::describe(edge));
    }
    const NodeId a = requireId(edge[0], key + "[0]");
    const NodeId b = requireId(edge[1], key + "[1]");
    const std::string kind_name = reader.string(edge[2], key + "[2]");
    EdgeKind kind = EdgeKind::kTraversable;
    if (kind_name == "traversable") {
      kind = EdgeKind::kTraversable;
    } else if (kind_name == "non_traversable") {
      kind = EdgeKind::kNonTraversable;
    } else {
      reader.fail(key + "[2]", "expected traversable or non_traversable, got '" + kind_name + "'");
    }
    if (a == b) reader.fail(key, "self edge " + std::to_string(a) + "-" + std::to_string(b));
    const auto pair = std::make_pair(std::min(a, b), std::max(a, b));
    const auto previous = listed.find(pair);
    if (previous != listed.end()) {
      reader.fail(key, "duplicate edge " + std::to_string(pair.first) + "-" + std::to_string(pair.second) +
                           " (also edges[" + std::to_string(previous->second) + "])");
    }
    listed.emplace(pair, e);
    apply(reader, key, [&] { graph.setEdge(a, b, kind); });
  }
  auto requireEdge = [&](const std::string& key, NodeId a, NodeId b) {
    if (graph.findEdge(a, b) == nullptr) {
      reader.fail(key, "edge " + std::to_string(std::min(a, b)) + "-" + std::to_string(std::max(a, b)) +
                           " of the measurement is not listed in edges");
    }
  };

  const YAML::Node relations = root["pose_relations"];
  for (std::size_t r = 0; r < relations.size(); ++r) {
    const std::string key = item("pose_relations", r);
    const YAML::Node node = relations[r];
    reader.requireMapping(node, key, {"from", "to", "delta", "covariance"});
    PoseRelation relation;
    relation.from = requireId(node["from"], key + ".from");
    relation.to = requireId(node["to"], key + ".to");
    relation.delta = reader.pose(node["delta"], key + ".delta");
    relation.covariance = reader.matrix<3>(node["covariance"], key + ".covariance");
    if (relation.from != relation.to) requireEdge(key, relation.from, relation.to);
    apply(reader, key, [&] { graph.addPoseRelation(relation); });
  }

  const YAML::Node triplets = root["triplets"];
  for (std::size_t t = 0; t < triplets.size(); ++t) {
    const std::string key = item("triplets", t);
    const YAML::Node node = triplets[t];
    reader.requireMapping(node, key, {"i", "j", "k", "x_j", "x_k", "covariance"});
    TripletMeasurement triplet;
    triplet.i = requireId(node["i"], key + ".i");
    triplet.j = requireId(node["j"], key + ".j");
    triplet.k = requireId(node["k"], key + ".k");
    triplet.x_j = reader.vector2(node["x_j"], key + ".x_j");
    triplet.x_k = reader.vector2(node["x_k"], key + ".x_k");
    triplet.covariance = reader.matrix<4>(node["covariance"], key + ".covariance");
    if (triplet.i != triplet.j) requireEdge(key, triplet.i, triplet.j);
    if (triplet.j != triplet.k) requireEdge(key, triplet.j, triplet.k);
    apply(reader, key, [&] { graph.addTriplet(triplet); });
  }

  const YAML::Node headings = root["headings"];
  for (std::size_t h = 0; h < headings.size(); ++h) {
    const std::string key = item("headings", h);
    const YAML::Node node = headings[h];
    reader.requireMapping(node, key, {"from", "to", "delta_rad", "variance_rad2"});
    HeadingMeasurement heading;
    heading.from = requireId(node["from"], key + ".from");
    heading.to = requireId(node["to"], key + ".to");
    heading.delta_rad = reader.number(node["delta_rad"], key + ".delta_rad");
    heading.variance_rad2 = reader.number(node["variance_rad2"], key + ".variance_rad2");
    apply(reader, key, [&] { graph.addHeading(heading); });
  }
  return graph;
}

void saveViewGraph(const ViewGraph& graph, const std::string& path) {
  writeFileAtomically(path, viewGraphToString(graph));
}

ViewGraph loadViewGraph(const std::string& path) { return viewGraphFromString(readFile(path), path); }

}  // namespace vgn
