// Snapshots per second of the panoramic camera (notes §7) in the cluttered 300 × 300 cm arena, at
// seeded random free poses, default camera (72 px, 4 azimuth × 3 elevation sub-rays). Target: ≥ 20 000
// per second on one core (≤ 50 µs per snapshot). The straightforward method (RayCaster::castAll
// against every obstacle for every sub-ray) runs alongside for comparison.
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include "view_graph_nav/core/random.h"
#include "view_graph_nav/sim/arena.h"
#include "view_graph_nav/sim/panorama_renderer.h"

#ifndef VGN_SOURCE_DIR
#error "VGN_SOURCE_DIR must name the repository root"
#endif

namespace vgn {
namespace {

const Arena& clutteredArena() {
  static const Arena arena = loadArena(std::string(VGN_SOURCE_DIR) + "/config/arenas/cluttered_300x300.yaml");
  return arena;
}

// Poses where the robot (Ø 55 mm) fits, seeded.
const std::vector<Pose2>& freePoses() {
  static const std::vector<Pose2> poses = [] {
    const Arena& a = clutteredArena();
    Random rng(20070301);
    std::vector<Pose2> out;
    while (out.size() < 4096) {
      const Eigen::Vector2d p(rng.uniform(-0.5 * a.width_m, 0.5 * a.width_m),
                              rng.uniform(-0.5 * a.height_m, 0.5 * a.height_m));
      if (a.discIsFree(p, kDefaultRobotRadius_m)) out.push_back({p.x(), p.y(), rng.uniform(-kPi, kPi)});
    }
    return out;
  }();
  return poses;
}

template <bool kReference, bool kNoise>
void BM_Render(benchmark::State& state) {
  CameraOptions options;
  options.pixels = static_cast<int>(state.range(0));
  const PanoramaRenderer renderer(clutteredArena(), options);
  const std::vector<Pose2>& poses = freePoses();
  Random noise(1);
  std::size_t i = 0;
  for (auto _ : state) {
    Random* n = kNoise ? &noise : nullptr;
    Snapshot s = kReference ? renderer.renderReference(poses[i], n) : renderer.render(poses[i], n);
    benchmark::DoNotOptimize(s.values.data());
    if (++i == poses.size()) i = 0;
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()));
  state.SetLabel(std::to_string(clutteredArena().obstacles.size()) + " obstacles");
}

BENCHMARK_TEMPLATE(BM_Render, false, false)->Name("render/fast")->Arg(72)->Arg(144);
BENCHMARK_TEMPLATE(BM_Render, false, true)->Name("render/fast_with_noise")->Arg(72);
BENCHMARK_TEMPLATE(BM_Render, true, false)->Name("render/reference")->Arg(72)->Arg(144);

}  // namespace
}  // namespace vgn

BENCHMARK_MAIN();
