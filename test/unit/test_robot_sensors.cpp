// Tests of the simulated wheel encoders and IR proximity sensors.
#include "view_graph_nav/sim/robot.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "view_graph_nav/core/errors.h"

namespace vgn {
namespace {

EncoderOptions noiseless() {
  EncoderOptions o;
  o.random_variance_per_m = 0.0;
  return o;
}

// ---------------------------------------------------------------------------------------------
// Encoders

TEST(EncoderOptions, DefaultsAreValid) { EXPECT_NO_THROW(EncoderOptions().validate()); }

TEST(EncoderOptions, ValidationNamesTheField) {
  auto expectRefused = [](EncoderOptions o, const std::string& field) {
    try {
      o.validate();
      ADD_FAILURE() << field << " accepted";
    } catch (const InvalidArgument& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  };
  const double nan = std::nan("");
  EncoderOptions o;
  o.ticks_per_m = 0.0;
  expectRefused(o, "ticks_per_m");
  o.ticks_per_m = nan;
  expectRefused(o, "ticks_per_m");
  o = EncoderOptions();
  o.left_scale_error = -1.0;
  expectRefused(o, "left_scale_error");
  o.left_scale_error = nan;
  expectRefused(o, "left_scale_error");
  o = EncoderOptions();
  o.right_scale_error = 1.5;
  expectRefused(o, "right_scale_error");
  o = EncoderOptions();
  o.random_variance_per_m = -1e-9;
  expectRefused(o, "random_variance_per_m");
  o.random_variance_per_m = std::numeric_limits<double>::infinity();
  expectRefused(o, "random_variance_per_m");
  o = EncoderOptions();
  o.ticks_per_m = -5.0;
  EXPECT_THROW(WheelEncoders(o, 1), InvalidArgument);
}

TEST(WheelEncoders, RefusesNonFiniteTravel) {
  WheelEncoders enc(EncoderOptions(), 1);
  EXPECT_THROW(enc.measure(std::nan(""), 0.0), InvalidArgument);
  EXPECT_THROW(enc.measure(0.0, std::numeric_limits<double>::infinity()), InvalidArgument);
  EXPECT_THROW(enc.measure(1e9, 0.0), InvalidArgument);  // would overflow the int32 count
}

TEST(WheelEncoders, ZeroTravelGivesZeroTicks) {
  WheelEncoders enc(EncoderOptions(), 3);
  for (int i = 0; i < 100; ++i) {
    const EncoderTicks t = enc.measure(0.0, 0.0);
    EXPECT_EQ(t.left, 0);
    EXPECT_EQ(t.right, 0);
  }
}

TEST(WheelEncoders, NoiselessTicksSumToTheTravelWithinOneTick) {
  WheelEncoders enc(noiseless(), 1);
  const double tpm = enc.options().ticks_per_m;
  Random rng(11);
  double true_left = 0.0, true_right = 0.0;
  long sum_left = 0, sum_right = 0;
  for (int i = 0; i < 20000; ++i) {
    // Steps of a fraction of a tick up to a few ticks, both directions (negative travel too).
    const double l = rng.uniform(-3e-4, 4e-4);
    const double r = (i % 1000 < 500) ? rng.uniform(-2e-5, 2e-5) : -rng.uniform(0.0, 1e-4);
    const EncoderTicks t = enc.measure(l, r);
    true_left += l;
    true_right += r;
    sum_left += t.left;
    sum_right += t.right;
    // Rounding with carry: the cumulative count is the rounded cumulative travel.
    ASSERT_LE(std::abs(sum_left - true_left * tpm), 0.5 + 1e-6) << "step " << i;
    ASSERT_LE(std::abs(sum_right - true_right * tpm), 0.5 + 1e-6) << "step " << i;
  }
}

TEST(WheelEncoders, SubTickStepsAreNotLost) {
  WheelEncoders enc(noiseless(), 1);
  // A third of a tick per reading: one tick every three readings, never more, never lost.
  const double step = 1.0 / 3.0 / 12000.0;
  long sum = 0;
  int nonzero = 0;
  for (int i = 0; i < 3000; ++i) {
    const EncoderTicks t = enc.measure(step, -step);
    EXPECT_GE(t.left, 0);
    EXPECT_LE(t.left, 1);
    EXPECT_EQ(t.right, -t.left);
    sum += t.left;
    nonzero += t.left != 0;
  }
  EXPECT_NEAR(sum, 1000, 1);
  EXPECT_NEAR(nonzero, 1000, 1);
}

TEST(WheelEncoders, ForwardThenBackBalancesOut) {
  WheelEncoders enc(noiseless(), 1);
  long sum = 0;
  for (int i = 0; i < 777; ++i) sum += enc.measure(1.234e-4, 0.0).left;
  for (int i = 0; i < 777; ++i) sum += enc.measure(-1.234e-4, 0.0).left;
  EXPECT_LE(std::abs(sum), 1);
}

TEST(WheelEncoders, SystematicScaleErrorShowsInTheSum) {
  EncoderOptions o = noiseless();
  o.left_scale_error = 0.02;
  o.right_scale_error = -0.01;
  WheelEncoders enc(o, 1);
  long sum_left = 0, sum_right = 0;
  for (int i = 0; i < 1000; ++i) {  // 1 m on each wheel in 1 mm steps
    const EncoderTicks t = enc.measure(0.001, 0.001);
    sum_left += t.left;
    sum_right += t.right;
  }
  EXPECT_NEAR(sum_left, 1.02 * 12000.0, 1.0);
  EXPECT_NEAR(sum_right, 0.99 * 12000.0, 1.0);
  // Backwards the scale applies the same way.
  WheelEncoders back(o, 1);
  long sum_back = 0;
  for (int i = 0; i < 500; ++i) sum_back += back.measure(-0.001, 0.0).left;
  EXPECT_NEAR(sum_back, -0.5 * 1.02 * 12000.0, 1.0);
}

TEST(WheelEncoders, SameSeedSameTicks) {
  WheelEncoders a(EncoderOptions(), 42), b(EncoderOptions(), 42), c(EncoderOptions(), 43);
  bool differs = false;
  for (int i = 0; i < 500; ++i) {
    const EncoderTicks ta = a.measure(0.001, 0.0005);
    const EncoderTicks tb = b.measure(0.001, 0.0005);
    const EncoderTicks tc = c.measure(0.001, 0.0005);
    ASSERT_EQ(ta.left, tb.left);
    ASSERT_EQ(ta.right, tb.right);
    differs = differs || ta.left != tc.left || ta.right != tc.right;
  }
  EXPECT_TRUE(differs);
}

// Error of the measured distance (ticks / ticks_per_m − truth) over `trials` seeded runs covering
// `distance_m` on both wheels in `steps` equal steps.
struct ErrorStats {
  double mean_left = 0.0, var_left = 0.0, mean_right = 0.0, var_right = 0.0, correlation = 0.0;
};

ErrorStats encoderErrorStats(const EncoderOptions& o, double distance_m, int steps, int trials,
                             std::uint64_t seed) {
  std::vector<double> el(trials), er(trials);
  for (int k = 0; k < trials; ++k) {
    WheelEncoders enc(o, seed + static_cast<std::uint64_t>(k));
    long sl = 0, sr = 0;
    for (int i = 0; i < steps; ++i) {
      const EncoderTicks t = enc.measure(distance_m / steps, distance_m / steps);
      sl += t.left;
      sr += t.right;
    }
    el[k] = sl / o.ticks_per_m - distance_m;
    er[k] = sr / o.ticks_per_m - distance_m;
  }
  ErrorStats s;
  for (int k = 0; k < trials; ++k) {
    s.mean_left += el[k] / trials;
    s.mean_right += er[k] / trials;
  }
  double cov = 0.0;
  for (int k = 0; k < trials; ++k) {
    s.var_left += (el[k] - s.mean_left) * (el[k] - s.mean_left) / (trials - 1);
    s.var_right += (er[k] - s.mean_right) * (er[k] - s.mean_right) / (trials - 1);
    cov += (el[k] - s.mean_left) * (er[k] - s.mean_right) / (trials - 1);
  }
  s.correlation = cov / std::sqrt(s.var_left * s.var_right);
  return s;
}

// "encoder noise statistics": variance per metre 1e-5 m²/m over 0.5 m gives σ = 2.24 mm (27 ticks),
// so the quantisation (≤ 0.5 tick = 42 µm) adds < 0.04 % to the variance. With N = 4000 trials the
// mean's standard error is σ/√N = 35 µm (bound: 5 standard errors = 177 µm) and the sample
// variance's relative standard error is √(2/(N−1)) = 2.2 % (bound: 12 %, > 5 standard errors);
// the wheels are independent, |correlation| < 5/√N = 0.079.
TEST(WheelEncoders, NoiseStatisticsDoNotDependOnTheStepSize) {
  EncoderOptions o;
  o.random_variance_per_m = 1e-5;
  const double distance = 0.5;
  const int trials = 4000;
  const double expected_var = o.random_variance_per_m * distance;
  const double mean_bound = 5.0 * std::sqrt(expected_var / trials);
  for (int steps : {1, 10, 500}) {
    const ErrorStats s = encoderErrorStats(o, distance, steps, trials, 1000 + steps);
    EXPECT_NEAR(s.mean_left, 0.0, mean_bound) << steps << " steps";
    EXPECT_NEAR(s.mean_right, 0.0, mean_bound) << steps << " steps";
    EXPECT_NEAR(s.var_left / expected_var, 1.0, 0.12) << steps << " steps";
    EXPECT_NEAR(s.var_right / expected_var, 1.0, 0.12) << steps << " steps";
    EXPECT_LT(std::abs(s.correlation), 0.079) << steps << " steps";
  }
}

TEST(WheelEncoders, NoiseScalesWithDistanceAndAppliesBackwards) {
  EncoderOptions o;
  o.random_variance_per_m = 4e-5;
  const int trials = 4000;
  // Backwards 0.25 m: the variance uses |travel|. Same bounds as above (σ = 3.2 mm here).
  const ErrorStats s = encoderErrorStats(o, -0.25, 50, trials, 77);
  const double expected_var = 4e-5 * 0.25;
  EXPECT_NEAR(s.mean_left, 0.0, 5.0 * std::sqrt(expected_var / trials));
  EXPECT_NEAR(s.var_left / expected_var, 1.0, 0.12);
  EXPECT_NEAR(s.var_right / expected_var, 1.0, 0.12);
}

TEST(WheelEncoders, ScaleErrorShiftsTheMeanOnly) {
  EncoderOptions o;
  o.random_variance_per_m = 1e-5;
  o.left_scale_error = 0.01;
  const int trials = 4000;
  const ErrorStats s = encoderErrorStats(o, 0.5, 20, trials, 5);
  const double expected_var = 1e-5 * 0.5;
  EXPECT_NEAR(s.mean_left, 0.005, 5.0 * std::sqrt(expected_var / trials));
  EXPECT_NEAR(s.mean_right, 0.0, 5.0 * std::sqrt(expected_var / trials));
  EXPECT_NEAR(s.var_left / expected_var, 1.0, 0.12);
}

// ---------------------------------------------------------------------------------------------
// IR sensors

Surface grey(double r) {
  Surface s;
  s.reflectance = r;
  return s;
}

Arena box1m(double wall_reflectance = 1.0) {
  Arena a;
  a.name = "ir";
  a.width_m = 1.0;
  a.height_m = 1.0;
  a.wall = grey(wall_reflectance);
  return a;
}

IrOptions noiselessIr() {
  IrOptions o;
  o.noise_fraction = 0.0;
  return o;
}

TEST(IrOptions, DefaultKheperaLayout) {
  const std::vector<IrSensorPlacement> s = IrOptions::defaultKheperaLayout();
  ASSERT_EQ(s.size(), 8u);
  EXPECT_DOUBLE_EQ(s[0].x_m, 0.010);
  EXPECT_DOUBLE_EQ(s[0].y_m, 0.024);
  EXPECT_DOUBLE_EQ(s[0].bearing_rad, kPi / 2);
  EXPECT_DOUBLE_EQ(s[2].x_m, 0.025);
  EXPECT_DOUBLE_EQ(s[2].bearing_rad, 0.0);
  EXPECT_DOUBLE_EQ(s[6].x_m, -0.024);
  EXPECT_DOUBLE_EQ(s[6].y_m, -0.010);
  EXPECT_DOUBLE_EQ(s[6].bearing_rad, kPi);
  // Mirror-symmetric about the x axis: sensor i and 5 - i for the six front ones, 6 and 7 at the rear.
  for (int i = 0; i < 3; ++i) {
    EXPECT_DOUBLE_EQ(s[i].x_m, s[5 - i].x_m);
    EXPECT_DOUBLE_EQ(s[i].y_m, -s[5 - i].y_m);
    EXPECT_DOUBLE_EQ(s[i].bearing_rad, -s[5 - i].bearing_rad);
  }
  EXPECT_DOUBLE_EQ(s[6].y_m, -s[7].y_m);
  // All sensors sit on the body (radius 27.5 mm), within 2.5 mm of its rim.
  for (const IrSensorPlacement& p : s) {
    const double r = std::hypot(p.x_m, p.y_m);
    EXPECT_LT(r, 0.0275);
    EXPECT_GT(r, 0.025);
  }
  EXPECT_EQ(IrOptions().sensors.size(), 8u);
}

TEST(IrOptions, ValidationNamesTheField) {
  auto expectRefused = [](IrOptions o, const std::string& field) {
    try {
      o.validate();
      ADD_FAILURE() << field << " accepted";
    } catch (const InvalidArgument& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  };
  EXPECT_NO_THROW(IrOptions().validate());
  IrOptions o;
  o.sensors.clear();
  expectRefused(o, "sensors");
  o = IrOptions();
  o.sensors[3].bearing_rad = std::nan("");
  expectRefused(o, "sensors[3]");
  o = IrOptions();
  o.max_range_m = 0.0;
  expectRefused(o, "max_range_m");
  o = IrOptions();
  o.aperture_rad = -0.1;
  expectRefused(o, "aperture_rad");
  o.aperture_rad = 4.0;
  expectRefused(o, "aperture_rad");
  o = IrOptions();
  o.rays = 0;
  expectRefused(o, "rays");
  o = IrOptions();
  o.exponent = 0.0;
  expectRefused(o, "exponent");
  o = IrOptions();
  o.min_gain = 1.1;
  expectRefused(o, "min_gain");
  o = IrOptions();
  o.noise_fraction = -0.01;
  expectRefused(o, "noise_fraction");
  o = IrOptions();
  o.max_value = 0;
  expectRefused(o, "max_value");
  o.max_value = 70000;
  expectRefused(o, "max_value");
  const RayCaster caster(box1m());
  o = IrOptions();
  o.rays = -1;
  EXPECT_THROW(IrSensors(caster, o), InvalidArgument);
}

TEST(IrSensors, ResponseCurve) {
  const IrOptions o;  // 1023, 5 cm, exponent 2, min_gain 0.3
  EXPECT_DOUBLE_EQ(IrSensors::response(0.0, 1.0, o), 1023.0);
  EXPECT_DOUBLE_EQ(IrSensors::response(0.05, 1.0, o), 0.0);
  EXPECT_DOUBLE_EQ(IrSensors::response(0.2, 1.0, o), 0.0);
  EXPECT_NEAR(IrSensors::response(0.025, 1.0, o), 1023.0 / 4.0, 1e-9);
  EXPECT_NEAR(IrSensors::response(0.04, 1.0, o), 1023.0 * 0.04, 1e-9);
  // Reflectance: gain 0.3 for black, 0.65 for mid grey.
  EXPECT_NEAR(IrSensors::response(0.0, 0.0, o), 0.3 * 1023.0, 1e-9);
  EXPECT_NEAR(IrSensors::response(0.025, 0.5, o), 0.65 * 1023.0 / 4.0, 1e-9);
  // Touching (a negative distance from rounding) is full response; monotone in distance.
  EXPECT_DOUBLE_EQ(IrSensors::response(-1e-4, 1.0, o), 1023.0);
  double previous = 2000.0;
  for (double d = 0.0; d < 0.06; d += 0.001) {
    const double v = IrSensors::response(d, 0.7, o);
    EXPECT_LE(v, previous);
    EXPECT_GE(v, 0.0);
    previous = v;
  }
  // "On" at about 1.5 cm for a white surface (notes §7): about half of the full answer.
  EXPECT_NEAR(IrSensors::response(0.015, 1.0, o) / 1023.0, 0.49, 1e-9);
  IrOptions linear = o;
  linear.exponent = 1.0;
  EXPECT_NEAR(IrSensors::response(0.01, 1.0, linear), 0.8 * 1023.0, 1e-9);
  EXPECT_THROW(IrSensors::response(std::nan(""), 1.0, o), InvalidArgument);
}

TEST(IrSensors, NothingInRangeReadsZero) {
  const RayCaster caster(box1m());
  const IrSensors ir(caster, IrOptions());
  Random rng(1);
  const std::vector<std::uint16_t> v = ir.read(Pose2{0.0, 0.0, 0.3}, rng);
  ASSERT_EQ(v.size(), 8u);
  for (std::uint16_t x : v) EXPECT_EQ(x, 0);
}

TEST(IrSensors, WallAheadLightsTheFrontSensorsOnly) {
  const RayCaster caster(box1m(0.8));
  const IrOptions o = noiselessIr();
  const IrSensors ir(caster, o);
  Random rng(1);
  // Facing the east wall (x = 0.5) with the body 1 cm from it.
  const double x = 0.5 - 0.0275 - 0.01;
  const std::vector<std::uint16_t> v = ir.read(Pose2{x, 0.0, 0.0}, rng);
  ASSERT_EQ(v.size(), 8u);
  // Front sensors (bearing 0, at x + 25 mm): the central ray hits perpendicularly, the shortest.
  const double d_front = 0.5 - (x + 0.025);
  const double expected_front = std::round(IrSensors::response(d_front, 0.8, o));
  EXPECT_EQ(v[2], expected_front);
  EXPECT_EQ(v[3], expected_front);
  EXPECT_GT(v[2], 400);
  // Diagonal sensors (bearing ±45°, at x + 19 mm): their inner edge ray (30° off the normal) is the
  // shortest of the three.
  const double d_diag = (0.5 - (x + 0.019)) / std::cos(degToRad(30.0));
  EXPECT_EQ(v[1], std::round(IrSensors::response(d_diag, 0.8, o)));
  EXPECT_EQ(v[4], v[1]);
  EXPECT_GT(v[1], 0);
  EXPECT_LT(v[1], v[2]);
  // Side sensors see the wall only at 75° off its normal (≈ 10 cm): out of range; rear: nothing.
  EXPECT_EQ(v[0], 0);
  EXPECT_EQ(v[5], 0);
  EXPECT_EQ(v[6], 0);
  EXPECT_EQ(v[7], 0);
  // Turned around, the rear sensors light up and the front ones go dark.
  const std::vector<std::uint16_t> back = ir.read(Pose2{x, 0.0, kPi}, rng);
  EXPECT_GT(back[6], 0);
  EXPECT_GT(back[7], 0);
  EXPECT_EQ(back[6], back[7]);
  EXPECT_EQ(back[2], 0);
  EXPECT_EQ(back[3], 0);
}

TEST(IrSensors, DarkObstacleAnswersWeakerThanABrightWall) {
  Arena a = box1m(1.0);
  a.obstacles.push_back(makeCircleObstacle({0.0, 0.2}, 0.05, 0.1, grey(0.0)));
  const RayCaster caster(a);
  IrOptions o = noiselessIr();
  o.rays = 1;
  const IrSensors ir(caster, o);
  Random rng(1);
  // Sensor 2 at 2 cm from the dark circle (facing +y), and 2 cm from the bright wall (facing +x).
  const double gap = 0.02;
  const std::vector<std::uint16_t> dark = ir.read(Pose2{0.006, 0.15 - gap - 0.025, kPi / 2}, rng);
  const std::vector<std::uint16_t> bright = ir.read(Pose2{0.5 - gap - 0.025, 0.006, 0.0}, rng);
  EXPECT_NEAR(dark[2], IrSensors::response(gap, 0.0, o), 0.5 + 1e-9);
  EXPECT_NEAR(bright[2], IrSensors::response(gap, 1.0, o), 0.5 + 1e-9);
  EXPECT_LT(dark[2], 0.35 * bright[2]);
}

TEST(IrSensors, ApertureWidensTheView) {
  const RayCaster caster(box1m());
  IrOptions o = noiselessIr();
  o.sensors = {IrSensorPlacement{0.0, 0.0, 0.0}};
  o.rays = 1;
  // The wall 3 cm away at 60° off the sensor's axis: one axial ray misses it (3 cm / cos 60° = 6 cm,
  // beyond the 5 cm range)...
  const Pose2 pose{0.0, 0.5 - 0.03, degToRad(30.0)};
  Random rng(1);
  EXPECT_EQ(IrSensors(caster, o).read(pose, rng)[0], 0);
  // ...while a 120° aperture's edge ray meets it perpendicularly at 3 cm.
  o.aperture_rad = degToRad(120.0);
  o.rays = 3;
  EXPECT_EQ(IrSensors(caster, o).read(pose, rng)[0], std::round(IrSensors::response(0.03, 1.0, o)));
}

TEST(IrSensors, NoiseIsBoundedAndUnbiased) {
  const RayCaster caster(box1m(0.8));
  const IrOptions o;  // 1 % multiplicative noise
  const IrSensors ir(caster, o);
  const double x = 0.5 - 0.0275 - 0.01;
  const double clean = IrSensors::response(0.5 - (x + 0.025), 0.8, o);
  Random rng(2024);
  const int n = 4000;
  double sum = 0.0, sum_sq = 0.0;
  for (int i = 0; i < n; ++i) {
    const std::vector<std::uint16_t> v = ir.read(Pose2{x, 0.0, 0.0}, rng);
    // Gaussian noise of σ = 1 % stays within 5 σ (+0.5 rounding) in 4000 draws (p ≈ 2e-3).
    ASSERT_NEAR(v[2], clean, 0.05 * clean + 0.5);
    ASSERT_EQ(v[6], 0);  // nothing in range stays exactly 0
    sum += v[2];
    sum_sq += (v[2] - clean) * (v[2] - clean);
  }
  // Mean within 5 standard errors (σ/√n ≈ 0.1 counts); rms ≈ σ (sampling 1.1 %, rounding adds 1/12).
  EXPECT_NEAR(sum / n, clean, 5.0 * 0.01 * clean / std::sqrt(n) + 0.05);
  EXPECT_NEAR(std::sqrt(sum_sq / n) / (0.01 * clean), 1.0, 0.1);
}

TEST(IrSensors, ReadingsNeverExceedTheRange) {
  const RayCaster caster(box1m(1.0));
  IrOptions o;
  o.noise_fraction = 0.2;  // large noise around a full reading
  o.sensors = {IrSensorPlacement{0.0, 0.0, 0.0}};
  const IrSensors ir(caster, o);
  Random rng(5);
  int at_max = 0;
  for (int i = 0; i < 500; ++i) {
    const std::uint16_t v = ir.read(Pose2{0.5 - 1e-4, 0.0, 0.0}, rng)[0];
    EXPECT_LE(v, 1023);
    at_max += v == 1023;
  }
  EXPECT_GT(at_max, 100);  // about half the draws are above the maximum and are clipped
}

TEST(IrSensors, SameSeedSameReadings) {
  const RayCaster caster(box1m(0.8));
  const IrSensors ir(caster, IrOptions());
  Random a(9), b(9);
  const Pose2 pose{0.5 - 0.04, 0.5 - 0.045, kPi / 4};
  for (int i = 0; i < 50; ++i) EXPECT_EQ(ir.read(pose, a), ir.read(pose, b));
}

}  // namespace
}  // namespace vgn
