#include "view_graph_nav/exploration/open_angle.h"

#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "view_graph_nav/core/errors.h"

namespace vgn {
namespace {

Snapshot flat() { return Snapshot{std::vector<double>(72, 100.0)}; }

TEST(OpenAngle, NoBearingIsFullyOpenTowardsTheFallback) {
  const OpenAngle a = largestOpenAngle({}, 0.7);
  EXPECT_DOUBLE_EQ(a.gap_rad, kTwoPi);
  EXPECT_DOUBLE_EQ(a.bisector_rad, 0.7);
}

TEST(OpenAngle, OneBearingOpensTheOppositeDirection) {
  const OpenAngle a = largestOpenAngle({degToRad(30.0)});
  EXPECT_NEAR(a.gap_rad, kTwoPi, 1e-12);
  EXPECT_NEAR(a.bisector_rad, degToRad(-150.0), 1e-12);
}

TEST(OpenAngle, TwoBearingsLeaveTheLargerSide) {
  const OpenAngle a = largestOpenAngle({0.0, degToRad(90.0)});
  EXPECT_NEAR(a.gap_rad, degToRad(270.0), 1e-12);
  EXPECT_NEAR(a.bisector_rad, degToRad(-135.0), 1e-12);
}

TEST(OpenAngle, GapAcrossTheWrapIsFound) {
  // 170° and −170° are 20° apart across ±180°: the large gap is the 340° from −170° round to 170°.
  const OpenAngle a = largestOpenAngle({degToRad(170.0), degToRad(-170.0)});
  EXPECT_NEAR(a.gap_rad, degToRad(340.0), 1e-12);
  EXPECT_NEAR(a.bisector_rad, 0.0, 1e-12);
  // Angles outside (−π, π] are wrapped first; duplicates do not open a gap.
  const OpenAngle b = largestOpenAngle({degToRad(10.0), degToRad(370.0), degToRad(100.0)});
  EXPECT_NEAR(b.gap_rad, degToRad(270.0), 1e-9);
  EXPECT_NEAR(b.bisector_rad, degToRad(-125.0), 1e-9);
}

TEST(OpenAngle, NonFiniteBearingIsRefused) {
  EXPECT_THROW(largestOpenAngle({0.0, std::numeric_limits<double>::quiet_NaN()}), InvalidArgument);
}

TEST(OpenAngle, NodeBearingsCountNeighboursOfEveryKindAndDeadEnds) {
  ViewGraph g;
  g.addNode(flat(), {0.0, 0.0, 0.3});
  g.addNode(flat(), {1.0, 0.0, 0.0});
  g.addNode(flat(), {0.0, 2.0, 0.0});
  g.addNode(flat(), {0.0, 0.0005, 0.0});  // coincides with node 0 within 1 mm: no direction
  g.setEdge(0, 1, EdgeKind::kTraversable);
  g.setEdge(0, 2, EdgeKind::kNonTraversable);
  g.setEdge(0, 3, EdgeKind::kTraversable);
  g.addDeadEnd(0, kPi);
  const std::vector<double> b = nodeBearings(g, 0);
  ASSERT_EQ(b.size(), 3u);
  const OpenAngle a = nodeOpenAngle(g, 0);
  EXPECT_NEAR(a.gap_rad, kPi, 1e-12);  // from 180° round to 360°
  EXPECT_NEAR(a.bisector_rad, -kPi / 2, 1e-12);
  // An isolated node is open towards its own heading.
  EXPECT_NEAR(nodeOpenAngle(g, 1).bisector_rad, 0.0, 1e-12);  // its one neighbour (node 0) lies at 180°
  ViewGraph lone;
  lone.addNode(flat(), {0.0, 0.0, 0.3});
  EXPECT_NEAR(nodeOpenAngle(lone, 0).bisector_rad, 0.3, 1e-12);
}

}  // namespace
}  // namespace vgn
