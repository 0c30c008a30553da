#include "view_graph_nav/graph/pose_graph.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <gtest/gtest.h>

#include "view_graph_nav/core/errors.h"
#include "view_graph_nav/core/random.h"

namespace vgn {
namespace {

std::string num(double v) {
  char buffer[40];
  std::snprintf(buffer, sizeof(buffer), "%.17g", v);
  return buffer;
}

// The tiny graph of the χ² tests: three vertices, three edges with anisotropic, correlated
// information, including an angle residual that needs wrapping (edge 0→2).
const double kThetaA = kPi / 2 - 0.1;   // edge 0→1
const double kThetaB = kPi / 2 + 0.05;  // edge 1→2
const double kThetaC = -kPi + 0.03;     // edge 0→2

Eigen::Matrix3d omegaA() {
  Eigen::Matrix3d m;
  m << 4, 1, 0.5, 1, 9, 0.2, 0.5, 0.2, 16;
  return m;
}
Eigen::Matrix3d omegaB() {
  Eigen::Matrix3d m;
  m << 10, -2, 0, -2, 3, 0.1, 0, 0.1, 50;
  return m;
}
Eigen::Matrix3d omegaC() {
  Eigen::Matrix3d m;
  m << 1, 0, 0.3, 0, 25, -0.5, 0.3, -0.5, 2;
  return m;
}

std::string g2oEdgeLine(int i, int j, double dx, double dy, double dt, const Eigen::Matrix3d& m) {
  return "EDGE_SE2 " + std::to_string(i) + " " + std::to_string(j) + " " + num(dx) + " " + num(dy) + " " +
         num(dt) + " " + num(m(0, 0)) + " " + num(m(0, 1)) + " " + num(m(0, 2)) + " " + num(m(1, 1)) + " " +
         num(m(1, 2)) + " " + num(m(2, 2)) + "\n";
}

std::string toroEdgeLine(int i, int j, double dx, double dy, double dt, const Eigen::Matrix3d& m) {
  // TORO's order: I11 I12 I22 I33 I13 I23.
  return "EDGE2 " + std::to_string(i) + " " + std::to_string(j) + " " + num(dx) + " " + num(dy) + " " +
         num(dt) + " " + num(m(0, 0)) + " " + num(m(0, 1)) + " " + num(m(1, 1)) + " " + num(m(2, 2)) + " " +
         num(m(0, 2)) + " " + num(m(1, 2)) + "\n";
}

std::string tinyG2o() {
  return "# a tiny graph\n"
         "VERTEX_SE2 0 0 0 0\n"
         "VERTEX_SE2 1 2 1 " + num(kPi / 2) + "\n"
         "\n"
         "VERTEX_SE2 2 1 3 " + num(kPi) + "\n" +
         g2oEdgeLine(0, 1, 1.8, 1.1, kThetaA, omegaA()) + g2oEdgeLine(1, 2, 2.1, 0.8, kThetaB, omegaB()) +
         g2oEdgeLine(0, 2, 1.1, 2.9, kThetaC, omegaC());
}

std::string tinyToro() {
  return "VERTEX2 0 0 0 0\n"
         "VERTEX2 1 2 1 " + num(kPi / 2) + "\n"
         "VERTEX2 2 1 3 " + num(kPi) + "\n" +
         toroEdgeLine(0, 1, 1.8, 1.1, kThetaA, omegaA()) + toroEdgeLine(1, 2, 2.1, 0.8, kThetaB, omegaB()) +
         toroEdgeLine(0, 2, 1.1, 2.9, kThetaC, omegaC());
}

// eᵀΩe written out from the upper triangle.
double quadratic(const Eigen::Matrix3d& m, double ex, double ey, double et) {
  return m(0, 0) * ex * ex + m(1, 1) * ey * ey + m(2, 2) * et * et + 2 * m(0, 1) * ex * ey +
         2 * m(0, 2) * ex * et + 2 * m(1, 2) * ey * et;
}

// By hand. Vertex 1 has θ = π/2, so R_1ᵀ(u, v) = (v, −u); vertices 0 has θ = 0.
//   edge 0→1: R_0ᵀ(p1 − p0) = (2, 1);            minus t = (0.2, −0.1);  angle π/2 − 0 − θ_A = 0.1
//   edge 1→2: R_1ᵀ(p2 − p1) = R_1ᵀ(−1, 2) = (2, 1); minus t = (−0.1, 0.2);  angle π − π/2 − θ_B = −0.05
//   edge 0→2: R_0ᵀ(p2 − p0) = (1, 3);            minus t = (−0.1, 0.1);  angle π − θ_C = 2π − 0.03 → −0.03
// TORO uses these residuals directly; g2o rotates the translation part by R(dθ)ᵀ:
//   (u, v) ↦ (cos dθ·u + sin dθ·v, −sin dθ·u + cos dθ·v).
double handToroChi2() {
  return quadratic(omegaA(), 0.2, -0.1, 0.1) + quadratic(omegaB(), -0.1, 0.2, -0.05) +
         quadratic(omegaC(), -0.1, 0.1, -0.03);
}

double handG2oChi2() {
  auto rotated = [](double dt, double u, double v, const Eigen::Matrix3d& m, double et) {
    const double c = std::cos(dt);
    const double s = std::sin(dt);
    return quadratic(m, c * u + s * v, -s * u + c * v, et);
  };
  return rotated(kThetaA, 0.2, -0.1, omegaA(), 0.1) + rotated(kThetaB, -0.1, 0.2, omegaB(), -0.05) +
         rotated(kThetaC, -0.1, 0.1, omegaC(), -0.03);
}

void expectRefused(const std::string& text, PoseGraphFormat format, const std::string& fragment,
                   const PoseGraphReadOptions& options = {}) {
  try {
    parsePoseGraph(text, format, "test.g2o", options);
    ADD_FAILURE() << "accepted; expected: " << fragment;
  } catch (const ConfigError& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find(fragment), std::string::npos) << message << "\n  lacks: " << fragment;
  }
}

void expectSamePose(const Pose2& a, const Pose2& b, double tolerance) {
  EXPECT_NEAR(a.x, b.x, tolerance);
  EXPECT_NEAR(a.y, b.y, tolerance);
  EXPECT_NEAR(wrapAngle(a.theta - b.theta), 0.0, tolerance);
}

TEST(PoseGraphTest, G2oReaderAndChi2MatchTheHandComputation) {
  const PoseGraph2D g = parsePoseGraph(tinyG2o(), PoseGraphFormat::kG2o, "tiny.g2o");
  ASSERT_EQ(g.poses.size(), 3u);
  ASSERT_EQ(g.edges.size(), 3u);
  EXPECT_TRUE(g.had_vertices);
  EXPECT_EQ(g.poses[1].x, 2);
  EXPECT_EQ(g.poses[2].theta, kPi);
  EXPECT_EQ(g.edges[1].from, 1);
  EXPECT_EQ(g.edges[1].to, 2);
  EXPECT_EQ(g.edges[2].measurement.theta, kThetaC);
  EXPECT_TRUE(g.edges[0].information == omegaA());
  EXPECT_TRUE(g.edges[2].information == omegaC());
  const double hand_g2o = handG2oChi2();
  const double hand_toro = handToroChi2();
  EXPECT_NEAR(g2oChi2(g), hand_g2o, 1e-12 * hand_g2o);
  EXPECT_NEAR(toroChi2(g), hand_toro, 1e-12 * hand_toro);
  // With anisotropic information the two conventions really differ here.
  EXPECT_GT(std::abs(hand_g2o - hand_toro), 0.01 * hand_toro);
  // Per-edge error of the wrapped edge.
  const Eigen::Vector3d e = g2oEdgeError(g.edges[2], g.poses[0], g.poses[2]);
  EXPECT_NEAR(e.z(), -0.03, 1e-12);
}

TEST(PoseGraphTest, ToroReaderUsesItsOwnFieldOrder) {
  const PoseGraph2D g = parsePoseGraph(tinyToro(), PoseGraphFormat::kToro, "tiny.graph");
  ASSERT_EQ(g.edges.size(), 3u);
  EXPECT_EQ(g.format, PoseGraphFormat::kToro);
  for (int e = 0; e < 3; ++e) {
    const Eigen::Matrix3d expected = e == 0 ? omegaA() : e == 1 ? omegaB() : omegaC();
    EXPECT_TRUE(g.edges[static_cast<std::size_t>(e)].information == expected) << "edge " << e;
  }
  EXPECT_NEAR(toroChi2(g), handToroChi2(), 1e-12 * handToroChi2());
  EXPECT_NEAR(g2oChi2(g), handG2oChi2(), 1e-12 * handG2oChi2());
  // Field names as values: I11 = 11, I12 = 12, … (positive-definite: leading minors 11, 98, 873).
  Eigen::Matrix3d named;
  named << 11, 12, 13, 12, 22, 23, 13, 23, 33;
  const std::string toro_vertices = "VERTEX2 0 0 0 0\nVERTEX2 1 1 2 0.5\n";
  const PoseGraph2D toro = parsePoseGraph(toro_vertices + "EDGE2 0 1 1 2 0.5 11 12 22 33 13 23\n",
                                          PoseGraphFormat::kToro, "named.graph");
  EXPECT_TRUE(toro.edges[0].information == named);
  const PoseGraph2D g2o =
      parsePoseGraph("VERTEX_SE2 0 0 0 0\nVERTEX_SE2 1 1 2 0.5\nEDGE_SE2 0 1 1 2 0.5 11 12 13 22 23 33\n",
                     PoseGraphFormat::kG2o, "named.g2o");
  EXPECT_TRUE(g2o.edges[0].information == named);
  // A g2o-ordered line read as TORO puts I33 where I23 belongs: not positive-definite, refused.
  expectRefused(toro_vertices + "EDGE2 0 1 1 2 0.5 11 12 13 22 23 33\n", PoseGraphFormat::kToro,
                "test.g2o:3: information matrix is not positive-definite");
}

TEST(PoseGraphTest, FormatDetection) {
  EXPECT_EQ(detectPoseGraphFormat("a/b.g2o", ""), PoseGraphFormat::kG2o);
  EXPECT_EQ(detectPoseGraphFormat("a/b.G2O", "EDGE2 0 1"), PoseGraphFormat::kG2o);
  EXPECT_EQ(detectPoseGraphFormat("b.graph", ""), PoseGraphFormat::kToro);
  EXPECT_EQ(detectPoseGraphFormat("b.txt", "# comment\n\nEDGE2 0 1 0 0 0 1 0 1 1 0 0\n"),
            PoseGraphFormat::kToro);
  EXPECT_EQ(detectPoseGraphFormat("b.txt", "  VERTEX_SE2 0 0 0 0\n"), PoseGraphFormat::kG2o);
  EXPECT_THROW(detectPoseGraphFormat("b.txt", "hello world\n"), ConfigError);
}

TEST(PoseGraphTest, SparseUnorderedIdsAreIndexedAscendingAndWrittenBack) {
  const std::string text = "VERTEX_SE2 30 3 0 0\nVERTEX_SE2 10 1 0 0\nVERTEX_SE2 20 2 0 0\nFIX 20\n" +
                           g2oEdgeLine(30, 10, -2, 0, 0, Eigen::Matrix3d::Identity());
  const PoseGraph2D g = parsePoseGraph(text, PoseGraphFormat::kG2o, "sparse.g2o");
  EXPECT_EQ(g.original_ids, (std::vector<long long>{10, 20, 30}));
  EXPECT_EQ(g.poses[0].x, 1);
  EXPECT_EQ(g.poses[2].x, 3);
  EXPECT_EQ(g.edges[0].from, 2);
  EXPECT_EQ(g.edges[0].to, 0);
  EXPECT_EQ(g.fixed, (std::vector<int>{1}));
  const std::string written = poseGraphToString(g, PoseGraphFormat::kG2o);
  EXPECT_NE(written.find("VERTEX_SE2 30 3 0 0\n"), std::string::npos) << written;
  EXPECT_NE(written.find("FIX 20\n"), std::string::npos);
  EXPECT_NE(written.find("EDGE_SE2 30 10 -2 0 0 1 0 0 1 0 1\n"), std::string::npos) << written;
}

TEST(PoseGraphTest, WriteReadRoundTripIsExactInBothFormats) {
  PoseGraph2D g = parsePoseGraph(tinyG2o(), PoseGraphFormat::kG2o, "tiny.g2o");
  g.poses[1].x = 1.0 / 3.0;
  g.edges[1].measurement.y = -1e-17;
  g.fixed = {0};
  const auto folder = std::filesystem::temp_directory_path() / "vgn_pose_graph_round_trip";
  std::filesystem::remove_all(folder);
  std::filesystem::create_directories(folder);
  for (const char* name : {"g.g2o", "g.graph"}) {
    const std::string path = (folder / name).string();
    writePoseGraph(g, path);
    const PoseGraph2D back = readPoseGraph(path);
    EXPECT_EQ(back.format, std::string(name) == "g.g2o" ? PoseGraphFormat::kG2o : PoseGraphFormat::kToro);
    ASSERT_EQ(back.poses.size(), g.poses.size());
    for (std::size_t v = 0; v < g.poses.size(); ++v) {
      EXPECT_EQ(back.poses[v].x, g.poses[v].x);
      EXPECT_EQ(back.poses[v].y, g.poses[v].y);
      EXPECT_EQ(back.poses[v].theta, g.poses[v].theta);
    }
    ASSERT_EQ(back.edges.size(), g.edges.size());
    for (std::size_t e = 0; e < g.edges.size(); ++e) {
      EXPECT_EQ(back.edges[e].from, g.edges[e].from);
      EXPECT_EQ(back.edges[e].to, g.edges[e].to);
      EXPECT_EQ(back.edges[e].measurement.x, g.edges[e].measurement.x);
      EXPECT_EQ(back.edges[e].measurement.y, g.edges[e].measurement.y);
      EXPECT_EQ(back.edges[e].measurement.theta, g.edges[e].measurement.theta);
      EXPECT_TRUE(back.edges[e].information == g.edges[e].information);
    }
    EXPECT_EQ(back.fixed, g.fixed);
    EXPECT_EQ(back.original_ids, (std::vector<long long>{0, 1, 2}));
    EXPECT_EQ(poseGraphToString(back, back.format), poseGraphToString(g, back.format));
  }
  int files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(folder)) {
    files += entry.is_regular_file() ? 1 : 0;
  }
  EXPECT_EQ(files, 2);  // no temporary file left
  std::filesystem::remove_all(folder);
  PoseGraph2D broken = g;
  broken.edges[0].to = 7;
  EXPECT_THROW(poseGraphToString(broken, PoseGraphFormat::kG2o), InvalidArgument);
}

// True poses with T_0 = identity, and a measurement between two of them.
std::vector<Pose2> truth() {
  return {{0, 0, 0}, {1, 0.2, 0.3}, {1.8, 1.1, 1.2}, {1.2, 2.3, 2.9}, {0.1, 2.0, -2.8}};
}
PoseGraphEdge exact(int i, int j) {
  const auto t = truth();
  return PoseGraphEdge{i, j, between(t[static_cast<std::size_t>(i)], t[static_cast<std::size_t>(j)]),
                       Eigen::Matrix3d::Identity()};
}

TEST(PoseGraphTest, SpanningTreeReproducesANoiseFreeGraphAndPrefersOdometry) {
  // Odometry chain with two edges stored backwards, plus two loop closures with biased measurements:
  // the tree takes the chain, so the poses are exact.
  std::vector<PoseGraphEdge> edges = {exact(0, 1), exact(2, 1), exact(2, 3), exact(4, 3)};
  PoseGraphEdge closure_a = exact(0, 3);
  closure_a.measurement.x += 0.5;
  PoseGraphEdge closure_b = exact(1, 4);
  closure_b.measurement.theta += 0.2;
  edges.insert(edges.begin(), closure_a);  // first in file order: must still lose to odometry
  edges.push_back(closure_b);
  const std::vector<Pose2> poses = spanningTreePoses(5, edges);
  ASSERT_EQ(poses.size(), 5u);
  for (std::size_t v = 0; v < 5; ++v) expectSamePose(poses[v], truth()[v], 1e-12);
}

TEST(PoseGraphTest, FileWithoutVerticesGetsTheSpanningTreeGuess) {
  // Sparse ids 10, 20, 30, 40 → indices 0..3; a star-like tree with backward edges.
  std::string text;
  auto add = [&](int id_i, int id_j, int i, int j) {
    const PoseGraphEdge e = exact(i, j);
    const Pose2& z = e.measurement;
    text += g2oEdgeLine(id_i, id_j, z.x, z.y, z.theta, Eigen::Matrix3d::Identity());
  };
  add(10, 30, 0, 2);
  add(40, 10, 3, 0);
  add(30, 20, 2, 1);
  const PoseGraph2D g = parsePoseGraph(text, PoseGraphFormat::kG2o, "novertex.g2o");
  EXPECT_FALSE(g.had_vertices);
  EXPECT_EQ(g.original_ids, (std::vector<long long>{10, 20, 30, 40}));
  ASSERT_EQ(g.poses.size(), 4u);
  for (std::size_t v = 0; v < 4; ++v) expectSamePose(g.poses[v], truth()[v], 1e-12);
  EXPECT_NEAR(g2oChi2(g), 0.0, 1e-20);
}

TEST(PoseGraphTest, DisconnectedComponentsStartAtTheOrigin) {
  const std::vector<PoseGraphEdge> edges = {exact(0, 1), exact(3, 4)};
  const std::vector<Pose2> poses = spanningTreePoses(5, edges);
  expectSamePose(poses[1], truth()[1], 1e-12);
  expectSamePose(poses[2], {0, 0, 0}, 0.0);  // isolated
  expectSamePose(poses[3], {0, 0, 0}, 0.0);  // root of the second component
  expectSamePose(poses[4], between(truth()[3], truth()[4]), 1e-12);
  EXPECT_THROW(spanningTreePoses(2, edges), InvalidArgument);
}

TEST(PoseGraphTest, MalformedLinesAreRefusedWithFileAndLine) {
  const auto g2o = PoseGraphFormat::kG2o;
  const std::string v = "VERTEX_SE2 0 0 0 0\nVERTEX_SE2 1 1 0 0\n";
  expectRefused(v + "EDGE_SE2 0 1 1 0 0 1 0 0 1 0\n", g2o, "test.g2o:3: EDGE_SE2 expects 11 values");
  expectRefused("VERTEX_SE2 0 0 0\n", g2o, "test.g2o:1: VERTEX_SE2 expects 4 values (id x y theta), got 3");
  expectRefused("VERTEX_SE2 0 x 0 0\n", g2o, "test.g2o:1: x: expected a number, got 'x'");
  expectRefused("VERTEX_SE2 0 0 0 1.5e\n", g2o, "theta: expected a number");
  expectRefused("VERTEX_SE2 0 nan 0 0\n", g2o, "x: expected a finite number, got 'nan'");
  expectRefused("VERTEX_SE2 0.5 0 0 0\n", g2o, "id: expected an integer vertex id, got '0.5'");
  expectRefused(v + "EDGE_SE2 1 1 1 0 0 1 0 0 1 0 1\n", g2o, "test.g2o:3: self edge 1 -> 1");
  expectRefused(v + "EDGE_SE2 0 1 1 0 0 1 0 0 -1 0 1\n", g2o,
                "test.g2o:3: information matrix is not positive");
  expectRefused(v + "EDGE_SE2 0 1 1 0 0 1 0 0 1 0 inf\n", g2o, "I33: expected a finite number");
  expectRefused(v + "VERTEX_SE2 0 5 5 5\n", g2o, "test.g2o:3: duplicate vertex 0 (first on line 1)");
  expectRefused(v + "EDGE_SE2 0 5 1 0 0 1 0 0 1 0 1\n", g2o,
                "test.g2o:3: edge 0 -> 5 names vertex 5, which has no VERTEX_SE2 line");
  expectRefused(v + "FIX 9\n", g2o, "test.g2o:3: FIX names vertex 9");
  expectRefused(v + "FIX\n", g2o, "test.g2o:3: FIX expects at least one vertex id");
  expectRefused(v + "VERTEX_XY 3 1 2\n", g2o, "test.g2o:3: unsupported tag 'VERTEX_XY'");
  expectRefused(v + "EDGE2 0 1 1 0 0 1 0 1 1 0 0\n", g2o, "belongs to the other format");
  expectRefused("VERTEX_SE2 0 0 0 0\n", PoseGraphFormat::kToro,
                "unsupported tag 'VERTEX_SE2' in a TORO file");
  // Unknown tags may be skipped on request; comments and blank lines always are.
  PoseGraphReadOptions lenient;
  lenient.ignore_unknown_tags = true;
  const std::string extra = "# note\n\nVERTEX_XY 3 1 2\nPARAMS_SE2OFFSET 0 0 0 0\nFIX 1\n";
  const PoseGraph2D g = parsePoseGraph(v + extra, g2o, "test.g2o", lenient);
  EXPECT_EQ(g.ignored_lines, 2);
  EXPECT_EQ(g.poses.size(), 2u);
  EXPECT_EQ(g.fixed, (std::vector<int>{1}));
  // TORO accepts the old VERTEX/EDGE tags.
  const PoseGraph2D toro =
      parsePoseGraph("VERTEX 0 0 0 0\nVERTEX 1 1 0 0\nEDGE 0 1 1 0 0 1 0 1 1 0 0\n", PoseGraphFormat::kToro,
                     "t");
  EXPECT_EQ(toro.edges.size(), 1u);
}

TEST(PoseGraphTest, Chi2RejectsMismatchedPoses) {
  const PoseGraph2D g = parsePoseGraph(tinyG2o(), PoseGraphFormat::kG2o, "tiny.g2o");
  EXPECT_THROW(g2oChi2(g, std::vector<Pose2>(2)), InvalidArgument);
  EXPECT_THROW(toroChi2(g, std::vector<Pose2>(4)), InvalidArgument);
}

// ---------------------------------------------------------------------------------------------------
// Triplets.

Eigen::Vector4d tripletPositions(const Pose2& a, const Pose2& b) {
  const Eigen::Vector2d x_k = a.position() + rotation(a.theta) * b.position();
  return {a.x, a.y, x_k.x(), x_k.y()};
}

TEST(PoseGraphTripletTest, JacobiansMatchFiniteDifferences) {
  const Pose2 a{0.7, -0.3, 0.9};
  const Pose2 b{1.2, 0.4, -0.6};
  Eigen::Matrix<double, 4, 3> j_a, j_b;
  tripletJacobians(a, b, &j_a, &j_b);
  const double h = 1e-6;
  for (int c = 0; c < 3; ++c) {
    Eigen::Vector3d step = Eigen::Vector3d::Zero();
    step(c) = h;
    const Eigen::Vector4d da = (tripletPositions(Pose2::fromVector(a.vector() + step), b) -
                                tripletPositions(Pose2::fromVector(a.vector() - step), b)) / (2 * h);
    const Eigen::Vector4d db = (tripletPositions(a, Pose2::fromVector(b.vector() + step)) -
                                tripletPositions(a, Pose2::fromVector(b.vector() - step))) / (2 * h);
    EXPECT_LT((da - j_a.col(c)).cwiseAbs().maxCoeff(), 1e-8) << "column " << c;
    EXPECT_LT((db - j_b.col(c)).cwiseAbs().maxCoeff(), 1e-8) << "column " << c;
  }
  const Pose2 z{0.8, -1.1, 2.0};
  const Eigen::Matrix3d g = inverseJacobian(z);
  for (int c = 0; c < 3; ++c) {
    Eigen::Vector3d step = Eigen::Vector3d::Zero();
    step(c) = h;
    const Eigen::Vector3d plus = inverse(Pose2::fromVector(z.vector() + step)).vector();
    const Eigen::Vector3d minus = inverse(Pose2::fromVector(z.vector() - step)).vector();
    const Eigen::Vector3d d = (plus - minus) / (2 * h);
    EXPECT_LT((d - g.col(c)).cwiseAbs().maxCoeff(), 1e-8) << "column " << c;
  }
}

Eigen::Matrix3d anisotropicInformation(double sx, double sy, double st, double rho) {
  Eigen::Matrix3d cov;
  cov << sx * sx, rho * sx * sy, 0.3 * sx * st, rho * sx * sy, sy * sy, -0.2 * sy * st, 0.3 * sx * st,
      -0.2 * sy * st, st * st;
  return cov.inverse();
}

// A draw of the noisy measurement of an edge under the graph's convention.
Pose2 noisy(const PoseGraphEdge& e, PoseGraphFormat convention, const Eigen::Matrix3d& chol_lower,
            Random* rng) {
  const Eigen::Vector3d unit(rng->gaussian(1), rng->gaussian(1), rng->gaussian(1));
  const Eigen::Vector3d delta = chol_lower * unit;
  if (convention == PoseGraphFormat::kToro) return Pose2::fromVector(e.measurement.vector() + delta);
  return compose(e.measurement, Pose2::fromVector(delta));  // g2o: X_ij = Z ⊕ δ
}

struct Moments {
  Eigen::Vector4d mean = Eigen::Vector4d::Zero();
  Eigen::Matrix4d covariance = Eigen::Matrix4d::Zero();
};

template <typename Draw>
Moments monteCarlo(int samples, Draw draw) {
  std::vector<Eigen::Vector4d> xs;
  xs.reserve(static_cast<std::size_t>(samples));
  Moments m;
  for (int s = 0; s < samples; ++s) {
    xs.push_back(draw());
    m.mean += xs.back();
  }
  m.mean /= samples;
  for (const auto& x : xs) m.covariance += (x - m.mean) * (x - m.mean).transpose();
  m.covariance /= (samples - 1);
  return m;
}

// Each entry within 5 standard errors of the sample covariance, sd(Ĉ_ab) ≈ √((C_aa C_bb + C_ab²)/N),
// plus 2% of the largest entry for the second-order terms the first-order propagation leaves out
// (relative size ~σ_θ² · |t|²/σ_t² ≲ 1e-2 for the noise used here).
void expectCovarianceClose(const Eigen::Matrix4d& predicted, const Eigen::Matrix4d& sampled, int samples) {
  const double scale = predicted.cwiseAbs().maxCoeff();
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) {
      const double se =
          std::sqrt((predicted(r, r) * predicted(c, c) + predicted(r, c) * predicted(r, c)) / samples);
      EXPECT_NEAR(sampled(r, c), predicted(r, c), 5 * se + 0.02 * scale) << "entry " << r << "," << c;
    }
  }
}

PoseGraph2D threeNodeGraph(PoseGraphFormat format) {
  // 0→1 forwards and 2→1 stored backwards: the triplet through 1 is (0, 1, 2) and needs the inverse of
  // the second edge.
  PoseGraph2D g;
  g.format = format;
  g.poses = {{0, 0, 0}, {1.5, 0.4, 0.5}, {2.0, 2.2, 1.9}};
  g.edges.push_back({0, 1, between(g.poses[0], g.poses[1]), anisotropicInformation(0.05, 0.02, 0.03, 0.4)});
  g.edges.push_back({2, 1, between(g.poses[2], g.poses[1]), anisotropicInformation(0.03, 0.06, 0.02, -0.3)});
  g.had_vertices = true;
  return g;
}

class TripletMonteCarloTest : public ::testing::TestWithParam<PoseGraphFormat> {};

TEST_P(TripletMonteCarloTest, PairTripletCovarianceMatchesSampling) {
  const PoseGraphFormat convention = GetParam();
  const PoseGraph2D g = threeNodeGraph(convention);
  const ViewGraph vg = viewGraphFromPoseGraph(g);
  const TripletMeasurement* t = nullptr;
  for (const auto& m : vg.triplets()) {
    if (m.i == 0 && m.j == 1 && m.k == 2) t = &m;
  }
  ASSERT_NE(t, nullptr);
  // Noise-free graph: the positions are those of the true poses in the frame of 0.
  EXPECT_LT((t->x_j - g.poses[1].position()).norm(), 1e-12);
  EXPECT_LT((t->x_k - g.poses[2].position()).norm(), 1e-12);

  const Eigen::Matrix3d l0 = Eigen::Matrix3d(g.edges[0].information.inverse()).llt().matrixL();
  const Eigen::Matrix3d l1 = Eigen::Matrix3d(g.edges[1].information.inverse()).llt().matrixL();
  Random rng(20240607);
  const int samples = 200000;
  const Moments m = monteCarlo(samples, [&] {
    const Pose2 a = noisy(g.edges[0], convention, l0, &rng);           // 1 in the frame of 0
    const Pose2 b = inverse(noisy(g.edges[1], convention, l1, &rng));  // 2 in the frame of 1
    return tripletPositions(a, b);
  });
  expectCovarianceClose(t->covariance, m.covariance, samples);
  EXPECT_LT((m.mean.head<2>() - t->x_j).norm(), 2e-3);
  EXPECT_LT((m.mean.tail<2>() - t->x_k).norm(), 5e-3);  // second-order bias ~ ½σ_θ²|t|
}

TEST_P(TripletMonteCarloTest, GoAndReturnCovarianceMatchesTwoIndependentTraversals) {
  const PoseGraphFormat convention = GetParam();
  const PoseGraph2D g = threeNodeGraph(convention);
  const ViewGraph vg = viewGraphFromPoseGraph(g);
  const TripletMeasurement* t = nullptr;
  for (const auto& m : vg.triplets()) {
    if (m.i == 0 && m.j == 1 && m.k == 0) t = &m;
  }
  ASSERT_NE(t, nullptr);
  EXPECT_LT((t->x_j - g.poses[1].position()).norm(), 1e-12);
  EXPECT_EQ(t->x_k, Eigen::Vector2d::Zero());
  const Eigen::Matrix3d l0 = Eigen::Matrix3d(g.edges[0].information.inverse()).llt().matrixL();
  Random rng(77);
  const int samples = 200000;
  const Moments m = monteCarlo(samples, [&] {
    const Pose2 there = noisy(g.edges[0], convention, l0, &rng);
    const Pose2 back = inverse(noisy(g.edges[0], convention, l0, &rng));  // a second, independent traversal
    return tripletPositions(there, back);
  });
  expectCovarianceClose(t->covariance, m.covariance, samples);
  EXPECT_LT(m.mean.tail<2>().norm(), 3e-3);
}

INSTANTIATE_TEST_SUITE_P(Conventions, TripletMonteCarloTest,
                         ::testing::Values(PoseGraphFormat::kG2o, PoseGraphFormat::kToro));

TEST(PoseGraphTripletTest, MeasurementVectorCovarianceFollowsTheConvention) {
  PoseGraphEdge e{0, 1, {1, 2, 0.7}, anisotropicInformation(0.05, 0.02, 0.03, 0.4)};
  const Eigen::Matrix3d sigma = e.information.inverse();
  EXPECT_LT((measurementVectorCovariance(e, PoseGraphFormat::kToro) - sigma).cwiseAbs().maxCoeff(), 1e-15);
  const Eigen::Matrix3d g2o = measurementVectorCovariance(e, PoseGraphFormat::kG2o);
  // Rotating by R(0.7) keeps the trace of the translation block and the angle variance.
  const double g2o_trace = g2o.topLeftCorner<2, 2>().trace();
  const double sigma_trace = sigma.topLeftCorner<2, 2>().trace();
  EXPECT_NEAR(g2o_trace, sigma_trace, 1e-15);
  EXPECT_NEAR(g2o(2, 2), sigma(2, 2), 1e-18);
  EXPECT_GT((g2o - sigma).cwiseAbs().maxCoeff(), 1e-5);
  Eigen::Matrix3d m = Eigen::Matrix3d::Identity();
  m.topLeftCorner<2, 2>() = rotation(0.7);
  EXPECT_LT((g2o - m * sigma * m.transpose()).cwiseAbs().maxCoeff(), 1e-16);
}

// Square 0-1-2-3 with the diagonal 0-2: degrees 3, 2, 3, 2.
PoseGraph2D squareWithDiagonal() {
  PoseGraph2D g;
  g.poses = {{0, 0, 0}, {1, 0, kPi / 2}, {1, 1, kPi}, {0, 1, -kPi / 2}};
  for (const auto& [i, j] : std::vector<std::pair<int, int>>{{0, 1}, {1, 2}, {2, 3}, {3, 0}, {0, 2}}) {
    const Pose2 z = between(g.poses[static_cast<std::size_t>(i)], g.poses[static_cast<std::size_t>(j)]);
    g.edges.push_back({i, j, z, anisotropicInformation(0.05, 0.03, 0.02, 0.1)});
  }
  g.had_vertices = true;
  return g;
}

TEST(PoseGraphTripletTest, NumberOfTripletsAndTheCap) {
  const PoseGraph2D g = squareWithDiagonal();
  auto count = [&](int cap, bool go_and_return) {
    PoseGraphImportOptions options;
    options.max_triplets_per_node = cap;
    options.go_and_return_triplets = go_and_return;
    const int made = static_cast<int>(viewGraphFromPoseGraph(g, options).triplets().size());
    EXPECT_EQ(made, tripletCountForPoseGraph(g, options));
    return made;
  };
  // Pairs: C(3,2) + C(2,2) + C(3,2) + C(2,2) = 8; go-and-return: 5 edges.
  EXPECT_EQ(count(12, true), 13);
  EXPECT_EQ(count(12, false), 8);
  EXPECT_EQ(count(2, true), 2 + 1 + 2 + 1 + 5);
  EXPECT_EQ(count(1, true), 4 + 5);
  EXPECT_EQ(count(0, true), 5);
  PoseGraphImportOptions bad;
  bad.max_triplets_per_node = -1;
  EXPECT_THROW(viewGraphFromPoseGraph(g, bad), InvalidArgument);

  // Node 0's incident edges in order: e0 (0-1), e3 (3-0), e4 (0-2). Gap 1 first: (e0,e3), (e3,e4).
  PoseGraphImportOptions two;
  two.max_triplets_per_node = 2;
  const ViewGraph vg = viewGraphFromPoseGraph(g, two);
  ASSERT_GE(vg.triplets().size(), 2u);
  EXPECT_EQ(vg.triplets()[0].i, 1);
  EXPECT_EQ(vg.triplets()[0].j, 0);
  EXPECT_EQ(vg.triplets()[0].k, 3);
  EXPECT_EQ(vg.triplets()[1].i, 3);
  EXPECT_EQ(vg.triplets()[1].j, 0);
  EXPECT_EQ(vg.triplets()[1].k, 2);
}

TEST(PoseGraphTripletTest, ConsecutivePairsOnlyMakeDegreeMinusOneTripletsPerNode) {
  // A star: node 0 with four edges (to 1..4) in file order, plus the path 1-2 (degrees 4, 2, 2, 1, 1).
  PoseGraph2D g;
  g.poses = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {-1, 0, 0}, {0, -1, 0}};
  for (const auto& [i, j] : std::vector<std::pair<int, int>>{{0, 1}, {0, 2}, {0, 3}, {0, 4}, {1, 2}}) {
    const Pose2 z = between(g.poses[static_cast<std::size_t>(i)], g.poses[static_cast<std::size_t>(j)]);
    g.edges.push_back({i, j, z, anisotropicInformation(0.05, 0.03, 0.02, 0.1)});
  }
  g.had_vertices = true;
  PoseGraphImportOptions all;
  all.go_and_return_triplets = false;
  PoseGraphImportOptions consecutive = all;
  consecutive.consecutive_pairs_only = true;
  // All pairs: C(4,2) + 1 + 1 = 8; consecutive: (4 − 1) + 1 + 1 = 5.
  EXPECT_EQ(tripletCountForPoseGraph(g, all), 8);
  EXPECT_EQ(tripletCountForPoseGraph(g, consecutive), 5);
  const ViewGraph vg = viewGraphFromPoseGraph(g, consecutive);
  ASSERT_EQ(vg.triplets().size(), 5u);
  // Node 0's triplets chain its edges in file order: (1, 0, 2), (2, 0, 3), (3, 0, 4).
  for (int t = 0; t < 3; ++t) {
    EXPECT_EQ(vg.triplets()[static_cast<std::size_t>(t)].i, t + 1);
    EXPECT_EQ(vg.triplets()[static_cast<std::size_t>(t)].j, 0);
    EXPECT_EQ(vg.triplets()[static_cast<std::size_t>(t)].k, t + 2);
  }
  // The cap still applies, and the extension's import uses the consecutive pairs.
  consecutive.max_triplets_per_node = 2;
  EXPECT_EQ(tripletCountForPoseGraph(g, consecutive), 4);
  EXPECT_TRUE(poseGraphImportOptions().consecutive_pairs_only);
  EXPECT_FALSE(PoseGraphImportOptions{}.consecutive_pairs_only);
}

TEST(PoseGraphTripletTest, ViewGraphFromPoseGraphCarriesTheMeasurements) {
  const PoseGraph2D g = squareWithDiagonal();
  const ViewGraph vg = viewGraphFromPoseGraph(g);
  ASSERT_EQ(vg.nodeCount(), 4);
  EXPECT_EQ(vg.node(2).pose.theta, kPi);
  EXPECT_TRUE(vg.node(2).snapshot.values.empty());
  ASSERT_EQ(vg.poseRelations().size(), 5u);
  ASSERT_EQ(vg.headings().size(), 5u);
  EXPECT_EQ(vg.edges().size(), 5u);
  for (std::size_t e = 0; e < 5; ++e) {
    const PoseRelation& r = vg.poseRelations()[e];
    EXPECT_EQ(r.from, g.edges[e].from);
    EXPECT_EQ(r.to, g.edges[e].to);
    const Eigen::Matrix3d product = r.covariance * g.edges[e].information;
    EXPECT_LT((product - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff(), 1e-12);
    const HeadingMeasurement& h = vg.headings()[e];
    EXPECT_NEAR(wrapAngle(h.delta_rad - g.edges[e].measurement.theta), 0.0, 1e-15);
    EXPECT_NEAR(h.variance_rad2, r.covariance(2, 2), 1e-18);
  }
  // Noise-free: every triplet's positions are the true ones in the frame of i.
  for (const TripletMeasurement& t : vg.triplets()) {
    const Pose2& xi = g.poses[static_cast<std::size_t>(t.i)];
    EXPECT_LT((t.x_j - between(xi, g.poses[static_cast<std::size_t>(t.j)]).position()).norm(), 1e-12);
    EXPECT_LT((t.x_k - between(xi, g.poses[static_cast<std::size_t>(t.k)]).position()).norm(), 1e-12);
  }
}

TEST(PoseGraphTest, PosesOfGivesTheGraphBack) {
  const PoseGraph2D g = parsePoseGraph(tinyG2o(), PoseGraphFormat::kG2o, "tiny.g2o");
  const ViewGraph vg = viewGraphFromPoseGraph(g);
  const PoseGraph2D back = posesOf(vg);
  EXPECT_TRUE(back.had_vertices);
  ASSERT_EQ(back.edges.size(), g.edges.size());
  for (std::size_t e = 0; e < g.edges.size(); ++e) {
    EXPECT_EQ(back.edges[e].from, g.edges[e].from);
    EXPECT_EQ(back.edges[e].measurement.x, g.edges[e].measurement.x);
    EXPECT_LT((back.edges[e].information - g.edges[e].information).cwiseAbs().maxCoeff(), 1e-10);
  }
  EXPECT_NEAR(g2oChi2(back), g2oChi2(g), 1e-10 * g2oChi2(g));
  const std::vector<Pose2> poses = nodePoses(vg);
  ASSERT_EQ(poses.size(), 3u);
  EXPECT_EQ(poses[1].x, 2);
  EXPECT_EQ(poses[2].theta, kPi);
}

}  // namespace
}  // namespace vgn
