// vgn: the in-process command-line tool. The same core code as the nodes, without ROS, for checks,
// experiments and reproducible runs (same seed, same numbers).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <opencv2/core.hpp>

#include "view_graph_nav/core/atomic_file.h"
#include "view_graph_nav/core/errors.h"
#include "view_graph_nav/core/random.h"
#include "view_graph_nav/core/validation.h"
#include "view_graph_nav/core/yaml_params.h"
#include "view_graph_nav/experiments/catchment.h"
#include "view_graph_nav/experiments/exploration_run.h"
#include "view_graph_nav/experiments/figures.h"
#include "view_graph_nav/experiments/metrics.h"
#include "view_graph_nav/experiments/route_run.h"
#include "view_graph_nav/experiments/trajectory_io.h"
#include "view_graph_nav/experiments/trajectory_reconstruction.h"
#include "view_graph_nav/graph/embedding.h"
#include "view_graph_nav/graph/embedding_init.h"
#include "view_graph_nav/graph/relaxation.h"
#include "view_graph_nav/graph/solve_outcome.h"
#include "view_graph_nav/graph/pose_graph.h"
#include "view_graph_nav/graph/view_graph_io.h"
#include "view_graph_nav/motion/combined_homing.h"
#include "view_graph_nav/motion/path_integrator.h"
#include "view_graph_nav/robot/robot_description.h"
#include "view_graph_nav/sim/arena.h"
#include "view_graph_nav/sim/panorama_renderer.h"

namespace {

// The package's config folder beside this executable: <prefix>/lib/view_graph_nav/vgn →
// <prefix>/share/view_graph_nav/config (the install space; the devel space links it to the source's
// config/). Overridden by --config.
std::string defaultConfigDir() {
  std::error_code error;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", error);
  if (error) return "config";
  return (exe.parent_path().parent_path().parent_path() / "share" / "view_graph_nav" / "config").string();
}

int checkArena(const std::string& path, double robot_radius) {
  const vgn::Arena arena = vgn::loadArena(path, robot_radius);
  std::printf("%s: ok: arena '%s', %.2f x %.2f m, %zu obstacles, start (%.3f, %.3f, %.1f deg)\n", path.c_str(),
              arena.name.c_str(), arena.width_m, arena.height_m, arena.obstacles.size(), arena.start.x, arena.start.y,
              vgn::radToDeg(arena.start.theta));
  return 0;
}

int generateArena(vgn::ArenaGeneratorOptions options, std::uint64_t seed, const std::string& out) {
  const vgn::Arena arena = vgn::generateArena(options, seed);
  vgn::saveArena(arena, out);
  std::printf("%s: wrote arena '%s' with %zu obstacles (seed %lu)\n", out.c_str(), arena.name.c_str(),
              arena.obstacles.size(), static_cast<unsigned long>(seed));
  return 0;
}

int render(const std::string& arena_file, const std::string& robot_file, const std::vector<double>& pose,
           std::uint64_t seed, bool noise, const std::string& out_folder) {
  const vgn::Arena arena = vgn::loadArena(arena_file);
  const vgn::RobotDescription robot = vgn::loadRobotDescription(robot_file);
  const vgn::PanoramaRenderer renderer(arena, robot.camera);
  vgn::Pose2 p = arena.start;
  if (pose.size() == 3) p = {pose[0], pose[1], vgn::degToRad(pose[2])};
  std::string why;
  if (!arena.discIsFree(p.position(), robot.drive.body_radius_m)) {
    throw vgn::InvalidArgument("--pose: the robot's disc at (" + std::to_string(p.x) + ", " + std::to_string(p.y) +
                               ") overlaps a wall or an obstacle");
  }
  vgn::Random rng(seed);
  const vgn::Snapshot snapshot = renderer.render(p, noise ? &rng : nullptr);
  vgn::makeDirectories(out_folder);
  std::string csv = "pixel,bearing_deg,intensity\n";
  char line[96];
  for (int i = 0; i < snapshot.size(); ++i) {
    std::snprintf(line, sizeof(line), "%d,%.3f,%.4f\n", i, vgn::radToDeg(renderer.pixelBearing(i)), snapshot[i]);
    csv += line;
  }
  vgn::writeFileAtomically(out_folder + "/snapshot.csv", csv);
  vgn::writePng(out_folder + "/snapshot.png", vgn::drawPanoramaStrip({snapshot}, 8, 40));
  vgn::FigureMarkers place{{p.position()}, cv::Scalar(0, 200, 255), "camera", 5};
  vgn::writePng(out_folder + "/arena.png", vgn::drawArenaFigure(arena, {}, {place}, arena.name));
  std::printf("%s: wrote snapshot.csv, snapshot.png, arena.png (pose %.3f %.3f %.1f deg)\n", out_folder.c_str(), p.x,
              p.y, vgn::radToDeg(p.theta));
  return 0;
}

// Relaxation as the only solver: sweeps of eq. 19 started at every node in turn, until a sweep moves
// the nodes by less than the threshold in total or `max_sweeps` is reached.
vgn::SolveReport relaxWholeGraph(vgn::ViewGraph* graph, int max_sweeps, const vgn::EmbeddingOptions& embedding) {
  vgn::SolveReport report;
  const auto start = std::chrono::steady_clock::now();
  vgn::RelaxationOptions options;
  options.embedding = embedding;
  options.max_node_updates = 50;
  for (int sweep = 0; sweep < max_sweeps; ++sweep) {
    double moved = 0.0;
    for (vgn::NodeId v = 0; v < graph->nodeCount(); ++v) moved += vgn::relaxLocally(graph, v, options).total_move_m;
    report.iterations = sweep + 1;
    if (moved < 1e-6 * std::max(1, graph->nodeCount())) {
      report.converged = true;
      break;
    }
  }
  report.time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  report.message = report.converged ? "relaxation converged" : "relaxation stopped at the sweep limit";
  return report;
}

bool isViewGraphFile(const std::string& path) {
  // The own format is YAML; its first key names it (comments may come before it).
  const std::string text = vgn::readFile(path);
  return text.find("format: view_graph_nav/view_graph") != std::string::npos &&
         text.find("EDGE_SE2") == std::string::npos && text.find("EDGE2") == std::string::npos;
}

int optimize(const std::string& in, const std::string& method, const std::string& out, const std::string& truth_file,
             int max_sweeps, const std::string& objective, const std::string& init) {
  const bool own_format = isViewGraphFile(in);
  vgn::PoseGraph2D pose_graph;
  vgn::ViewGraph graph;
  if (own_format) {
    graph = vgn::loadViewGraph(in);
  } else {
    pose_graph = vgn::readPoseGraph(in);
    // The extended objective's import adds two-hop triplets; --objective paper keeps the paper's triplets.
    graph = vgn::viewGraphFromPoseGraph(pose_graph, objective == "paper" ? vgn::PoseGraphImportOptions{}
                                                                         : vgn::poseGraphImportOptions());
    const std::vector<long long>& loose = pose_graph.unconstrained_ids;
    if (!loose.empty()) {
      std::string ids;
      for (std::size_t i = 0; i < loose.size() && i < 20; ++i) ids += (i ? ", " : "") + std::to_string(loose[i]);
      std::fprintf(stderr, "warning: %s: %zu unconstrained vertices (in no edge; they stay where the file puts "
                   "them): %s%s\n", in.c_str(), loose.size(), ids.c_str(), loose.size() > 20 ? ", ..." : "");
    }
  }
  if (graph.nodeCount() == 0) throw vgn::ConfigError(in + ": the graph has no nodes: nothing to optimise");
  // The χ² the SE(2) baseline minimises (twice its final Ceres cost): g2o's error convention, also for
  // TORO files, whose information entries are reordered on reading as g2o's own converter does.
  auto chi2 = [&](const vgn::ViewGraph& g) {
    if (own_format) return vgn::g2oChi2(vgn::posesOf(g));
    vgn::PoseGraph2D p = pose_graph;
    p.poses = vgn::nodePoses(g);
    return vgn::baselineChi2(p, p.poses);
  };
  const char* convention = "g2o";
  // Pose graphs get the extended objective (leg-length terms, measurement variance floor, heading-first
  // start) unless --objective paper; own view graphs the paper's form unless --objective extended.
  const bool extended = objective == "extended" || (objective == "auto" && !own_format);
  // Pose graphs: every method to the pose graphs' function tolerance (graph/embedding.h).
  const vgn::EmbeddingOptions base = own_format ? vgn::EmbeddingOptions{} : vgn::poseGraphSe2Options();
  vgn::EmbeddingOptions options = extended ? vgn::poseGraphEmbeddingOptions() : base;
  if (init == "headings") options.initialise_from_headings = true;
  if (init == "current") options.initialise_from_headings = false;
  // The SE(2) baseline starts from the file's guess unless --init headings.
  vgn::EmbeddingOptions se2_options = base;
  se2_options.initialise_from_headings = init == "headings";
  std::printf("%s: %d nodes, %zu pose relations, %zu triplets, %zu headings\n", in.c_str(), graph.nodeCount(),
              graph.poseRelations().size(), graph.triplets().size(), graph.headings().size());
  std::printf("initial  chi2 (%s convention) %.6g\n", convention, chi2(graph));
  vgn::SolveReport report;
  if (method == "se2") {
    report = vgn::solveSe2Batch(&graph, se2_options);
  } else if (method == "triplet-batch") {
    std::printf("objective %s\n", extended ? "extended (paper + leg lengths, two-hop triplets, measurement variance "
                                             "floor, heading-first start)"
                                             : "paper (eqs 10 + 18)");
    report = vgn::solveTripletBatch(&graph, options);
  } else if (method == "triplet-relax") {
    if (init == "headings") vgn::initialiseFromHeadings(&graph, options);  // the sweeps start from there
    options.leg_length_terms = false;  // the node sweep has no leg terms: print the objective it minimises
    report = relaxWholeGraph(&graph, max_sweeps, options);
  } else {
    throw vgn::InvalidArgument("--method: expected triplet-relax, triplet-batch or se2, got '" + method + "'");
  }
  std::printf("method   %s: %s\n", method.c_str(), report.message.c_str());
  const double final_chi2 = chi2(graph);
  std::printf("final    chi2 (%s convention) %.6g\n", convention, final_chi2);
  // A failed solve is a failure: non-zero exit, no output file (main prints the reason).
  vgn::requireSolveUsable(report, in + ": optimize " + method);
  if (!std::isfinite(final_chi2)) {
    throw vgn::SolveFailed(in + ": optimize " + method + ": final chi2 " + vgn::formatNumber(final_chi2) +
                           " is not finite");
  }
  std::printf("time     %.3f s, iterations %d\n", report.time_s, report.iterations);
  std::printf("objective: position Q_p %.6g, heading Q_r %.6g\n", vgn::positionObjective(graph, options),
              vgn::headingObjective(graph, options));
  if (!truth_file.empty()) {
    const vgn::PoseGraph2D truth = vgn::readPoseGraph(truth_file);
    if (static_cast<int>(truth.poses.size()) != graph.nodeCount()) {
      throw vgn::InvalidArgument("--ground-truth: " + truth_file + " has " + std::to_string(truth.poses.size()) +
                                 " poses, the graph " + std::to_string(graph.nodeCount()));
    }
    const vgn::PoseErrors e = vgn::poseErrors(vgn::nodePoses(graph), truth.poses, false);
    std::printf("ground truth (rigid alignment): position RMSE %.4f m (max %.4f m), heading RMSE %.4f rad\n",
                e.position_rmse_m, e.max_position_error_m, e.heading_rmse_rad);
  }
  if (!out.empty()) {
    if (own_format) {
      vgn::saveViewGraph(graph, out);
    } else {
      vgn::PoseGraph2D result = pose_graph;
      result.poses = vgn::nodePoses(graph);
      result.had_vertices = true;
      vgn::writePoseGraph(result, out);
    }
    std::printf("wrote %s\n", out.c_str());
  }
  return 0;
}

// The motion model of the odometry node's config (alpha1..alpha4, segment length and angle).
vgn::PathIntegratorOptions integratorFromConfig(const std::string& config_dir) {
  const std::string file = config_dir + "/odometry.yaml";
  vgn::PathIntegratorOptions integrator;
  vgn::parseMotionModelKeys(vgn::YamlReader(vgn::loadYamlFile(file), file), &integrator);
  return integrator;
}

// Homing trial options from the shipped node configs, so that in-process trials behave like the nodes.
vgn::HomingTrialOptions trialOptionsFromConfig(const std::string& config_dir) {
  const std::string file = config_dir + "/homing.yaml";
  YAML::Node homing = vgn::loadYamlFile(file);
  homing["motion_model"] = vgn::loadYamlFile(config_dir + "/odometry.yaml");
  const vgn::HomingControllerOptions h = vgn::parseHomingControllerOptions(vgn::YamlReader(homing, file));
  vgn::HomingTrialOptions trial;
  trial.homing = h.homing;
  trial.method = h.method;
  trial.warping = h.warping;
  trial.control_rate_hz = h.control_rate_hz;
  trial.odometry = integratorFromConfig(config_dir);
  return trial;
}

int catchment(const std::string& arena_file, const std::string& robot_file, const std::string& config_dir,
              const std::vector<double>& place, int places, std::uint64_t seed, double spacing, double radius,
              const std::string& out_folder) {
  const vgn::Arena arena = vgn::loadArena(arena_file);
  const vgn::RobotDescription robot = vgn::loadRobotDescription(robot_file);
  vgn::CatchmentOptions options;
  options.trial = trialOptionsFromConfig(config_dir);
  options.grid_spacing_m = spacing;
  options.grid_radius_m = radius;
  std::vector<vgn::Pose2> targets;
  if (place.size() == 3) {
    targets.push_back({place[0], place[1], vgn::degToRad(place[2])});
  } else {
    targets = vgn::randomFreePlaces(arena, places, 0.10, seed, robot.drive.body_radius_m);
  }
  vgn::makeDirectories(out_folder);
  std::vector<vgn::CatchmentResult> results;
  for (std::size_t i = 0; i < targets.size(); ++i) {
    options.place = targets[i];
    const vgn::CatchmentResult r = vgn::measureCatchment(arena, robot, options, seed + i);
    char folder[32];
    std::snprintf(folder, sizeof(folder), "/place_%02zu", i);
    vgn::writeCatchmentResults(r, out_folder + folder);
    std::printf("place %zu at (%.2f, %.2f): C %.0f cm^2, H in C %.2f, U radius %.1f cm, success %.2f, %.1f s\n", i,
                targets[i].x, targets[i].y, 1e4 * r.catchment_area_m2, r.share_of_h_in_c,
                100.0 * r.uncertainty_radius_m, r.success_rate, r.wall_time_s);
    std::fflush(stdout);
    results.push_back(r);
  }
  vgn::writeFileAtomically(out_folder + "/table.csv", vgn::catchmentTableCsv(results));
  const std::string table = vgn::catchmentTableMarkdown(results);
  vgn::writeFileAtomically(out_folder + "/table.md", table);
  std::printf("\n%s\nwrote %s/table.csv, table.md and place_*/\n", table.c_str(), out_folder.c_str());
  return 0;
}

// Autonomous exploration (§4, §5.2) in process with the shipped node configs (explorer.yaml, homing.yaml,
// odometry.yaml, graph_mapper.yaml): the result folder of writeExplorationResults.
int explore(const std::string& arena_file, const std::string& robot_file, const std::string& config_dir,
            std::uint64_t seed, int max_nodes, double max_time_s, const std::string& out_folder) {
  const vgn::Arena arena = vgn::loadArena(arena_file);
  const vgn::RobotDescription robot = vgn::loadRobotDescription(robot_file);
  vgn::ExplorationRunOptions options = vgn::loadExplorationRunOptions(config_dir);
  if (max_nodes >= 0) options.planner.max_nodes = max_nodes;
  if (max_time_s >= 0.0) options.planner.max_time_s = max_time_s;
  const vgn::ExplorationRecord record = vgn::runExploration(arena, robot, arena.start, options, seed);
  const vgn::ExplorationSummary s = vgn::summarizeExploration(record, robot.drive.body_radius_m);
  vgn::writeExplorationResults(record, s, out_folder);
  std::printf("explore: %d nodes, %d edges (mean degree %.2f), %d dead ends, %d loop closures, homing %d/%d\n",
              s.nodes, s.edges, s.mean_degree, s.dead_ends, s.loop_closures, s.homing_successes, s.homing_trials);
  std::printf("explore: coverage %.3f, node RMSE (rigid) %.2f cm, scale %.3f, heading error max %.1f deg p95 %.1f deg "
              "(drift since the last node: max %.1f deg p95 %.1f deg)\n",
              s.coverage, s.node_rmse_rigid_cm, s.node_scale, s.heading_error_max_deg, s.heading_error_p95_deg,
              s.heading_drift_max_deg, s.heading_drift_p95_deg);
  std::printf("explore: trajectory error p95 %.1f cm (uncalibrated %.1f cm), %.1f m driven, sim %.0f s, wall %.1f s, "
              "end: %s, %d nodes still extendable\n",
              s.trajectory_error_p95_cm, s.uncalibrated_trajectory_error_p95_cm, s.distance_m, s.sim_time_s,
              s.wall_time_s, s.end_reason.c_str(), record.status.extendable_left);
  std::printf("wrote %s (summary.yaml, fig8.png, fig9.png, fig10a.png, *.tum, graph.yaml)\n", out_folder.c_str());
  return 0;
}

// Route following with shortcuts (§5.2, Figs 10b-c, 11): explore first (or load a graph saved by `vgn
// explore`, with its nodes_truth.tum beside it for the evaluation), then routes from the centre node to
// `targets` seeded random nodes.
int routes(const std::string& arena_file, const std::string& robot_file, const std::string& config_dir,
           std::uint64_t seed, const std::string& graph_file, int targets, const std::string& out_folder) {
  const vgn::Arena arena = vgn::loadArena(arena_file);
  const vgn::RobotDescription robot = vgn::loadRobotDescription(robot_file);
  vgn::RouteRunOptions options = vgn::loadRouteRunOptions(config_dir);
  if (targets > 0) options.targets = targets;
  vgn::ViewGraph graph;
  std::vector<vgn::Pose2> truth;
  if (graph_file.empty()) {
    const vgn::ExplorationRecord e = vgn::runExploration(arena, robot, arena.start, options.run, seed);
    const vgn::ExplorationSummary es = vgn::summarizeExploration(e, robot.drive.body_radius_m);
    vgn::writeExplorationResults(e, es, out_folder + "/exploration");
    std::printf("routes: explored %d nodes (coverage %.3f, end: %s), wrote %s/exploration\n", es.nodes, es.coverage,
                es.end_reason.c_str(), out_folder.c_str());
    graph = e.graph;
    truth = e.node_truth;
  } else {
    graph = vgn::loadViewGraph(graph_file);
    const std::string truth_file = (std::filesystem::path(graph_file).parent_path() / "nodes_truth.tum").string();
    for (const vgn::StampedPose& p : vgn::parseTum(vgn::readFile(truth_file), truth_file)) truth.push_back(p.pose);
  }
  const vgn::RoutesRecord record = vgn::runRoutes(arena, robot, graph, truth, options, seed);
  const vgn::RoutesSummary s = vgn::summarizeRoutes(record);
  vgn::writeRouteResults(record, s, out_folder);
  std::printf("routes: %d/%d arrived (success rate %.2f), final distance median %.1f cm (max %.1f), path-length ratio "
              "median %.2f (max %.2f), %d replans, %d failed legs, skeleton %d nodes, %d shortcuts, wall %.1f s\n",
              s.successes, s.routes, s.success_rate, s.final_distance_median_cm, s.final_distance_max_cm,
              s.path_length_ratio_median, s.path_length_ratio_max, s.replans, s.failed_legs, s.skeleton_nodes,
              s.shortcuts, s.wall_time_s);
  std::printf("wrote %s (summary.yaml, routes.csv, fig10b.png, fig10c.png, fig11.png)\n", out_folder.c_str());
  return 0;
}

// The trajectory-reconstruction experiment of §5.1 (Figs 6-7): record the spiral once per seed, evaluate
// the four conditions, write each seed's folder and a table over the seeds.
int reconstruct(const std::string& arena_file, const std::string& robot_file, const std::string& config_dir,
                std::uint64_t first_seed, int seeds, bool per_relation_sigma, bool extended,
                const std::string& out_folder) {
  const vgn::Arena arena = vgn::loadArena(arena_file);
  const vgn::RobotDescription robot = vgn::loadRobotDescription(robot_file);
  vgn::ReconstructionOptions options;
  options.integrator = integratorFromConfig(config_dir);
  options.vision_sigma_from_mean_distance = !per_relation_sigma;
  if (extended) options.embedding = vgn::poseGraphEmbeddingOptions();  // leg lengths, floor, heading-first
  vgn::makeDirectories(out_folder);
  std::string csv = "seed,condition,rmse_rigid_cm,rmse_similarity_cm,scale,heading_rmse_deg,heading_max_deg\n";
  struct SeedFigures {
    double rmse_m, scale, heading_max_rad;
  };
  std::map<std::string, std::vector<SeedFigures>> per_condition;
  char line[256];
  for (int n = 0; n < seeds; ++n) {
    const std::uint64_t seed = first_seed + static_cast<std::uint64_t>(n);
    const vgn::ReconstructionRecord record = vgn::recordSpiral(arena, robot, options, seed);
    const std::vector<vgn::ReconstructionResult> results = vgn::reconstructAll(record);
    std::snprintf(line, sizeof(line), "/seed_%02d", static_cast<int>(seed));
    vgn::writeReconstructionResults(record, results, out_folder + line);
    for (const vgn::ReconstructionResult& r : results) {
      const std::string name = vgn::conditionName(r.condition);
      std::snprintf(line, sizeof(line), "%lu,%s,%.3f,%.3f,%.4f,%.2f,%.2f\n", static_cast<unsigned long>(seed),
                    name.c_str(), 100.0 * r.rigid.position_rmse_m, 100.0 * r.similarity.position_rmse_m, r.scale,
                    vgn::radToDeg(r.rigid.heading_rmse_rad), vgn::radToDeg(r.rigid.max_heading_error_rad));
      csv += line;
      per_condition[name].push_back({r.rigid.position_rmse_m, r.scale, r.rigid.max_heading_error_rad});
    }
  }
  vgn::writeFileAtomically(out_folder + "/table.csv", csv);
  std::printf("%-20s %22s %22s %24s %26s\n", "condition", "rigid RMSE median cm", "rigid RMSE worst cm",
              "scale median [min, max]", "heading max median/worst");
  for (const vgn::ReconstructionCondition c : vgn::allConditions()) {
    auto v = per_condition[vgn::conditionName(c)];
    std::vector<double> rmse;
    std::vector<double> scale;
    std::vector<double> heading_max;
    for (const SeedFigures& f : v) {
      rmse.push_back(f.rmse_m);
      scale.push_back(f.scale);
      heading_max.push_back(vgn::radToDeg(f.heading_max_rad));
    }
    std::sort(rmse.begin(), rmse.end());
    std::sort(scale.begin(), scale.end());
    std::sort(heading_max.begin(), heading_max.end());
    auto median = [](const std::vector<double>& x) {
      return x.size() % 2 ? x[x.size() / 2] : 0.5 * (x[x.size() / 2 - 1] + x[x.size() / 2]);
    };
    std::printf("%-20s %22.2f %22.2f %12.3f [%.3f, %.3f] %14.1f / %.1f deg\n", vgn::conditionName(c).c_str(),
                100.0 * median(rmse), 100.0 * rmse.back(), median(scale), scale.front(), scale.back(),
                median(heading_max), heading_max.back());
  }
  std::printf("wrote %s/table.csv and seed_*/ (fig7.png, table.csv, summary.yaml, TUM files)\n", out_folder.c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"vgn: view-graph navigation, in process (no ROS)"};
  app.require_subcommand(1);

  std::string arena_path;
  double robot_radius = vgn::kDefaultRobotRadius_m;
  auto* check = app.add_subcommand("check-arena", "validate an arena file (exit 1 with a one-line reason if invalid)");
  check->add_option("file", arena_path, "arena YAML file")->required();
  check->add_option("--robot-radius", robot_radius, "robot radius in metres for the start-pose check");

  vgn::ArenaGeneratorOptions gen;
  std::uint64_t seed = 1;
  std::string out;
  auto* generate = app.add_subcommand("generate-arena", "write a random arena (seeded)");
  generate->add_option("--seed", seed, "random seed");
  generate->add_option("--out", out, "output YAML file")->required();
  generate->add_option("--name", gen.name, "arena name");
  generate->add_option("--width", gen.width_m, "arena width in metres");
  generate->add_option("--height", gen.height_m, "arena height in metres");
  generate->add_option("--min-obstacles", gen.min_obstacles, "minimum number of obstacles");
  generate->add_option("--max-obstacles", gen.max_obstacles, "maximum number of obstacles");
  generate->add_option("--min-size", gen.min_size_m, "minimum obstacle size in metres");
  generate->add_option("--max-size", gen.max_size_m, "maximum obstacle size in metres");
  generate->add_option("--clearance", gen.min_clearance_m, "minimum free gap in metres");
  generate->add_option("--start-free-radius", gen.start_free_radius_m, "obstacle-free radius around the start");

  std::string robot_file;
  std::vector<double> pose;
  bool noise = false;
  std::string out_folder = "vgn_render";
  auto* rend = app.add_subcommand("render", "render the panoramic snapshot at a pose");
  rend->add_option("--arena", arena_path, "arena YAML file")->required();
  rend->add_option("--robot", robot_file, "robot description YAML file")->required();
  rend->add_option("--pose", pose, "x_m y_m theta_deg (default: the arena's start pose)")->expected(3);
  rend->add_option("--seed", seed, "seed of the image noise");
  rend->add_flag("--noise", noise, "add the camera's image noise");
  rend->add_option("--out", out_folder, "result folder");

  std::string in_file;
  std::string method = "triplet-batch";
  std::string truth_file;
  int max_sweeps = 50;
  std::string objective = "auto";
  std::string init = "auto";
  auto* opt = app.add_subcommand("optimize", "embed a view graph or a g2o/TORO pose graph");
  opt->add_option("in", in_file, "view graph (own format) or .g2o / .graph pose graph")->required();
  opt->add_option("--method", method, "triplet-relax, triplet-batch or se2")
      ->check(CLI::IsMember({"triplet-relax", "triplet-batch", "se2"}));
  opt->add_option("--out", out, "write the optimised graph here (same format as the input)");
  opt->add_option("--ground-truth", truth_file, "pose graph with the true poses (errors after rigid alignment)");
  opt->add_option("--max-sweeps", max_sweeps, "triplet-relax: maximum number of sweeps over all nodes");
  opt->add_option("--objective", objective,
                  "triplet-batch: paper (eqs 10 + 18), extended (+ leg lengths, two-hop triplets, variance floor, "
                  "heading-first start) or auto (extended for g2o/TORO files, paper for view graphs)")
      ->check(CLI::IsMember({"auto", "paper", "extended"}));
  opt->add_option("--init", init, "start: auto (the objective's), headings (heading-first) or current poses")
      ->check(CLI::IsMember({"auto", "headings", "current"}));

  std::string config_dir = defaultConfigDir();
  std::vector<double> place;
  int places = 10;
  double grid_spacing = 0.10;
  double grid_radius = 0.80;
  std::string catchment_out = "vgn_catchment";
  std::string catchment_robot;  // default: CONFIG/robot.yaml
  std::string catchment_arena;  // default: CONFIG/arenas/cluttered_300x300.yaml
  std::uint64_t catchment_seed = 1;
  auto* catch_cmd = app.add_subcommand("catchment", "catchment area, homing range, region of uncertainty (eqs 2, 5-7)");
  catch_cmd->add_option("--arena", catchment_arena, "arena YAML file (default: CONFIG/arenas/cluttered_300x300.yaml)");
  catch_cmd->add_option("--robot", catchment_robot, "robot description YAML file (default: CONFIG/robot.yaml)");
  catch_cmd->add_option("--config", config_dir, "CONFIG: folder with homing.yaml and odometry.yaml")
      ->capture_default_str();
  catch_cmd->add_option("--place", place, "x_m y_m theta_deg of the snapshot (default: --places random ones)")
      ->expected(3);
  catch_cmd->add_option("--places", places, "number of random snapshot places");
  catch_cmd->add_option("--seed", catchment_seed, "seed of places, start headings and noise");
  catch_cmd->add_option("--grid-spacing", grid_spacing, "start grid spacing in metres");
  catch_cmd->add_option("--grid-radius", grid_radius, "start grid radius in metres");
  catch_cmd->add_option("--out", catchment_out, "result folder");

  std::string reconstruct_arena;  // default: CONFIG/arenas/toyhouses_140x120.yaml
  std::string reconstruct_out = "vgn_reconstruct";
  std::uint64_t reconstruct_seed = 1;
  int reconstruct_seeds = 1;
  auto* rec_cmd = app.add_subcommand("reconstruct", "trajectory reconstruction of section 5.1 (four conditions)");
  rec_cmd->add_option("--arena", reconstruct_arena, "arena YAML file (default: CONFIG/arenas/toyhouses_140x120.yaml)");
  rec_cmd->add_option("--robot", catchment_robot, "robot description YAML file (default: CONFIG/robot.yaml)");
  rec_cmd->add_option("--config", config_dir, "CONFIG: folder with odometry.yaml")->capture_default_str();
  rec_cmd->add_option("--seed", reconstruct_seed, "first seed");
  rec_cmd->add_option("--seeds", reconstruct_seeds, "number of seeds (seed, seed + 1, ...)");
  rec_cmd->add_option("--out", reconstruct_out, "result folder");
  bool per_relation_sigma = false;
  rec_cmd->add_flag("--per-relation-sigma", per_relation_sigma,
                    "vision relations' distance sigma from each one's own measured distance, not the mean");
  std::string reconstruct_objective = "paper";
  rec_cmd->add_option("--objective", reconstruct_objective,
                      "paper (eqs 10 + 18) or extended (+ leg lengths, variance floor, heading-first start)")
      ->check(CLI::IsMember({"paper", "extended"}));

  std::string explore_arena;  // default: CONFIG/arenas/cluttered_300x300.yaml
  std::string explore_out = "vgn_explore";
  std::uint64_t explore_seed = 1;
  int explore_max_nodes = -1;
  double explore_max_time = -1.0;
  auto* explore_cmd = app.add_subcommand("explore", "autonomous exploration of section 4 (Figs 8, 9, 10a)");
  explore_cmd->add_option("--arena", explore_arena, "arena YAML file (default: CONFIG/arenas/cluttered_300x300.yaml)");
  explore_cmd->add_option("--robot", catchment_robot, "robot description YAML file (default: CONFIG/robot.yaml)");
  explore_cmd->add_option("--config", config_dir,
                          "CONFIG: folder with explorer.yaml, homing.yaml, odometry.yaml, graph_mapper.yaml")
      ->capture_default_str();
  explore_cmd->add_option("--seed", explore_seed, "seed of the run");
  explore_cmd->add_option("--max-nodes", explore_max_nodes, "node budget (0 = none; default: explorer.yaml)");
  explore_cmd->add_option("--max-time-s", explore_max_time, "sim-time budget in s (0 = none; default: explorer.yaml)");
  explore_cmd->add_option("--out", explore_out, "result folder");

  std::string routes_arena;  // default: CONFIG/arenas/cluttered_300x300.yaml
  std::string routes_out = "vgn_routes";
  std::string routes_graph;
  std::uint64_t routes_seed = 1;
  int routes_targets = 0;
  auto* routes_cmd = app.add_subcommand("routes", "route following with shortcuts of section 5.2 (Figs 10b, 10c, 11)");
  routes_cmd->add_option("--arena", routes_arena, "arena YAML file (default: CONFIG/arenas/cluttered_300x300.yaml)");
  routes_cmd->add_option("--robot", catchment_robot, "robot description YAML file (default: CONFIG/robot.yaml)");
  routes_cmd->add_option("--config", config_dir, "CONFIG: folder with explorer.yaml (section routes) and the others")
      ->capture_default_str();
  routes_cmd->add_option("--seed", routes_seed, "seed of the run (exploration, targets, simulation)");
  routes_cmd->add_option("--graph", routes_graph,
                         "graph.yaml of vgn explore (nodes_truth.tum beside it); default: explore first");
  routes_cmd->add_option("--targets", routes_targets, "number of random target nodes (default 10)");
  routes_cmd->add_option("--out", routes_out, "result folder");

  CLI11_PARSE(app, argc, argv);
  if (catchment_robot.empty()) catchment_robot = config_dir + "/robot.yaml";
  if (catchment_arena.empty()) catchment_arena = config_dir + "/arenas/cluttered_300x300.yaml";
  if (reconstruct_arena.empty()) reconstruct_arena = config_dir + "/arenas/toyhouses_140x120.yaml";
  if (explore_arena.empty()) explore_arena = config_dir + "/arenas/cluttered_300x300.yaml";
  if (routes_arena.empty()) routes_arena = config_dir + "/arenas/cluttered_300x300.yaml";
  try {
    if (*check) return checkArena(arena_path, robot_radius);
    if (*generate) return generateArena(gen, seed, out);
    if (*rend) return render(arena_path, robot_file, pose, seed, noise, out_folder);
    if (*opt) return optimize(in_file, method, out, truth_file, max_sweeps, objective, init);
    if (*rec_cmd) {
      return reconstruct(reconstruct_arena, catchment_robot, config_dir, reconstruct_seed, reconstruct_seeds,
                         per_relation_sigma, reconstruct_objective == "extended", reconstruct_out);
    }
    if (*explore_cmd) {
      return explore(explore_arena, catchment_robot, config_dir, explore_seed, explore_max_nodes, explore_max_time,
                     explore_out);
    }
    if (*routes_cmd) {
      return routes(routes_arena, catchment_robot, config_dir, routes_seed, routes_graph, routes_targets, routes_out);
    }
    if (*catch_cmd) {
      return catchment(catchment_arena, catchment_robot, config_dir, place, places, catchment_seed, grid_spacing,
                       grid_radius, catchment_out);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 1;
  }
  return 0;
}
