#include <cmath>

#include "view_graph_nav/core/errors.h"
#include "view_graph_nav/core/validation.h"
#include "view_graph_nav/exploration/exploration_planner.h"

namespace vgn {

namespace {

constexpr const char* kWhere = "ExplorationOptions";

void requireUnit(const char* field, double value) {
  if (!(value >= 0.0 && value <= 1.0)) throwExpected(kWhere, field, "a number in [0, 1]", formatNumber(value));
}

void requireAngle(const char* field, double value, double max) {
  if (!(value > 0.0 && value <= max)) {
    throwExpected(kWhere, field, "an angle in (0, " + formatNumber(radToDeg(max)) + "] degrees",
                  formatNumber(radToDeg(value)) + " degrees");
  }
}

}  // namespace

void ExplorationOptions::validate() const {
  requirePositive(kWhere, "min_node_distance_m", min_node_distance_m);
  requirePositive(kWhere, "max_node_distance_m", max_node_distance_m);
  requireAtLeast(kWhere, "max_node_distance_m", max_node_distance_m, "min_node_distance_m", min_node_distance_m);
  if (!(dissimilarity_threshold >= 0.0 && dissimilarity_threshold <= 2.0)) {
    throwExpected(kWhere, "dissimilarity_threshold", "a number in [0, 2]", formatNumber(dissimilarity_threshold));
  }
  if (!std::isfinite(turn_after_node_rad)) {
    throwExpected(kWhere, "turn_after_node", "a finite angle", formatNumber(turn_after_node_rad));
  }
  requireAngle("extendable_angle", extendable_angle_rad, kTwoPi);
  requireAngle("refine_angle", refine_angle_rad, kTwoPi);
  requireNonNegative(kWhere, "min_leg_gap_rad", min_leg_gap_rad);
  requireAtLeast(kWhere, "max_extensions_per_node", max_extensions_per_node, 1);
  requireAtLeast(kWhere, "max_failed_extensions", max_failed_extensions, 0);
  requireAtLeast(kWhere, "max_bypass_steps", max_bypass_steps, 0);
  if (!(bypass_step_m > 0.0 && bypass_step_m <= max_node_distance_m)) {
    throwExpected(kWhere, "bypass_step_m", "in (0, max_node_distance_m = " + formatNumber(max_node_distance_m) + "]",
                  formatNumber(bypass_step_m));
  }
  if (!(recognition_similarity >= -1.0 && recognition_similarity <= 1.0)) {
    throwExpected(kWhere, "recognition_similarity", "a number in [-1, 1]", formatNumber(recognition_similarity));
  }
  requireNonNegative(kWhere, "recognition_margin", recognition_margin);
  requireNonNegative(kWhere, "min_recognition_distance_m", min_recognition_distance_m);
  requireNonNegative(kWhere, "focus_mahalanobis2", focus_mahalanobis2);
  requirePositive(kWhere, "focus_base_radius_m", focus_base_radius_m);
  if (!(localize_similarity >= -1.0 && localize_similarity <= 1.0)) {
    throwExpected(kWhere, "localize_similarity", "a number in [-1, 1]", formatNumber(localize_similarity));
  }
  requireAtLeast(kWhere, "max_localize_attempts", max_localize_attempts, 1);
  requireAtLeast(kWhere, "max_lost_nodes", max_lost_nodes, 0);
  requireAtLeast(kWhere, "max_clearance_moves", max_clearance_moves, 0);
  if (localize_choice != "similarity" && localize_choice != "nearest") {
    throwExpected(kWhere, "localize_choice", "similarity or nearest", "'" + localize_choice + "'");
  }
  requireAtLeast(kWhere, "optimize_every_nodes", optimize_every_nodes, 0);
  requireNonNegative(kWhere, "escape_distance_m", escape_distance_m);
  if (!(max_escape_distance_m >= escape_distance_m)) {
    throwExpected(kWhere, "max_escape_distance_m",
                  "at least escape_distance_m (" + formatNumber(escape_distance_m) + ")", formatNumber(max_escape_distance_m));
  }
  if (!(std::abs(escape_turn_rad) <= kPi)) {
    throwExpected(kWhere, "escape_turn", "an angle in [-180, 180] degrees", formatNumber(radToDeg(escape_turn_rad)));
  }
  requireAtLeast(kWhere, "escape_retry_turns", escape_retry_turns, 0);
  requireNonNegative(kWhere, "max_record_proximity", max_record_proximity);
  requireNonNegative(kWhere, "odometry_return_m", odometry_return_m);
  requireNonNegative(kWhere, "straight_on_after_blocked_turn_m", straight_on_after_blocked_turn_m);
  requireNonNegative(kWhere, "homing_position_stddev_m", homing_position_stddev_m);
  if (!(max_recalibration_turn_rad >= 0.0 && max_recalibration_turn_rad <= kPi)) {
    throwExpected(kWhere, "max_recalibration_turn", "an angle in [0, 180] degrees (0 = off)",
                  formatNumber(radToDeg(max_recalibration_turn_rad)));
  }
  requireNonNegative(kWhere, "recalibration_gate_sigma", recalibration_gate_sigma);
  requireNonNegative(kWhere, "max_weak_success_offset_m", max_weak_success_offset_m);
  if (!(max_extension_heading_stddev_rad >= 0.0 && max_extension_heading_stddev_rad <= kPi)) {
    throwExpected(kWhere, "max_extension_heading_stddev", "an angle in [0, 180] degrees (0 = off)",
                  formatNumber(radToDeg(max_extension_heading_stddev_rad)));
  }
  if (optimize_method != "se2" && optimize_method != "triplet-batch") {
    throwExpected(kWhere, "optimize_method", "se2 or triplet-batch", "'" + optimize_method + "'");
  }
  requireAtLeast(kWhere, "focus_hops", focus_hops, 1);
  requireUnit("weak_success_similarity", weak_success_similarity);
  requireUnit("p_close_loop", p_close_loop);
  requireUnit("p_extend", p_extend);
  requireUnit("p_verify", p_verify);
  requireUnit("p_refine", p_refine);
  const double sum = p_close_loop + p_extend + p_verify + p_refine;
  if (std::abs(sum - 1.0) > 1e-6) {
    throwExpected(kWhere, "p_close_loop + p_extend + p_verify + p_refine", "a sum of 1", formatNumber(sum));
  }
  requirePositive(kWhere, "loop_distance_m", loop_distance_m);
  requireNonNegative(kWhere, "heading_offset_variance_rad2", heading_offset_variance_rad2);
  if (recalibration != "reset" && recalibration != "fused") {
    throwExpected(kWhere, "recalibration", "reset or fused", "'" + recalibration + "'");
  }
  relative_integrator.validate();
  requireAtLeast(kWhere, "max_nodes", max_nodes, 0);
  requireNonNegative(kWhere, "max_time_s", max_time_s);
}

ExplorationOptions parseExplorationOptions(const YamlReader& r) {
  ExplorationOptions o;
  o.min_node_distance_m = r.optionalDouble("min_node_distance_m", o.min_node_distance_m);
  o.max_node_distance_m = r.optionalDouble("max_node_distance_m", o.max_node_distance_m);
  o.dissimilarity_threshold = r.optionalDouble("dissimilarity_threshold", o.dissimilarity_threshold);
  o.turn_after_node_rad = degToRad(r.optionalDouble("turn_after_node_deg", radToDeg(o.turn_after_node_rad)));
  o.extendable_angle_rad = degToRad(r.optionalDouble("extendable_angle_deg", radToDeg(o.extendable_angle_rad)));
  o.min_leg_gap_rad = degToRad(r.optionalDouble("min_leg_gap_deg", radToDeg(o.min_leg_gap_rad)));
  o.max_extensions_per_node = r.optionalInt("max_extensions_per_node", o.max_extensions_per_node);
  o.max_failed_extensions = r.optionalInt("max_failed_extensions", o.max_failed_extensions);
  o.max_bypass_steps = r.optionalInt("max_bypass_steps", o.max_bypass_steps);
  o.bypass_step_m = r.optionalDouble("bypass_step_m", o.bypass_step_m);
  o.recognition_similarity = r.optionalDouble("recognition_similarity", o.recognition_similarity);
  o.recognition_margin = r.optionalDouble("recognition_margin", o.recognition_margin);
  o.min_recognition_distance_m = r.optionalDouble("min_recognition_distance_m", o.min_recognition_distance_m);
  o.focus_mahalanobis2 = r.optionalDouble("focus_mahalanobis2", o.focus_mahalanobis2);
  o.focus_base_radius_m = r.optionalDouble("focus_base_radius_m", o.focus_base_radius_m);
  o.localize_similarity = r.optionalDouble("localize_similarity", o.localize_similarity);
  o.max_localize_attempts = r.optionalInt("max_localize_attempts", o.max_localize_attempts);
  o.max_lost_nodes = r.optionalInt("max_lost_nodes", o.max_lost_nodes);
  o.max_clearance_moves = r.optionalInt("max_clearance_moves", o.max_clearance_moves);
  o.localize_choice = r.optionalString("localize_choice", o.localize_choice);
  o.optimize_every_nodes = r.optionalInt("optimize_every_nodes", o.optimize_every_nodes);
  o.optimize_method = r.optionalString("optimize_method", o.optimize_method);
  o.escape_distance_m = r.optionalDouble("escape_distance_m", o.escape_distance_m);
  o.escape_turn_rad = degToRad(r.optionalDouble("escape_turn_deg", radToDeg(o.escape_turn_rad)));
  o.max_escape_distance_m = r.optionalDouble("max_escape_distance_m", o.max_escape_distance_m);
  o.escape_retry_turns = r.optionalInt("escape_retry_turns", o.escape_retry_turns);
  o.max_record_proximity = r.optionalDouble("max_record_proximity", o.max_record_proximity);
  o.odometry_return_m = r.optionalDouble("odometry_return_m", o.odometry_return_m);
  o.straight_on_after_blocked_turn_m =
      r.optionalDouble("straight_on_after_blocked_turn_m", o.straight_on_after_blocked_turn_m);
  o.max_recalibration_turn_rad =
      degToRad(r.optionalDouble("max_recalibration_turn_deg", radToDeg(o.max_recalibration_turn_rad)));
  o.recalibration_gate_sigma = r.optionalDouble("recalibration_gate_sigma", o.recalibration_gate_sigma);
  o.weak_success_similarity = r.optionalDouble("weak_success_similarity", o.weak_success_similarity);
  o.max_weak_success_offset_m = r.optionalDouble("max_weak_success_offset_m", o.max_weak_success_offset_m);
  o.max_extension_heading_stddev_rad = degToRad(
      r.optionalDouble("max_extension_heading_stddev_deg", radToDeg(o.max_extension_heading_stddev_rad)));
  o.retry_failed_edges = r.optionalBool("retry_failed_edges", o.retry_failed_edges);
  o.focus_hops = r.optionalInt("focus_hops", o.focus_hops);
  o.p_close_loop = r.optionalDouble("p_close_loop", o.p_close_loop);
  o.p_extend = r.optionalDouble("p_extend", o.p_extend);
  o.p_verify = r.optionalDouble("p_verify", o.p_verify);
  o.p_refine = r.optionalDouble("p_refine", o.p_refine);
  o.loop_distance_m = r.optionalDouble("loop_distance_m", o.loop_distance_m);
  o.refine_angle_rad = degToRad(r.optionalDouble("refine_angle_deg", radToDeg(o.refine_angle_rad)));
  if (r.has("heading_offset_stddev_deg")) {
    const double s = degToRad(r.nonNegativeDouble("heading_offset_stddev_deg", 0.0));
    o.heading_offset_variance_rad2 = s * s;
  }
  o.homing_position_stddev_m = r.optionalDouble("homing_position_stddev_m", o.homing_position_stddev_m);
  o.recalibration = r.optionalString("recalibration", o.recalibration);
  o.max_nodes = r.optionalInt("max_nodes", o.max_nodes);
  o.max_time_s = r.optionalDouble("max_time_s", o.max_time_s);
  r.finish();
  try {
    o.validate();
  } catch (const InvalidArgument& e) {
    throw ConfigError(r.source() + ": " + e.what());
  }
  return o;
}

}  // namespace vgn
