// The whole exploration of the paper's 9 m² arena in process (vgn explore's run), one seed per
// benchmark argument, on one core: wall time per run, and counters for what the run did
// (sim_s: simulated seconds; rtf: simulated seconds per wall second; nodes, coverage, end: 1 when the
// planner ended by itself, anchor_loops). Target (issue 8): the whole run in at most 60 s of wall time.
// The second argument sets the planner's max_extension_heading_stddev_deg over the shipped file's (0:
// no anchoring loops, the paper; 3: the value measured in the README), side by side: what the loops cost
// in wall time and what they give.
#include <benchmark/benchmark.h>

#include <string>

#include "view_graph_nav/core/geometry.h"
#include "view_graph_nav/experiments/exploration_run.h"
#include "view_graph_nav/robot/robot_description.h"
#include "view_graph_nav/sim/arena.h"

namespace {

const std::string kConfig = std::string(VGN_SOURCE_DIR) + "/config";

void BM_Exploration9m2(benchmark::State& state) {
  const vgn::Arena arena = vgn::loadArena(kConfig + "/arenas/cluttered_300x300.yaml");
  const vgn::RobotDescription robot = vgn::loadRobotDescription(kConfig + "/robot.yaml");
  vgn::ExplorationRunOptions options = vgn::loadExplorationRunOptions(kConfig);
  options.planner.max_extension_heading_stddev_rad = vgn::degToRad(static_cast<double>(state.range(1)));
  const auto seed = static_cast<std::uint64_t>(state.range(0));
  vgn::ExplorationRecord record;
  for (auto _ : state) {
    record = vgn::runExploration(arena, robot, arena.start, options, seed);
    benchmark::DoNotOptimize(record.graph.nodeCount());
  }
  const vgn::ExplorationSummary s = vgn::summarizeExploration(record, robot.drive.body_radius_m);
  state.counters["sim_s"] = s.sim_time_s;
  state.counters["rtf"] = s.sim_time_s / s.wall_time_s;
  state.counters["nodes"] = s.nodes;
  state.counters["coverage"] = s.coverage;
  state.counters["ended_itself"] = s.end_reason == "explored" ? 1.0 : 0.0;
  state.counters["anchor_loops"] = record.status.anchor_loops;
  state.counters["heading_max_deg"] = s.heading_error_max_deg;
  state.counters["heading_p95_deg"] = s.heading_error_p95_deg;
  state.SetLabel("end " + s.end_reason);
}
BENCHMARK(BM_Exploration9m2)
    ->ArgNames({"seed", "anchor_sd_deg"})
    ->ArgsProduct({{1, 2, 3}, {0, 3}})
    ->Iterations(1)
    ->Unit(benchmark::kSecond);

}  // namespace

BENCHMARK_MAIN();
