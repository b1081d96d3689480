// The twin's drives with a response (TwinOptions::dynamics, issue 13 item 4): each against its
// closed form, the replay open loop, the closed loop on them.
#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "models/units.h"
#include "planner/planner.h"
#include "tests/testing/helpers.h"
#include "twin/closed_loop.h"
#include "twin/twin.h"

namespace fibertwin {
namespace {

constexpr double kDeg = kRadPerDeg;
constexpr double kPi = std::numbers::pi;

Scene lone_unit() {
  return testing::moons_scene({testing::layout_entry(1, Vec2(0, 0))});
}

// Unit 1's alpha after `steps` substeps of `h` at a constant command of `speed` from rest.
double alpha_after(const DriveDynamics& d, double speed, int steps, double h) {
  const Scene s = lone_unit();
  TwinOptions o;
  o.dynamics = d;
  Twin twin(s, {JointPose{0, kPi}}, o);
  for (int k = 0; k < steps; ++k) {
    twin.command(0, speed, 0);
    twin.step(h);
  }
  return twin.pose(0).alpha;
}

TEST(TwinDynamics, AFirstOrderDriveLagsByItsTimeConstant) {
  DriveDynamics d;
  d.alpha.time_constant_s = 0.02;
  const double v = 10 * kDeg, h = 0.001;
  for (const int steps : {10, 50, 200}) {
    // The drive's velocity after k substeps is v (1 - exp(-k h / tau)), the joint its sum.
    double expected = 0;
    for (int k = 1; k <= steps; ++k) expected += v * (1 - std::exp(-k * h / 0.02)) * h;
    EXPECT_NEAR(alpha_after(d, v, steps, h), expected, 2e-3 * v * steps * h) << steps;
  }
  // In the steady state the joint trails the ideal drive by v h sum exp(-k h / tau), about
  // v (tau - h / 2).
  const double r = std::exp(-h / 0.02), lag = v * h * r / (1 - r);
  EXPECT_NEAR(lag, v * (0.02 - h / 2), 1e-3 * lag);
  EXPECT_NEAR(v * 1.0 - alpha_after(d, v, 1000, h), lag, 2e-3 * lag);
}

TEST(TwinDynamics, AnAccelerationLimitRampsTheSpeed) {
  DriveDynamics d;
  d.alpha.max_acceleration = 100 * kDeg;  // 16 deg/s reached after 0.16 s
  const double v = 16 * kDeg, h = 0.001;
  // k substeps into the ramp the drive runs at a k h: the joint has turned a h^2 k (k + 1) / 2.
  for (const int steps : {20, 100, 150})
    EXPECT_NEAR(alpha_after(d, v, steps, h), 100 * kDeg * h * h * steps * (steps + 1) / 2,
                1e-3 * kDeg)
        << steps;
  // After the ramp, at full speed.
  const double at_300 = alpha_after(d, v, 300, h), at_400 = alpha_after(d, v, 400, h);
  EXPECT_NEAR((at_400 - at_300) / (100 * h), v, 1e-3 * v);
}

TEST(TwinDynamics, IdealDrivesAreUnchanged) {
  const Scene s = lone_unit();
  Twin ideal(s, {JointPose{0, kPi}}, TwinOptions{});
  TwinOptions o;
  o.dynamics = DriveDynamics{};  // a response of zeros: immediate and unlimited
  Twin zero(s, {JointPose{0, kPi}}, o);
  for (int k = 0; k < 50; ++k) {
    ideal.command(0, 0.2, -0.1);
    zero.command(0, 0.2, -0.1);
    ideal.step(0.01);
    zero.step(0.01);
  }
  EXPECT_EQ(ideal.pose(0), zero.pose(0));
}

// A stepper's joint stands on whole motor steps from where it started, while the drive counts
// the commanded motion: a slow command moves it a step at a time, never between two.
TEST(TwinDynamics, AJointStandsOnWholeMotorSteps) {
  const Scene s = lone_unit();
  DriveDynamics d;
  d.alpha.step = 0.1 * kDeg;
  TwinOptions o;
  o.dynamics = d;
  const double start = 0.0123;  // not on any step from 0: steps count from here
  Twin twin(s, {JointPose{start, kPi}}, o);
  const double v = 0.93 * kDeg, h = 0.01;  // a step about every 11 substeps
  int moves = 0;
  double last = start;
  for (int k = 1; k <= 95; ++k) {
    twin.command(0, v, 0);
    twin.step(h);
    const double a = twin.pose(0).alpha, steps = (a - start) / d.alpha.step;
    EXPECT_NEAR(steps, std::round(steps), 1e-9) << k;
    // The nearest step to what it has counted.
    EXPECT_NEAR(a, start + std::round(v * h * k / d.alpha.step) * d.alpha.step, 1e-12) << k;
    moves += a != last;
    last = a;
  }
  EXPECT_EQ(moves, 9);  // 0.8835 deg counted: 9 whole steps, each taken once
  // The model's drive gives the steps: MOONS's 43200 and 32000 steps per turn.
  const Model m = load_model("moons");
  ASSERT_TRUE(m.dynamics.has_value());
  EXPECT_NEAR(m.dynamics->alpha.step, 2 * kPi / 43200, 1e-15);
  EXPECT_NEAR(m.dynamics->beta.step, 2 * kPi / 32000, 1e-15);
}

// Alpha 0 -> 30 deg at full speed from the first sample: no ramp in the trajectory.
Trajectory abrupt_move() {
  Trajectory tr;
  tr.positioners = 1;
  const double speed = 16.68 * kDeg * 0.99, dt = 0.05;
  const int moving = static_cast<int>(std::floor(30 * kDeg / (speed * dt)));
  for (int k = 0; k <= moving + 20; ++k) {
    tr.times.push_back(k * dt);
    tr.alpha.push_back(quantize_angle(std::min(k, moving) * speed * dt));
    tr.beta.push_back(kPi);
  }
  return tr;
}

TEST(TwinDynamics, TheReplayReportsTheLagAndEndsWhereItShould) {
  const Scene s = lone_unit();
  const Trajectory tr = abrupt_move();
  const ReplayResult ideal = replay(s, tr, TwinOptions{});
  EXPECT_TRUE(ideal.max_lag_rad.empty());
  TwinOptions o;
  o.dynamics = load_model("moons").dynamics;
  ASSERT_TRUE(o.dynamics);
  const ReplayResult r = replay(s, tr, o);
  ASSERT_EQ(r.max_lag_rad.size(), 1u);
  // At speed the drive trails by what its response lost on the way up, substep by substep
  // (0.01 s): the velocity moves towards the command through the lag, within the acceleration.
  const double v = 16.68 * kDeg * 0.99, tau = o.dynamics->alpha.time_constant_s,
               a = o.dynamics->alpha.max_acceleration, h = 0.01;
  double running = 0, lag = 0;
  for (int k = 0; k < 100; ++k) {
    running += (v - running) * -std::expm1(-h / tau);
    running = std::min(running, a * h * (k + 1));
    lag += (v - running) * h;
  }
  EXPECT_GT(lag, 0.5 * v * v / (2 * a));  // most of it the ramp's
  EXPECT_NEAR(r.max_lag_rad[0], lag, 0.05 * lag);
  EXPECT_GT(r.max_lag_rad[0], 10 * ideal.max_tracking_error_rad);
  // A lag is the drive's nature, not a following fault, and the move ends where it should: a
  // ramp up and a ramp down lose and win back the same angle.
  EXPECT_TRUE(r.followed()) << r.follow_faults.size();
  // (Within half a motor step: the model's drive stands on whole ones.)
  EXPECT_NEAR(r.final_pose[0].alpha, tr.pose(tr.samples() - 1, 0).alpha,
              0.5 * o.dynamics->alpha.step + 1e-3 * kDeg);
}

TEST(TwinDynamics, TheClosedLoopRunsOnThem) {
  const Scene scene = testing::hex_scene(7, 2);
  ClosedLoopOptions o;
  o.twin.dynamics = load_model("moons").dynamics;
  const ClosedLoopResult r = run_closed_loop(make_problem(scene, PlannerParams{}), o);
  EXPECT_GT(r.converged, 0);
  EXPECT_GT(r.max_tracking_error_rad, 0);
  const ClosedLoopResult ideal =
      run_closed_loop(make_problem(scene, PlannerParams{}), ClosedLoopOptions{});
  // The same field with lagging drives is not the same run.
  EXPECT_NE(r.trajectory.alpha, ideal.trajectory.alpha);
}

}  // namespace
}  // namespace fibertwin
