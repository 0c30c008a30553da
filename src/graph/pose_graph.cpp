// SE(2) pose graphs in g2o and TORO files, their χ², and the conversion to and from a view graph with
// pose relations (eq. 9), heading measurements (eqs 16–18) and triplets (eqs 10–14, notes §3).
#include "view_graph_nav/graph/pose_graph.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <map>
#include <numeric>
#include <queue>
#include <sstream>

#include <Eigen/Cholesky>
#include <Eigen/LU>

#include "view_graph_nav/core/atomic_file.h"
#include "view_graph_nav/core/errors.h"
#include "view_graph_nav/graph/view_graph_io.h"

namespace vgn {

namespace {

bool endsWith(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

bool isG2oTag(const std::string& tag) { return tag == "VERTEX_SE2" || tag == "EDGE_SE2"; }
bool isToroTag(const std::string& tag) {
  return tag == "VERTEX2" || tag == "EDGE2" || tag == "VERTEX" || tag == "EDGE";
}

// One line of a pose-graph file, split into whitespace-separated fields.
struct Line {
  int number = 0;  // 1-based
  std::vector<std::string> fields;
};

class LineParser {
 public:
  LineParser(const std::string& source, const Line& line) : source_(source), line_(line) {}

  [[noreturn]] void fail(const std::string& what) const {
    throw ConfigError(source_ + ":" + std::to_string(line_.number) + ": " + what);
  }

  void requireFieldCount(std::size_t count, const char* layout) const {
    if (line_.fields.size() != count) {
      fail(line_.fields[0] + " expects " + std::to_string(count - 1) + " values (" + layout + "), got " +
           std::to_string(line_.fields.size() - 1));
    }
  }

  double number(std::size_t index, const char* name) const {
    const std::string& text = line_.fields[index];
    char* end = nullptr;
    errno = 0;
    const double value = std::strtod(text.c_str(), &end);
    if (end != text.c_str() + text.size()) {
      fail(std::string(name) + ": expected a number, got '" + text + "'");
    }
    if (!std::isfinite(value)) fail(std::string(name) + ": expected a finite number, got '" + text + "'");
    return value;
  }

  long long id(std::size_t index, const char* name) const {
    const std::string& text = line_.fields[index];
    char* end = nullptr;
    errno = 0;
    const long long value = std::strtoll(text.c_str(), &end, 10);
    if (end != text.c_str() + text.size() || errno == ERANGE) {
      fail(std::string(name) + ": expected an integer vertex id, got '" + text + "'");
    }
    return value;
  }

 private:
  const std::string& source_;
  const Line& line_;
};

struct RawEdge {
  long long from = 0;
  long long to = 0;
  Pose2 measurement;
  Eigen::Matrix3d information;
  int line = 0;
};

void requireConsistent(const PoseGraph2D& graph, const char* where) {
  const int n = static_cast<int>(graph.poses.size());
  if (!graph.original_ids.empty() && graph.original_ids.size() != graph.poses.size()) {
    throw InvalidArgument(std::string(where) + ": original_ids has " +
                          std::to_string(graph.original_ids.size()) + " entries for " + std::to_string(n) +
                          " poses");
  }
  for (std::size_t v = 0; v < graph.poses.size(); ++v) {
    const Pose2& p = graph.poses[v];
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.theta)) {
      throw InvalidArgument(std::string(where) + ": pose of vertex " + std::to_string(v) + " is not finite");
    }
  }
  for (std::size_t e = 0; e < graph.edges.size(); ++e) {
    const PoseGraphEdge& edge = graph.edges[e];
    const std::string name = std::string(where) + ": edge " + std::to_string(e) + " (" +
                             std::to_string(edge.from) + " -> " + std::to_string(edge.to) + ")";
    if (edge.from < 0 || edge.from >= n || edge.to < 0 || edge.to >= n) {
      throw InvalidArgument(name + ": vertex index out of range (" + std::to_string(n) + " vertices)");
    }
    if (edge.from == edge.to) throw InvalidArgument(name + ": self edge");
    const Pose2& z = edge.measurement;
    if (!std::isfinite(z.x) || !std::isfinite(z.y) || !std::isfinite(z.theta) ||
        !edge.information.allFinite()) {
      throw InvalidArgument(name + ": measurement or information is not finite");
    }
  }
  for (int f : graph.fixed) {
    if (f < 0 || f >= n) {
      throw InvalidArgument(std::string(where) + ": fixed vertex " + std::to_string(f) + " out of range");
    }
  }
}

long long originalId(const PoseGraph2D& graph, int index) {
  return graph.original_ids.empty() ? index : graph.original_ids[static_cast<std::size_t>(index)];
}

// Union–find for the spanning tree.
int findRoot(std::vector<int>& parent, int v) {
  auto at = [&](int u) -> int& { return parent[static_cast<std::size_t>(u)]; };
  while (at(v) != v) {
    at(v) = at(at(v));  // path halving
    v = at(v);
  }
  return v;
}

}  // namespace

PoseGraphFormat detectPoseGraphFormat(const std::string& source, const std::string& text) {
  const std::string name = lower(source);
  if (endsWith(name, ".g2o")) return PoseGraphFormat::kG2o;
  if (endsWith(name, ".graph")) return PoseGraphFormat::kToro;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream fields(line);
    std::string tag;
    if (!(fields >> tag) || tag[0] == '#') continue;
    if (isG2oTag(tag)) return PoseGraphFormat::kG2o;
    if (isToroTag(tag)) return PoseGraphFormat::kToro;
  }
  throw ConfigError(source + ": cannot tell the pose-graph format (no .g2o/.graph extension and no "
                    "VERTEX_SE2/EDGE_SE2 or VERTEX2/EDGE2 line)");
}

PoseGraph2D parsePoseGraph(const std::string& text, PoseGraphFormat format, const std::string& source,
                           const PoseGraphReadOptions& options) {
  const bool g2o = format == PoseGraphFormat::kG2o;
  const char* vertex_tag = g2o ? "VERTEX_SE2" : "VERTEX2";
  const char* edge_tag = g2o ? "EDGE_SE2" : "EDGE2";
  std::map<long long, std::pair<Pose2, int>> vertices;  // id → (pose, line)
  std::vector<RawEdge> raw_edges;
  std::vector<std::pair<long long, int>> fixed_ids;  // (id, line)
  PoseGraph2D graph;
  graph.format = format;

  std::istringstream in(text);
  std::string text_line;
  Line line;
  while (std::getline(in, text_line)) {
    ++line.number;
    line.fields.clear();
    std::istringstream split(text_line);
    std::string field;
    while (split >> field) line.fields.push_back(field);
    if (line.fields.empty() || line.fields[0][0] == '#') continue;
    const LineParser p(source, line);
    const std::string& tag = line.fields[0];
    const bool is_vertex = g2o ? tag == "VERTEX_SE2" : (tag == "VERTEX2" || tag == "VERTEX");
    const bool is_edge = g2o ? tag == "EDGE_SE2" : (tag == "EDGE2" || tag == "EDGE");
    if (is_vertex) {
      p.requireFieldCount(5, "id x y theta");
      const long long id = p.id(1, "id");
      const Pose2 pose{p.number(2, "x"), p.number(3, "y"), p.number(4, "theta")};
      const auto previous = vertices.find(id);
      if (previous != vertices.end()) {
        p.fail("duplicate vertex " + std::to_string(id) + " (first on line " +
               std::to_string(previous->second.second) + ")");
      }
      vertices.emplace(id, std::make_pair(pose, line.number));
    } else if (is_edge) {
      RawEdge edge;
      edge.line = line.number;
      Eigen::Matrix3d& info = edge.information;
      if (g2o) {
        p.requireFieldCount(12, "i j dx dy dtheta I11 I12 I13 I22 I23 I33");
        const double i11 = p.number(6, "I11"), i12 = p.number(7, "I12"), i13 = p.number(8, "I13");
        const double i22 = p.number(9, "I22"), i23 = p.number(10, "I23"), i33 = p.number(11, "I33");
        info << i11, i12, i13, i12, i22, i23, i13, i23, i33;
      } else {
        p.requireFieldCount(12, "i j dx dy dtheta I11 I12 I22 I33 I13 I23");
        const double i11 = p.number(6, "I11"), i12 = p.number(7, "I12"), i22 = p.number(8, "I22");
        const double i33 = p.number(9, "I33"), i13 = p.number(10, "I13"), i23 = p.number(11, "I23");
        info << i11, i12, i13, i12, i22, i23, i13, i23, i33;
      }
      edge.from = p.id(1, "i");
      edge.to = p.id(2, "j");
      edge.measurement = {p.number(3, "dx"), p.number(4, "dy"), p.number(5, "dtheta")};
      if (edge.from == edge.to) {
        p.fail("self edge " + std::to_string(edge.from) + " -> " + std::to_string(edge.to));
      }
      std::string why;
      if (!isSymmetricPositiveDefinite(info, &why)) p.fail("information matrix " + why);
      raw_edges.push_back(edge);
    } else if (tag == "FIX") {
      if (line.fields.size() < 2) p.fail("FIX expects at least one vertex id");
      for (std::size_t f = 1; f < line.fields.size(); ++f) fixed_ids.emplace_back(p.id(f, "id"), line.number);
    } else if (options.ignore_unknown_tags) {
      ++graph.ignored_lines;
    } else {
      const bool other_format = g2o ? isToroTag(tag) : isG2oTag(tag);
      p.fail("unsupported tag '" + tag + "' in a " + (g2o ? "g2o" : "TORO") + " file (expected " +
             vertex_tag + ", " + edge_tag + " or FIX" +
             (other_format ? "; the line belongs to the other format" : "") + ")");
    }
  }

  // Index the vertices in ascending id order: from the VERTEX lines, or from the edges if there are none.
  graph.had_vertices = !vertices.empty();
  std::map<long long, int> index_of;
  if (graph.had_vertices) {
    for (const auto& [id, pose_line] : vertices) {
      index_of.emplace(id, static_cast<int>(graph.poses.size()));
      graph.poses.push_back(pose_line.first);
      graph.original_ids.push_back(id);
    }
  } else {
    std::vector<long long> ids;
    for (const RawEdge& e : raw_edges) {
      ids.push_back(e.from);
      ids.push_back(e.to);
    }
    std::sort(ids.begin(), ids.end());
    ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
    for (long long id : ids) {
      index_of.emplace(id, static_cast<int>(graph.original_ids.size()));
      graph.original_ids.push_back(id);
    }
  }
  for (const RawEdge& raw : raw_edges) {
    const auto from = index_of.find(raw.from);
    const auto to = index_of.find(raw.to);
    if (from == index_of.end() || to == index_of.end()) {
      const long long missing = from == index_of.end() ? raw.from : raw.to;
      throw ConfigError(source + ":" + std::to_string(raw.line) + ": edge " + std::to_string(raw.from) +
                        " -> " + std::to_string(raw.to) + " names vertex " + std::to_string(missing) +
                        ", which has no " + vertex_tag + " line");
    }
    graph.edges.push_back(PoseGraphEdge{from->second, to->second, raw.measurement, raw.information});
  }
  for (const auto& [id, fix_line] : fixed_ids) {
    const auto found = index_of.find(id);
    if (found == index_of.end()) {
      throw ConfigError(source + ":" + std::to_string(fix_line) + ": FIX names vertex " + std::to_string(id) +
                        ", which is in no " + vertex_tag + " or " + edge_tag + " line");
    }
    graph.fixed.push_back(found->second);
  }
  std::sort(graph.fixed.begin(), graph.fixed.end());
  graph.fixed.erase(std::unique(graph.fixed.begin(), graph.fixed.end()), graph.fixed.end());
  if (!graph.had_vertices) {
    graph.poses = spanningTreePoses(static_cast<int>(graph.original_ids.size()), graph.edges);
  }
  return graph;
}

PoseGraph2D readPoseGraph(const std::string& path, const PoseGraphReadOptions& options) {
  const std::string text = readFile(path);
  return parsePoseGraph(text, detectPoseGraphFormat(path, text), path, options);
}

std::string poseGraphToString(const PoseGraph2D& graph, PoseGraphFormat format) {
  requireConsistent(graph, "poseGraphToString");
  const bool g2o = format == PoseGraphFormat::kG2o;
  std::ostringstream out;
  auto d = [](double v) { return formatDoubleExact(v); };
  for (std::size_t v = 0; v < graph.poses.size(); ++v) {
    const Pose2& p = graph.poses[v];
    out << (g2o ? "VERTEX_SE2 " : "VERTEX2 ") << originalId(graph, static_cast<int>(v)) << ' ' << d(p.x)
        << ' ' << d(p.y) << ' ' << d(p.theta) << '\n';
  }
  for (int f : graph.fixed) out << "FIX " << originalId(graph, f) << '\n';
  for (const PoseGraphEdge& e : graph.edges) {
    const Pose2& z = e.measurement;
    const Eigen::Matrix3d& I = e.information;
    out << (g2o ? "EDGE_SE2 " : "EDGE2 ") << originalId(graph, e.from) << ' ' << originalId(graph, e.to)
        << ' ' << d(z.x) << ' ' << d(z.y) << ' ' << d(z.theta) << ' ';
    if (g2o) {
      out << d(I(0, 0)) << ' ' << d(I(0, 1)) << ' ' << d(I(0, 2)) << ' ' << d(I(1, 1)) << ' '
          << d(I(1, 2)) << ' ' << d(I(2, 2)) << '\n';
    } else {
      out << d(I(0, 0)) << ' ' << d(I(0, 1)) << ' ' << d(I(1, 1)) << ' ' << d(I(2, 2)) << ' '
          << d(I(0, 2)) << ' ' << d(I(1, 2)) << '\n';
    }
  }
  return out.str();
}

void writePoseGraph(const PoseGraph2D& graph, const std::string& path) {
  const PoseGraphFormat format =
      endsWith(lower(path), ".graph") ? PoseGraphFormat::kToro : PoseGraphFormat::kG2o;
  writeFileAtomically(path, poseGraphToString(graph, format));
}

std::vector<Pose2> spanningTreePoses(int vertex_count, const std::vector<PoseGraphEdge>& edges) {
  if (vertex_count < 0) throw InvalidArgument("spanningTreePoses: negative vertex count");
  const auto n = static_cast<std::size_t>(vertex_count);
  for (const PoseGraphEdge& e : edges) {
    if (e.from < 0 || e.from >= vertex_count || e.to < 0 || e.to >= vertex_count) {
      throw InvalidArgument("spanningTreePoses: edge " + std::to_string(e.from) + " -> " +
                            std::to_string(e.to) + " out of range (" + std::to_string(vertex_count) +
                            " vertices)");
    }
  }
  // Kruskal with priority: odometry edges (consecutive indices) first, then the rest, each in file order.
  std::vector<std::size_t> order(edges.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_partition(order.begin(), order.end(),
                        [&](std::size_t e) { return std::abs(edges[e].from - edges[e].to) == 1; });
  std::vector<int> parent(n);
  std::iota(parent.begin(), parent.end(), 0);
  std::vector<std::vector<std::size_t>> tree(n);  // tree edges incident to each vertex
  for (std::size_t e : order) {
    const int a = findRoot(parent, edges[e].from);
    const int b = findRoot(parent, edges[e].to);
    if (a == b) continue;
    parent[static_cast<std::size_t>(a)] = b;
    tree[static_cast<std::size_t>(edges[e].from)].push_back(e);
    tree[static_cast<std::size_t>(edges[e].to)].push_back(e);
  }
  for (auto& incident : tree) std::sort(incident.begin(), incident.end());
  std::vector<Pose2> poses(n);
  std::vector<bool> placed(n, false);
  for (std::size_t root = 0; root < n; ++root) {
    if (placed[root]) continue;
    placed[root] = true;  // the origin
    std::queue<std::size_t> queue;
    queue.push(root);
    while (!queue.empty()) {
      const std::size_t v = queue.front();
      queue.pop();
      for (std::size_t e : tree[v]) {
        const PoseGraphEdge& edge = edges[e];
        const bool forwards = static_cast<std::size_t>(edge.from) == v;
        const auto other = static_cast<std::size_t>(forwards ? edge.to : edge.from);
        if (placed[other]) continue;
        poses[other] = compose(poses[v], forwards ? edge.measurement : inverse(edge.measurement));
        placed[other] = true;
        queue.push(other);
      }
    }
  }
  return poses;
}

Eigen::Vector3d g2oEdgeError(const PoseGraphEdge& edge, const Pose2& x_i, const Pose2& x_j) {
  // toVector(Z⁻¹·(X_i⁻¹·X_j)): translation R(dθ)ᵀ(R_iᵀ(p_j − p_i) − t_ij), angle wrapped.
  const Eigen::Vector2d frame_i = rotation(x_i.theta).transpose() * (x_j.position() - x_i.position());
  const Eigen::Vector2d t =
      rotation(edge.measurement.theta).transpose() * (frame_i - edge.measurement.position());
  return {t.x(), t.y(), wrapAngle(x_j.theta - x_i.theta - edge.measurement.theta)};
}

Eigen::Vector3d toroEdgeError(const PoseGraphEdge& edge, const Pose2& x_i, const Pose2& x_j) {
  // Eq. 9 as corrected in notes §5: R_iᵀ(p_j − p_i) − t_ij, angle wrapped.
  const Eigen::Vector2d t =
      rotation(x_i.theta).transpose() * (x_j.position() - x_i.position()) - edge.measurement.position();
  return {t.x(), t.y(), wrapAngle(x_j.theta - x_i.theta - edge.measurement.theta)};
}

namespace {

template <typename ErrorFn>
double chi2(const PoseGraph2D& graph, const std::vector<Pose2>& poses, ErrorFn error, const char* where) {
  if (poses.size() != graph.poses.size()) {
    throw InvalidArgument(std::string(where) + ": " + std::to_string(poses.size()) +
                          " poses for a graph of " + std::to_string(graph.poses.size()) + " vertices");
  }
  const int n = static_cast<int>(poses.size());
  double sum = 0.0;
  for (std::size_t e = 0; e < graph.edges.size(); ++e) {
    const PoseGraphEdge& edge = graph.edges[e];
    if (edge.from < 0 || edge.from >= n || edge.to < 0 || edge.to >= n) {
      throw InvalidArgument(std::string(where) + ": edge " + std::to_string(e) +
                            " names a vertex out of range");
    }
    const Eigen::Vector3d r =
        error(edge, poses[static_cast<std::size_t>(edge.from)], poses[static_cast<std::size_t>(edge.to)]);
    sum += r.dot(edge.information * r);
  }
  return sum;
}

Eigen::Matrix3d symmetricInverse(const Eigen::Matrix3d& m) {
  const Eigen::Matrix3d inv = m.inverse();
  return 0.5 * (inv + inv.transpose());
}

}  // namespace

double g2oChi2(const PoseGraph2D& graph, const std::vector<Pose2>& poses) {
  return chi2(graph, poses, g2oEdgeError, "g2oChi2");
}

double toroChi2(const PoseGraph2D& graph, const std::vector<Pose2>& poses) {
  return chi2(graph, poses, toroEdgeError, "toroChi2");
}

Eigen::Matrix3d measurementVectorCovariance(const PoseGraphEdge& edge, PoseGraphFormat convention) {
  const Eigen::Matrix3d sigma = symmetricInverse(edge.information);
  if (convention == PoseGraphFormat::kToro) return sigma;
  // g2o: X_ij = Z ⊕ δ ⇒ t = t_z + R(dθ) δ_t, θ = dθ + δ_θ (exact in t, additive in θ).
  Eigen::Matrix3d m = Eigen::Matrix3d::Identity();
  m.topLeftCorner<2, 2>() = rotation(edge.measurement.theta);
  const Eigen::Matrix3d c = m * sigma * m.transpose();
  return 0.5 * (c + c.transpose());
}

Eigen::Matrix3d inverseJacobian(const Pose2& z) {
  // z⁻¹ = (−c x − s y, s x − c y, −θ).
  const double c = std::cos(z.theta);
  const double s = std::sin(z.theta);
  Eigen::Matrix3d j;
  j << -c, -s, s * z.x - c * z.y,  //
      s, -c, c * z.x + s * z.y,    //
      0.0, 0.0, -1.0;
  return j;
}

void tripletJacobians(const Pose2& a, const Pose2& b, Eigen::Matrix<double, 4, 3>* j_a,
                      Eigen::Matrix<double, 4, 3>* j_b) {
  // x_j = t_A; x_k = t_A + R(θ_A) t_B.
  const double c = std::cos(a.theta);
  const double s = std::sin(a.theta);
  if (j_a) {
    *j_a << 1.0, 0.0, 0.0,              //
        0.0, 1.0, 0.0,                  //
        1.0, 0.0, -s * b.x - c * b.y,   //
        0.0, 1.0, c * b.x - s * b.y;
  }
  if (j_b) {
    *j_b << 0.0, 0.0, 0.0,  //
        0.0, 0.0, 0.0,      //
        c, -s, 0.0,         //
        s, c, 0.0;
  }
}

TripletMeasurement composeTriplet(NodeId i, NodeId j, NodeId k, const Pose2& a, const Eigen::Matrix3d& cov_a,
                                  const Pose2& b, const Eigen::Matrix3d& cov_b) {
  TripletMeasurement t;
  t.i = i;
  t.j = j;
  t.k = k;
  t.x_j = a.position();
  t.x_k = a.position() + rotation(a.theta) * b.position();
  Eigen::Matrix<double, 4, 3> j_a;
  Eigen::Matrix<double, 4, 3> j_b;
  tripletJacobians(a, b, &j_a, &j_b);
  // A and B are independent measurements; x_k inherits A's error, hence the cross-covariance.
  const Eigen::Matrix4d c = j_a * cov_a * j_a.transpose() + j_b * cov_b * j_b.transpose();
  t.covariance = 0.5 * (c + c.transpose());
  return t;
}

namespace {

// The incident edges of every vertex, in edge order.
std::vector<std::vector<int>> incidentEdges(const PoseGraph2D& graph) {
  std::vector<std::vector<int>> incident(graph.poses.size());
  for (std::size_t e = 0; e < graph.edges.size(); ++e) {
    incident[static_cast<std::size_t>(graph.edges[e].from)].push_back(static_cast<int>(e));
    incident[static_cast<std::size_t>(graph.edges[e].to)].push_back(static_cast<int>(e));
  }
  return incident;
}

// The pairs (a, b) of positions in a node's incident-edge list, by increasing gap, at most `cap`.
std::vector<std::pair<int, int>> edgePairs(int degree, int cap) {
  std::vector<std::pair<int, int>> pairs;
  for (int gap = 1; gap < degree; ++gap) {
    for (int a = 0; a + gap < degree; ++a) {
      if (static_cast<int>(pairs.size()) >= cap) return pairs;
      pairs.emplace_back(a, a + gap);
    }
  }
  return pairs;
}

void requireImportOptions(const PoseGraphImportOptions& options) {
  if (options.max_triplets_per_node < 0) {
    throw InvalidArgument("PoseGraphImportOptions: max_triplets_per_node must be >= 0, got " +
                          std::to_string(options.max_triplets_per_node));
  }
}

}  // namespace

int tripletCountForPoseGraph(const PoseGraph2D& graph, const PoseGraphImportOptions& options) {
  requireConsistent(graph, "tripletCountForPoseGraph");
  requireImportOptions(options);
  int count = options.go_and_return_triplets ? static_cast<int>(graph.edges.size()) : 0;
  for (const auto& incident : incidentEdges(graph)) {
    const int degree = static_cast<int>(incident.size());
    count += static_cast<int>(edgePairs(degree, options.max_triplets_per_node).size());
  }
  return count;
}

ViewGraph viewGraphFromPoseGraph(const PoseGraph2D& graph, const PoseGraphImportOptions& options) {
  requireConsistent(graph, "viewGraphFromPoseGraph");
  requireImportOptions(options);
  ViewGraph view_graph;
  for (const Pose2& pose : graph.poses) view_graph.addNode(Snapshot{}, pose, pose, Eigen::Matrix3d::Zero());

  // Vector covariances of the measurements, and of their inverses (an edge traversed backwards).
  std::vector<Eigen::Matrix3d> forward_cov(graph.edges.size());
  std::vector<Eigen::Matrix3d> backward_cov(graph.edges.size());
  for (std::size_t e = 0; e < graph.edges.size(); ++e) {
    const PoseGraphEdge& edge = graph.edges[e];
    const Eigen::Matrix3d sigma = symmetricInverse(edge.information);
    // Eq. 9: ΔP_ij with covariance Ω⁻¹ (the SE(2) baseline uses g2o's convention with it).
    view_graph.addPoseRelation(PoseRelation{edge.from, edge.to, edge.measurement, sigma});
    // Eqs 16–18: Δω_ij = dθ with variance (Ω⁻¹)₂₂.
    view_graph.addHeading(HeadingMeasurement{edge.from, edge.to, edge.measurement.theta, sigma(2, 2)});
    forward_cov[e] = measurementVectorCovariance(edge, graph.format);
    const Eigen::Matrix3d g = inverseJacobian(edge.measurement);
    const Eigen::Matrix3d c = g * forward_cov[e] * g.transpose();
    backward_cov[e] = 0.5 * (c + c.transpose());
  }

  // The relative pose of `to_node` in the frame of `from_node` along edge e, and its vector covariance.
  auto along = [&](int e, int from_node, Pose2* pose, Eigen::Matrix3d* cov) {
    const PoseGraphEdge& edge = graph.edges[static_cast<std::size_t>(e)];
    if (edge.from == from_node) {
      *pose = edge.measurement;
      *cov = forward_cov[static_cast<std::size_t>(e)];
    } else {
      *pose = inverse(edge.measurement);
      *cov = backward_cov[static_cast<std::size_t>(e)];
    }
  };

  // Pair triplets (eq. 10): through every node j, for pairs of incident edges i–j, j–k (capped).
  const auto incident = incidentEdges(graph);
  for (std::size_t j = 0; j < incident.size(); ++j) {
    const auto& edges_j = incident[j];
    const int node_j = static_cast<int>(j);
    for (const auto& [p, q] : edgePairs(static_cast<int>(edges_j.size()), options.max_triplets_per_node)) {
      const PoseGraphEdge& e1 = graph.edges[static_cast<std::size_t>(edges_j[static_cast<std::size_t>(p)])];
      const PoseGraphEdge& e2 = graph.edges[static_cast<std::size_t>(edges_j[static_cast<std::size_t>(q)])];
      const int node_i = e1.from == node_j ? e1.to : e1.from;
      const int node_k = e2.from == node_j ? e2.to : e2.from;
      Pose2 a, b;
      Eigen::Matrix3d cov_a, cov_b;
      along(edges_j[static_cast<std::size_t>(p)], node_i, &a, &cov_a);  // j in the frame of i
      along(edges_j[static_cast<std::size_t>(q)], node_j, &b, &cov_b);  // k in the frame of j
      view_graph.addTriplet(composeTriplet(node_i, node_j, node_k, a, cov_a, b, cov_b));
    }
  }

  // Go-and-return triplets {i, j, i} (notes §3: they fix the edge lengths). Composing Z with Z⁻¹ of
  // the same measurement would give x_k = 0 with zero variance (the errors cancel exactly), i.e. a
  // singular covariance that says nothing. A real go-and-return traversal measures the return leg
  // again with fresh odometry noise, so the model here is: the return leg B is a second, independent
  // measurement of the same relative pose Z⁻¹, with the covariance the edge gives for it. Its mean is
  // the inverse of the forward measurement, so x_k = 0 exactly, and C_kk = J Σ_A Jᵀ + R Σ_B,tt Rᵀ
  // (the return leg is driven in the robot's believed frame, so A's heading error rotates it).
  if (options.go_and_return_triplets) {
    for (std::size_t e = 0; e < graph.edges.size(); ++e) {
      const PoseGraphEdge& edge = graph.edges[e];
      TripletMeasurement t = composeTriplet(edge.from, edge.to, edge.from, edge.measurement, forward_cov[e],
                                            inverse(edge.measurement), backward_cov[e]);
      t.x_k = Eigen::Vector2d::Zero();  // exactly, instead of the round-off of Z ⊕ Z⁻¹
      view_graph.addTriplet(t);
    }
  }
  return view_graph;
}

PoseGraph2D posesOf(const ViewGraph& graph) {
  PoseGraph2D out;
  out.poses = nodePoses(graph);
  out.had_vertices = true;
  out.format = PoseGraphFormat::kG2o;
  for (const PoseRelation& r : graph.poseRelations()) {
    out.edges.push_back(PoseGraphEdge{r.from, r.to, r.delta, symmetricInverse(r.covariance)});
  }
  return out;
}

std::vector<Pose2> nodePoses(const ViewGraph& graph) {
  std::vector<Pose2> poses;
  poses.reserve(static_cast<std::size_t>(graph.nodeCount()));
  for (const ViewNode& n : graph.nodes()) poses.push_back(n.pose);
  return poses;
}

}  // namespace vgn
