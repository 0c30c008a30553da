// Every shipped config file loads with the parser that the project uses for it (cartographer_ros
// configuration_files_test style). A new YAML file under config/ must be added to the dispatch below.
#include <cstdio>
#include <filesystem>
#include <functional>
#include <string>

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include "view_graph_nav/core/errors.h"
#include "view_graph_nav/core/yaml_params.h"
#include "view_graph_nav/ros/arena_sim_options.h"
#include "view_graph_nav/ros/exploration_client_options.h"
#include "view_graph_nav/ros/explorer_options.h"
#include "view_graph_nav/ros/graph_mapper_options.h"
#include "view_graph_nav/ros/homing_options.h"
#include "view_graph_nav/ros/odometry_options.h"
#include "view_graph_nav/ros/panorama_renderer_options.h"
#include "view_graph_nav/ros/reconstruction_driver_options.h"
#include "view_graph_nav/ros/spiral_demo_options.h"
#include "view_graph_nav/sim/arena.h"
#include "view_graph_nav/robot/robot_description.h"

namespace vgn {
namespace {

const std::string kConfig = std::string(VGN_SOURCE_DIR) + "/config";

// A node's YAML plus the keys launch files set (file paths), as the node would see its parameters.
YAML::Node withLaunchKeys(const std::string& path) {
  YAML::Node node = loadYamlFile(path);
  node["arena_file"] = kConfig + "/arenas/cluttered_300x300.yaml";
  node["robot_file"] = kConfig + "/robot.yaml";
  node["output_dir"] = "/tmp/unused";
  return node;
}

TEST(ConfigurationFiles, EveryShippedYamlLoads) {
  int checked = 0;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(kConfig)) {
    if (!entry.is_regular_file()) continue;
    const std::string path = entry.path().string();
    const std::string name = entry.path().filename().string();
    const std::string folder = entry.path().parent_path().filename().string();
    SCOPED_TRACE(path);
    if (entry.path().extension() == ".rviz") {
      EXPECT_NO_THROW(loadYamlFile(path));  // rviz configs are YAML
      ++checked;
      continue;
    }
    if (entry.path().extension() != ".yaml") continue;
    if (folder == "arenas") {
      EXPECT_NO_THROW(loadArena(path));
    } else if (name == "robot.yaml") {
      EXPECT_NO_THROW(loadRobotDescription(path));
    } else if (name == "arena_sim.yaml") {
      YAML::Node n = withLaunchKeys(path);
      n.remove("output_dir");
      EXPECT_NO_THROW(parseArenaSimOptions(n, path));
    } else if (name == "panorama_renderer.yaml") {
      YAML::Node n = withLaunchKeys(path);
      n.remove("output_dir");
      EXPECT_NO_THROW(parsePanoramaRendererOptions(n, path));
    } else if (name == "odometry.yaml") {
      YAML::Node n = withLaunchKeys(path);
      n.remove("output_dir");
      n.remove("arena_file");
      EXPECT_NO_THROW(parseOdometryOptions(n, path));
    } else if (name == "spiral_demo.yaml") {
      YAML::Node n = withLaunchKeys(path);
      n.remove("robot_file");
      EXPECT_NO_THROW(parseSpiralDemoOptions(n, path));
    } else if (name == "homing.yaml") {
      YAML::Node n = loadYamlFile(path);
      n["robot_file"] = kConfig + "/robot.yaml";
      n["motion_model"] = loadYamlFile(kConfig + "/odometry.yaml");  // as the launch file loads it
      EXPECT_NO_THROW(parseHomingNodeOptions(n, path));
    } else if (name == "reconstruction_driver.yaml") {
      YAML::Node n = withLaunchKeys(path);
      n["arena_file"] = kConfig + "/arenas/toyhouses_140x120.yaml";
      n["motion_model"] = loadYamlFile(kConfig + "/odometry.yaml");  // as the launch file loads it
      EXPECT_NO_THROW(parseReconstructionDriverOptions(n, path));
    } else if (name == "explorer.yaml") {
      YAML::Node n = loadYamlFile(path);
      n["motion_model"] = loadYamlFile(kConfig + "/odometry.yaml");  // as the launch file loads it
      EXPECT_NO_THROW(parseExplorerNodeOptions(n, path));
    } else if (name == "exploration_client.yaml") {
      EXPECT_NO_THROW(parseExplorationClientOptions(withLaunchKeys(path), path));
    } else if (name == "graph_mapper.yaml") {
      EXPECT_NO_THROW(parseGraphMapperNodeOptions(loadYamlFile(path), path));
    } else {
      ADD_FAILURE() << "no parser is known for " << path << ": add it to this test";
    }
    ++checked;
  }
  EXPECT_GE(checked, 8);
}

TEST(ConfigurationFiles, OdometryAlphasMatchTheEncoderModel) {
  // config/odometry.yaml derives its alphas from the robot's encoder noise; keep them in step.
  const RobotDescription robot = loadRobotDescription(kConfig + "/robot.yaml");
  YAML::Node n = loadYamlFile(kConfig + "/odometry.yaml");
  n["robot_file"] = kConfig + "/robot.yaml";
  const OdometryOptions o = parseOdometryOptions(n, "odometry.yaml");
  const double k = robot.encoders.random_variance_per_m;
  const double b = robot.drive.wheel_base_m;
  const double L = o.integrator.segment_length_m;
  const double A = o.integrator.segment_angle_rad;
  EXPECT_NEAR(o.integrator.model.alpha3, k / (2 * L), 0.02 * k / (2 * L));
  EXPECT_NEAR(o.integrator.model.alpha2, k / (b * b * L), 0.02 * k / (b * b * L));
  EXPECT_NEAR(o.integrator.model.alpha1, k / (b * A), 0.02 * k / (b * A));
  EXPECT_NEAR(o.integrator.model.alpha4, k * b / (4 * A), 0.02 * k * b / (4 * A));
}

std::string errorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(NodeOptions, RequiredUnknownAndInvalidKeysAreRefusedWithTheKey) {
  YAML::Node n;
  n["robot_file"] = "r.yaml";
  EXPECT_NE(errorOf([&] { parseArenaSimOptions(n, "sim params"); }).find("sim params: arena_file: expected a string"),
            std::string::npos);
  n["arena_file"] = "a.yaml";
  EXPECT_NO_THROW(parseArenaSimOptions(n, "sim params"));
  n["real_time_factr"] = 2.0;
  EXPECT_NE(errorOf([&] { parseArenaSimOptions(n, "sim params"); }).find("sim params: real_time_factr: expected a known key ("),
            std::string::npos);
  n.remove("real_time_factr");
  n["real_time_factor"] = -1.0;
  // Parameters converted from ROS have no file lines: the message names the source and no line.
  const std::string negative = errorOf([&] { parseArenaSimOptions(n, "sim params"); });
  EXPECT_EQ(negative, "sim params: real_time_factor: expected a non-negative number, got '-1'");
  n["real_time_factor"] = 0.0;  // as fast as possible
  EXPECT_DOUBLE_EQ(parseArenaSimOptions(n, "sim params").real_time_factor, 0.0);
  n["encoder_rate_hz"] = 500.0;  // faster than one per 10 ms step
  EXPECT_NE(errorOf([&] { parseArenaSimOptions(n, "sim params"); }).find("encoder_rate_hz: expected at most"),
            std::string::npos);
  n["encoder_rate_hz"] = "fast";
  EXPECT_NE(errorOf([&] { parseArenaSimOptions(n, "sim params"); }).find("encoder_rate_hz: expected a positive number, got 'fast'"),
            std::string::npos);
}

TEST(NodeOptions, OdometryDegreesAndAlphas) {
  YAML::Node n;
  n["robot_file"] = "r.yaml";
  n["segment_angle_deg"] = 90.0;
  n["alpha2"] = 0.5;
  const OdometryOptions o = parseOdometryOptions(n, "odom");
  EXPECT_NEAR(o.integrator.segment_angle_rad, kPi / 2, 1e-12);
  EXPECT_DOUBLE_EQ(o.integrator.model.alpha2, 0.5);
  n["alpha1"] = -0.1;
  EXPECT_NE(errorOf([&] { parseOdometryOptions(n, "odom"); }).find("odom: alpha1: expected a non-negative number"),
            std::string::npos);
}

TEST(NodeOptions, SpiralRadiiMustBeOrdered) {
  YAML::Node n;
  n["output_dir"] = "/tmp/x";
  n["arena_file"] = "a.yaml";
  n["start_radius_m"] = 0.5;
  n["max_radius_m"] = 0.4;
  EXPECT_NE(errorOf([&] { parseSpiralDemoOptions(n, "demo"); }).find("demo: max_radius_m: expected a radius larger"),
            std::string::npos);
}

TEST(NodeOptions, ExplorerRefusesInvalidValuesNamingTheKey) {
  YAML::Node n = loadYamlFile(kConfig + "/explorer.yaml");
  EXPECT_NO_THROW(parseExplorerNodeOptions(n, "explorer"));
  n["settle_s"] = -0.1;
  EXPECT_NE(errorOf([&] { parseExplorerNodeOptions(n, "explorer"); }).find("explorer: settle_s: expected a non-negative number"),
            std::string::npos);
  n = loadYamlFile(kConfig + "/explorer.yaml");
  n["planner"]["min_node_distance_m"] = 0.5;  // above d_max
  EXPECT_NE(errorOf([&] { parseExplorerNodeOptions(n, "explorer"); }).find("min_node_distance_m"), std::string::npos);
  n = loadYamlFile(kConfig + "/explorer.yaml");
  n["motion_model"] = YAML::Load("{alpha1: -1.0}");
  EXPECT_NE(errorOf([&] { parseExplorerNodeOptions(n, "explorer"); }).find("motion_model.alpha1: expected a non-negative number"),
            std::string::npos);
  YAML::Node c = withLaunchKeys(kConfig + "/exploration_client.yaml");
  c["max_nodes"] = -3;
  EXPECT_NE(errorOf([&] { parseExplorationClientOptions(c, "client"); }).find("client: max_nodes: expected an integer >= 0"),
            std::string::npos);
}

// The mapper's solver keys, shared by the node and the in-process runs.
TEST(GraphMapperOptions, SolverKeysSelectRelaxationAndLoopClosures) {
  YAML::Node n = loadYamlFile(kConfig + "/graph_mapper.yaml");
  GraphMapperNodeOptions o = parseGraphMapperNodeOptions(n, "m");
  EXPECT_EQ(o.solver.relaxation.method, RelaxationMethod::kNodeSweep);
  n["relaxation"] = "window";
  n["window_hops"] = 3;
  n["loop_closure_hops"] = 12;
  n["loop_closure_action"] = "batch";
  n["max_node_updates"] = 77;
  o = parseGraphMapperNodeOptions(n, "m");
  EXPECT_EQ(o.solver.relaxation.method, RelaxationMethod::kWindow);
  EXPECT_EQ(o.solver.relaxation.window_hops, 3);
  EXPECT_EQ(o.solver.relaxation.loop_closure_hops, 12);
  EXPECT_EQ(o.solver.relaxation.loop_closure_action, LoopClosureAction::kBatch);
  EXPECT_EQ(o.solver.relaxation.max_node_updates, 77);
  const bool legs = o.solver.relaxation.embedding.leg_length_terms;
  EXPECT_EQ(o.solver.batch.leg_length_terms, legs);
  n["leg_length_terms"] = !legs;  // the extension's terms, in the relaxation and the batch alike
  o = parseGraphMapperNodeOptions(n, "m");
  EXPECT_EQ(o.solver.relaxation.embedding.leg_length_terms, !legs);
  EXPECT_EQ(o.solver.batch.leg_length_terms, !legs);
  n["leg_length_terms"] = "sometimes";
  EXPECT_NE(errorOf([&] { parseGraphMapperNodeOptions(n, "m"); }).find("m: leg_length_terms"), std::string::npos);
  n["leg_length_terms"] = legs;
  n["relaxation"] = "gauss-seidel";
  EXPECT_NE(errorOf([&] { parseGraphMapperNodeOptions(n, "m"); }).find("m: relaxation: expected sweep or window, got 'gauss-seidel'"),
            std::string::npos);
  n["relaxation"] = "sweep";
  n["loop_closure_hops"] = -1;
  EXPECT_NE(errorOf([&] { parseGraphMapperNodeOptions(n, "m"); }).find("m: loop_closure_hops: expected an integer >= 0"),
            std::string::npos);
  n["loop_closure_hops"] = 0;
  n["loop_closure_action"] = "global";
  EXPECT_NE(errorOf([&] { parseGraphMapperNodeOptions(n, "m"); }).find("loop_closure_action: expected loop_window or batch"),
            std::string::npos);
}

TEST(RobotDescription, RefusesBadValuesNamingFileAndKey) {
  YAML::Node n = loadYamlFile(kConfig + "/robot.yaml");
  n["drive"]["wheel_base_m"] = -0.05;
  EXPECT_NE(errorOf([&] { parseRobotDescription(n, "robot.yaml"); }).find("robot.yaml: drive.wheel_base_m: expected a positive"),
            std::string::npos);
  n = loadYamlFile(kConfig + "/robot.yaml");
  n["camera"]["pixelz"] = 72;
  EXPECT_NE(errorOf([&] { parseRobotDescription(n, "robot.yaml"); }).find("camera.pixelz: expected a known key"), std::string::npos);
  n = loadYamlFile(kConfig + "/robot.yaml");
  n["ir"]["sensors"][2] = YAML::Load("[0.1, 0.2]");
  EXPECT_NE(errorOf([&] { parseRobotDescription(n, "robot.yaml"); }).find("ir.sensors[2]"), std::string::npos);
  n = loadYamlFile(kConfig + "/robot.yaml");
  n["format"] = "something/else";
  EXPECT_NE(errorOf([&] { parseRobotDescription(n, "robot.yaml"); }).find("format: expected 'view_graph_nav/robot'"),
            std::string::npos);
}

TEST(RobotDescription, ShippedValuesAreTheKheperaOnes) {
  const RobotDescription r = loadRobotDescription(kConfig + "/robot.yaml");
  EXPECT_DOUBLE_EQ(r.drive.body_radius_m, 0.0275);
  EXPECT_EQ(r.ir.sensors.size(), 8u);
  EXPECT_NEAR(r.ir.sensors[0].bearing_rad, kPi / 2, 1e-12);
  EXPECT_EQ(r.camera.pixels, 72);
  EXPECT_DOUBLE_EQ(r.encoders.ticks_per_m, r.drive.ticks_per_m);
}

TEST(YamlFiles, SyntaxErrorNamesFileAndLine) {
  const std::string path = (std::filesystem::temp_directory_path() / "vgn_bad_syntax.yaml").string();
  {
    std::FILE* f = std::fopen(path.c_str(), "w");
    std::fputs("a: 1\nb: [1, 2\nc: 3\n", f);
    std::fclose(f);
  }
  const std::string message = errorOf([&] { loadYamlFile(path); });
  EXPECT_EQ(message.rfind(path + ": (document): expected valid YAML, got a syntax error", 0), 0u) << message;
  EXPECT_NE(message.find("(line "), std::string::npos) << message;
  std::filesystem::remove(path);
  EXPECT_NE(errorOf([&] { loadYamlFile("/nonexistent/x.yaml"); }).find("/nonexistent/x.yaml: (file): expected a readable file, got cannot open"),
            std::string::npos);
}

}  // namespace
}  // namespace vgn
