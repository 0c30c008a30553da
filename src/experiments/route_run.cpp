#include "view_graph_nav/experiments/route_run.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <limits>
#include <queue>

#include "view_graph_nav/core/errors.h"
#include "view_graph_nav/core/random.h"
#include "view_graph_nav/core/validation.h"
#include "view_graph_nav/core/yaml_params.h"
#include "view_graph_nav/experiments/in_process_rig.h"

namespace vgn {

void RouteRunOptions::validate() const {
  run.validate();
  routes.validate();
  requireAtLeast("RouteRunOptions", "targets", targets, 1);
  requirePositive("RouteRunOptions", "max_route_time_s", max_route_time_s);
}

RouteRunOptions loadRouteRunOptions(const std::string& config_dir) {
  RouteRunOptions o;
  o.run = loadExplorationRunOptions(config_dir);
  const std::string explorer_file = config_dir + "/explorer.yaml";
  const YamlReader top(loadYamlFile(explorer_file), explorer_file);
  if (top.hasChild("routes")) o.routes = parseRoutePlannerOptions(top.child("routes"));
  return o;
}

NodeId centreNode(const std::vector<Pose2>& node_truth) {
  NodeId best = -1;
  double best_d = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < node_truth.size(); ++i) {
    const double d = node_truth[i].position().norm();
    if (d < best_d) {
      best_d = d;
      best = static_cast<NodeId>(i);
    }
  }
  return best;
}

double shortestFreePath(const Arena& a, const Eigen::Vector2d& from, const Eigen::Vector2d& to, double radius_m,
                        double cell_m) {
  const int nx = std::max(1, static_cast<int>(std::floor(a.width_m / cell_m)));
  const int ny = std::max(1, static_cast<int>(std::floor(a.height_m / cell_m)));
  auto centre = [&](int ix, int iy) {
    return Eigen::Vector2d(-a.width_m / 2 + (ix + 0.5) * cell_m, -a.height_m / 2 + (iy + 0.5) * cell_m);
  };
  auto index = [&](const Eigen::Vector2d& p) {
    const int ix = std::clamp(static_cast<int>(std::floor((p.x() + a.width_m / 2) / cell_m)), 0, nx - 1);
    const int iy = std::clamp(static_cast<int>(std::floor((p.y() + a.height_m / 2) / cell_m)), 0, ny - 1);
    return iy * nx + ix;
  };
  std::vector<char> free(static_cast<std::size_t>(nx * ny), 0);
  for (int iy = 0; iy < ny; ++iy) {
    for (int ix = 0; ix < nx; ++ix) free[static_cast<std::size_t>(iy * nx + ix)] = a.discIsFree(centre(ix, iy), radius_m);
  }
  if (!a.discIsFree(from, radius_m) || !a.discIsFree(to, radius_m)) return 0.0;
  // The nearest free cell to each end (the end itself is free, its cell centre may not be).
  auto nearestFree = [&](const Eigen::Vector2d& p) {
    const int i0 = index(p);
    if (free[static_cast<std::size_t>(i0)]) return i0;
    int best = -1;
    double best_d = std::numeric_limits<double>::infinity();
    for (int dy = -3; dy <= 3; ++dy) {
      for (int dx = -3; dx <= 3; ++dx) {
        const int ix = i0 % nx + dx, iy = i0 / nx + dy;
        if (ix < 0 || iy < 0 || ix >= nx || iy >= ny || !free[static_cast<std::size_t>(iy * nx + ix)]) continue;
        const double d = (centre(ix, iy) - p).norm();
        if (d < best_d) {
          best_d = d;
          best = iy * nx + ix;
        }
      }
    }
    return best;
  };
  const int s = nearestFree(from), g = nearestFree(to);
  if (s < 0 || g < 0) return 0.0;
  std::vector<double> dist(free.size(), std::numeric_limits<double>::infinity());
  std::vector<int> previous(free.size(), -1);
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> queue;
  dist[static_cast<std::size_t>(s)] = 0.0;
  queue.push({0.0, s});
  while (!queue.empty()) {
    const auto [d, u] = queue.top();
    queue.pop();
    if (d > dist[static_cast<std::size_t>(u)]) continue;
    if (u == g) break;
    for (int dy = -1; dy <= 1; ++dy) {
      for (int dx = -1; dx <= 1; ++dx) {
        const int ix = u % nx + dx, iy = u / nx + dy;
        if ((dx == 0 && dy == 0) || ix < 0 || iy < 0 || ix >= nx || iy >= ny) continue;
        const int v = iy * nx + ix;
        if (!free[static_cast<std::size_t>(v)]) continue;
        const double nd = d + cell_m * std::hypot(dx, dy);
        if (nd < dist[static_cast<std::size_t>(v)]) {
          dist[static_cast<std::size_t>(v)] = nd;
          previous[static_cast<std::size_t>(v)] = u;
          queue.push({nd, v});
        }
      }
    }
  }
  if (!std::isfinite(dist[static_cast<std::size_t>(g)])) return 0.0;
  std::vector<Eigen::Vector2d> path{to};
  for (int u = g; u >= 0; u = previous[static_cast<std::size_t>(u)]) path.push_back(centre(u % nx, u / nx));
  path.push_back(from);
  std::reverse(path.begin(), path.end());
  // Line-of-sight shortening: from each kept point, the farthest point of the path reachable straight.
  auto visible = [&](const Eigen::Vector2d& p, const Eigen::Vector2d& q) {
    const int steps = std::max(1, static_cast<int>(std::ceil((q - p).norm() / (0.25 * cell_m))));
    for (int k = 1; k < steps; ++k) {
      if (!a.discIsFree(p + (q - p) * (static_cast<double>(k) / steps), radius_m)) return false;
    }
    return true;
  };
  double length = 0.0;
  std::size_t i = 0;
  while (i + 1 < path.size()) {
    std::size_t j = i + 1;
    for (std::size_t k = path.size() - 1; k > i + 1; --k) {
      if (visible(path[i], path[k])) {
        j = k;
        break;
      }
    }
    length += (path[j] - path[i]).norm();
    i = j;
  }
  return length;
}

RoutesRecord runRoutes(const Arena& arena, const RobotDescription& robot, const ViewGraph& graph,
                       const std::vector<Pose2>& node_truth, const RouteRunOptions& options, std::uint64_t seed) {
  options.validate();
  if (graph.nodeCount() < 2) throw InvalidArgument("runRoutes: the graph needs at least two nodes");
  if (static_cast<int>(node_truth.size()) != graph.nodeCount()) {
    throw InvalidArgument("runRoutes: node_truth has " + std::to_string(node_truth.size()) + " poses for " +
                          std::to_string(graph.nodeCount()) + " nodes");
  }
  const auto wall_start = std::chrono::steady_clock::now();
  Random rng(seed);
  InProcessRig rig(arena, robot, options.run, &rng);
  rig.mapper.setGraph(graph);
  RouteFollower follower(options.routes, &rig.client);

  RoutesRecord record;
  record.arena = arena;
  record.seed = seed;
  record.graph = graph;
  record.node_truth = node_truth;
  record.start = centreNode(node_truth);
  record.robot_radius_m = robot.drive.body_radius_m;
  record.route_graph = buildRouteGraph(graph, record.start, -1, options.routes);
  std::vector<NodeId> targets;
  for (int k = 0; k < options.targets; ++k) {
    NodeId t = rng.uniformInt(0, graph.nodeCount() - 2);
    if (t >= record.start) ++t;  // any node but the start
    targets.push_back(t);
  }
  for (const NodeId target : targets) {
    RouteRecord route;
    route.start = record.start;
    route.target = target;
    std::string why;
    if (!rig.sim.setPose(node_truth[static_cast<std::size_t>(record.start)], &why)) {
      throw InvalidArgument("runRoutes: the start node's true pose is not free: " + why);
    }
    rig.sim.setCommand(0.0, 0.0);
    // The robot stands at the start node with its recording heading (υ = 0): recalibrate there.
    rig.mapper.recalibrate(record.start, rig.odometry.pose(), 0.0);
    const double t0 = rig.sim.time_s();
    follower.start(t0, {target, std::nullopt}, record.start, rig.odometry.pose());
    ExecutorHooks hooks;
    hooks.sample = [&](double) { route.trajectory.push_back(rig.sim.pose().position()); };
    hooks.event = [&](double t, const std::string& what, const ExplorationRequest& request, const std::string& detail) {
      std::string d = detail;
      std::replace(d.begin(), d.end(), ',', ';');
      route.events.push_back(formatNumber(t - t0) + "," + what + "," + std::to_string(request.node) + "," + d);
    };
    hooks.sample(t0);
    const long max_steps = rig.sim.steps() + std::lround(options.max_route_time_s / rig.sim_options.step_s);
    const bool done = executeRequests(rig, follower, max_steps, hooks, &route.driven_m);
    hooks.sample(rig.sim.time_s());
    route.status = follower.status();
    if (!done) {
      route.status.finished = true;
      route.status.success = false;
      route.status.end_reason = "time_limit";
    }
    route.sim_time_s = rig.sim.time_s() - t0;
    const Eigen::Vector2d goal = node_truth[static_cast<std::size_t>(target)].position();
    route.final_distance_m = (rig.sim.pose().position() - goal).norm();
    route.shortest_m = shortestFreePath(arena, node_truth[static_cast<std::size_t>(record.start)].position(), goal,
                                        record.robot_radius_m);
    record.routes.push_back(std::move(route));
  }
  record.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  return record;
}

}  // namespace vgn
