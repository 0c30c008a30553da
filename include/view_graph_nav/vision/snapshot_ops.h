// Operations on panoramic snapshots (paper §2, notes §1). Snapshots are circular: index arithmetic is
// modulo N, and a bearing θ (robot frame, counter-clockwise) falls at the fractional pixel θ·N/2π.
#pragma once

#include <vector>

#include "view_graph_nav/vision/snapshot.h"

namespace vgn {

// Throws InvalidArgument unless the snapshot is non-empty and every value is finite.
void requireValidSnapshot(const Snapshot& s, const char* what);

// Mean-subtracted and scaled to unit Euclidean norm. Throws InvalidArgument for a zero-variance image.
Snapshot normalized(const Snapshot& s);

// Circular Gaussian blur with standard deviation sigma_px (no-op for sigma_px <= 0).
Snapshot blurred(const Snapshot& s, double sigma_px);

// The view after the robot turned by `angle_rad` (counter-clockwise) in place:
// rotated(s, a)(θ) = s(θ + a), with circular linear interpolation (so a whole-pixel angle is an exact
// circular shift: rotated(s, k·2π/N)[n] = s[n + k]).
Snapshot rotated(const Snapshot& s, double angle_rad);

// Eq. 4: rotation-invariant similarity, the maximum over whole-pixel rotations of the inner product of
// the normalised images (an NCC in [-1, 1]). Throws InvalidArgument on mismatched sizes, non-finite
// values or a zero-variance image.
double dCorr(const Snapshot& a, const Snapshot& b);

// Eq. 15: the heading offset υ = φ_t − φ_r (current heading minus recording heading), the rotation
// with rotated(home, υ) ≈ current (equivalently rotated(current, −υ) ≈ home): a robot on the home place
// turned by +δ counter-clockwise sees rotated(home, δ) and gets υ = +δ. The correlation
// c_k = Σ_n current[n]·home[n + k] of the normalised images is maximised over whole pixels, then refined
// by a parabola through the peak and its two neighbours (no refinement for N < 3); in (−π, π].
// Throws InvalidArgument on mismatched sizes, non-finite values or a zero-variance image.
double headingOffset(const Snapshot& current, const Snapshot& home);

// Eq. 7: local image variation liv = sqrt(det Σ g gᵀ) from snapshots taken at (x ± h, y) and
// (x, y ± h) with the same heading (central differences g_n = (I(x+h) − I(x−h))/2h, …); h in metres,
// g in grey levels per metre, so liv (a square root of a 2×2 determinant) is in (grey levels per metre)².
// Throws InvalidArgument on mismatched sizes, non-finite values or h_m not positive and finite.
double localImageVariation(const Snapshot& x_plus, const Snapshot& x_minus, const Snapshot& y_plus,
                           const Snapshot& y_minus, double h_m);

}  // namespace vgn
