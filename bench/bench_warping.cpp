// One homing step of image warping and min-warping (notes §1) at 72 px with the full default grid
// (72 α × 72 ψ × 20 ρ ≈ 1e5 candidates × 72 px). Target: ≤ 1 ms per warping step with the precomputed
// tables on one core. The straightforward search (trigonometry per candidate and pixel) runs in the same
// binary for comparison, and the portable 4-wide kernel next to the run-time dispatched one (AVX2 + FMA
// on x86-64 CPUs that have it). Inputs: snapshot/current pairs rendered in the cluttered 300 × 300 cm
// arena, 20 cm apart, seeded.
#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include <benchmark/benchmark.h>

#include "view_graph_nav/core/geometry.h"
#include "view_graph_nav/core/random.h"
#include "view_graph_nav/sim/arena.h"
#include "view_graph_nav/vision/panorama_renderer.h"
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
