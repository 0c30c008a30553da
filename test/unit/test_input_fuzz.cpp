// Seeded fuzz-style tests: mutations of valid inputs, per parser (g2o, TORO, view-graph file, mapper
// journal) and per mapper request type (the services' core calls). Every input is either refused with
// a reason (and the state is exactly as before, the message has no raw control byte) or accepted, and
// an accepted input never poisons later calls: both batch solvers still succeed.
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "view_graph_nav/core/atomic_file.h"
#include "view_graph_nav/core/errors.h"
#include "view_graph_nav/graph/graph_mapper.h"
#include "view_graph_nav/graph/mapper_journal.h"
#include "view_graph_nav/graph/pose_graph.h"
#include "view_graph_nav/graph/view_graph_io.h"

namespace vgn {
namespace {

class Rng {
 public:
  explicit Rng(std::uint64_t seed) : state_(seed * 2654435761ULL + 1) {}
  std::uint64_t next() {
    state_ = state_ * 6364136223846793005ULL + 1442695040888963407ULL;
    return state_ >> 17;
  }
  int below(int n) { return static_cast<int>(next() % static_cast<std::uint64_t>(n)); }
  double unit() { return static_cast<double>(next() % 1000000) / 1e6; }

 private:
  std::uint64_t state_;
};

// A hostile value in place of a valid one.
double mutate(double v, Rng* rng) {
  const double inf = std::numeric_limits<double>::infinity();
  const double values[] = {std::nan(""), inf, -inf, 1e308, -1e308, 1e-300, -1e-300, 0.0, -1.0, 1e30, -v, 300.0};
  switch (rng->below(4)) {
    case 0: return values[rng->below(static_cast<int>(sizeof(values) / sizeof(values[0])))];
    case 1: return v * 1e6;
    case 2: return v + 1e-9;
    default: return v;  // unchanged: the mutation may land elsewhere
  }
}

bool noControlBytes(const std::string& s) {
  for (unsigned char c : s) {
    if (c < 0x20 || c == 0x7f) return false;
  }
  return true;
}

Snapshot view(int phase) {
  Snapshot s;
  for (int i = 0; i < 72; ++i) s.values.push_back(128.0 + 60.0 * std::sin(0.35 * (i + phase)) + 5.0 * (i % 7));
  return s;
}

// A small mapper graph: a square with triplets, headings and pose relations.
GraphMapper seededMapper() {
  GraphMapperOptions options;
  options.snapshot_pixels = 72;
  GraphMapper m(options);
  const Pose2 poses[] = {{0, 0, 0}, {0.3, 0, 0.1}, {0.3, 0.3, 1.6}, {0, 0.3, 3.0}};
  for (int i = 0; i < 4; ++i) m.addNode(view(i), poses[i], 1e-4 * Eigen::Matrix3d::Identity());
  for (int i = 0; i < 4; ++i) {
    const int j = (i + 1) % 4;
    m.addPoseRelation({i, j, between(poses[i], poses[j]), 1e-3 * Eigen::Matrix3d::Identity()});
    m.addHeading({i, j, wrapAngle(poses[j].theta - poses[i].theta), 1e-3});
  }
  m.addTriplet({0, 1, 2, between(poses[0], poses[1]).position(), between(poses[0], poses[2]).position(),
                1e-3 * Eigen::Matrix4d::Identity()});
  return m;
}

void expectStillSolvable(const GraphMapper& m) {
  for (const char* method : {"se2", "triplet-batch"}) {
    GraphMapper copy = m;
    EXPECT_NO_THROW(copy.optimize(method)) << method;
  }
}

// Runs `call` on a copy of `base`: either it throws a vgn error with a printable reason and the graph
// is unchanged, or it is accepted and the graph stays solvable. Returns whether it was accepted.
bool expectRefusedCleanlyOrHarmless(const GraphMapper& base, const std::function<void(GraphMapper*)>& call) {
  GraphMapper m = base;
  const std::string before = viewGraphToString(m.graph());
  try {
    call(&m);
  } catch (const InvalidArgument& e) {
    EXPECT_FALSE(std::string(e.what()).empty());
    EXPECT_TRUE(noControlBytes(e.what())) << e.what();
    EXPECT_EQ(viewGraphToString(m.graph()), before) << "refused call changed the graph: " << e.what();
    return false;
  } catch (const SolveFailed& e) {
    EXPECT_EQ(viewGraphToString(m.graph()), before) << e.what();
    return false;
  }
  expectStillSolvable(m);
  return true;
}

constexpr int kRounds = 300;

TEST(RequestFuzz, AddNode) {
  const GraphMapper base = seededMapper();
  Rng rng(1);
  int accepted = 0;
  for (int round = 0; round < kRounds; ++round) {
    Snapshot s = view(round);
    Pose2 p{0.1, 0.2, 0.3};
    Eigen::Matrix3d c = 1e-4 * Eigen::Matrix3d::Identity();
    switch (rng.below(5)) {
      case 0: s.values[static_cast<std::size_t>(rng.below(72))] = mutate(100.0, &rng); break;
      case 1: s.values.resize(static_cast<std::size_t>(rng.below(80))); break;
      case 2: p.x = mutate(p.x, &rng); p.theta = mutate(p.theta, &rng); break;
      case 3: c(rng.below(3), rng.below(3)) = mutate(1e-4, &rng); break;
      default: c *= mutate(1.0, &rng); break;
    }
    accepted += expectRefusedCleanlyOrHarmless(base, [&](GraphMapper* m) { m->addNode(s, p, c); }) ? 1 : 0;
  }
  EXPECT_GT(accepted, 0);
  EXPECT_LT(accepted, kRounds);
}

TEST(RequestFuzz, TheIssuesAddNodeCasesAreRefused) {
  const GraphMapper base = seededMapper();
  const Eigen::Matrix3d ok = 1e-4 * Eigen::Matrix3d::Identity();
  Snapshot negative = view(0);
  negative.values[3] = -1e30;
  for (auto call : std::vector<std::function<void(GraphMapper*)>>{
           [&](GraphMapper* m) { m->addNode(Snapshot{}, {0, 0, 0}, ok); },
           [&](GraphMapper* m) { m->addNode(negative, {0, 0, 0}, ok); },
           [&](GraphMapper* m) { m->addNode(view(1), {1e308, 0, 0}, ok); },
           [&](GraphMapper* m) { m->addNode(view(1), {0, 0, 0}, 1e308 * Eigen::Matrix3d::Identity()); },
           [&](GraphMapper* m) { m->addNode(Snapshot{std::vector<double>(36, 1.0)}, {0, 0, 0}, ok); }}) {
    EXPECT_FALSE(expectRefusedCleanlyOrHarmless(base, call));
  }
}

TEST(RequestFuzz, AddRelationPoseRelation) {
  const GraphMapper base = seededMapper();
  Rng rng(2);
  int accepted = 0;
  for (int round = 0; round < kRounds; ++round) {
    PoseRelation r{0, 2, {0.3, 0.3, 1.6}, 1e-3 * Eigen::Matrix3d::Identity()};
    switch (rng.below(4)) {
      case 0: r.delta.x = mutate(r.delta.x, &rng); break;
      case 1: r.delta.theta = mutate(r.delta.theta, &rng); break;
      case 2: r.covariance(rng.below(3), rng.below(3)) = mutate(1e-3, &rng); break;
      default: r.covariance *= mutate(1.0, &rng); r.to = rng.below(6) - 1; break;
    }
    accepted += expectRefusedCleanlyOrHarmless(base, [&](GraphMapper* m) { m->addPoseRelation(r); }) ? 1 : 0;
  }
  EXPECT_GT(accepted, 0);
  // The issue's cases: a 1e308 delta and a 1e-300 covariance are refused when added.
  EXPECT_FALSE(expectRefusedCleanlyOrHarmless(base, [](GraphMapper* m) {
    m->addPoseRelation({0, 2, {1e308, 0, 0}, 1e-3 * Eigen::Matrix3d::Identity()});
  }));
  EXPECT_FALSE(expectRefusedCleanlyOrHarmless(base, [](GraphMapper* m) {
    m->addPoseRelation({0, 2, {0.3, 0.3, 1.6}, 1e-300 * Eigen::Matrix3d::Identity()});
  }));
}

TEST(RequestFuzz, AddRelationTriplet) {
  const GraphMapper base = seededMapper();
  Rng rng(3);
  for (int round = 0; round < kRounds; ++round) {
    TripletMeasurement t{1, 2, 3, {0.3, 0.0}, {0.3, 0.3}, 1e-3 * Eigen::Matrix4d::Identity()};
    switch (rng.below(3)) {
      case 0: t.x_j.x() = mutate(0.3, &rng); t.x_k.y() = mutate(0.3, &rng); break;
      case 1: t.covariance(rng.below(4), rng.below(4)) = mutate(1e-3, &rng); break;
      default: t.covariance *= mutate(1.0, &rng); t.k = rng.below(6) - 1; break;
    }
    expectRefusedCleanlyOrHarmless(base, [&](GraphMapper* m) { m->addTriplet(t); });
  }
}

TEST(RequestFuzz, AddRelationHeading) {
  const GraphMapper base = seededMapper();
  Rng rng(4);
  for (int round = 0; round < kRounds; ++round) {
    HeadingMeasurement h{0, 2, 1.6, 1e-3};
    h.delta_rad = mutate(h.delta_rad, &rng);
    h.variance_rad2 = mutate(h.variance_rad2, &rng);
    if (rng.below(4) == 0) h.from = rng.below(6) - 1;
    expectRefusedCleanlyOrHarmless(base, [&](GraphMapper* m) { m->addHeading(h); });
  }
}

TEST(RequestFuzz, MarkEdgeAndDeadEnd) {
  const GraphMapper base = seededMapper();
  Rng rng(5);
  for (int round = 0; round < kRounds; ++round) {
    const int a = rng.below(7) - 1, b = rng.below(7) - 1;
    const double bearing = mutate(0.5, &rng);
    expectRefusedCleanlyOrHarmless(base, [&](GraphMapper* m) {
      m->markEdge(a, b, rng.below(2) ? EdgeKind::kTraversable : EdgeKind::kNonTraversable);
    });
    expectRefusedCleanlyOrHarmless(base, [&](GraphMapper* m) { m->addDeadEnd(a, bearing); });
  }
}

TEST(RequestFuzz, LocalizeAndRecalibrate) {
  const GraphMapper base = seededMapper();
  Rng rng(6);
  for (int round = 0; round < kRounds; ++round) {
    Snapshot s = view(round);
    if (rng.below(3) == 0) s.values[static_cast<std::size_t>(rng.below(72))] = mutate(50.0, &rng);
    const Pose2 p{mutate(0.1, &rng), 0.2, mutate(0.3, &rng)};
    Eigen::Matrix3d c = 1e-2 * Eigen::Matrix3d::Identity();
    c(rng.below(3), rng.below(3)) = mutate(1e-2, &rng);
    const double m2 = mutate(9.0, &rng), radius = mutate(0.2, &rng);
    expectRefusedCleanlyOrHarmless(base, [&](GraphMapper* m) { m->localize(s, p, c, m2, radius); });
    const int node = rng.below(6) - 1;
    const double offset = mutate(0.05, &rng);
    expectRefusedCleanlyOrHarmless(base, [&](GraphMapper* m) { m->recalibrate(node, p, offset); });
  }
}

TEST(RequestFuzz, LocalizeChecksTheWholeCovarianceItIsGiven) {
  // Only the position part defines the region, but a NaN or an asymmetry in the heading row is a
  // corrupt request: refused, naming the covariance. Without a Mahalanobis region it is not read.
  const GraphMapper base = seededMapper();
  Eigen::Matrix3d c = 1e-2 * Eigen::Matrix3d::Identity();
  c(2, 1) = std::numeric_limits<double>::infinity();
  try {
    base.localize(view(1), {0.1, 0.2, 0.0}, c, 9.0, 0.2);
    FAIL() << "an infinite heading-row entry was accepted";
  } catch (const InvalidArgument& e) {
    EXPECT_EQ(std::string(e.what()).rfind("covariance: ", 0), 0u) << e.what();
  }
  EXPECT_NO_THROW(base.localize(view(1), {0.1, 0.2, 0.0}, c, 0.0, 0.2));
}

TEST(RequestFuzz, OptimizeMethodAndLoadPath) {
  const GraphMapper base = seededMapper();
  const std::vector<std::string> methods = {"", "se2", "triplet-batch", "SE2", "se2\x01", std::string(1000, 'x')};
  for (const std::string& method : methods) {
    expectRefusedCleanlyOrHarmless(base, [&](GraphMapper* m) { m->optimize(method); });
  }
  GraphMapper m = base;
  const std::string before = viewGraphToString(m.graph());
  const std::vector<std::string> paths = {"", "/nonexistent/graph.yaml", "/proc/self/status", "/dev/null"};
  for (const std::string& path : paths) {
    EXPECT_ANY_THROW(m.load(path)) << path;
    EXPECT_EQ(viewGraphToString(m.graph()), before);
  }
}

// Mutations of a file text: a byte flipped, a control byte inserted, a number replaced, a line cut or
// doubled, the text truncated.
std::string mutateText(const std::string& text, Rng* rng) {
  std::string t = text;
  if (t.empty()) return t;
  const std::size_t at = static_cast<std::size_t>(rng->below(static_cast<int>(t.size())));
  switch (rng->below(6)) {
    case 0: t[at] = static_cast<char>(rng->below(256)); break;
    case 1: t.insert(at, 1, static_cast<char>(rng->below(32))); break;
    case 2: {
      const char* huge[] = {"1e308", "-1e308", "1e-300", "nan", "inf", "0", "-1", "99999999999999999999"};
      const std::size_t end = t.find_first_of(" \n", at);
      t.replace(at, (end == std::string::npos ? t.size() : end) - at, huge[rng->below(8)]);
      break;
    }
    case 3: t.resize(at); break;
    case 4: {
      const std::size_t nl = t.find('\n', at);
      if (nl != std::string::npos) t.insert(nl + 1, t.substr(at, nl + 1 - at));
      break;
    }
    default: t.erase(at, static_cast<std::size_t>(rng->below(20))); break;
  }
  return t;
}

void expectParsedOrRefused(const std::function<void()>& parse, const std::string& text) {
  try {
    parse();
  } catch (const ConfigError& e) {
    EXPECT_TRUE(noControlBytes(e.what())) << e.what();
  } catch (const InvalidArgument& e) {
    EXPECT_TRUE(noControlBytes(e.what())) << e.what();
  } catch (const std::exception& e) {
    ADD_FAILURE() << "unexpected exception type for\n" << text << "\n" << e.what();
  }
}

TEST(ParserFuzz, G2oAndToro) {
  const std::string g2o =
      "VERTEX_SE2 0 0 0 0\nVERTEX_SE2 1 1 0 0.1\nVERTEX_SE2 2 1 1 1.6\n"
      "EDGE_SE2 0 1 1 0 0.1 100 0 0 100 0 1000\nEDGE_SE2 1 2 0 1 1.5 100 0 0 100 0 1000\n"
      "EDGE_SE2 2 0 -1 -1 -1.6 100 0 0 100 0 1000\nFIX 0\n";
  const std::string toro =
      "VERTEX2 0 0 0 0\nVERTEX2 1 1 0 0.1\nEDGE2 0 1 1 0 0.1 100 0 100 1000 0 0\n";
  Rng rng(7);
  for (int round = 0; round < 2 * kRounds; ++round) {
    const bool is_g2o = round % 2 == 0;
    const std::string text = mutateText(is_g2o ? g2o : toro, &rng);
    expectParsedOrRefused([&] {
      const PoseGraph2D g = parsePoseGraph(text, is_g2o ? PoseGraphFormat::kG2o : PoseGraphFormat::kToro, "fuzz");
      ViewGraph v = viewGraphFromPoseGraph(g);
      EXPECT_NO_THROW(solveSe2Batch(&v));
    }, text);
  }
}

TEST(ParserFuzz, EmptyAndUnconstrainedPoseGraphsAreRefusedNamingTheVertices) {
  EXPECT_THROW(parsePoseGraph("", PoseGraphFormat::kG2o, "empty.g2o"), ConfigError);
  EXPECT_THROW(parsePoseGraph("# only a comment\n", PoseGraphFormat::kToro, "empty.graph"), ConfigError);
  // Unconstrained vertices do not break a solve: accepted, and named (vgn optimize warns with them).
  const PoseGraph2D loose = parsePoseGraph(
      "VERTEX_SE2 0 0 0 0\nVERTEX_SE2 1 1 0 0\nVERTEX_SE2 7 5 5 0\nEDGE_SE2 0 1 1 0 0 1 0 0 1 0 1\n",
      PoseGraphFormat::kG2o, "loose.g2o");
  EXPECT_EQ(loose.unconstrained_ids, (std::vector<long long>{7}));
  try {
    parsePoseGraph("VERTEX_SE2 0 0 0 0\x01\x7f\n", PoseGraphFormat::kG2o, "damaged.g2o");
    ADD_FAILURE() << "a damaged line was accepted";
  } catch (const ConfigError& e) {
    EXPECT_TRUE(noControlBytes(e.what())) << e.what();
    EXPECT_NE(std::string(e.what()).find("\\x01\\x7f"), std::string::npos) << e.what();
  }
}

TEST(ParserFuzz, ViewGraphFile) {
  const std::string text = viewGraphToString(seededMapper().graph());
  Rng rng(8);
  for (int round = 0; round < kRounds; ++round) {
    const std::string mutated = mutateText(text, &rng);
    expectParsedOrRefused([&] {
      ViewGraph g = viewGraphFromString(mutated, "fuzz.yaml");
      if (!g.poseRelations().empty()) {
        EXPECT_NO_THROW(solveSe2Batch(&g));
      }
    }, mutated);
  }
}

std::string tempPath(const std::string& name) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "vgn_test_input_fuzz";
  std::filesystem::create_directories(dir);
  return (dir / name).string();
}

TEST(ParserFuzz, JournalReplay) {
  const std::string path = tempPath("fuzz.journal");
  {
    GraphMapper m;
    MapperJournal j;
    j.open(path, false, &m);
    const GraphMapper seeded = seededMapper();
    for (const ViewNode& n : seeded.graph().nodes()) {
      m.addNode(n.snapshot, n.odometry_pose, n.odometry_covariance);
      j.addNode(n.snapshot, n.odometry_pose, n.odometry_covariance);
    }
    for (const PoseRelation& r : seeded.graph().poseRelations()) {
      m.addPoseRelation(r);
      j.addPoseRelation(r);
    }
  }
  const std::string text = readFile(path);
  Rng rng(9);
  for (int round = 0; round < kRounds; ++round) {
    const std::string mutated = mutateText(text, &rng);
    writeFileAtomically(path, mutated);
    GraphMapper m;
    MapperJournal j;
    try {
      j.open(path, true, &m);
    } catch (const ConfigError& e) {
      EXPECT_TRUE(noControlBytes(e.what())) << e.what();
    }
  }
}

}  // namespace
}  // namespace vgn
