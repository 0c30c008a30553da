// The layer table of DESIGN.md ("Layers"): every `#include "view_graph_nav/X/…"` in include/ and src/
// names a layer that the including file's layer may include, so the order cannot rot. Reads the source
// tree at VGN_SOURCE_DIR.
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <string>
#include <vector>

#include <gtest/gtest.h>

namespace {

namespace fs = std::filesystem;

// Layer → the layers it may include (besides itself). `ros`, `nodes` and `tools` sit on top and may
// include anything; `exploration` may not exist yet.
const std::map<std::string, std::set<std::string>>& layerTable() {
  static const std::map<std::string, std::set<std::string>> table = {
      {"core", {}},
      {"robot", {"core"}},
      {"vision", {"core"}},
      {"motion", {"core", "robot", "vision"}},
      {"graph", {"core", "vision"}},
      {"exploration", {"core", "robot", "vision", "motion", "graph"}},
      {"sim", {"core", "robot", "vision", "motion"}},
      {"experiments", {"core", "robot", "vision", "motion", "graph", "exploration", "sim"}},
  };
  return table;
}

const std::set<std::string>& topLayers() {
  static const std::set<std::string> top = {"ros", "nodes", "tools"};
  return top;
}

struct Include {
  std::string file;  // relative to the source root
  int line;
  std::string layer;  // the included layer
};

// The layer of a file: include/view_graph_nav/<layer>/… or src/<layer>/….
std::string layerOf(const fs::path& relative) {
  auto it = relative.begin();
  if (it == relative.end()) return "";
  if (*it == "include") {
    ++it;
    if (it == relative.end() || *it != "view_graph_nav") return "";
  } else if (*it != "src") {
    return "";
  }
  ++it;
  if (it == relative.end()) return "";
  const fs::path next = *it;
  ++it;
  return it == relative.end() ? "" : next.string();  // a file directly in the folder has no layer
}

std::vector<Include> projectIncludes(const fs::path& file, const fs::path& root) {
  static const std::regex include_re(R"(^\s*#\s*include\s*"view_graph_nav/([a-z_]+)/)");
  std::vector<Include> out;
  std::ifstream in(file);
  std::string text;
  int line = 0;
  while (std::getline(in, text)) {
    ++line;
    std::smatch m;
    if (std::regex_search(text, m, include_re)) {
      out.push_back({fs::relative(file, root).string(), line, m[1].str()});
    }
  }
  return out;
}

std::vector<fs::path> sourceFiles(const fs::path& root) {
  std::vector<fs::path> files;
  for (const char* top : {"include/view_graph_nav", "src"}) {
    const fs::path dir = root / top;
    if (!fs::exists(dir)) continue;
    for (const auto& entry : fs::recursive_directory_iterator(dir)) {
      if (!entry.is_regular_file()) continue;
      const std::string ext = entry.path().extension().string();
      if (ext == ".h" || ext == ".hpp" || ext == ".cpp") files.push_back(entry.path());
    }
  }
  return files;
}

TEST(Layers, LayerOfFile) {
  EXPECT_EQ(layerOf("include/view_graph_nav/sim/arena.h"), "sim");
  EXPECT_EQ(layerOf("src/graph/view_graph.cpp"), "graph");
  EXPECT_EQ(layerOf("src/nodes/homing_node.cpp"), "nodes");
  EXPECT_EQ(layerOf("include/view_graph_nav/Snapshot.h"), "");
  EXPECT_EQ(layerOf("test/unit/test_layers.cpp"), "");
}

TEST(Layers, TableIsOrdered) {
  // Each layer may include only layers earlier in this order, so the table has no cycle; the simulator
  // comes after every estimation, control and planning layer (a leaf: only experiments includes it).
  const std::vector<std::string> order = {"core", "robot", "vision", "motion", "graph",
                                          "exploration", "sim", "experiments"};
  const auto& table = layerTable();
  ASSERT_EQ(table.size(), order.size());
  for (std::size_t i = 0; i < order.size(); ++i) {
    ASSERT_TRUE(table.count(order[i])) << order[i];
    for (const std::string& dep : table.at(order[i])) {
      const auto pos = std::find(order.begin(), order.end(), dep);
      ASSERT_NE(pos, order.end()) << order[i] << " -> " << dep;
      EXPECT_LT(static_cast<std::size_t>(pos - order.begin()), i) << order[i] << " -> " << dep;
    }
    if (order[i] != "experiments") {
      EXPECT_EQ(table.at(order[i]).count("sim"), 0u) << order[i];
    }
  }
}

TEST(Layers, EveryIncludeFollowsTheTable) {
  const fs::path root = VGN_SOURCE_DIR;
  const std::vector<fs::path> files = sourceFiles(root);
  ASSERT_GT(files.size(), 50u) << "source tree not found at " << root;
  const auto& table = layerTable();
  int checked = 0;
  for (const fs::path& file : files) {
    const std::string layer = layerOf(fs::relative(file, root));
    if (layer.empty()) continue;
    const bool top = topLayers().count(layer) > 0;
    if (!top) {
      EXPECT_TRUE(table.count(layer)) << fs::relative(file, root).string() << ": folder '" << layer
                                      << "' is not a layer of the table";
      if (!table.count(layer)) continue;
    }
    for (const Include& inc : projectIncludes(file, root)) {
      ++checked;
      if (top || inc.layer == layer) continue;
      EXPECT_TRUE(table.at(layer).count(inc.layer))
          << inc.file << ":" << inc.line << ": layer '" << layer << "' may not include '" << inc.layer << "'";
    }
  }
  EXPECT_GT(checked, 100);
}

TEST(Layers, RosIncludesOnlyInTheRosLayer) {
  // The core layers are ROS-free: no roscpp, message or tf header outside src/ros, src/nodes and
  // include/view_graph_nav/ros.
  static const std::regex ros_re(
      R"(^\s*#\s*include\s*[<"](ros/|tf2|tf2_ros/|actionlib|[a-z_]+_msgs/|view_graph_nav/[A-Z]))");
  const fs::path root = VGN_SOURCE_DIR;
  for (const fs::path& file : sourceFiles(root)) {
    const std::string layer = layerOf(fs::relative(file, root));
    if (layer.empty() || layer == "ros" || layer == "nodes") continue;
    std::ifstream in(file);
    std::string text;
    int line = 0;
    while (std::getline(in, text)) {
      ++line;
      EXPECT_FALSE(std::regex_search(text, ros_re))
          << fs::relative(file, root).string() << ":" << line << ": " << text;
    }
  }
}

}  // namespace
