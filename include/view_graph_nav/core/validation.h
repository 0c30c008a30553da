// Shared checks for option structs and function arguments. Each throws InvalidArgument with a one-line
// message naming where (the struct or function), the field, what was expected and the value found.
//
// Two phrasings exist in the code base and both are kept verbatim:
//   require*: "<where>: <field>: expected a positive finite number, got <value>"   (option structs)
//   mustBe*:  "<where>: <field> must be a positive finite number, got <value>"     (kinematics code)
// Numbers are written by formatNumber.
#pragma once

#include <string>

namespace vgn {

// A number for a message: shortest %g-style text with up to 9 significant digits ("0.1", "1e-12",
// "3.14159265", "nan", "inf", "-inf").
std::string formatNumber(double value);
// A number with `significant_digits` significant digits, %g style ("0.1235", "1.235e-05").
std::string formatSignificant(double value, int significant_digits);

// Throws InvalidArgument("<where>: <field>: expected <expected>, got <got>").
[[noreturn]] void throwExpected(const std::string& where, const std::string& field,
                                const std::string& expected, const std::string& got);

// value finite and > 0, else "<where>: <field>: expected a positive finite number, got <value>".
void requirePositive(const char* where, const char* field, double value);
// value finite and >= 0, else "<where>: <field>: expected a non-negative finite number, got <value>".
void requireNonNegative(const char* where, const char* field, double value);
// value <= limit (NaN passes: check finiteness first), else
// "<where>: <field>: expected at most <limit_field> (<limit>), got <value>".
void requireAtMost(const char* where, const char* field, double value, const char* limit_field,
                   double limit);
// value >= limit (NaN passes: check finiteness first), else
// "<where>: <field>: expected at least <limit_field> (<limit>), got <value>".
void requireAtLeast(const char* where, const char* field, double value, const char* limit_field,
                    double limit);
// value >= minimum, else "<where>: <field>: expected at least <minimum>, got <value>".
void requireAtLeast(const char* where, const char* field, int value, int minimum);

// value finite and > 0, else "<where>: <field> must be a positive finite number, got <value>".
void mustBePositive(const char* where, const char* field, double value);
// value finite and >= 0, else "<where>: <field> must be a non-negative finite number, got <value>".
void mustBeNonNegative(const char* where, const char* field, double value);
// value finite, else "<where>: <field> must be finite, got <value>".
void mustBeFinite(const char* where, const char* field, double value);

}  // namespace vgn
