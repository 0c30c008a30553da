#include "view_graph_nav/core/validation.h"

#include <cmath>

#include "view_graph_nav/core/errors.h"

namespace vgn {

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

void requireFinite(const char* where, const char* field, double value) {
  if (!std::isfinite(value)) throwExpected(where, field, "a finite number", formatNumber(value));
}

}  // namespace vgn
