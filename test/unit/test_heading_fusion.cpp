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

}  // namespace
}  // namespace vgn
