// The project's two ways of writing a number: formatNumber for messages (short, readable) and
// formatDoubleExact for files (the shortest text that reads back to exactly the same double, used by
// the arena and view-graph writers so that save → load → save is byte-identical).
#pragma once

#include <string>

namespace vgn {

// A number for a message: shortest %g-style text with up to 9 significant digits ("0.1", "1e-12",
// "3.14159265", "nan", "inf", "-inf").
std::string formatNumber(double value);
// A number with `significant_digits` significant digits, %g style ("0.1235", "1.235e-05").
std::string formatSignificant(double value, int significant_digits);

// The shortest decimal text that parses back to exactly `value` (std::to_chars: "0.1", "255", "-0",
// "1e-300"). Throws InvalidArgument for a non-finite value: files hold finite numbers only.
std::string formatDoubleExact(double value);
// Appends formatDoubleExact(value) to `out` (the writers' hot path: no temporary string).
void appendDoubleExact(std::string& out, double value);

}  // namespace vgn
