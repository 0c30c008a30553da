#include "view_graph_nav/graph/view_graph_io.h"

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <string>

#include <gtest/gtest.h>

#include "view_graph_nav/core/atomic_file.h"
#include "view_graph_nav/core/errors.h"

namespace vgn {
namespace {

Eigen::Matrix3d cov3(double scale) {
  Eigen::Matrix3d c;
  c << 0.04, 0.01, 0.0, 0.01, 0.09, 0.002, 0.0, 0.002, 0.01;
  return c * scale;
}

Eigen::Matrix4d cov4() {
  Eigen::Matrix4d c = Eigen::Matrix4d::Identity() * 0.01;
  c(0, 2) = c(2, 0) = 1.0 / 300.0;
  c(1, 3) = c(3, 1) = 0.004;
  return c;
}

// A graph with every kind of content and awkward doubles (1/3, 0.1, 1e-300, −0, π, denormals).
ViewGraph richGraph() {
  ViewGraph g;
  Snapshot s;
  for (int p = 0; p < 6; ++p) s.values.push_back(255.0 * p / 7.0);
  g.addNode(s, {0, 0, 0});
  g.addNode(s, {1.0 / 3.0, 0.1, kPi}, {1e-300, -0.0, -2.5}, cov3(1.0 / 7.0));
  Snapshot t = s;
  t.values[2] = 4.9e-324;  // the smallest denormal
  g.addNode(t, {-1.25, 2e4, -kPi / 3}, {0.2, 0.3, 0.4}, Eigen::Matrix3d::Zero());
  g.addNode(Snapshot{}, {3, 4, 1});
  g.addDeadEnd(3, 0.7);
  g.addDeadEnd(3, -3.0);
  g.setEdge(2, 3, EdgeKind::kNonTraversable);
  g.addPoseRelation({0, 1, {1.0 / 3.0, 0.1, kPi}, cov3(1.0)});
  g.addPoseRelation({1, 0, {-1.0 / 3.0, 0.1, -kPi + 1e-9}, cov3(2.0)});
  g.addTriplet({0, 1, 2, {0.1, 0.2}, {0.3, -0.4}, cov4()});
  g.addTriplet({1, 2, 1, {0.5, 0.6}, {0, 0}, cov4() * 3.0});
  g.addHeading({0, 1, kPi, 1e-3});
  g.addHeading({2, 3, -0.1, 1.0 / 3.0});
  return g;
}

std::string replaceOnce(std::string text, const std::string& from, const std::string& to) {
  const std::size_t at = text.find(from);
  if (at == std::string::npos) {
    ADD_FAILURE() << "test setup: '" << from << "' not in the text";
    return text;
  }
  return text.replace(at, from.size(), to);
}

// Parses `text`; expects a ConfigError starting with the source name and containing `fragment`.
void expectRefused(const std::string& text, const std::string& fragment) {
  try {
    viewGraphFromString(text, "bad.yaml");
    ADD_FAILURE() << "accepted a damaged file; expected '" << fragment << "'";
  } catch (const ConfigError& e) {
    const std::string message = e.what();
    EXPECT_EQ(message.rfind("bad.yaml: ", 0), 0u) << message;
    EXPECT_NE(message.find(fragment), std::string::npos) << message << "\n  lacks: " << fragment;
    EXPECT_EQ(message.find('\n'), std::string::npos) << message;
  }
}

class ViewGraphIoTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const std::string test = ::testing::UnitTest::GetInstance()->current_test_info()->name();
    folder_ = std::filesystem::temp_directory_path() / ("vgn_view_graph_io_" + test);
    std::filesystem::remove_all(folder_);
    std::filesystem::create_directories(folder_);
  }
  void TearDown() override { std::filesystem::remove_all(folder_); }
  std::filesystem::path folder_;
  const std::string good_ = viewGraphToString(richGraph());
};

TEST_F(ViewGraphIoTest, StringRoundTripIsExact) {
  const ViewGraph g = richGraph();
  const ViewGraph back = viewGraphFromString(good_, "mem");
  EXPECT_TRUE(back == g);
  EXPECT_EQ(viewGraphToString(back), good_);
  // Spot checks of values that only survive an exact format.
  EXPECT_EQ(back.node(1).pose.x, 1.0 / 3.0);
  EXPECT_TRUE(std::signbit(back.node(1).odometry_pose.y));
  EXPECT_EQ(back.node(2).snapshot.values[2], 4.9e-324);
  EXPECT_EQ(back.findEdge(2, 3)->kind, EdgeKind::kNonTraversable);
  EXPECT_EQ(back.tripletsOf(1), g.tripletsOf(1));
  EXPECT_EQ(back.node(3).dead_end_bearings_rad, (std::vector<double>{0.7, -3.0}));
  EXPECT_NE(good_.find("format: view_graph_nav/view_graph\nversion: 1\n"), std::string::npos);
}

// The writer's layout is read by a fast reader, any other layout of the same YAML by yaml-cpp: both
// give the same graph.
TEST_F(ViewGraphIoTest, AnotherLayoutOfTheSameYamlGivesTheSameGraph) {
  const ViewGraph g = richGraph();
  std::string other = "# written by hand\n" + replaceOnce(good_, "version: 1\n", "version:   1\n");
  other = replaceOnce(other, "edges:", "edges :");
  const ViewGraph back = viewGraphFromString(other, "other");
  EXPECT_TRUE(back == g);
  EXPECT_EQ(viewGraphToString(back), good_);
  // A writer-layout text with trailing content goes to yaml-cpp, which refuses the unknown key.
  EXPECT_THROW(viewGraphFromString(good_ + "extra: 1\n", "extra"), ConfigError);
}

TEST_F(ViewGraphIoTest, EmptyGraphRoundTrips) {
  const std::string text = viewGraphToString(ViewGraph());
  const ViewGraph back = viewGraphFromString(text);
  EXPECT_EQ(back.nodeCount(), 0);
  EXPECT_EQ(viewGraphToString(back), text);
}

TEST_F(ViewGraphIoTest, SaveLoadSaveIsByteIdenticalAndLeavesNoTemporaryFile) {
  const std::string first = (folder_ / "graph.yaml").string();
  const std::string second = (folder_ / "again.yaml").string();
  saveViewGraph(richGraph(), first);
  const ViewGraph loaded = loadViewGraph(first);
  EXPECT_TRUE(loaded == richGraph());
  saveViewGraph(loaded, second);
  EXPECT_EQ(readFile(first), readFile(second));
  saveViewGraph(loaded, first);  // overwrite in place
  int files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(folder_)) {
    ++files;
    const std::string name = entry.path().filename().string();
    EXPECT_TRUE(name == "graph.yaml" || name == "again.yaml") << "left behind: " << name;
  }
  EXPECT_EQ(files, 2);
}

TEST_F(ViewGraphIoTest, LoadNamesTheFile) {
  const std::string path = (folder_ / "damaged.yaml").string();
  writeFileAtomically(path, replaceOnce(good_, "version: 1", "version: 7"));
  try {
    loadViewGraph(path);
    FAIL() << "accepted";
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()).rfind(path + ": version: expected 1 (the version this build reads), got '7' (line 2)", 0), 0u) << e.what();
  }
  EXPECT_THROW(loadViewGraph((folder_ / "missing.yaml").string()), IoError);
}

TEST_F(ViewGraphIoTest, RefusesForeignFiles) {
  expectRefused(replaceOnce(good_, "format: view_graph_nav/view_graph", "format: other/thing"),
                "bad.yaml: format: expected view_graph_nav/view_graph (a view graph file), got 'other/thing' (line 1)");
  expectRefused(replaceOnce(good_, "format: view_graph_nav/view_graph\n", ""),
                "format: expected view_graph_nav/view_graph (a view graph file), got nothing (missing key) (line 1)");
  expectRefused("- 1\n- 2\n",
                "bad.yaml: (document): expected a view graph file (a map with format: view_graph_nav/view_graph), got "
                "a list of 2 items (line 1)");
  expectRefused("", "(document): expected a view graph file");
  expectRefused("arena:\n  size: 3\n", "format: expected view_graph_nav/view_graph (a view graph file), got nothing");
  expectRefused(replaceOnce(good_, "version: 1", "version: 2"),
                "version: expected 1 (the version this build reads), got '2' (line 2)");
  expectRefused(replaceOnce(good_, "version: 1", "version: one"), "version: expected 1 (the version this build reads), got 'one'");
  expectRefused(replaceOnce(good_, "version: 1\n", ""), "version: expected 1 (the version this build reads), got nothing (missing key)");
  expectRefused("format: view_graph_nav/view_graph\nversion: 1\nnodes: [\n",
                "bad.yaml: (document): expected valid YAML, got a syntax error");
}

TEST_F(ViewGraphIoTest, RefusesTruncatedFiles) {
  // Cut in the middle of a line: a flow collection is left open.
  const std::size_t mid = good_.find("odometry_covariance", good_.find("id: 1"));
  expectRefused(good_.substr(0, mid), "(document): expected valid YAML, got a syntax error");
  // Cut at a line boundary inside the last list: the counts disagree.
  const std::size_t last_line = good_.rfind("  - {from: 2, to: 3");
  expectRefused(good_.substr(0, last_line), "headings: expected 2 items as counts.headings says (truncated or edited file?), got 1");
  // Cut before whole sections.
  expectRefused(good_.substr(0, good_.find("\ntriplets:") + 1), "triplets: expected a list, got nothing (missing key) (line 1)");
  expectRefused(good_.substr(0, good_.find("\nnodes:") + 1), "nodes: expected a list, got nothing (missing key)");
}

TEST_F(ViewGraphIoTest, RefusesMissingUnknownAndMistypedKeys) {
  expectRefused(replaceOnce(good_, "snapshot_pixels: 6\n", ""), "snapshot_pixels: expected an integer >= 0, got nothing (missing key) (line 1)");
  expectRefused(good_ + "extra: 1\n", "extra: expected a known key (counts, edges, format, headings, nodes, pose_relations, "
                "snapshot_pixels, triplets, version), got an unknown key");
  expectRefused(replaceOnce(good_, ", variance_rad2: 0.001", ""), "headings[0].variance_rad2: expected a finite number, got nothing (missing key)");
  expectRefused(replaceOnce(good_, "{id: 2,", "{id: 2, colour: red,"), "nodes[2].colour: expected a known key (dead_end_bearings_rad, id, odometry_covariance, "
                "odometry_pose, pose, snapshot), got an unknown key");
  expectRefused(replaceOnce(good_, "{id: 2,", "{id: 2, id: 2,"), "nodes[2].id: expected each key once, got a duplicate key");
  expectRefused(replaceOnce(good_, "pose: [0, 0, 0]", "pose: flat"),
                "nodes[0].pose: expected a list of 3 numbers, got 'flat'");
  expectRefused(replaceOnce(good_, "pose: [0, 0, 0]", "pose: [0, 0]"),
                "nodes[0].pose: expected a list of 3 numbers, got a list of 2 items");
  expectRefused(replaceOnce(good_, "pose: [0, 0, 0]", "pose: [0, zero, 0]"),
                "nodes[0].pose[1]: expected a finite number, got 'zero'");
  expectRefused(replaceOnce(good_, "pose: [0, 0, 0]", "pose: [0, [1], 0]"),
                "nodes[0].pose[1]: expected a finite number, got a list of 1 item");
  expectRefused(replaceOnce(good_, "x_j: [0.1, 0.2]", "x_j: {a: 1}"), "triplets[0].x_j: expected a list");
  expectRefused(replaceOnce(good_, "counts: {nodes: 4,", "counts: {nodes: four,"), "counts.nodes");
  expectRefused(replaceOnce(good_, "edges: 3, ", ""), "counts.edges: expected an integer >= 0, got nothing (missing key)");
  expectRefused(replaceOnce(good_, "{id: 1,", "{id: 7,"), "nodes[1].id: expected 1");
  expectRefused(replaceOnce(good_, "{id: 1,", "{id: 1.5,"), "nodes[1].id: expected an integer");
  expectRefused(replaceOnce(good_, "[2, 3, non_traversable]", "[2, 3, maybe]"),
                "edges[0][2]: expected traversable or non_traversable, got 'maybe'");
  expectRefused(replaceOnce(good_, "[2, 3, non_traversable]", "[2, 3]"), "edges[0]: expected [a, b,");
}

TEST_F(ViewGraphIoTest, RefusesNonFiniteNumbers) {
  expectRefused(replaceOnce(good_, "pose: [0, 0, 0]", "pose: [0, nan, 0]"),
                "nodes[0].pose[1]: expected a finite number, got 'nan'");
  expectRefused(replaceOnce(good_, "pose: [0, 0, 0]", "pose: [0, .nan, 0]"), "nodes[0].pose[1]");
  expectRefused(replaceOnce(good_, "pose: [0, 0, 0]", "pose: [inf, 0, 0]"),
                "expected a finite number, got 'inf'");
  expectRefused(replaceOnce(good_, "delta_rad: -0.1", "delta_rad: -inf"), "headings[1].delta_rad");
  expectRefused(replaceOnce(good_, "x_k: [0.3, -0.4]", "x_k: [0.3, 1e999]"), "triplets[0].x_k[1]");
}

TEST_F(ViewGraphIoTest, RefusesInconsistentContent) {
  // Unknown node ids.
  expectRefused(replaceOnce(good_, "[2, 3, non_traversable]", "[2, 9, non_traversable]"),
                "edges[0][1]: expected the id of one of the 4 nodes of the file, got 9");
  expectRefused(replaceOnce(good_, "{from: 0, to: 1, delta:", "{from: 0, to: 4, delta:"),
                "pose_relations[0].to: expected the id of one of the 4 nodes of the file, got 4");
  expectRefused(replaceOnce(good_, "{i: 0, j: 1, k: 2,", "{i: -1, j: 1, k: 2,"),
                "triplets[0].i: expected the id of one of the 4 nodes of the file, got -1");
  expectRefused(replaceOnce(good_, "{from: 2, to: 3,", "{from: 2, to: 30,"),
                "headings[1].to: expected the id of one of the 4 nodes of the file, got 30");
  // Self and duplicate edges.
  expectRefused(replaceOnce(good_, "[2, 3, non_traversable]", "[3, 3, non_traversable]"),
                "edges[0]: expected two different nodes, got the self edge 3-3");
  expectRefused(replaceOnce(good_, "[2, 3, non_traversable]", "[1, 0, non_traversable]"),
                "expected each edge once, got the duplicate edge 0-1 (also edges[0])");
  // A measurement whose edge is missing from the list (the count is adjusted so only that is wrong).
  std::string no_edge = replaceOnce(good_, "  - [2, 3, non_traversable]\n", "");
  no_edge = replaceOnce(no_edge, "edges: 3,", "edges: 2,");
  expectRefused(replaceOnce(no_edge, "{from: 0, to: 1, delta:", "{from: 3, to: 2, delta:"),
                "pose_relations[0]: expected a measurement along a listed edge, got the edge 2-3, which edges does not list");
  // Measurements refused by the ViewGraph API.
  expectRefused(replaceOnce(good_, "{from: 0, to: 1, delta:", "{from: 1, to: 1, delta:"),
                "pose_relations[0]: expected an item the view graph accepts, got ViewGraph::addPoseRelation(1 -> 1)");
  expectRefused(replaceOnce(good_, "variance_rad2: 0.001", "variance_rad2: 0"),
                "headings[0]: expected an item the view graph accepts, got ViewGraph::addHeading");
  expectRefused(replaceOnce(good_, "{i: 0, j: 1, k: 2,", "{i: 0, j: 0, k: 2,"), "triplets[0]");
}

TEST_F(ViewGraphIoTest, RefusesBadCovariances) {
  // Asymmetric relation covariance.
  const std::string rel = "covariance: [0.04, 0.01, 0, 0.01,";
  ASSERT_NE(good_.find(rel), std::string::npos);
  expectRefused(replaceOnce(good_, rel, "covariance: [0.04, 0.02, 0, 0.01,"),
                "pose_relations[0]: expected an item the view graph accepts, got ViewGraph::addPoseRelation(0 -> 1): covariance is not symmetric");
  // Negative-definite triplet covariance.
  const std::size_t at = good_.find("covariance: [0.01,", good_.find("\ntriplets:"));
  ASSERT_NE(at, std::string::npos);
  std::string negative = good_;
  negative.replace(at, std::string("covariance: [0.01,").size(), "covariance: [-0.01,");
  expectRefused(negative, "triplets[0]: expected an item the view graph accepts, got ViewGraph::addTriplet(0, 1, 2): covariance is not positive-definite");
  // Wrong size.
  expectRefused(replaceOnce(good_, rel, "covariance: [0.01,"),
                "pose_relations[0].covariance: expected a list of 9");
  // An indefinite odometry covariance.
  std::string odometry = good_;
  const std::string zero9 = "odometry_covariance: [0, 0, 0, 0, 0, 0, 0, 0, 0]";
  odometry = replaceOnce(odometry, zero9, "odometry_covariance: [0, 1, 0, 1, 0, 0, 0, 0, 0]");
  expectRefused(odometry,
                "nodes[0]: expected an item the view graph accepts, got ViewGraph::addNode(node 0): odometry covariance is not positive semi-definite");
}

TEST_F(ViewGraphIoTest, RefusesInconsistentSnapshots) {
  const std::string first = "snapshot: [0, 36.42857142857143,";
  ASSERT_NE(good_.find(first), std::string::npos);
  expectRefused(replaceOnce(good_, first, "snapshot: [36.42857142857143,"),
                "nodes[0].snapshot: expected 6 pixels (snapshot_pixels), got 5");
  expectRefused(replaceOnce(good_, "snapshot_pixels: 6", "snapshot_pixels: 5"),
                "nodes[0].snapshot: expected 5 pixels (snapshot_pixels), got 6");
  expectRefused(replaceOnce(good_, "snapshot_pixels: 6", "snapshot_pixels: -6"),
                "snapshot_pixels: expected an integer >= 0, got '-6'");
  // snapshot_pixels without any snapshot.
  ViewGraph plain;
  plain.addNode(Snapshot{}, {});
  const std::string text = viewGraphToString(plain);
  expectRefused(replaceOnce(text, "snapshot_pixels: 0", "snapshot_pixels: 4"), "snapshot_pixels: expected 0 (no node has a snapshot), got 4");
  expectRefused(replaceOnce(good_, "182.14285714285714]", "182.14285714285714, 1]"),
                "nodes[0].snapshot: expected 6 pixels (snapshot_pixels), got 7");
}

}  // namespace
}  // namespace vgn
