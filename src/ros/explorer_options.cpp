#include "view_graph_nav/ros/explorer_options.h"

#include "view_graph_nav/core/yaml_params.h"
#include "view_graph_nav/ros/node_keys.h"

namespace vgn {

ExplorerNodeOptions parseExplorerNodeOptions(const YAML::Node& node, const std::string& source) {
  const YamlReader r(node, source);
  markNodeKeys(r);
  ExplorerNodeOptions o;
  if (r.has("planner")) o.planner = parseExplorationOptions(r.child("planner"));
  if (r.has("routes")) o.routes = parseRoutePlannerOptions(r.child("routes"));
  if (r.has("motion_model")) parseMotionModelSection(r.child("motion_model"), &o.planner.relative_integrator);
  o.seed = r.seed("seed", o.seed);
  o.robot_file = r.optionalString("robot_file", o.robot_file);
  o.settle_s = r.nonNegativeDouble("settle_s", o.settle_s);
  o.move_timeout_s = r.positiveDouble("move_timeout_s", o.move_timeout_s);
  o.home_timeout_s = r.positiveDouble("home_timeout_s", o.home_timeout_s);
  o.snapshot_timeout_s = r.positiveDouble("snapshot_timeout_s", o.snapshot_timeout_s);
  o.service_wait_s = r.positiveDouble("service_wait_s", o.service_wait_s);
  o.state_rate_hz = r.positiveDouble("state_rate_hz", o.state_rate_hz);
  o.coverage_radius_m = r.positiveDouble("coverage_radius_m", o.coverage_radius_m);
  o.coverage_cell_m = r.positiveDouble("coverage_cell_m", o.coverage_cell_m);
  o.navigate_timeout_s = r.positiveDouble("navigate_timeout_s", o.navigate_timeout_s);
  o.map_frame = r.optionalString("map_frame", o.map_frame);
  o.add_node_service = r.optionalString("add_node_service", o.add_node_service);
  o.add_relation_service = r.optionalString("add_relation_service", o.add_relation_service);
  o.mark_edge_service = r.optionalString("mark_edge_service", o.mark_edge_service);
  o.get_graph_service = r.optionalString("get_graph_service", o.get_graph_service);
  o.localize_service = r.optionalString("localize_service", o.localize_service);
  o.recalibrate_service = r.optionalString("recalibrate_service", o.recalibrate_service);
  o.optimize_service = r.optionalString("optimize_service", o.optimize_service);
  r.finish();
  if (o.coverage_cell_m > o.coverage_radius_m) {
    r.fail("coverage_cell_m", "at most coverage_radius_m (" + std::to_string(o.coverage_radius_m) + ")",
           std::to_string(o.coverage_cell_m));
  }
  rethrowAsConfigError(source + ": planner", [&] { o.planner.validate(); });
  return o;
}

}  // namespace vgn
