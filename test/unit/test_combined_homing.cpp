#include "view_graph_nav/motion/combined_homing.h"

#include <cmath>
#include <functional>
#include <limits>
#include <vector>

#include <Eigen/LU>
#include <gtest/gtest.h>

#include "view_graph_nav/core/errors.h"
#include "view_graph_nav/core/yaml_params.h"
#include "view_graph_nav/motion/diff_drive.h"
#include "view_graph_nav/vision/snapshot_ops.h"

namespace vgn {
namespace {

const std::vector<IrSensorPlacement> kLayout = IrOptions::defaultKheperaLayout();
constexpr double kDt = 0.05;  // 20 Hz control, snapshots at 10 Hz

// A textured 72-pixel panorama.
Snapshot pattern() {
  Snapshot s;
  for (int n = 0; n < 72; ++n) {
    s.values.push_back(120.0 + 60.0 * std::sin(n * kTwoPi / 72.0) +
                       40.0 * std::sin(3.0 * n * kTwoPi / 72.0 + 1.0) + (n % 7 == 0 ? 30.0 : 0.0));
  }
  return s;
}

// A homing method with scripted answers (the last one repeats); records when it was called.
class ScriptedHoming : public SnapshotHoming {
 public:
  explicit ScriptedHoming(std::vector<HomingEstimate> script) : script_(std::move(script)) {}
  HomingEstimate estimate(const Snapshot& home, const Snapshot& current) const override {
    requireValidSnapshot(home, "home");
    requireValidSnapshot(current, "current");
    const std::size_t i = std::min(calls_, script_.size() - 1);
    ++calls_;
    return script_[i];
  }
  std::string name() const override { return "scripted"; }
  std::size_t calls() const { return calls_; }

 private:
  std::vector<HomingEstimate> script_;
  mutable std::size_t calls_ = 0;
};

HomingEstimate estimate(double distance_ratio, double beta = 0.0, double similarity = 0.9) {
  HomingEstimate e;
  e.distance_ratio = distance_ratio;
  e.home_direction_rad = beta;
  e.similarity = similarity;
  return e;
}

// The controller in a loop with an ideal unicycle (odometry = truth).
struct Harness {
  std::shared_ptr<ScriptedHoming> homing;
  CombinedHoming controller;
  Pose2 pose;
  int tick = 0;
  std::function<IrReadings(const Harness&)> ir = [](const Harness&) { return IrReadings(8, 0); };
  std::function<Snapshot(const Harness&)> view = [](const Harness&) { return pattern(); };
  bool provide_snapshots = true;
  std::vector<Pose2> pose_at_iteration;   // the pose when each estimate was made
  std::vector<HomingPhase> phases;        // the phase sequence (without repeats)
  std::vector<BodyIncrement> increments;  // what the unicycle did each tick
  bool forward_into_obstacle = false;

  Harness(std::vector<HomingEstimate> script, const CombinedHomingOptions& options = {},
          std::uint64_t seed = 1)
      : homing(std::make_shared<ScriptedHoming>(std::move(script))),
        controller(kLayout, homing, options, seed) {}

  double t() const { return tick * kDt; }

  void run(double max_s) {
    StampedSnapshot latest;
    bool has = false;
    while (controller.running() && t() < max_s) {
      if (provide_snapshots && tick % 2 == 0) {
        latest = {t(), view(*this)};
        has = true;
      }
      const IrReadings readings = ir(*this);
      const int before = controller.status().iterations;
      const VelocityCommand c = controller.update(t(), pose, readings, has ? &latest : nullptr);
      if (controller.status().iterations != before) pose_at_iteration.push_back(pose);
      if (phases.empty() || phases.back() != controller.status().phase)
        phases.push_back(controller.status().phase);
      if (c.v_m_per_s > 0.0 && controller.avoidance().sectors().obstacleAhead(readings, 150.0)) {
        forward_into_obstacle = true;
      }
      const BodyIncrement inc{c.v_m_per_s * kDt, c.omega_rad_per_s * kDt};
      increments.push_back(inc);
      pose = integrateArc(pose, inc);
      ++tick;
    }
  }
};

TEST(CombinedHomingOptions, ValidateNamesTheField) {
  CombinedHomingOptions o;
  EXPECT_NO_THROW(o.validate());
  auto expectRefused = [](CombinedHomingOptions bad, const std::string& field) {
    try {
      bad.validate();
      ADD_FAILURE() << field << " accepted";
    } catch (const InvalidArgument& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  };
  o.landmark_distance_m = 0.0;
  expectRefused(o, "landmark_distance_m");
  o = {};
  o.max_step_m = -0.01;
  expectRefused(o, "max_step_m");
  o = {};
  o.success_distance_ratio = 1.0;
  expectRefused(o, "success_distance_ratio");
  o = {};
  o.success_iterations = 0;
  expectRefused(o, "success_iterations");
  o = {};
  o.max_iterations = 1;
  expectRefused(o, "max_iterations");
  o = {};
  o.max_avoidance_episodes = 0;
  expectRefused(o, "max_avoidance_episodes");
  o = {};
  o.reversal_step_factor = 0.0;
  expectRefused(o, "reversal_step_factor");
  o.reversal_step_factor = 1.5;
  expectRefused(o, "reversal_step_factor");
  o = {};
  o.converged_step_m = -0.001;
  expectRefused(o, "converged_step_m");
  o = {};
  o.step_deflection_m = -0.001;
  expectRefused(o, "step_deflection_m");
  o = {};
  o.snapshot_timeout_s = 0.0;
  expectRefused(o, "snapshot_timeout_s");
  o = {};
  o.move.lookahead_m = 0.0;
  expectRefused(o, "lookahead_m");
  o = {};
  o.avoidance.turn_speed_rad_per_s = std::numeric_limits<double>::quiet_NaN();
  expectRefused(o, "turn_speed_rad_per_s");
  EXPECT_THROW(CombinedHoming(kLayout, nullptr, CombinedHomingOptions{}, 1), InvalidArgument);
}

// The move section's max_deflection_m is for move goals (the move action, the planner's legs): the
// trial's own steps keep stopping at an obstacle and handing over to the avoidance layer (Fig. 2),
// unless the homing section's step_deflection_m lets them slide aside too.
TEST(CombinedHoming, TheTrialsOwnStepsSlideAsideOnlyByStepDeflection) {
  const HomingControllerOptions o =
      parseHomingControllerOptions(YamlReader(YAML::Load("{move: {max_deflection_m: 0.05}}"), "homing.yaml"));
  EXPECT_DOUBLE_EQ(o.homing.move.max_deflection_m, 0.05);
  EXPECT_EQ(o.homing.step_deflection_m, 0.0);
  CombinedHoming homing(kLayout, std::make_shared<ScriptedHoming>(std::vector<HomingEstimate>{HomingEstimate{}}),
                        o.homing, 1);
  EXPECT_EQ(homing.move().options().max_deflection_m, 0.0);
  const HomingControllerOptions sliding = parseHomingControllerOptions(
      YamlReader(YAML::Load("{move: {max_deflection_m: 0.05}, homing: {step_deflection_m: 0.03}}"), "homing.yaml"));
  CombinedHoming slides(kLayout, std::make_shared<ScriptedHoming>(std::vector<HomingEstimate>{HomingEstimate{}}),
                        sliding.homing, 1);
  EXPECT_EQ(slides.move().options().max_deflection_m, 0.03);
  for (const char* bad : {"{move: {max_deflection_m: -0.01}}", "{homing: {step_deflection_m: -0.01}}"}) {
    try {
      parseHomingControllerOptions(YamlReader(YAML::Load(bad), "homing.yaml"));
      FAIL() << "accepted " << bad;
    } catch (const std::exception& e) {
      EXPECT_NE(std::string(e.what()).find("deflection_m"), std::string::npos) << e.what();
    }
  }
}

// A visual step whose left front flank (the +45° sensor) sees an edge 1–3 cm ahead while the robot is
// within 5 mm of the step's line: with step_deflection_m the step slides right past it and the trial
// goes on without an avoidance episode; without, the step is blocked and the avoidance layer takes over.
TEST(CombinedHoming, StepDeflectionSlidesAVisualStepPastAFlankObstacle) {
  for (const double deflection : {0.0, 0.04}) {
    CombinedHomingOptions options;
    options.step_deflection_m = deflection;
    Harness h({estimate(0.5, 0.0), estimate(0.0), estimate(0.0)}, options);
    h.ir = [](const Harness& harness) {
      IrReadings ir(8, 0);
      if (harness.pose.x > 0.01 && harness.pose.x < 0.03 && harness.pose.y > -0.005) ir[1] = 400;
      return ir;
    };
    h.controller.start(0.0, h.pose, pattern());
    h.run(60.0);
    const HomingStatus& s = h.controller.status();
    if (deflection > 0.0) {
      EXPECT_EQ(s.state, HomingState::kSucceeded);
      EXPECT_EQ(s.avoidance_episodes, 0);
      EXPECT_LT(h.pose.y, -0.005) << "passed on the side away from the edge";
      EXPECT_GT(h.pose.x, 0.04);
    } else {
      EXPECT_GE(s.avoidance_episodes, 1);
    }
  }
}

TEST(CombinedHoming, ReverseStepsIsReadFromTheHomingSection) {
  EXPECT_FALSE(parseHomingControllerOptions(YamlReader(YAML::Load("{}"), "homing.yaml")).homing.reverse_steps);
  EXPECT_TRUE(parseHomingControllerOptions(YamlReader(YAML::Load("{homing: {reverse_steps: true}}"), "homing.yaml"))
                  .homing.reverse_steps);
  try {
    parseHomingControllerOptions(YamlReader(YAML::Load("{homing: {reverse_steps: 0.5}}"), "homing.yaml"));
    FAIL() << "a number accepted for reverse_steps";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("reverse_steps"), std::string::npos) << e.what();
  }
}

TEST(ArcIncrementBetween, RecoversArcsExactly) {
  const Pose2 from{0.3, -0.7, 2.9};
  for (const BodyIncrement& inc :
       {BodyIncrement{0.02, 0.0}, BodyIncrement{0.02, 0.3}, BodyIncrement{-0.015, 0.2},
        BodyIncrement{0.0, -0.4}, BodyIncrement{0.05, -2.5}, BodyIncrement{-0.01, -3.0},
        BodyIncrement{1e-7, 1e-10}}) {
    const BodyIncrement got = arcIncrementBetween(from, integrateArc(from, inc));
    EXPECT_NEAR(got.ds_m, inc.ds_m, 1e-12) << inc.ds_m << " " << inc.dtheta_rad;
    EXPECT_NEAR(got.dtheta_rad, inc.dtheta_rad, 1e-12);
  }
  const BodyIncrement none = arcIncrementBetween(from, from);
  EXPECT_EQ(none.ds_m, 0.0);
  EXPECT_EQ(none.dtheta_rad, 0.0);
}

TEST(CombinedHoming, SucceedsAfterTwoConsecutiveZeroRatios) {
  CombinedHomingOptions o;
  o.landmark_distance_m = 0.5;
  o.step_gain = 0.5;
  o.max_step_m = 0.05;
  // Steps: min(0.05, 0.5·0.4·0.5 = 0.1) = 0.05, then min(0.05, 0.5·0.12·0.5 = 0.03) = 0.03, then
  // nothing twice.
  Harness h({estimate(0.4), estimate(0.12), estimate(0.0, 2.0), estimate(0.0, -1.0, 0.97)}, o);
  // The last view is the one of a robot on the home place turned 20° counter-clockwise.
  const double upsilon = degToRad(20.0);
  h.view = [&](const Harness& self) {
    return self.controller.status().iterations >= 3 ? rotated(pattern(), upsilon) : pattern();
  };
  h.controller.start(0.0, h.pose, pattern());
  EXPECT_TRUE(h.controller.running());
  EXPECT_EQ(h.controller.status().phase, HomingPhase::kStopping);  // no metric vector: visual at once
  h.run(60.0);
  const HomingStatus& s = h.controller.status();
  ASSERT_EQ(s.state, HomingState::kSucceeded) << s.message;
  EXPECT_EQ(s.reason, HomingFailure::kNone);
  EXPECT_EQ(s.iterations, 4);
  EXPECT_EQ(h.homing->calls(), 4u);
  EXPECT_EQ(s.zero_ratio_streak, 2);
  EXPECT_DOUBLE_EQ(s.last_similarity, 0.97);
  EXPECT_EQ(s.phase, HomingPhase::kFinished);
  // Drove 5 + 3 cm straight ahead (β = 0), and did not move between the two zero-ρ iterations.
  ASSERT_EQ(h.pose_at_iteration.size(), 4u);
  EXPECT_NEAR(h.pose_at_iteration[1].x, 0.05, 0.003);
  EXPECT_NEAR(h.pose_at_iteration[2].x, 0.08, 0.004);
  EXPECT_EQ(h.pose_at_iteration[3].x, h.pose_at_iteration[2].x);
  EXPECT_EQ(h.pose_at_iteration[3].theta, h.pose_at_iteration[2].theta);
  // υ = φ_t − φ_r (eq. 15) of that last view: +20°.
  ASSERT_TRUE(s.has_heading_offset);
  EXPECT_NEAR(s.heading_offset_rad, upsilon, degToRad(0.5));
  // The relative path integrator saw the whole trial.
  EXPECT_NEAR(s.pose_change.x, h.pose.x, 1e-9);
  EXPECT_NEAR(s.pose_change.y, h.pose.y, 1e-9);
  EXPECT_GT(s.pose_change_covariance(0, 0), 0.0);
  EXPECT_GT(s.pose_change_covariance.determinant(), 0.0);
  EXPECT_NE(s.message.find("4 iterations"), std::string::npos);
  // Finished: zero commands, no more estimates.
  const VelocityCommand c = h.controller.update(h.t(), h.pose, IrReadings(8, 0), nullptr);
  EXPECT_EQ(c.v_m_per_s, 0.0);
  EXPECT_EQ(c.omega_rad_per_s, 0.0);
  EXPECT_STREQ(toString(s.state), "succeeded");
}

TEST(CombinedHoming, NonZeroRatioResetsTheStreak) {
  Harness h({estimate(0.0), estimate(0.3), estimate(0.0), estimate(0.0)});
  h.controller.start(0.0, h.pose, pattern());
  h.run(60.0);
  ASSERT_EQ(h.controller.status().state, HomingState::kSucceeded);
  EXPECT_EQ(h.controller.status().iterations, 4);
}

TEST(CombinedHoming, SuccessThresholdOnTheDistanceRatio) {
  CombinedHomingOptions o;
  o.success_distance_ratio = 0.05;
  Harness h({estimate(0.05), estimate(0.04)}, o);
  h.controller.start(0.0, h.pose, pattern());
  h.run(60.0);
  EXPECT_EQ(h.controller.status().state, HomingState::kSucceeded);
  EXPECT_EQ(h.controller.status().iterations, 2);
}

TEST(CombinedHoming, StepIsTurnByBetaThenMinOfMaxStepAndKRhoR) {
  CombinedHomingOptions o;
  o.landmark_distance_m = 0.4;
  o.step_gain = 0.5;
  o.max_step_m = 0.05;
  for (const auto& [rho, expected] : {std::pair<double, double>{0.1, 0.02}, {0.2, 0.04}, {0.9, 0.05}}) {
    Harness h({estimate(rho, 1.2), estimate(0.0), estimate(0.0)}, o);
    h.controller.start(0.0, h.pose, pattern());
    while (h.controller.status().iterations == 0 && h.t() < 5.0) h.run(h.t() + kDt);
    EXPECT_EQ(h.controller.status().phase, HomingPhase::kVisualStep);
    EXPECT_DOUBLE_EQ(h.controller.move().motion().distance_m, expected) << rho;
    EXPECT_DOUBLE_EQ(h.controller.move().motion().turn_rad, 1.2);
    EXPECT_DOUBLE_EQ(h.controller.status().home_vector.turn_rad, 1.2);
    EXPECT_DOUBLE_EQ(h.controller.status().home_vector.distance_m, rho * 0.4);  // ρ*·R
    h.run(60.0);
    ASSERT_EQ(h.controller.status().state, HomingState::kSucceeded);
    // Turned to β and drove the step.
    EXPECT_NEAR(h.pose.theta, 1.2, 0.03);
    EXPECT_NEAR(h.pose.position().norm(), expected, 0.003);
  }
}

TEST(CombinedHoming, UsesOnlySnapshotsStampedAfterTheStop) {
  CombinedHomingOptions o;
  o.settle_s = 0.2;
  auto homing = std::make_shared<ScriptedHoming>(std::vector<HomingEstimate>{estimate(0.0), estimate(0.0)});
  CombinedHoming c(kLayout, homing, o, 1);
  const IrReadings ir(8, 0);
  const Pose2 pose;
  const StampedSnapshot stale{-0.5, pattern()};
  c.start(0.0, pose, pattern());
  EXPECT_FALSE(c.wantsSnapshot());  // still settling
  for (int i = 1; i <= 6; ++i) c.update(i * kDt, pose, ir, &stale);
  EXPECT_TRUE(c.wantsSnapshot());
  EXPECT_DOUBLE_EQ(c.snapshotWantedAfter_s(), 0.2);
  EXPECT_EQ(homing->calls(), 0u);  // the stale one was never used
  const StampedSnapshot early{0.19, pattern()};
  c.update(0.35, pose, ir, &early);
  EXPECT_EQ(homing->calls(), 0u);
  const StampedSnapshot fresh{0.2, pattern()};
  c.update(0.4, pose, ir, &fresh);
  EXPECT_EQ(homing->calls(), 1u);
  EXPECT_EQ(c.status().iterations, 1);
  // ρ* = 0 once: waits for another fresh snapshot, the same one does not count twice.
  EXPECT_TRUE(c.wantsSnapshot());
  c.update(0.45, pose, ir, &fresh);
  c.update(0.5, pose, ir, nullptr);
  EXPECT_EQ(homing->calls(), 1u);
  const StampedSnapshot next{0.5, pattern()};
  c.update(0.55, pose, ir, &next);
  EXPECT_EQ(homing->calls(), 2u);
  EXPECT_EQ(c.status().state, HomingState::kSucceeded);
}

TEST(CombinedHoming, FailsAfterTooManyIterations) {
  CombinedHomingOptions o;
  o.max_iterations = 5;
  Harness h({estimate(0.5, 0.7)}, o);
  h.controller.start(0.0, h.pose, pattern());
  h.run(200.0);
  const HomingStatus& s = h.controller.status();
  EXPECT_EQ(s.state, HomingState::kFailed);
  EXPECT_EQ(s.reason, HomingFailure::kTooManyIterations);
  EXPECT_STREQ(toString(s.reason), "too_many_iterations");
  EXPECT_EQ(s.iterations, 5);
  EXPECT_EQ(h.homing->calls(), 5u);
  EXPECT_FALSE(s.has_heading_offset);
  EXPECT_NE(s.message.find("5 iterations"), std::string::npos);
  // Bounded time: 5 iterations of at most (settle + snapshot wait + turn + 5 cm drive) each.
  EXPECT_LT(s.finished_s, 5 * (0.2 + 0.1 + 0.7 / 0.15 + 0.05 / 0.008) + 1.0);
}

// A home vector field whose sink the fixed steps overshoot: the direction always points at `sink`
// (odometry frame) but ρ* stays 0.4, as warping reports it next to an obstacle (the too_many_iterations
// trials of exploration: 2 cm from the node, β = 180° on every step).
class SinkHoming : public SnapshotHoming {
 public:
  SinkHoming(const Pose2* pose, Eigen::Vector2d sink) : pose_(pose), sink_(std::move(sink)) {}
  HomingEstimate estimate(const Snapshot&, const Snapshot&) const override {
    const Eigen::Vector2d d = sink_ - pose_->position();
    return ::vgn::estimate(0.4, wrapAngle(std::atan2(d.y(), d.x()) - pose_->theta));
  }
  std::string name() const override { return "sink"; }

 private:
  const Pose2* pose_;
  Eigen::Vector2d sink_;
};

// What a trial against SinkHoming did besides its end pose.
struct SinkRun {
  double turned_rad = 0.0;     // Σ |ω|·dt
  double backed_m = 0.0;       // Σ distance driven with v < 0
  bool backed_into_obstacle = false;  // v < 0 while the rear sensors read above the threshold
};

// Runs a trial against SinkHoming with an ideal unicycle; returns the final pose. `ir` gives the
// readings at a pose (none by default).
Pose2 homeToSink(const CombinedHomingOptions& o, const Eigen::Vector2d& sink, HomingStatus* status,
                 SinkRun* run = nullptr,
                 const std::function<IrReadings(const Pose2&)>& ir = [](const Pose2&) { return IrReadings(8, 0); }) {
  Pose2 pose;
  CombinedHoming c(kLayout, std::make_shared<SinkHoming>(&pose, sink), o, 1);
  c.start(0.0, pose, pattern());
  SinkRun r;
  for (int tick = 0; c.running() && tick < 100000; ++tick) {
    const StampedSnapshot s{tick * kDt, pattern()};
    const IrReadings readings = ir(pose);
    const VelocityCommand v = c.update(tick * kDt, pose, readings, &s);
    r.turned_rad += std::abs(v.omega_rad_per_s) * kDt;
    if (v.v_m_per_s < 0.0) {
      r.backed_m -= v.v_m_per_s * kDt;
      if (c.avoidance().sectors().obstacleBehind(readings, o.move.obstacle_threshold)) {
        r.backed_into_obstacle = true;
      }
    }
    pose = integrateArc(pose, {v.v_m_per_s * kDt, v.omega_rad_per_s * kDt});
  }
  *status = c.status();
  if (run) *run = r;
  return pose;
}

TEST(CombinedHoming, DampedStepsStopWhereTheHomeVectorsMeet) {
  const Eigen::Vector2d sink(0.12, 0.03);
  CombinedHomingOptions undamped;
  HomingStatus s;
  homeToSink(undamped, sink, &s);
  // Undamped (the paper's controller), 5 cm steps straddle the sink until the iterations run out.
  EXPECT_EQ(s.state, HomingState::kFailed);
  EXPECT_EQ(s.reason, HomingFailure::kTooManyIterations);
  EXPECT_GT(s.reversals, 30) << "turned back on nearly every step";
  EXPECT_DOUBLE_EQ(s.step_scale, 1.0);

  CombinedHomingOptions damped;
  damped.reversal_step_factor = 0.5;
  damped.converged_step_m = 0.005;
  const Pose2 end = homeToSink(damped, sink, &s);
  ASSERT_EQ(s.state, HomingState::kSucceeded) << s.message;
  EXPECT_TRUE(s.converged);
  EXPECT_TRUE(s.has_heading_offset);
  EXPECT_NE(s.message.find("converged"), std::string::npos) << s.message;
  // 5 → 2.5 → 1.25 → 0.63 → 0.31 cm: after four reversals the step is below 5 mm.
  EXPECT_EQ(s.reversals, 4);
  EXPECT_DOUBLE_EQ(s.step_scale, std::pow(0.5, s.reversals));
  EXPECT_LT(s.iterations, 12);
  EXPECT_LT((end.position() - sink).norm(), 0.01);

  // Damped without the convergence test: it still ends near the sink, but by the iteration limit.
  damped.converged_step_m = 0.0;
  const Pose2 late = homeToSink(damped, sink, &s);
  EXPECT_EQ(s.reason, HomingFailure::kTooManyIterations);
  EXPECT_LT((late.position() - sink).norm(), 0.01);
}

TEST(CombinedHoming, DampingDoesNotShortenStepsThatKeepTheirDirection) {
  // The sink straight ahead, 30 cm: no reversal until it is passed, so the first steps are the full 5 cm.
  CombinedHomingOptions damped;
  damped.reversal_step_factor = 0.5;
  damped.converged_step_m = 0.005;
  damped.max_iterations = 5;
  HomingStatus s;
  const Pose2 end = homeToSink(damped, {0.3, 0.0}, &s);
  EXPECT_EQ(s.reason, HomingFailure::kTooManyIterations);
  EXPECT_EQ(s.reversals, 0);
  // Four 5 cm steps (the fifth estimate ends the trial before driving; each drive stops a little short).
  EXPECT_NEAR(end.x, 0.20, 0.01);
}

// reverse_steps: the same overshot sink, but a home direction behind the robot is driven backwards
// after turning by its deviation from 180° - the dithering that half-turned on every step (and drifted
// the odometry's heading by each half turn's encoder error) hardly turns at all.
TEST(CombinedHoming, ReverseStepsBackUpInsteadOfTurningRound) {
  const Eigen::Vector2d sink(0.12, 0.03);
  HomingStatus forward, backing;
  SinkRun f, b;
  const Pose2 forward_end = homeToSink({}, sink, &forward, &f);
  CombinedHomingOptions o;
  o.reverse_steps = true;
  const Pose2 backing_end = homeToSink(o, sink, &backing, &b);
  // The trial is the same one - the steps still straddle the sink until the iterations run out ...
  EXPECT_EQ(backing.reason, HomingFailure::kTooManyIterations);
  EXPECT_EQ(backing.iterations, forward.iterations);
  EXPECT_GT(backing.reversals, 30);
  EXPECT_LT((backing_end.position() - sink).norm(), 0.06);
  EXPECT_LT((forward_end.position() - sink).norm(), 0.06);
  // ... but forwards it turned half round on nearly every step, backing up it turned only on the way in.
  EXPECT_DOUBLE_EQ(f.backed_m, 0.0);
  EXPECT_GT(f.turned_rad, 30 * (kPi - 0.3));
  EXPECT_LT(b.turned_rad, 1.0);
  EXPECT_GT(b.backed_m, 15 * 0.045);
  EXPECT_NEAR(wrapAngle(backing_end.theta - std::atan2(sink.y(), sink.x())), 0.0, 0.1)
      << "still facing the way it came";

  // Something behind the robot: no backing up into it - it turns round as the paper's controller does.
  const auto wall_behind = [](const Pose2&) {
    IrReadings ir(8, 0);
    ir[6] = ir[7] = 400;  // the two rear sensors
    return ir;
  };
  HomingStatus walled;
  SinkRun w;
  homeToSink(o, sink, &walled, &w, wall_behind);
  EXPECT_DOUBLE_EQ(w.backed_m, 0.0);
  EXPECT_GT(w.turned_rad, 30 * (kPi - 0.3));
  EXPECT_EQ(walled.avoidance_episodes, 0);
}

// A reverse step that the rear sensors stop ends like a step that arrived: the robot looks again;
// it never backs into what they see, and the avoidance layer (which looks ahead) is not started.
TEST(CombinedHoming, AnObstacleBehindEndsAReverseStepWithoutAvoidance) {
  CombinedHomingOptions o;
  o.reverse_steps = true;
  HomingStatus s;
  SinkRun r;
  // The sink 20 cm behind the start; a wall appears behind the robot once it has backed 2 cm.
  homeToSink(o, {-0.2, 0.0}, &s, &r, [](const Pose2& p) {
    IrReadings ir(8, 0);
    if (p.x < -0.02) ir[6] = ir[7] = 400;
    return ir;
  });
  EXPECT_FALSE(r.backed_into_obstacle);
  EXPECT_GT(r.backed_m, 0.015);
  EXPECT_EQ(s.avoidance_episodes, 0);
  EXPECT_EQ(s.reason, HomingFailure::kTooManyIterations);
  // Then (rear blocked) it turned round once and stepped forwards towards the sink.
  EXPECT_GT(r.turned_rad, kPi - 0.1);
}

TEST(CombinedHoming, FailsAfterRepeatedAvoidance) {
  // An obstacle straight ahead whatever the heading: every step is blocked as it starts to drive.
  Harness h({estimate(0.5, 0.4)});
  h.ir = [](const Harness&) {
    IrReadings ir(8, 0);
    ir[2] = ir[3] = 600;
    ir[1] = 300;
    return ir;
  };
  h.controller.start(0.0, h.pose, pattern());
  h.run(200.0);
  const HomingStatus& s = h.controller.status();
  EXPECT_EQ(s.state, HomingState::kFailed);
  EXPECT_EQ(s.reason, HomingFailure::kRepeatedAvoidance);
  EXPECT_EQ(s.avoidance_episodes, 3);
  EXPECT_EQ(s.iterations, 3);  // one blocked step per iteration
  EXPECT_FALSE(h.forward_into_obstacle);
  EXPECT_FALSE(h.controller.avoidance().active());  // the third episode was completed
  // The phases: stop, snapshot, step, avoid — three times.
  int avoiding = 0;
  for (HomingPhase p : h.phases) avoiding += p == HomingPhase::kAvoiding ? 1 : 0;
  EXPECT_EQ(avoiding, 3);
}

TEST(CombinedHoming, Cancel) {
  Harness h({estimate(0.5)});
  h.controller.cancel(0.0);  // idle: no effect
  EXPECT_EQ(h.controller.status().state, HomingState::kIdle);
  h.controller.start(0.0, h.pose, pattern());
  h.run(2.0);
  ASSERT_TRUE(h.controller.running());
  h.controller.cancel(h.t());
  EXPECT_EQ(h.controller.status().state, HomingState::kFailed);
  EXPECT_EQ(h.controller.status().reason, HomingFailure::kCancelled);
  EXPECT_STREQ(toString(HomingFailure::kCancelled), "cancelled");
  const VelocityCommand c = h.controller.update(h.t(), h.pose, IrReadings(8, 0), nullptr);
  EXPECT_EQ(c.v_m_per_s, 0.0);
  EXPECT_EQ(c.omega_rad_per_s, 0.0);
  EXPECT_FALSE(h.controller.move().running());
  h.controller.cancel(h.t());  // finished: no effect
  EXPECT_EQ(h.controller.status().reason, HomingFailure::kCancelled);
}

TEST(CombinedHoming, FailsWithoutFreshSnapshots) {
  CombinedHomingOptions o;
  o.settle_s = 0.2;
  o.snapshot_timeout_s = 1.0;
  Harness h({estimate(0.5)}, o);
  h.provide_snapshots = false;
  h.controller.start(0.0, h.pose, pattern());
  h.run(10.0);
  EXPECT_EQ(h.controller.status().reason, HomingFailure::kSnapshotTimeout);
  EXPECT_NEAR(h.controller.status().finished_s, 0.2 + 1.0, kDt + 1e-9);
}

TEST(CombinedHoming, UnusableSnapshotFailsCleanly) {
  auto warping = std::make_shared<ImageWarping>(72, WarpingOptions{});
  CombinedHoming c(kLayout, warping, CombinedHomingOptions{}, 1);
  Snapshot flat;
  flat.values.assign(72, 100.0);
  EXPECT_THROW(c.start(0.0, {}, Snapshot{}), InvalidArgument);
  EXPECT_FALSE(c.running());
  c.start(0.0, {}, pattern());
  const StampedSnapshot current{1.0, flat};  // zero variance: warping refuses it
  for (int i = 1; i <= 10 && c.running(); ++i) c.update(0.2 + i * kDt, {}, IrReadings(8, 0), &current);
  EXPECT_EQ(c.status().state, HomingState::kFailed);
  EXPECT_EQ(c.status().reason, HomingFailure::kInvalidSnapshot);
  EXPECT_NE(c.status().message.find("unusable snapshot"), std::string::npos);
}

TEST(CombinedHoming, FollowsTheMetricVectorFirst) {
  Harness h({estimate(0.0), estimate(0.0)});
  const Eigen::Vector2d goal(0.3, 0.1);
  h.pose = {0.0, 0.0, -0.5};
  h.controller.start(0.0, h.pose, pattern(), goal);
  EXPECT_EQ(h.controller.status().phase, HomingPhase::kMetricVector);
  EXPECT_NEAR(h.controller.status().home_vector.distance_m, goal.norm(), 1e-12);
  EXPECT_NEAR(h.controller.status().home_vector.turn_rad, std::atan2(0.1, 0.3) + 0.5, 1e-12);
  EXPECT_FALSE(h.controller.wantsSnapshot());
  h.run(60.0);
  ASSERT_EQ(h.controller.status().state, HomingState::kSucceeded);
  ASSERT_EQ(h.pose_at_iteration.size(), 2u);
  // No estimate before the metric goal was reached.
  EXPECT_LT((h.pose_at_iteration[0].position() - goal).norm(), 0.005);
  EXPECT_EQ(h.phases.front(), HomingPhase::kMetricVector);
  // The same with the paper's polar vector p = (turn, distance) from the start pose (eq. 3).
  Harness g({estimate(0.0), estimate(0.0)});
  g.pose = {0.0, 0.0, -0.5};
  g.controller.startWithVector(0.0, g.pose, pattern(), {std::atan2(0.1, 0.3) + 0.5, goal.norm()});
  g.run(60.0);
  ASSERT_EQ(g.pose_at_iteration.size(), 2u);
  EXPECT_LT((g.pose_at_iteration[0].position() - goal).norm(), 0.005);
}

TEST(CombinedHoming, AvoidanceInTheMetricPhaseResumesTheVectorThenAborts) {
  // A wall across the way at x = 0.1 (seen ahead when facing +x): the metric vector to (0.3, 0) is
  // blocked every time it is resumed.
  Harness h({estimate(0.0)});
  h.ir = [](const Harness& self) {
    IrReadings ir(8, 0);
    if (self.pose.x > 0.08 && std::abs(wrapAngle(self.pose.theta)) < degToRad(60.0)) ir[2] = ir[3] = 500;
    return ir;
  };
  h.controller.start(0.0, h.pose, pattern(), Eigen::Vector2d(0.3, 0.0));
  h.run(120.0);
  const HomingStatus& s = h.controller.status();
  EXPECT_EQ(s.reason, HomingFailure::kRepeatedAvoidance);
  EXPECT_EQ(s.iterations, 0);  // never reached the visual phase
  EXPECT_EQ(h.homing->calls(), 0u);
  EXPECT_FALSE(h.forward_into_obstacle);
  const std::vector<HomingPhase> expected = {
      HomingPhase::kMetricVector, HomingPhase::kAvoiding, HomingPhase::kMetricVector, HomingPhase::kAvoiding,
      HomingPhase::kMetricVector, HomingPhase::kAvoiding, HomingPhase::kFinished};
  EXPECT_EQ(h.phases, expected);
  EXPECT_LT(h.pose.x, 0.1);
}

TEST(CombinedHoming, PoseChangeFromPosesEqualsFedIncrements) {
  Harness h({estimate(0.6, 1.0), estimate(0.3, -2.0), estimate(0.2, 0.5), estimate(0.0), estimate(0.0)});
  h.controller.start(0.0, h.pose, pattern());
  h.run(60.0);
  ASSERT_EQ(h.controller.status().state, HomingState::kSucceeded);
  // A second controller that is fed the raw increments instead of odometry poses.
  CombinedHomingOptions o;
  o.integrate_odometry_poses = false;
  CombinedHoming fed(kLayout, std::make_shared<ScriptedHoming>(std::vector<HomingEstimate>{estimate(0.5)}), o,
                     1);
  fed.start(0.0, {}, pattern());
  for (const BodyIncrement& inc : h.increments) fed.addOdometryIncrement(inc);
  const HomingStatus& a = h.controller.status();
  const HomingStatus& b = fed.status();
  EXPECT_NEAR(a.pose_change.x, b.pose_change.x, 1e-9);
  EXPECT_NEAR(a.pose_change.y, b.pose_change.y, 1e-9);
  EXPECT_NEAR(wrapAngle(a.pose_change.theta - b.pose_change.theta), 0.0, 1e-9);
  EXPECT_LT((a.pose_change_covariance - b.pose_change_covariance).cwiseAbs().maxCoeff(),
            1e-9 * b.pose_change_covariance.cwiseAbs().maxCoeff());
  // And it equals the true relative pose (odometry is ideal here).
  EXPECT_NEAR(a.pose_change.x, h.pose.x, 1e-9);
  EXPECT_NEAR(a.pose_change.y, h.pose.y, 1e-9);
  EXPECT_NEAR(wrapAngle(a.pose_change.theta - h.pose.theta), 0.0, 1e-9);
  EXPECT_THROW(fed.addOdometryIncrement({std::nan(""), 0.0}), InvalidArgument);
}

TEST(CombinedHoming, RestartResetsCountersAndBadInputThrows) {
  Harness h({estimate(0.5)});
  h.controller.start(0.0, h.pose, pattern());
  h.run(5.0);
  ASSERT_GT(h.controller.status().iterations, 0);
  h.controller.start(h.t(), h.pose, pattern());
  EXPECT_EQ(h.controller.status().iterations, 0);
  EXPECT_EQ(h.controller.status().avoidance_episodes, 0);
  EXPECT_DOUBLE_EQ(h.controller.status().started_s, h.t());
  EXPECT_THROW(h.controller.update(h.t(), h.pose, IrReadings(3, 0), nullptr), InvalidArgument);
  EXPECT_THROW(h.controller.update(std::nan(""), h.pose, IrReadings(8, 0), nullptr), InvalidArgument);
  EXPECT_THROW(h.controller.start(0.0, {}, pattern(), Eigen::Vector2d(std::nan(""), 0.0)), InvalidArgument);
  EXPECT_STREQ(toString(HomingPhase::kAwaitingSnapshot), "awaiting_snapshot");
}

}  // namespace
}  // namespace vgn
