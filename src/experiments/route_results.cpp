// Evaluation and result folder of a route run (summary.yaml, routes.csv, Figs 10b, 10c and 11).
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <set>
#include <sstream>

#include <opencv2/imgproc.hpp>
#include <yaml-cpp/yaml.h>

#include "view_graph_nav/core/atomic_file.h"
#include "view_graph_nav/core/errors.h"
#include "view_graph_nav/core/validation.h"
#include "view_graph_nav/experiments/figures.h"
#include "view_graph_nav/experiments/route_run.h"

namespace vgn {

namespace {

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

double maxOf(const std::vector<double>& v) { return v.empty() ? 0.0 : *std::max_element(v.begin(), v.end()); }

double pathRatio(const RouteRecord& r) { return r.shortest_m > 0.0 ? r.driven_m / r.shortest_m : 0.0; }

std::string joined(const std::vector<NodeId>& nodes, const char* separator) {
  std::string out;
  for (std::size_t i = 0; i < nodes.size(); ++i) out += (i ? separator : "") + std::to_string(nodes[i]);
  return out;
}

Eigen::Vector2d truthOf(const RoutesRecord& r, NodeId n) { return r.node_truth[static_cast<std::size_t>(n)].position(); }

std::vector<Eigen::Vector2d> truthOf(const RoutesRecord& r, const std::vector<NodeId>& nodes) {
  std::vector<Eigen::Vector2d> out;
  for (NodeId n : nodes) out.push_back(truthOf(r, n));
  return out;
}

// The links of the route graph as two-point polylines (nodes at their true positions).
void addLinks(const RoutesRecord& r, bool shortcuts, const cv::Scalar& color, const std::string& label,
              std::vector<FigurePolyline>* lines) {
  bool first = true;
  for (const RouteLink& l : r.route_graph.links) {
    if (l.shortcut != shortcuts) continue;
    lines->push_back({{truthOf(r, l.a), truthOf(r, l.b)}, color, first ? label : "", 1});
    first = false;
  }
}

cv::Mat routeDetail(const RoutesRecord& r, std::size_t index, const std::string& title) {
  const RouteRecord& route = r.routes[index];
  std::vector<FigurePolyline> lines{{route.trajectory, cv::Scalar(0, 0, 0), "driven trajectory (true)", 1}};
  std::vector<FigureMarkers> markers;
  markers.push_back({truthOf(r, route.status.planned_route), cv::Scalar(220, 90, 0), "planned route", 5});
  std::vector<NodeId> replanned;
  for (const auto& p : route.status.replanned_routes) replanned.insert(replanned.end(), p.begin() + 1, p.end());
  markers.push_back({truthOf(r, replanned), cv::Scalar(0, 170, 0), "replanned route", 4});
  markers.push_back({{truthOf(r, route.target)}, cv::Scalar(0, 0, 220), "target node", 6});
  return drawArenaFigure(r.arena, lines, markers, title, 150.0);
}

}  // namespace

RoutesSummary summarizeRoutes(const RoutesRecord& r) {
  RoutesSummary s;
  s.routes = static_cast<int>(r.routes.size());
  std::vector<double> distance_cm, ratio;
  for (const RouteRecord& route : r.routes) {
    s.replans += route.status.replans;
    s.failed_legs += route.status.failed_legs;
    s.avoidance_legs += route.status.avoidance_legs;
    if (!route.status.success) continue;
    ++s.successes;
    distance_cm.push_back(100.0 * route.final_distance_m);
    if (route.shortest_m > 0.0) ratio.push_back(pathRatio(route));
  }
  s.success_rate = s.routes > 0 ? static_cast<double>(s.successes) / s.routes : 0.0;
  s.final_distance_median_cm = median(distance_cm);
  s.final_distance_max_cm = maxOf(distance_cm);
  s.path_length_ratio_median = median(ratio);
  s.path_length_ratio_max = maxOf(ratio);
  s.skeleton_nodes = static_cast<int>(r.route_graph.skeleton.size());
  for (const RouteLink& l : r.route_graph.links) s.shortcuts += l.shortcut ? 1 : 0;
  s.wall_time_s = r.wall_time_s;
  return s;
}

void writeRouteResults(const RoutesRecord& r, const RoutesSummary& s, const std::string& folder) {
  std::error_code ec;
  std::filesystem::create_directories(folder, ec);
  if (ec) throw IoError(folder + ": cannot create the folder: " + ec.message());

  YAML::Emitter y;
  y << YAML::BeginMap;
  y << YAML::Key << "experiment" << YAML::Value << "route following with shortcuts (paper 5.2, Figs 10b-c, 11)";
  y << YAML::Key << "arena" << YAML::Value << r.arena.name;
  y << YAML::Key << "seed" << YAML::Value << r.seed;
  y << YAML::Key << "nodes" << YAML::Value << r.graph.nodeCount();
  y << YAML::Key << "start_node" << YAML::Value << r.start;
  y << YAML::Key << "skeleton_nodes" << YAML::Value << s.skeleton_nodes;
  y << YAML::Key << "route_graph_nodes" << YAML::Value << static_cast<int>(r.route_graph.nodes.size());
  y << YAML::Key << "shortcuts" << YAML::Value << s.shortcuts;
  y << YAML::Key << "routes" << YAML::Value << s.routes;
  y << YAML::Key << "successes" << YAML::Value << s.successes;
  y << YAML::Key << "success_rate" << YAML::Value << s.success_rate;
  y << YAML::Key << "final_distance_median_cm" << YAML::Value << s.final_distance_median_cm;
  y << YAML::Key << "final_distance_max_cm" << YAML::Value << s.final_distance_max_cm;
  y << YAML::Key << "path_length_ratio_median" << YAML::Value << s.path_length_ratio_median;
  y << YAML::Key << "path_length_ratio_max" << YAML::Value << s.path_length_ratio_max;
  y << YAML::Key << "replans" << YAML::Value << s.replans;
  y << YAML::Key << "failed_legs" << YAML::Value << s.failed_legs;
  y << YAML::Key << "avoidance_legs" << YAML::Value << s.avoidance_legs;
  y << YAML::Key << "wall_time_s" << YAML::Value << s.wall_time_s;
  y << YAML::EndMap;
  writeFileAtomically(folder + "/summary.yaml", std::string(y.c_str()) + "\n");

  std::ostringstream csv;
  csv << "route,start,target,success,end_reason,legs,replans,failed_legs,avoidance_legs,final_distance_cm,driven_m,"
         "shortest_m,path_length_ratio,sim_time_s,planned_route,replanned_routes\n";
  for (std::size_t i = 0; i < r.routes.size(); ++i) {
    const RouteRecord& route = r.routes[i];
    std::string replanned;
    for (const auto& p : route.status.replanned_routes) replanned += (replanned.empty() ? "" : "|") + joined(p, " ");
    std::string reason = route.status.end_reason;
    std::replace(reason.begin(), reason.end(), ',', ';');
    csv << i << ',' << route.start << ',' << route.target << ',' << (route.status.success ? 1 : 0) << ',' << reason << ','
        << route.status.legs << ',' << route.status.replans << ',' << route.status.failed_legs << ','
        << route.status.avoidance_legs << ',' << formatNumber(100.0 * route.final_distance_m) << ','
        << formatNumber(route.driven_m) << ',' << formatNumber(route.shortest_m) << ','
        << formatNumber(pathRatio(route)) << ',' << formatNumber(route.sim_time_s) << ','
        << joined(route.status.planned_route, " ") << ',' << replanned << '\n';
  }
  writeFileAtomically(folder + "/routes.csv", csv.str());
  std::string events = "route,t_s,event,node,detail\n";
  for (std::size_t i = 0; i < r.routes.size(); ++i) {
    for (const std::string& e : r.routes[i].events) events += std::to_string(i) + "," + e + "\n";
  }
  writeFileAtomically(folder + "/events.csv", events);

  // Fig. 10b: the skeleton graph (nodes at their true positions).
  std::vector<Eigen::Vector2d> all, skeleton;
  for (std::size_t i = 0; i < r.node_truth.size(); ++i) all.push_back(r.node_truth[i].position());
  for (NodeId n : r.route_graph.skeleton) skeleton.push_back(truthOf(r, n));
  std::vector<FigurePolyline> skeleton_lines;
  addLinks(r, false, cv::Scalar(60, 60, 200), "learned edges (skeleton)", &skeleton_lines);
  writePng(folder + "/fig10b.png",
           drawArenaFigure(r.arena, skeleton_lines,
                           {{all, cv::Scalar(170, 170, 170), "other nodes", 2},
                            {skeleton, cv::Scalar(0, 0, 200), "skeleton nodes", 4}},
                           "Fig. 10b: skeleton graph", 150.0));

  // Fig. 10c: the learned edges, the shortcuts the routes planned (all of them would hide the arena),
  // and all routes driven.
  std::vector<FigurePolyline> lines = skeleton_lines;
  std::set<NodePair> learned, planned;
  for (const ViewEdge& e : r.graph.edges()) learned.insert(nodePair(e.a, e.b));
  for (const RouteRecord& route : r.routes) {
    std::vector<std::vector<NodeId>> plans = route.status.replanned_routes;
    plans.push_back(route.status.planned_route);
    for (const auto& p : plans) {
      for (std::size_t i = 0; i + 1 < p.size(); ++i) {
        if (learned.count(nodePair(p[i], p[i + 1])) == 0) planned.insert(nodePair(p[i], p[i + 1]));
      }
    }
  }
  for (const NodePair& l : planned) {
    lines.push_back({{truthOf(r, l.first), truthOf(r, l.second)}, cv::Scalar(220, 140, 0),
                     l == *planned.begin() ? "planned shortcuts" : "", 1});
  }
  std::vector<Eigen::Vector2d> targets;
  for (std::size_t i = 0; i < r.routes.size(); ++i) {
    const RouteRecord& route = r.routes[i];
    lines.push_back({route.trajectory, route.status.success ? cv::Scalar(0, 0, 0) : cv::Scalar(0, 0, 255),
                     i == 0 ? "routes (red: failed)" : "", 1});
    targets.push_back(truthOf(r, route.target));
  }
  writePng(folder + "/fig10c.png",
           drawArenaFigure(r.arena, lines,
                           {{skeleton, cv::Scalar(0, 0, 200), "skeleton nodes", 3},
                            {targets, cv::Scalar(0, 160, 0), "targets", 5},
                            {{truthOf(r, r.start)}, cv::Scalar(200, 0, 200), "start (centre node)", 7}},
                           "Fig. 10c: route following with shortcuts", 150.0));

  // Fig. 11: two routes in detail — the arrived one with the most replans (any, if none arrived after a
  // replan) and the longest one without.
  if (r.routes.empty()) return;
  std::size_t replanned = 0, plain = 0;
  auto score = [&](std::size_t i) { return r.routes[i].status.replans + (r.routes[i].status.success ? 1000 : 0); };
  for (std::size_t i = 0; i < r.routes.size(); ++i) {
    if (r.routes[i].status.replans > 0 && score(i) > score(replanned)) replanned = i;
  }
  for (std::size_t i = 0; i < r.routes.size(); ++i) {
    const bool better = r.routes[i].status.replans == 0 &&
                        (r.routes[plain].status.replans > 0 || r.routes[i].driven_m > r.routes[plain].driven_m);
    if (better && i != replanned) plain = i;
  }
  cv::Mat fig11;
  cv::hconcat(routeDetail(r, plain, "Fig. 11a: route " + std::to_string(plain) + " (course correction)"),
              routeDetail(r, replanned, "Fig. 11b: route " + std::to_string(replanned) + " (" +
                                            std::to_string(r.routes[replanned].status.replans) + " replans)"),
              fig11);
  writePng(folder + "/fig11.png", fig11);
}

}  // namespace vgn
