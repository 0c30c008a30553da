#include "view_graph_nav/experiments/trajectory_io.h"

#include <cmath>

#include <gtest/gtest.h>

#include "view_graph_nav/core/errors.h"

namespace vgn {
namespace {

TEST(Tum, LineFormatIsTimestampPositionQuaternion) {
  const std::string text = toTum({{1.5, {0.25, -0.5, kPi / 2}}});
  // Header line, then "t x y z qx qy qz qw" with the yaw quaternion (0, 0, sin(θ/2), cos(θ/2)).
  const std::string line = text.substr(text.find('\n') + 1);
  double v[8];
  ASSERT_EQ(std::sscanf(line.c_str(), "%lf %lf %lf %lf %lf %lf %lf %lf", &v[0], &v[1], &v[2], &v[3], &v[4], &v[5],
                        &v[6], &v[7]),
            8);
  EXPECT_DOUBLE_EQ(v[0], 1.5);
  EXPECT_DOUBLE_EQ(v[1], 0.25);
  EXPECT_DOUBLE_EQ(v[2], -0.5);
  EXPECT_DOUBLE_EQ(v[3], 0.0);
  EXPECT_NEAR(v[6], std::sin(kPi / 4), 1e-8);
  EXPECT_NEAR(v[7], std::cos(kPi / 4), 1e-8);
}

TEST(Tum, RoundTrip) {
  std::vector<StampedPose> in;
  for (int i = 0; i < 50; ++i) in.push_back({0.1 * i, {0.01 * i, -0.02 * i, wrapAngle(0.3 * i)}});
  const std::vector<StampedPose> out = parseTum(toTum(in), "mem");
  ASSERT_EQ(out.size(), in.size());
  for (std::size_t i = 0; i < in.size(); ++i) {
    EXPECT_NEAR(out[i].t_s, in[i].t_s, 1e-6);
    EXPECT_NEAR(out[i].pose.x, in[i].pose.x, 1e-8);
    EXPECT_NEAR(out[i].pose.y, in[i].pose.y, 1e-8);
    EXPECT_NEAR(wrapAngle(out[i].pose.theta - in[i].pose.theta), 0.0, 1e-7);
  }
}

TEST(Tum, MalformedLineNamesSourceAndLine) {
  try {
    parseTum("# header\n0 1 2 3 0 0 0 1\n1 2 3\n", "traj.tum");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("traj.tum: line 3"), std::string::npos);
  }
  EXPECT_THROW(parseTum("0 nan 0 0 0 0 0 1\n", "x"), ConfigError);
}

}  // namespace
}  // namespace vgn
