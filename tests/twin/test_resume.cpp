// A closed-loop run killed at any step and restarted from its checkpoint (issue 6, point 5):
// the resumed run goes on from the recorded state, the written trajectory covers the whole move
// without a gap, nothing collides, faults known before the kill stay known, and a checkpoint is
// only ever resumed by the run that wrote it.
#include <cmath>
#include <filesystem>

#include <gtest/gtest.h>

#include "models/error.h"
#include "planner/check.h"
#include "planner/param_table.h"
#include "scenes/generate.h"
#include "tests/testing/helpers.h"
#include "twin/closed_loop.h"

namespace fibertwin {
namespace {

namespace fs = std::filesystem;

const Scene& scene37() {
  static const Scene scene = testing::hex_scene(37, 3);
  return scene;
}

// With the closed loop's guard, as `fibertwin twin` runs it.
const Problem& problem37() {
  static const Problem problem = [] {
    PlannerParams params;
    params.async_guard = true;
    return make_problem(scene37(), params);
  }();
  return problem;
}

ClosedLoopOptions faulty_options(const std::string& checkpoint) {
  ClosedLoopOptions o;
  o.faults = {parse_fault_flag(Fault::Kind::kStuck, "2:alpha:1"),
              parse_fault_flag(Fault::Kind::kDropped, "5:0.3"),
              parse_fault_flag(Fault::Kind::kDelayed, "6:0.03")};
  o.noise_deg = 0.005;
  o.checkpoint = checkpoint;
  return o;
}

void expect_whole_and_clean(const Scene& scene, const ClosedLoopResult& r, double dt) {
  EXPECT_TRUE(r.contacts.empty());
  ASSERT_GT(r.trajectory.samples(), 1u);
  EXPECT_EQ(r.trajectory.times.front(), 0.0);
  for (size_t k = 1; k < r.trajectory.samples(); ++k)
    ASSERT_NEAR(r.trajectory.times[k] - r.trajectory.times[k - 1], dt, 1e-9) << "sample " << k;
  const CheckResult c = check_trajectory(scene, r.trajectory);
  EXPECT_TRUE(c.collisions.empty());
  EXPECT_TRUE(c.violations.empty());
}

TEST(Resume, AnInterruptedRunGoesOnFromItsCheckpointAndLosesNothing) {
  const Scene& scene = scene37();
  const Problem& problem = problem37();
  const double dt = problem.params.dt_s;
  const std::string dir = testing::temp_dir(), ckpt = dir + "/run.ckpt";
  const ClosedLoopResult whole = run_closed_loop(problem, faulty_options(""));

  ClosedLoopOptions o = faulty_options(ckpt);
  o.interrupt_after_steps = 40;
  const ClosedLoopResult first = run_closed_loop(problem, o);
  ASSERT_TRUE(first.interrupted);
  EXPECT_EQ(first.steps, 40);
  ASSERT_TRUE(fs::exists(ckpt));
  ASSERT_TRUE(fs::exists(ckpt + ".journal"));
  // The stuck joint (from 1 s) was found before the interruption at 2 s.
  ASSERT_TRUE(first.faults[0].detected);

  o.interrupt_after_steps = 0;
  o.resume = true;
  const ClosedLoopResult rest = run_closed_loop(problem, o);
  EXPECT_FALSE(rest.interrupted);
  EXPECT_EQ(rest.resumed_at_step, 40);
  expect_whole_and_clean(scene, rest, dt);
  // The samples before the interruption are the ones the first run recorded, bit for bit.
  for (size_t k = 0; k <= 40; ++k)
    for (size_t i = 0; i < problem.size(); ++i) {
      ASSERT_EQ(rest.trajectory.pose(k, i).alpha, first.trajectory.pose(k, i).alpha);
      ASSERT_EQ(rest.trajectory.pose(k, i).beta, first.trajectory.pose(k, i).beta);
    }
  // What the loop knew goes on: the stuck joint is not found a second time.
  EXPECT_EQ(rest.faults[0].detected_s, first.faults[0].detected_s);
  EXPECT_GE(rest.faults[1].commands_dropped, first.faults[1].commands_dropped);
  // The drives stop when the controller dies, so the resumed motion differs from the whole run
  // by the motors' restart only: the same targets are reached.
  EXPECT_NEAR(rest.converged, whole.converged, 2);
  EXPECT_GT(rest.trajectory.samples(), 41u);
}

TEST(Resume, ARunKilledAgainAndAgainStillFinishesWhole) {
  const Scene& scene = scene37();
  const Problem& problem = problem37();
  const std::string dir = testing::temp_dir(), ckpt = dir + "/run.ckpt";
  ClosedLoopOptions o = faulty_options(ckpt);
  o.interrupt_after_steps = 37;
  ClosedLoopResult r = run_closed_loop(problem, o);
  int restarts = 0;
  o.resume = true;
  while (r.interrupted && restarts < 100) {
    r = run_closed_loop(problem, o);
    ++restarts;
  }
  ASSERT_FALSE(r.interrupted);
  EXPECT_GT(restarts, 3);
  expect_whole_and_clean(scene, r, problem.params.dt_s);
  const ClosedLoopResult whole = run_closed_loop(problem, faulty_options(""));
  EXPECT_NEAR(r.converged, whole.converged, 2);
}

TEST(Resume, ARunKilledAfterItEndedOnlyFinishesAgain) {
  // Killed after the loop ended but before the outputs were final: the resumed run does no step,
  // and gives the same result.
  const Scene& scene = scene37();
  const Problem& problem = problem37();
  const std::string dir = testing::temp_dir(), ckpt = dir + "/run.ckpt";
  ClosedLoopOptions o = faulty_options(ckpt);
  const ClosedLoopResult done = run_closed_loop(problem, o);
  ASSERT_FALSE(done.interrupted);
  ASSERT_TRUE(fs::exists(ckpt));
  o.resume = true;
  const ClosedLoopResult again = run_closed_loop(problem, o);
  EXPECT_EQ(again.steps, done.steps);
  EXPECT_EQ(again.stop_reason, done.stop_reason);
  EXPECT_EQ(again.converged, done.converged);
  EXPECT_EQ(again.trajectory.alpha, done.trajectory.alpha);
  EXPECT_EQ(again.trajectory.beta, done.trajectory.beta);
  EXPECT_EQ(again.contacts.size(), done.contacts.size());
  EXPECT_EQ(again.near_contacts.size(), done.near_contacts.size());
  expect_whole_and_clean(scene, again, problem.params.dt_s);
}

TEST(Resume, ACheckpointIsOnlyResumedByTheRunThatWroteIt) {
  const Problem& problem = problem37();
  const std::string dir = testing::temp_dir(), ckpt = dir + "/run.ckpt";
  ClosedLoopOptions o = faulty_options(ckpt);
  o.interrupt_after_steps = 10;
  ASSERT_TRUE(run_closed_loop(problem, o).interrupted);
  o.interrupt_after_steps = 0;
  o.resume = true;
  ClosedLoopOptions other = o;
  other.seed = 2;
  FIBERTWIN_EXPECT_THROWS_MESSAGE(run_closed_loop(problem, other), InputError,
                                  "the checkpoint was written for other inputs");
  other = o;
  other.faults.pop_back();
  FIBERTWIN_EXPECT_THROWS_MESSAGE(run_closed_loop(problem, other), InputError, "other inputs");
  // Any planner parameter of the table, changed by the smallest step it can take.
  for (const ParamEntry& entry : planner_param_table()) {
    SCOPED_TRACE(entry.name);
    Problem changed = problem;
    const double v = planner_param_value(changed.params, entry);
    const bool is_double = std::holds_alternative<double PlannerParams::*>(entry.member);
    const double to = is_double ? std::nextafter(v, v + 1)
                      : std::holds_alternative<int PlannerParams::*>(entry.member) ? v + 1
                                                                                   : 1 - v;
    ASSERT_FALSE(set_planner_param(changed.params, entry.name, to).has_value());
    FIBERTWIN_EXPECT_THROWS_MESSAGE(run_closed_loop(changed, o), InputError, "other inputs");
  }

  // A journal that lost samples (a disk that lied) is an error naming the journal.
  const std::string journal = ckpt + ".journal";
  fs::resize_file(journal, fs::file_size(journal) / 2);
  FIBERTWIN_EXPECT_THROWS_MESSAGE(run_closed_loop(problem, o), InputError,
                                  journal + ": the journal holds");
  // A damaged checkpoint names the checkpoint.
  testing::write_text(ckpt, "{\"format\": \"fibertwin-twin-checkpoint/2\", \"inputs\": 3}");
  FIBERTWIN_EXPECT_THROWS_MESSAGE(run_closed_loop(problem, o), InputError,
                                  ckpt + ": malformed checkpoint");
  // One of an older format is refused by its format, not half read.
  testing::write_text(ckpt, "{\"format\": \"fibertwin-twin-checkpoint/1\", \"inputs\": 3}");
  FIBERTWIN_EXPECT_THROWS_MESSAGE(run_closed_loop(problem, o), InputError,
                                  ckpt + ": not a checkpoint: expected format");
  fs::remove(ckpt);
  FIBERTWIN_EXPECT_THROWS_MESSAGE(run_closed_loop(problem, o), InputError, "nothing to resume");
}

TEST(Resume, ASampleWrittenAfterTheLastCheckpointIsDoneAgain) {
  // A kill between the journal append and the checkpoint rename leaves one sample too many: the
  // resumed run drops it and does that step again.
  const Scene& scene = scene37();
  const Problem& problem = problem37();
  const std::string dir = testing::temp_dir(), ckpt = dir + "/run.ckpt";
  ClosedLoopOptions o = faulty_options(ckpt);
  o.interrupt_after_steps = 20;
  const ClosedLoopResult first = run_closed_loop(problem, o);
  ASSERT_TRUE(first.interrupted);
  const std::string saved = testing::read_text(ckpt);
  o.interrupt_after_steps = 1;
  o.resume = true;
  ASSERT_TRUE(run_closed_loop(problem, o).interrupted);  // the journal has 22 samples now
  testing::write_text(ckpt, saved);                      // the checkpoint of step 20
  o.interrupt_after_steps = 0;
  const ClosedLoopResult rest = run_closed_loop(problem, o);
  EXPECT_EQ(rest.resumed_at_step, 20);
  expect_whole_and_clean(scene, rest, problem.params.dt_s);
}

}  // namespace
}  // namespace fibertwin
