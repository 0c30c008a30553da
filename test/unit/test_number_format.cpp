#include "view_graph_nav/core/number_format.h"

#include <cstdlib>
#include <limits>
#include <string>

#include <gtest/gtest.h>

#include "view_graph_nav/core/errors.h"
#include "view_graph_nav/core/geometry.h"

namespace vgn {
namespace {

TEST(FormatDoubleExact, ShortestAndExact) {
  EXPECT_EQ(formatDoubleExact(0.1), "0.1");
  EXPECT_EQ(formatDoubleExact(255.0), "255");
  EXPECT_EQ(formatDoubleExact(-0.0), "-0");
  EXPECT_EQ(formatDoubleExact(1e-300), "1e-300");
  const double values[] = {1.0 / 3.0, kPi, -kPi / 3, 4.9e-324, std::numeric_limits<double>::max(),
                           std::numeric_limits<double>::min(), 123456789.123456789, -2.5e-7};
  for (double v : values) {
    const std::string text = formatDoubleExact(v);
    EXPECT_EQ(std::strtod(text.c_str(), nullptr), v) << text;
    EXPECT_LE(text.size(), 24u);
  }
  EXPECT_THROW(formatDoubleExact(std::numeric_limits<double>::quiet_NaN()), InvalidArgument);
  EXPECT_THROW(formatDoubleExact(std::numeric_limits<double>::infinity()), InvalidArgument);
}

TEST(FormatDoubleExact, AppendsWithoutChangingWhatIsThere) {
  std::string out = "x: ";
  appendDoubleExact(out, 0.25);
  EXPECT_EQ(out, "x: 0.25");
  EXPECT_THROW(appendDoubleExact(out, -std::numeric_limits<double>::infinity()), InvalidArgument);
  EXPECT_EQ(out, "x: 0.25");
}

TEST(FormatNumber, ShortReadableText) {
  EXPECT_EQ(formatNumber(0.1), "0.1");
  EXPECT_EQ(formatNumber(1.0 / 3.0), "0.333333333");
  EXPECT_EQ(formatNumber(1e-12), "1e-12");
  EXPECT_EQ(formatNumber(std::numeric_limits<double>::infinity()), "inf");
  EXPECT_EQ(formatSignificant(0.123456, 4), "0.1235");
}

}  // namespace
}  // namespace vgn
