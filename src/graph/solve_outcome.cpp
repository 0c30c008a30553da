#include "view_graph_nav/graph/solve_outcome.h"

#include <cmath>

#include "view_graph_nav/core/errors.h"
#include "view_graph_nav/core/validation.h"

namespace vgn {

std::string solveFailureReason(const SolveReport& report) {
  if (!report.usable) return "the solver did not return a usable solution";
  if (!std::isfinite(report.final_cost) || report.final_cost < 0.0) {
    return "final cost " + formatNumber(report.final_cost) + " is not a finite non-negative number";
  }
  if (!std::isfinite(report.initial_cost) || report.initial_cost < 0.0) {
    return "initial cost " + formatNumber(report.initial_cost) + " is not a finite non-negative number";
  }
  return "";
}

void requireSolveUsable(const SolveReport& report, const std::string& what) {
  const std::string why = solveFailureReason(report);
  if (why.empty()) return;
  throw SolveFailed(what + ": " + why + (report.message.empty() ? "" : "; " + report.message));
}

}  // namespace vgn
