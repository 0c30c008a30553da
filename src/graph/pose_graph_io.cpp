// SE(2) pose graphs in g2o and TORO files: format detection, parsing with line numbers, writing.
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
#include "view_graph_nav/core/number_format.h"
#include "view_graph_nav/core/physical_limits.h"
#include "view_graph_nav/graph/view_graph_io.h"
#include "pose_graph_detail.h"

namespace vgn {

using pose_graph_detail::requireConsistent;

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
      fail(escapedForMessage(line_.fields[0], 60) + " expects " + std::to_string(count - 1) + " values (" + layout + "), got " +
           std::to_string(line_.fields.size() - 1));
    }
  }

  double number(std::size_t index, const char* name) const {
    const std::string& text = line_.fields[index];
    char* end = nullptr;
    errno = 0;
    const double value = std::strtod(text.c_str(), &end);
    if (end != text.c_str() + text.size()) {
      fail(std::string(name) + ": expected a number, got '" + escapedForMessage(text, 60) + "'");
    }
    if (!std::isfinite(value)) {
      fail(std::string(name) + ": expected a finite number, got '" + escapedForMessage(text, 60) + "'");
    }
    return value;
  }

  long long id(std::size_t index, const char* name) const {
    const std::string& text = line_.fields[index];
    char* end = nullptr;
    errno = 0;
    const long long value = std::strtoll(text.c_str(), &end, 10);
    if (end != text.c_str() + text.size() || errno == ERANGE) {
      fail(std::string(name) + ": expected an integer vertex id, got '" + escapedForMessage(text, 60) + "'");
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

long long originalId(const PoseGraph2D& graph, int index) {
  return graph.original_ids.empty() ? index : graph.original_ids[static_cast<std::size_t>(index)];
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
      const std::string bad = poseProblem(pose);
      if (!bad.empty()) p.fail("vertex " + std::to_string(id) + ": " + bad);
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
      why = poseProblem(edge.measurement);
      if (!why.empty()) p.fail("measurement: " + why);
      // The covariance Ω⁻¹ must be representable, as for a pose relation added to a graph.
      why = covarianceProblem(info.inverse());
      if (!why.empty()) p.fail("information matrix: its inverse (the covariance) " + why);
      raw_edges.push_back(edge);
    } else if (tag == "FIX") {
      if (line.fields.size() < 2) p.fail("FIX expects at least one vertex id");
      for (std::size_t f = 1; f < line.fields.size(); ++f) fixed_ids.emplace_back(p.id(f, "id"), line.number);
    } else if (options.ignore_unknown_tags) {
      ++graph.ignored_lines;
    } else {
      const bool other_format = g2o ? isToroTag(tag) : isG2oTag(tag);
      p.fail("unsupported tag '" + escapedForMessage(tag, 60) + "' in a " + (g2o ? "g2o" : "TORO") + " file (expected " +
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
  if (graph.original_ids.empty()) {
    throw ConfigError(source + ": empty pose graph (no " + vertex_tag + " and no " + edge_tag + " line)");
  }
  // A vertex no edge touches is unconstrained: its pose is whatever the file says and the solvers leave
  // it there. It does not break a solve, so it is reported (vgn warns naming them), not refused.
  std::vector<bool> touched(graph.original_ids.size(), false);
  for (const PoseGraphEdge& e : graph.edges) {
    touched[static_cast<std::size_t>(e.from)] = touched[static_cast<std::size_t>(e.to)] = true;
  }
  for (std::size_t v = 0; v < touched.size(); ++v) {
    if (!touched[v]) graph.unconstrained_ids.push_back(graph.original_ids[v]);
  }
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

}  // namespace vgn
