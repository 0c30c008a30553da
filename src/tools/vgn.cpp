// vgn: the in-process command-line tool. The same core code as the nodes, without ROS, for checks,
// experiments and reproducible runs (same seed, same numbers).
#include <cstdio>
#include <iostream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <opencv2/core.hpp>

#include "view_graph_nav/core/atomic_file.h"
#include "view_graph_nav/core/errors.h"
#include "view_graph_nav/core/random.h"
#include "view_graph_nav/experiments/figures.h"
#include "view_graph_nav/sim/arena.h"
#include "view_graph_nav/sim/robot_description.h"
#include "view_graph_nav/vision/panorama_renderer.h"

namespace {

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

  CLI11_PARSE(app, argc, argv);
  try {
    if (*check) return checkArena(arena_path, robot_radius);
    if (*generate) return generateArena(gen, seed, out);
    if (*rend) return render(arena_path, robot_file, pose, seed, noise, out_folder);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 1;
  }
  return 0;
}
