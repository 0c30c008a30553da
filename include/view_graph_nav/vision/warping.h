// Scene-based homing by image warping (Franz, Schölkopf, Mallot & Bülthoff 1998; notes §1), and
// min-warping (Möller 2009) behind the same interface.
//
// Hypotheses: α, the direction of the current position seen from the snapshot position (snapshot
// frame); ψ, the rotation of the current heading relative to the snapshot heading; ρ = d/R, the
// distance ratio (0 ≤ ρ < 1). Under the equal-distance assumption a landmark seen at bearing θ in the
// snapshot appears in the current view at φ(θ) = θ + atan2(ρ sin(θ−α), 1 − ρ cos(θ−α)) − ψ. The
// predicted snapshot is Ŝ(θ_n) = C(φ(θ_n)); the estimate minimises the SSD between Ŝ and S.
// Result: home direction in the current robot frame β = α + π − ψ; distance estimate ρ·R.
//
// Reported angles α, ψ and β are wrapped to (−π, π]. The search visits (α_j, ρ_r, ψ_k) in lexicographic
// order and keeps the first strict minimum, so ties (e.g. every α at ρ = 0) go to the lowest indices.
// Both classes are immutable after construction and estimate() is thread-safe.
#pragma once

#include <memory>
#include <string>

#include "view_graph_nav/vision/snapshot.h"

namespace vgn {

class YamlReader;  // core/yaml_params.h

// The hypothesis grids: α_j = j·2π/alpha_steps, ψ_k = k·2π/psi_steps (both over the full circle),
// ρ_r = r·rho_max/(rho_steps − 1). Both images are blurred (blur_sigma_px, 0 = none), and the snapshot S
// is mean-subtracted and scaled to unit variance (norm √N).
struct WarpingOptions {
  int alpha_steps = 72;
  int psi_steps = 72;     // ψ on the pixel grid when psi_steps == N
  int rho_steps = 20;     // ρ in {0, ρ_max/(steps−1), …, ρ_max}
  double rho_max = 0.95;
  double blur_sigma_px = 1.0;

  // Throws InvalidArgument naming the field: alpha_steps, psi_steps ≥ 1, rho_steps ≥ 2,
  // 0 < rho_max < 1, blur_sigma_px finite and ≥ 0.
  void validate() const;
};

// Reads a warping section (alpha_steps, psi_steps, rho_steps, rho_max, blur_sigma_px) over *options;
// refuses other keys. Validation is the caller's (validate()).
void parseWarpingOptions(const YamlReader& r, WarpingOptions* options);

// The equal-distance warping of one bearing: where a landmark seen at bearing θ from the snapshot position
// appears in the current view under the hypothesis (α, ψ, ρ):
// φ(θ) = θ + atan2(ρ sin(θ−α), 1 − ρ cos(θ−α)) − ψ, wrapped to (−π, π].
double warpedBearing(double theta_rad, double alpha_rad, double psi_rad, double distance_ratio);
// β = α + π − ψ, wrapped to (−π, π]: the bearing of the snapshot position in the current robot frame.
double homeDirection(double alpha_rad, double psi_rad);

struct HomingEstimate {
  double alpha_rad = 0.0;
  double psi_rad = 0.0;
  double distance_ratio = 0.0;      // ρ*
  double home_direction_rad = 0.0;  // β = α + π − ψ, wrapped, in the current robot frame
  double ssd = 0.0;                 // the objective at the optimum (see the classes)
  double similarity = 0.0;          // 1 − ssd / (2N); for ImageWarping the NCC of Ŝ and S
};

// SIMD kernel of the table-based searches. kAuto: 8-wide AVX2 with fused multiply-adds when the x86-64
// CPU has AVX2 and FMA (checked at run time, so a default -O2 build uses it too), else the portable
// 4-wide kernel (GCC/Clang vector extensions, no fused operations); kPortable forces the latter. The
// scalar code of an instance (straightforward search, fractional-ψ path) does the same float operations
// as its kernel, so estimate() and estimateStraightforward() agree bit for bit (in a build without
// -mfma/-march=native, where the compiler cannot fuse the portable code by itself). The two kernels
// differ by float rounding only and find the same hypothesis except in near-ties.
enum class WarpingKernel { kAuto, kPortable };

class SnapshotHoming {
 public:
  virtual ~SnapshotHoming() = default;
  // Throws InvalidArgument on mismatched sizes, non-finite values or a zero-variance image.
  virtual HomingEstimate estimate(const Snapshot& home, const Snapshot& current) const = 0;
  virtual std::string name() const = 0;
};

// Image warping with precomputed (α, ρ) gather tables for a fixed pixel count. When psi_steps divides
// the pixel count, ψ is a whole-pixel circular shift of the current view and every ψ of one (α, ρ) shares
// the table; otherwise the fractional shift is applied per ψ (slower).
//
// Objective: the SSD between S and the prediction Ŝ normalised per candidate to zero mean and unit
// variance, SSD = 2N(1 − NCC(S, Ŝ)) (0 for a flat prediction's NCC). The prediction must be normalised
// after warping: the warp magnifies the side of the view towards α and compresses the other, so a view
// normalised before warping has the wrong mean and variance even at the true hypothesis, which biases
// the minimum (by a grid step in α and ρ on the equal-distance test scene). Sums in float.
class ImageWarping : public SnapshotHoming {
 public:
  // Throws InvalidArgument for pixels < 2, invalid options or tables beyond 1e8 entries.
  ImageWarping(int pixels, const WarpingOptions& options, WarpingKernel kernel = WarpingKernel::kAuto);
  HomingEstimate estimate(const Snapshot& home, const Snapshot& current) const override;
  // The same search without precomputed tables (for tests and the benchmark's comparison).
  HomingEstimate estimateStraightforward(const Snapshot& home, const Snapshot& current) const;
  std::string name() const override { return "warping"; }
  // "avx2" or "portable": the kernel estimate() runs.
  std::string kernelName() const;

 private:
  struct Impl;
  std::shared_ptr<const Impl> impl_;
};

// Min-warping: no single global ρ; per (α, ψ) each snapshot column takes its best current column over
// the admissible distance ratios, D(α, ψ) = Σ_n min_ρ (S_n − C(φ_{α,ψ,ρ}(θ_n)))², and (α*, ψ*) minimises
// D. Columns are single pixels, so C is scaled with the snapshot's mean and variance (not its own): then
// the true hypothesis reproduces the snapshot's grey levels. Reported: ssd = D(α*, ψ*); distance_ratio =
// the ρ of the grid that maximises the ImageWarping objective at (α*, ψ*) (a 1-D refit: columns near
// θ = α or α + π, where the warp does not depend on ρ, cannot bias it, unlike a median of the column-wise
// choices, whose ties fall on ρ = 0). With one-pixel columns min-warping fits wrong hypotheses more
// easily than warping: on rendered 72-px views it is less accurate (see test_warping.cpp).
class MinWarping : public SnapshotHoming {
 public:
  // Throws InvalidArgument for pixels < 2, invalid options or tables beyond 1e8 entries.
  MinWarping(int pixels, const WarpingOptions& options, WarpingKernel kernel = WarpingKernel::kAuto);
  HomingEstimate estimate(const Snapshot& home, const Snapshot& current) const override;
  // The same search without precomputed tables (trigonometry per candidate), for tests and benchmarks.
  HomingEstimate estimateStraightforward(const Snapshot& home, const Snapshot& current) const;
  std::string name() const override { return "min-warping"; }
  std::string kernelName() const;

 private:
  struct Impl;
  std::shared_ptr<const Impl> impl_;
};

// "warping" or "min-warping"; throws InvalidArgument naming the method otherwise.
std::unique_ptr<SnapshotHoming> makeSnapshotHoming(const std::string& method, int pixels,
                                                   const WarpingOptions& options);

}  // namespace vgn
