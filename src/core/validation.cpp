#include "view_graph_nav/core/validation.h"

#include <cmath>
#include <cstdio>
#include <sstream>

#include "view_graph_nav/core/errors.h"

namespace vgn {

namespace {

[[noreturn]] void throwMustBe(const char* where, const char* field, const char* what, double value) {
  throw InvalidArgument(std::string(where) + ": " + field + " must be " + what + ", got " +
                        formatNumber(value));
}

}  // namespace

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

void throwExpected(const std::string& where, const std::string& field, const std::string& expected,
                   const std::string& got) {
  throw InvalidArgument(where + ": " + field + ": expected " + expected + ", got " + got);
}

void requirePositive(const char* where, const char* field, double value) {
  if (!std::isfinite(value) || value <= 0.0) {
    throwExpected(where, field, "a positive finite number", formatNumber(value));
  }
}

void requireNonNegative(const char* where, const char* field, double value) {
  if (!std::isfinite(value) || value < 0.0) {
    throwExpected(where, field, "a non-negative finite number", formatNumber(value));
  }
}

void requireAtMost(const char* where, const char* field, double value, const char* limit_field,
                   double limit) {
  if (value > limit) {
    throwExpected(where, field, std::string("at most ") + limit_field + " (" + formatNumber(limit) + ")",
                  formatNumber(value));
  }
}

void requireAtLeast(const char* where, const char* field, double value, const char* limit_field,
                    double limit) {
  if (value < limit) {
    throwExpected(where, field, std::string("at least ") + limit_field + " (" + formatNumber(limit) + ")",
                  formatNumber(value));
  }
}

void requireAtLeast(const char* where, const char* field, int value, int minimum) {
  if (value < minimum) {
    throwExpected(where, field, "at least " + std::to_string(minimum), std::to_string(value));
  }
}

void mustBePositive(const char* where, const char* field, double value) {
  if (!std::isfinite(value) || value <= 0.0) throwMustBe(where, field, "a positive finite number", value);
}

void mustBeNonNegative(const char* where, const char* field, double value) {
  if (!std::isfinite(value) || value < 0.0) throwMustBe(where, field, "a non-negative finite number", value);
}

void mustBeFinite(const char* where, const char* field, double value) {
  if (!std::isfinite(value)) throwMustBe(where, field, "finite", value);
}

}  // namespace vgn
