// Physics and simulation throughput in process, reported as the achievable real-time factor
// (items_per_second = simulated seconds per wall-clock second, on one core):
//   BM_WorldStep            the Box2D world alone (ArenaWorld::step at 100 Hz)
//   BM_SimulationStep       world + encoders + IR (what arena_sim computes)
//   BM_SimRendererOdometry  the above + a 72-px snapshot at 10 Hz + wheel odometry (the three nodes' work)
#include <benchmark/benchmark.h>

#include <cmath>
#include <string>

#include "view_graph_nav/motion/wheel_odometry.h"
#include "view_graph_nav/sim/simulation.h"
#include "view_graph_nav/sim/panorama_renderer.h"

namespace {

const std::string kConfig = std::string(VGN_SOURCE_DIR) + "/config";

// A wandering command that keeps the robot moving among the obstacles.
void command(vgn::Simulation& sim, long step) {
  const double t = 0.01 * static_cast<double>(step);
  sim.setCommand(0.08, 0.8 * std::sin(0.3 * t) + 0.4 * std::sin(1.7 * t));
}

void BM_WorldStep(benchmark::State& state) {
  const vgn::Arena arena = vgn::loadArena(kConfig + "/arenas/cluttered_300x300.yaml");
  const vgn::RobotDescription robot = vgn::loadRobotDescription(kConfig + "/robot.yaml");
  vgn::ArenaWorld world(arena, robot.drive, 0.01);
  long step = 0;
  for (auto _ : state) {
    for (int i = 0; i < 100; ++i, ++step) {  // one simulated second
      const double t = 0.01 * static_cast<double>(step);
      world.setCommand(0.08, 0.8 * std::sin(0.3 * t) + 0.4 * std::sin(1.7 * t));
      world.step();
    }
    benchmark::DoNotOptimize(world.pose());
  }
  state.SetItemsProcessed(state.iterations());
  state.SetLabel("items/s = real-time factor");
}
BENCHMARK(BM_WorldStep)->Unit(benchmark::kMicrosecond);

void BM_SimulationStep(benchmark::State& state) {
  const vgn::Arena arena = vgn::loadArena(kConfig + "/arenas/cluttered_300x300.yaml");
  const vgn::RobotDescription robot = vgn::loadRobotDescription(kConfig + "/robot.yaml");
  vgn::Simulation sim(arena, robot, vgn::SimulationOptions{});
  vgn::SimulationStep out;
  for (auto _ : state) {
    for (int i = 0; i < 100; ++i) {
      command(sim, sim.steps());
      sim.step(&out);
    }
    benchmark::DoNotOptimize(out);
  }
  state.SetItemsProcessed(state.iterations());
  state.SetLabel("items/s = real-time factor");
}
BENCHMARK(BM_SimulationStep)->Unit(benchmark::kMicrosecond);

void BM_SimRendererOdometry(benchmark::State& state) {
  const vgn::Arena arena = vgn::loadArena(kConfig + "/arenas/cluttered_300x300.yaml");
  const vgn::RobotDescription robot = vgn::loadRobotDescription(kConfig + "/robot.yaml");
  vgn::Simulation sim(arena, robot, vgn::SimulationOptions{});
  const vgn::PanoramaRenderer renderer(arena, robot.camera);
  vgn::WheelOdometry odometry(robot.drive, vgn::PathIntegratorOptions{});
  vgn::Random noise(2);
  vgn::SimulationStep out;
  std::string why;
  for (auto _ : state) {
    for (int i = 0; i < 100; ++i) {
      command(sim, sim.steps());
      sim.step(&out);
      if (out.encoders_due) odometry.addTicks(out.ticks.left, out.ticks.right, 0.02, &why);
      if (sim.steps() % 10 == 0) benchmark::DoNotOptimize(renderer.render(sim.pose(), &noise));
    }
  }
  state.SetItemsProcessed(state.iterations());
  state.SetLabel("items/s = real-time factor");
}
BENCHMARK(BM_SimRendererOdometry)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
