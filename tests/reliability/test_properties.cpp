// Property tests (issue 6 point 6): random small scenes, 2-50 positioners on jittered hex
// layouts with random fields and random disabled units, seeds looped deterministically; every
// plan has zero collisions by the swept reference envelope, no joint-range or speed violation,
// and the same trajectory for 1 and 2 threads; with the asynchronous guard every step is safe
// for any timing of the two moves of a pair.
#include <cstdint>

#include <gtest/gtest.h>

#include "models/envelope.h"
#include "models/error.h"
#include "planner/check.h"
#include "planner/planner.h"
#include "scenes/generate.h"
#include "tests/testing/helpers.h"

namespace fibertwin {
namespace {

Scene random_scene(uint64_t seed) {
  uint64_t state = seed * 0x9E3779B97F4A7C15ull + 1;
  const Model model = load_model("moons");
  const int n = 2 + static_cast<int>(unit_uniform(state) * 49);  // 2..50
  Layout layout = hex_layout(n, model.pitch_mm);
  layout.origin = "random layout " + std::to_string(seed);
  const double disabled_share = unit_uniform(state) * 0.3;
  for (LayoutEntry& e : layout.positioners) {
    // Jitter of up to +-1.5 mm: real focal planes are not perfect grids.
    e.base += Vec2(unit_uniform(state) - 0.5, unit_uniform(state) - 0.5) * 3.0;
    e.enabled = unit_uniform(state) >= disabled_share;
  }
  FieldOptions field;
  field.seed = seed;
  field.fill_fraction = 0.3 + 0.7 * unit_uniform(state);
  field.open_parities = unit_uniform(state) < 0.3;
  TargetSet targets = random_field(model, layout, field);
  return make_scene(model, layout, targets, "random " + std::to_string(seed));
}

// Seeds 1-24 in four ctest entries of six, so that the sanitizer pass runs them in parallel.
class RandomSmallScenes : public ::testing::TestWithParam<int> {};

TEST_P(RandomSmallScenes, AreSafeAndDeterministic) {
  int planned = 0;
  const uint64_t first = 1 + 6 * static_cast<uint64_t>(GetParam());
  for (uint64_t seed = first; seed < first + 6; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    const Scene scene = random_scene(seed);
    std::vector<double> alpha[2], beta[2];
    for (int threads : {1, 2}) {
      PlannerParams params;
      params.threads = threads;
      params.max_time_s = 30;
      const Problem problem = make_problem(scene, params);
      const PlanResult r = plan(problem);
      alpha[threads - 1] = r.trajectory.alpha;
      beta[threads - 1] = r.trajectory.beta;
      if (threads == 2) continue;
      const CheckResult c = check_trajectory(scene, r.trajectory);
      EXPECT_TRUE(c.collisions.empty())
          << c.collisions.size() << " collisions, first ids " << c.collisions.front().id_a << " "
          << c.collisions.front().id_b;
      EXPECT_TRUE(c.violations.empty())
          << c.violations.size() << " violations, first: " << c.violations.front().what << " of "
          << c.violations.front().id;
      ++planned;
    }
    EXPECT_EQ(alpha[0], alpha[1]) << "the trajectory depends on the number of threads";
    EXPECT_EQ(beta[0], beta[1]);
  }
  EXPECT_EQ(planned, 6);
}

INSTANTIATE_TEST_SUITE_P(Properties, RandomSmallScenes, ::testing::Range(0, 4));

// With the closed loop's asynchronous guard, every step of every neighbour pair is apart for any
// timing of the two moves: checked per sample interval by swept_apart on the written grid (2 µm
// under the guard clearance, for the rounding of the file and the resolution of the check). The
// synchronous guard fails this on the same scenes.
TEST(Properties, AsynchronousGuardKeepsEverySteppedPairApartForAnyTiming) {
  int intervals = 0;
  for (uint64_t seed = 1; seed <= 8; ++seed) {  // the plain guard fails seed 7
    SCOPED_TRACE("seed " + std::to_string(seed));
    const Scene scene = random_scene(seed);
    PlannerParams params;
    params.async_guard = true;
    params.max_time_s = 20;
    const Problem problem = make_problem(scene, params);
    const PlanResult r = plan(problem);
    const Trajectory& tr = r.trajectory;
    EXPECT_TRUE(check_trajectory(scene, tr).collisions.empty());
    for (size_t k = 0; k + 1 < tr.samples(); ++k)
      for (const auto& [i, j] : problem.pairs) {
        const Motion a{&scene.arms[i], tr.pose(k, i), tr.pose(k + 1, i)};
        const Motion b{&scene.arms[j], tr.pose(k, j), tr.pose(k + 1, j)};
        for (const EnvelopeLayer& layer : scene.model.layers) {
          const double now = capsule_clearance(layer_capsule(*a.arm, layer, a.from),
                                               layer_capsule(*b.arm, layer, b.from));
          const double limit = std::min(params.guard_clearance_mm, 0.5 * now) - 2e-3;
          ASSERT_TRUE(swept_apart(a, b, layer, limit, 1e-3, 1 << 20))
              << "pair " << i << "-" << j << " step " << k;
          ++intervals;
        }
      }
  }
  EXPECT_GT(intervals, 1000);
}

}  // namespace
}  // namespace fibertwin
