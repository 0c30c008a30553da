#include "view_graph_nav/exploration/heading_fusion.h"

#include <cmath>

#include <gtest/gtest.h>

#include "view_graph_nav/core/errors.h"
#include "view_graph_nav/core/geometry.h"

namespace vgn {
namespace {

TEST(FuseHeading, WeighsByTheVariances) {
  const FusedHeading equal = fuseHeading(0.0, 0.01, 0.2, 0.01);
  EXPECT_NEAR(equal.heading_rad, 0.1, 1e-12);
  EXPECT_NEAR(equal.variance_rad2, 0.005, 1e-12);
  EXPECT_NEAR(equal.gain, 0.5, 1e-12);
  const FusedHeading precise = fuseHeading(0.0, 0.03, 0.2, 0.01);  // the measurement is 3x as precise
  EXPECT_NEAR(precise.heading_rad, 0.15, 1e-12);
  EXPECT_NEAR(precise.variance_rad2, 0.0075, 1e-12);
  EXPECT_DOUBLE_EQ(fuseHeading(0.3, 0.0, 0.2, 0.01).heading_rad, 0.3) << "an exact prior stays";
  EXPECT_DOUBLE_EQ(fuseHeading(0.3, 0.0, 0.2, 0.0).heading_rad, 0.2) << "both exact: the measurement";
}

TEST(FuseHeading, AveragesOnTheCircle) {
  // 170° and −170° are 20° apart across ±180°: the mean is 180°, not 0°.
  const FusedHeading f = fuseHeading(degToRad(170.0), 0.01, degToRad(-170.0), 0.01);
  EXPECT_NEAR(std::abs(f.heading_rad), kPi, 1e-9);
}

TEST(FuseHeading, RefusesNonFiniteAnglesAndBadVariances) {
  EXPECT_THROW(fuseHeading(NAN, 0.01, 0.0, 0.01), InvalidArgument);
  EXPECT_THROW(fuseHeading(0.0, 0.01, INFINITY, 0.01), InvalidArgument);
  EXPECT_THROW(fuseHeading(0.0, -0.01, 0.0, 0.01), InvalidArgument);
  EXPECT_THROW(fuseHeading(0.0, 0.01, 0.0, NAN), InvalidArgument);
}

// Nodes 1..count, each measured from the one before with variance v; node 0 is the anchor.
HeadingNetwork chainFromTheAnchor(int count, double v) {
  HeadingNetwork n;
  for (NodeId id = 1; id <= count; ++id) {
    n.addFreeNode(id);
    n.addMeasurement(id - 1, id, v);
  }
  return n;
}

// Variances of a chain and of loops are sums and parallel sums (effective resistances to the anchor);
// the weak prior of π² per free node changes them by less than v/π² relative.
TEST(HeadingNetwork, AChainAddsTheVariancesOfItsLegs) {
  const double v = 1e-3;
  HeadingNetwork n = chainFromTheAnchor(3, v);
  EXPECT_DOUBLE_EQ(n.variance(0), 0.0) << "node 0 is an anchor";
  EXPECT_NEAR(n.variance(1), v, 1e-3 * v);
  EXPECT_NEAR(n.variance(2), 2 * v, 2e-3 * v);
  EXPECT_NEAR(n.variance(3), 3 * v, 3e-3 * v);
}

TEST(HeadingNetwork, ALoopToTheAnchorMeasuresTheChainAgain) {
  const double v = 1e-3;
  HeadingNetwork n = chainFromTheAnchor(3, v);
  const double before = n.variance(3);
  n.addMeasurement(3, 0, v);  // the loop: the factorisation must be renewed
  EXPECT_LT(n.variance(3), 0.5 * before);
  // 0-1 (v) in parallel with 0-3-2-1 (3v): 3v/4; node 2: 2v in parallel with 2v.
  EXPECT_NEAR(n.variance(1), 0.75 * v, 1e-3 * v);
  EXPECT_NEAR(n.variance(2), v, 1e-3 * v);
  EXPECT_NEAR(n.variance(3), 0.75 * v, 1e-3 * v);
  // Two measurements of one pair weigh as one with half the variance.
  HeadingNetwork twice;
  twice.addFreeNode(5);
  twice.addMeasurement(4, 5, v);
  twice.addMeasurement(5, 4, v);
  EXPECT_NEAR(twice.variance(5), 0.5 * v, 1e-3 * v);
}

// The relative variance of two nodes is their effective resistance: along the chain the legs between
// them, through a loop the parallel sum of both ways; to the anchor it is the node's own variance.
TEST(HeadingNetwork, TheRelativeVarianceIsTheResistanceBetweenTwoNodes) {
  const double v = 1e-3;
  HeadingNetwork n = chainFromTheAnchor(3, v);
  EXPECT_NEAR(n.relativeVariance(2, 3), v, 1e-3 * v);
  EXPECT_NEAR(n.relativeVariance(3, 1), 2 * v, 2e-3 * v);
  EXPECT_NEAR(n.relativeVariance(0, 3), n.variance(3), 1e-15);
  EXPECT_DOUBLE_EQ(n.relativeVariance(3, 3), 0.0);
  EXPECT_DOUBLE_EQ(n.relativeVariance(0, 9), 0.0) << "two anchors";
  n.addMeasurement(3, 0, v);
  // 1-2-3 (2v) in parallel with 1-0-3 (2v); 2-3 (v) in parallel with 2-1-0-3 (3v).
  EXPECT_NEAR(n.relativeVariance(1, 3), v, 1e-3 * v);
  EXPECT_NEAR(n.relativeVariance(2, 3), 0.75 * v, 1e-3 * v);
  EXPECT_THROW(n.relativeVariance(-1, 2), InvalidArgument);
}

TEST(HeadingNetwork, ANodeNoMeasurementAnchorsIsAsUncertainAsTheCircle) {
  HeadingNetwork n;
  n.addFreeNode(7);
  n.addFreeNode(8);
  n.addMeasurement(7, 8, 1e-3);
  EXPECT_NEAR(n.variance(7), 0.5 * kPi * kPi, 0.01);  // two priors of π², tied together
  n.addFreeNode(7);                                   // again: no change
  EXPECT_NEAR(n.variance(7), 0.5 * kPi * kPi, 0.01);
  EXPECT_TRUE(n.isFree(8));
  EXPECT_FALSE(n.isFree(9));
  EXPECT_EQ(n.measurementCount(), 1);
}

TEST(HeadingNetwork, RefusesBadMeasurementsAndIds) {
  HeadingNetwork n;
  n.addFreeNode(1);
  EXPECT_THROW(n.addMeasurement(1, 1, 1e-3), InvalidArgument);
  EXPECT_THROW(n.addMeasurement(-1, 1, 1e-3), InvalidArgument);
  EXPECT_THROW(n.addMeasurement(0, 1, 0.0), InvalidArgument);
  EXPECT_THROW(n.addMeasurement(0, 1, NAN), InvalidArgument);
  EXPECT_THROW(n.addFreeNode(-2), InvalidArgument);
  EXPECT_THROW(n.variance(-1), InvalidArgument);
  EXPECT_EQ(n.measurementCount(), 0) << "refused measurements leave the network unchanged";
  EXPECT_NEAR(n.variance(1), kPi * kPi, 1e-9);
}

}  // namespace
}  // namespace vgn
