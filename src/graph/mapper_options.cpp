#include "view_graph_nav/graph/mapper_options.h"

#include <string>

namespace vgn {

void parseMapperSolverKeys(const YamlReader& r, GraphMapperOptions* options) {
  RelaxationOptions& relax = options->relaxation;
  relax.move_threshold_m = r.positiveDouble("move_threshold_m", relax.move_threshold_m);
  relax.total_move_threshold_m = r.positiveDouble("total_move_threshold_m", relax.total_move_threshold_m);
  relax.max_node_updates = r.positiveInt("max_node_updates", relax.max_node_updates);
  options->batch.max_iterations = r.positiveInt("max_iterations", options->batch.max_iterations);

  const std::string method =
      r.optionalString("relaxation", relax.method == RelaxationMethod::kWindow ? "window" : "sweep");
  if (method != "sweep" && method != "window") r.fail("relaxation", "sweep or window", "'" + method + "'");
  relax.method = method == "window" ? RelaxationMethod::kWindow : RelaxationMethod::kNodeSweep;
  relax.window_hops = r.positiveInt("window_hops", relax.window_hops);

  relax.loop_closure_hops = r.optionalInt("loop_closure_hops", relax.loop_closure_hops);
  if (relax.loop_closure_hops < 0) {
    r.fail("loop_closure_hops", "an integer >= 0 (0 = off)", std::to_string(relax.loop_closure_hops));
  }
  const std::string action = r.optionalString(
      "loop_closure_action", relax.loop_closure_action == LoopClosureAction::kBatch ? "batch" : "loop_window");
  if (action != "loop_window" && action != "batch") {
    r.fail("loop_closure_action", "loop_window or batch", "'" + action + "'");
  }
  relax.loop_closure_action = action == "batch" ? LoopClosureAction::kBatch : LoopClosureAction::kLoopWindow;
  relax.loop_max_iterations = r.positiveInt("loop_max_iterations", relax.loop_max_iterations);

  // The extension's leg-length terms (issue 12; the paper's objective without them), in the local
  // relaxation and the batch alike.
  const bool legs = r.optionalBool("leg_length_terms", relax.embedding.leg_length_terms);
  relax.embedding.leg_length_terms = legs;
  options->batch.leg_length_terms = legs;
}

}  // namespace vgn
