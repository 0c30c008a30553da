// When a batch solve counts as failed: a report that is not usable (Ceres FAILURE / USER_FAILURE), or a
// final cost that is not a finite non-negative number (Ceres reports −1 when it did not start). Callers
// (the mapper, vgn optimize) treat such a solve as a failure: no state changes, no output file.
#pragma once

#include <string>

#include "view_graph_nav/graph/embedding.h"

namespace vgn {

// Empty when the solve may be used, else one line saying why not.
std::string solveFailureReason(const SolveReport& report);
// Throws SolveFailed("<what>: <reason>; <report.message>") when solveFailureReason is not empty.
void requireSolveUsable(const SolveReport& report, const std::string& what);

}  // namespace vgn
