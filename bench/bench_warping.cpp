// One homing step of image warping and min-warping (notes §1) at 72 px with the full default grid
// (72 α × 72 ψ × 20 ρ ≈ 1e5 candidates × 72 px). Target: ≤ 1 ms per warping step with the precomputed
// tables on one core. The straightforward search (trigonometry per candidate and pixel) runs in the same
// binary for comparison, and the portable 4-wide kernel next to the run-time dispatched one (AVX2 + FMA
// on x86-64 CPUs that have it). Inputs: snapshot/current pairs rendered in the cluttered 300 × 300 cm
// arena, 20 cm apart, seeded.
#include <algorithm>
#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include <benchmark/benchmark.h>

#include "view_graph_nav/core/geometry.h"
#include "view_graph_nav/experiments/homing_trial.h"
#include "view_graph_nav/robot/robot_description.h"
#include "view_graph_nav/core/random.h"
#include "view_graph_nav/sim/arena.h"
#include "view_graph_nav/sim/panorama_renderer.h"
#include "view_graph_nav/vision/warping.h"

#ifndef VGN_SOURCE_DIR
#error "VGN_SOURCE_DIR must name the repository root"
#endif

namespace vgn {
namespace {

using Pair = std::pair<Snapshot, Snapshot>;

// 32 (snapshot, current view) pairs: both poses free for the robot disc, 20 cm apart, random headings.
const std::vector<Pair>& viewPairs() {
  static const std::vector<Pair> pairs = [] {
    const Arena arena = loadArena(std::string(VGN_SOURCE_DIR) + "/config/arenas/cluttered_300x300.yaml");
    const PanoramaRenderer camera(arena, CameraOptions());
    Random rng(20070301);
    std::vector<Pair> out;
    while (out.size() < 32) {
      const Eigen::Vector2d home(rng.uniform(-1.4, 1.4), rng.uniform(-1.4, 1.4));
      const double dir = rng.uniform(-kPi, kPi);
      const Eigen::Vector2d start = home + 0.2 * Eigen::Vector2d(std::cos(dir), std::sin(dir));
      if (!arena.discIsFree(home, kDefaultRobotRadius_m) || !arena.discIsFree(start, kDefaultRobotRadius_m)) {
        continue;
      }
      out.emplace_back(camera.render({home.x(), home.y(), rng.uniform(-kPi, kPi)}),
                       camera.render({start.x(), start.y(), rng.uniform(-kPi, kPi)}));
    }
    return out;
  }();
  return pairs;
}

enum class Method { kTables, kTablesPortable, kStraightforward };

template <typename Homing, Method kMethod>
void BM_Step(benchmark::State& state) {
  const Homing homing(72, WarpingOptions(),
                      kMethod == Method::kTablesPortable ? WarpingKernel::kPortable : WarpingKernel::kAuto);
  const std::vector<Pair>& pairs = viewPairs();
  std::size_t i = 0;
  for (auto _ : state) {
    const HomingEstimate e = kMethod == Method::kStraightforward
                                 ? homing.estimateStraightforward(pairs[i].first, pairs[i].second)
                                 : homing.estimate(pairs[i].first, pairs[i].second);
    benchmark::DoNotOptimize(e.home_direction_rad);
    if (++i == pairs.size()) i = 0;
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()));
  state.SetLabel(std::string("kernel ") +
                 (kMethod == Method::kStraightforward ? "scalar" : homing.kernelName().c_str()));
}

// Building the gather tables (once per process and option set).
template <typename Homing>
void BM_Construct(benchmark::State& state) {
  for (auto _ : state) {
    const Homing homing(72, WarpingOptions());
    benchmark::DoNotOptimize(&homing);
  }
}

BENCHMARK_TEMPLATE(BM_Step, ImageWarping, Method::kTables)
    ->Name("warping/tables")
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_TEMPLATE(BM_Step, ImageWarping, Method::kTablesPortable)
    ->Name("warping/tables_portable")
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_TEMPLATE(BM_Step, ImageWarping, Method::kStraightforward)
    ->Name("warping/straightforward")
    ->Unit(benchmark::kMillisecond);
BENCHMARK_TEMPLATE(BM_Step, MinWarping, Method::kTables)
    ->Name("min_warping/tables")
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_TEMPLATE(BM_Step, MinWarping, Method::kTablesPortable)
    ->Name("min_warping/tables_portable")
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_TEMPLATE(BM_Construct, ImageWarping)
    ->Name("warping/construct_tables")
    ->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace vgn

BENCHMARK_MAIN();

// ---------------------------------------------------------------------------------------------------
// A whole in-process homing trial (experiments/homing_trial.h): physics at 100 Hz, control at 20 Hz,
// snapshots on demand, image warping with the default grid, from starts 20 cm and 60 cm from a
// snapshot place in the open centre of the default arena, in varying directions (at 60 cm part of the
// starts lie outside the catchment area and fail after their 40 estimates or 3 avoidance episodes).
namespace {

void BM_HomingTrial(benchmark::State& state) {
  const std::string config = std::string(VGN_SOURCE_DIR) + "/config";
  const vgn::Arena arena = vgn::loadArena(config + "/arenas/cluttered_300x300.yaml");
  const vgn::RobotDescription robot = vgn::loadRobotDescription(config + "/robot.yaml");
  const vgn::HomingTrialRunner runner(arena, robot, vgn::HomingTrialOptions{});
  const vgn::Pose2 home{0.1, 0.1, 0.3};
  const double distance = static_cast<double>(state.range(0)) / 100.0;
  const vgn::HomingTarget target{home, runner.recordSnapshot(home, 1)};
  std::uint64_t seed = 1;
  int successes = 0;
  int trials = 0;
  double iterations = 0.0;
  for (auto _ : state) {
    const double a = 0.7 * static_cast<double>(seed);
    const vgn::Pose2 start{home.x + distance * std::cos(a), home.y + distance * std::sin(a), -a};
    const vgn::HomingTrialResult r = runner.run(target, start, seed++);
    successes += r.success ? 1 : 0;
    iterations += r.iterations;
    ++trials;
  }
  state.counters["success_rate"] = static_cast<double>(successes) / std::max(1, trials);
  state.counters["iterations"] = iterations / std::max(1, trials);
}
BENCHMARK(BM_HomingTrial)->Arg(20)->Arg(60)->Unit(benchmark::kMillisecond)->MinTime(2.0);

}  // namespace
