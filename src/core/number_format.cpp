#include "view_graph_nav/core/number_format.h"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "view_graph_nav/core/errors.h"

namespace vgn {

std::string formatNumber(double value) {
  std::ostringstream out;
  out.precision(9);
  out << value;
  return out.str();
}

std::string formatSignificant(double value, int significant_digits) {
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "%.*g", significant_digits, value);
  return buffer;
}

void appendDoubleExact(std::string& out, double value) {
  if (!std::isfinite(value)) throw InvalidArgument("formatDoubleExact: value is not finite");
  char buffer[64];
  // std::to_chars without a precision gives the shortest representation that round-trips exactly.
  const auto result = std::to_chars(buffer, buffer + sizeof(buffer), value);
  out.append(buffer, result.ptr);
}

std::string formatDoubleExact(double value) {
  std::string out;
  appendDoubleExact(out, value);
  return out;
}

}  // namespace vgn
