// Shared checks for option structs and function arguments. Each throws InvalidArgument with a one-line
// message naming where (the struct or function), the field, what was expected and the value found.
//
// One phrasing, the same as the YAML reader's (core/yaml_params.h):
//   "<where>: <field>: expected a positive finite number, got <value>"
// Numbers are written by formatNumber (core/number_format.h).
#pragma once

#include <string>

#include "view_graph_nav/core/number_format.h"

namespace vgn {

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

// value finite, else "<where>: <field>: expected a finite number, got <value>".
void requireFinite(const char* where, const char* field, double value);

}  // namespace vgn
