// The twin against analytic cases and against the swept reference checker (style.md: check one
// algorithm against another).
#include <cmath>
#include <filesystem>
#include <numbers>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "models/envelope.h"
#include "models/error.h"
#include "planner/check.h"
#include "planner/planner.h"
#include "scenes/generate.h"
#include "tests/testing/helpers.h"
#include "tests/twin/pair_moves.h"
#include "twin/closed_loop.h"
#include "twin/report.h"
#include "twin/twin.h"

namespace fibertwin {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kDeg = kPi / 180;

using testing::linear_move;
using testing::pair_scene;

// The first time (scanning finely) at which the reference capsules of `layer` overlap.
double first_overlap(const Scene& s, const Trajectory& tr, size_t layer) {
  for (size_t k = 0; k + 1 < tr.samples(); ++k)
    for (int m = 0; m < 200; ++m) {
      const double f = m / 200.0;
      JointPose q[2];
      for (size_t i = 0; i < 2; ++i) {
        const JointPose a = tr.pose(k, i), b = tr.pose(k + 1, i);
        q[i] = {a.alpha + f * (b.alpha - a.alpha), a.beta + f * (b.beta - a.beta)};
      }
      const double c = capsule_clearance(layer_capsule(s.arms[0], s.model.layers[layer], q[0]),
                                         layer_capsule(s.arms[1], s.model.layers[layer], q[1]));
      if (c < 0) return tr.times[k] + f * (tr.times[k + 1] - tr.times[k]);
    }
  return -1;
}

size_t layer_index(const Model& m, const std::string& name) {
  for (size_t l = 0; l < m.layers.size(); ++l)
    if (m.layers[l].name == name) return l;
  ADD_FAILURE() << "no layer " << name;
  return 0;
}

// Head-on: both beta arms unfold from folded to extended towards each other along x; the
// fiber holders (upper layer) meet, the lower arms stay 10 mm apart.
Trajectory head_on(double distance, Scene* scene) {
  *scene = pair_scene({0, 0}, {distance, 0});
  return linear_move({{0, kPi}, {kPi, kPi}}, {{0, 2 * kPi}, {kPi, 2 * kPi}}, 180 / 20.0, 0.05);
}

TEST(Twin, HeadOnBetaArmsReportExactlyThatPairOnTheUpperLayerInTime) {
  Scene s;
  const Trajectory tr = head_on(46, &s);
  const size_t upper = layer_index(s.model, "upper");
  const double expected = first_overlap(s, tr, upper);
  ASSERT_GT(expected, 0);
  const ReplayResult r = replay(s, tr, TwinOptions{});
  ASSERT_EQ(r.contacts.size(), 1u);
  EXPECT_EQ(r.contacts[0].id_a, 1);
  EXPECT_EQ(r.contacts[0].id_b, 2);
  EXPECT_EQ(r.contacts[0].layer, static_cast<int>(upper));
  EXPECT_NEAR(r.contacts[0].first_s, expected, 0.05);  // within one sample
  // The extended fiber holders' axes coincide: the overlap is the sum of the radii.
  EXPECT_NEAR(-r.contacts[0].deepest.distance_mm, 4.0, 1e-3);
  EXPECT_NEAR(r.contacts[0].deepest.z_mm, 9.0, 2.0);  // in the upper band
  // The checker agrees.
  const CheckResult c = check_trajectory(s, tr);
  ASSERT_EQ(c.collisions.size(), 1u);
  EXPECT_EQ(c.collisions[0].layer, "upper");
}

TEST(Twin, FiberHolderSweepsOverNeighboursLowerArmWithoutContact) {
  // B's lower arm points away from A's elbow, 10.5 mm from it, right under the annulus that A's
  // fiber holder sweeps; B's fiber holder is beyond A's reach.
  const Scene s = pair_scene({0, 0}, {16, -10.5});
  const Trajectory tr =
      linear_move({{0, kPi}, {kPi, kPi / 2}}, {{0, 2 * kPi}, {kPi, kPi / 2}}, 9.0, 0.05);
  // In the plane the holder does cross the lower arm: only the heights keep them apart.
  const size_t upper = layer_index(s.model, "upper"), lower = layer_index(s.model, "lower");
  double footprint = 1e9;
  for (size_t k = 0; k < tr.samples(); ++k)
    footprint =
        std::min(footprint,
                 capsule_clearance(layer_capsule(s.arms[0], s.model.layers[upper], tr.pose(k, 0)),
                                   layer_capsule(s.arms[1], s.model.layers[lower], tr.pose(k, 1))));
  ASSERT_LT(footprint, -2.0);
  const ReplayResult r = replay(s, tr, TwinOptions{});
  EXPECT_TRUE(r.contacts.empty());
  EXPECT_TRUE(r.near_contacts.empty());
  EXPECT_TRUE(check_trajectory(s, tr).collisions.empty());
}

TEST(Twin, AgreesWithTheSweptCheckerAcrossTheContactThreshold) {
  // The extended fiber holders end 54 mm - distance apart (clearance = distance - 54).
  const TwinOptions options;
  for (double distance : {50.0, 53.9, 53.98, 54.02, 54.05, 54.2, 56.0}) {
    Scene s;
    const Trajectory tr = head_on(distance, &s);
    // The swept reference clearance of the pair, over every sample interval and layer.
    double clearance = 1e300;
    for (size_t k = 0; k + 1 < tr.samples(); ++k)
      for (const EnvelopeLayer& layer : s.model.layers)
        clearance = std::min(
            clearance, swept_min_clearance({&s.arms[0], tr.pose(k, 0), tr.pose(k + 1, 0)},
                                           {&s.arms[1], tr.pose(k, 1), tr.pose(k + 1, 1)}, layer)
                           .value);
    const ReplayResult r = replay(s, tr, options);
    SCOPED_TRACE("distance " + std::to_string(distance) + ", swept clearance " +
                 std::to_string(clearance));
    if (clearance < 0) {
      EXPECT_EQ(r.contacts.size(), 1u);
    } else {
      EXPECT_TRUE(r.contacts.empty());
    }
    // Near-contacts: exactly the pairs within the margin.
    const bool near = clearance >= 0 && clearance < options.near_margin_mm;
    EXPECT_EQ(r.near_contacts.size(), near ? 1u : 0u);
  }
}

// A ~100-positioner MOONS field planned by the DNF planner.
struct Field {
  Scene scene;
  Problem problem;
  PlanResult plan;
};
Field& moons_field() {
  static Field f = [] {
    Field g;
    const Model model = load_model("moons");
    const Layout layout = hex_layout(91, model.pitch_mm);
    FieldOptions fo;
    fo.seed = 7;
    TargetSet targets = random_field(model, layout, fo);
    g.scene = make_scene(model, layout, targets, "hex91");
    return g;
  }();
  static bool planned = false;
  if (!planned) {
    f.problem = make_problem(f.scene, PlannerParams{});
    f.plan = plan(f.problem);
    planned = true;
  }
  return f;
}

TEST(Twin, CleanPlanOnAMoonsFieldHasNoContactAndTracksWithinBound) {
  Field& f = moons_field();
  ASSERT_TRUE(check_trajectory(f.scene, f.plan.trajectory).collisions.empty());
  const ReplayResult r = replay(f.scene, f.plan.trajectory, TwinOptions{});
  EXPECT_TRUE(r.contacts.empty());
  // Stated bound: the joint-space motor tracks the interpolated trajectory to 0.01 degree.
  EXPECT_LT(r.max_tracking_error_rad, 0.01 * kDeg);
  for (size_t i = 0; i < f.scene.arms.size(); ++i)
    if (f.plan.outcome[i] == Outcome::kConverged) {
      EXPECT_LE(r.final_error_mm[i], f.scene.model.positioning_tolerance_mm) << "positioner " << i;
    }
}

// Built where the units stand, the world's broadphase holds pairs of neighbours only: added at
// the origin and moved after, every collider of a layer overlapped every other (O(N^2) pairs:
// 915 MB and 3.3 s to validate 5000 DESI units' 1.4 s move).
TEST(Twin, TheBroadphaseStartsWithNeighboursOnly) {
  for (const char* name : {"desi", "moons"}) {
    const Model model = load_model(name);
    const Layout layout = hex_layout(400, model.pitch_mm);
    const Scene scene = make_scene(model, layout, TargetSet{}, "hex400");
    std::vector<JointPose> start;
    for (const Arm& arm : scene.arms) start.push_back({arm.alpha.datum, arm.beta.datum});
    for (const bool bodies : {false, true}) {
      TwinOptions o;
      o.bodies = bodies;
      const Twin twin(scene, start, o);
      // Folded, a unit's colliders overlap their own unit's and few of their neighbours': 12 and
      // 7 pairs a unit on the bodies, none on the envelope, where every pair of a layer would be
      // 400 * 399 / 2.
      EXPECT_LE(twin.broadphase_pairs(), 16 * layout.positioners.size())
          << name << (bodies ? " bodies" : " envelope");
    }
  }
}

TEST(Twin, ATrajectoryPastAHardStopIsNotFollowedAndNotClean) {
  // Issue 13: beta driven from 180 to 0 degrees, 30 past MOONS's stop at 30, apart from the
  // neighbour: the twin holds the joint at its stop, nothing touches, and the move is not clean.
  const Scene s = pair_scene({0, 0}, {25.2587, 0});
  const Trajectory tr = linear_move({{90 * kDeg, 180 * kDeg}, {90 * kDeg, 180 * kDeg}},
                                    {{90 * kDeg, 0}, {90 * kDeg, 180 * kDeg}}, 9.0, 0.05);
  const ReplayResult r = replay(s, tr, TwinOptions{});
  EXPECT_TRUE(r.contacts.empty());
  EXPECT_FALSE(r.clean());
  EXPECT_STREQ(r.verdict(), "not followed");
  bool range = false, tracking = false, fiber = false;
  for (const FollowFault& f : r.follow_faults) {
    EXPECT_EQ(f.id, 1);
    range |= f.joint == "beta" && f.what == "range" && std::abs(f.limit - 30) < 1e-9;
    tracking |= f.joint == "beta" && f.what == "tracking" && f.value > f.limit;
    fiber |= f.what == "final fiber" && f.value > 8;
  }
  EXPECT_TRUE(range);
  EXPECT_TRUE(tracking);
  EXPECT_TRUE(fiber);
  const auto j = nlohmann::json::parse(replay_report_json(s, r, TwinOptions{}));
  EXPECT_EQ(j["verdict"], "not followed");
  EXPECT_EQ(j["follow_faults"].size(), r.follow_faults.size());
}

TEST(Twin, AMoveWithinTheLimitsIsFollowed) {
  const Scene s = pair_scene({0, 0}, {25.2587, 0});
  const Trajectory tr = linear_move({{90 * kDeg, 180 * kDeg}, {90 * kDeg, 180 * kDeg}},
                                    {{120 * kDeg, 60 * kDeg}, {90 * kDeg, 180 * kDeg}}, 6.0, 0.05);
  const ReplayResult r = replay(s, tr, TwinOptions{});
  EXPECT_TRUE(r.follow_faults.empty()) << r.follow_faults.size() << " faults, first "
                                       << (r.follow_faults.empty() ? "" : r.follow_faults[0].what);
  EXPECT_TRUE(r.clean());
}

TEST(Twin, StuckJointInClosedLoopIsDetectedAndAvoided) {
  Field& f = moons_field();
  // The central positioner's beta sticks half a second in.
  ClosedLoopOptions o;
  o.faults.push_back(parse_fault_flag(Fault::Kind::kStuck, "1:beta:0.5"));
  const ClosedLoopResult r = run_closed_loop(f.problem, o);
  EXPECT_TRUE(r.contacts.empty());
  ASSERT_EQ(r.faults.size(), 1u);
  EXPECT_TRUE(r.faults[0].detected);
  EXPECT_GE(r.faults[0].detected_s, 0.5);
  const std::string report = closed_loop_report_json(f.problem, r, o);
  EXPECT_NE(report.find("\"kind\": \"stuck\""), std::string::npos);
  EXPECT_NE(report.find("\"id\": 1"), std::string::npos);
  // The recorded trajectory is clean for the swept checker too.
  EXPECT_TRUE(check_trajectory(f.scene, r.trajectory).collisions.empty());
}

TEST(Twin, ArmThatWaitsLongerThanBulletsSleepTimeoutStillFollowsItsCommands) {
  // Positioner 1 holds 3 s (Bullet puts a body at rest for 2 s to sleep), then unfolds its beta.
  const Scene s = pair_scene({0, 0}, {100, 0});
  Trajectory tr = linear_move({{0, kPi}, {0, kPi}}, {{0, kPi}, {0, kPi}}, 3.0, 0.05);
  const Trajectory move = linear_move({{0, kPi}, {0, kPi}}, {{0, 1.5 * kPi}, {0, kPi}}, 5.0, 0.05);
  for (size_t k = 1; k < move.samples(); ++k) {
    tr.times.push_back(tr.times.back() + 0.05);
    for (size_t i = 0; i < 2; ++i)
      tr.alpha.push_back(move.pose(k, i).alpha), tr.beta.push_back(move.pose(k, i).beta);
  }
  const ReplayResult r = replay(s, tr, TwinOptions{});
  EXPECT_LT(r.max_tracking_error_rad, 0.01 * kDeg);
  EXPECT_NEAR(r.final_pose[0].beta, 1.5 * kPi, 0.01 * kDeg);
}

// The 37-positioner field on which the closed loop first wrote a speed violation (22.50006 deg/s,
// positioner 8 at 7.45 s, with any fault): the motors' residual plus the file's rounding.
const Problem& problem37() {
  static const Scene scene = testing::hex_scene(37, 3);
  // The closed loop's guard (fibertwin twin's default): safe whatever a fault does to the timing.
  static const Problem problem = [] {
    PlannerParams params;
    params.async_guard = true;
    return make_problem(scene, params);
  }();
  return problem;
}

struct FaultCase {
  const char* name;
  std::vector<Fault> faults;
  double noise_deg = 0;
};

class ClosedLoopFault : public ::testing::TestWithParam<FaultCase> {};

TEST_P(ClosedLoopFault, WrittenTrajectoryPassesTheCheckerAndNeighboursStayClear) {
  const Problem& p = problem37();
  const Scene& s = *p.scene;
  ClosedLoopOptions o;
  o.faults = GetParam().faults;
  o.noise_deg = GetParam().noise_deg;
  const ClosedLoopResult r = run_closed_loop(p, o);
  EXPECT_TRUE(r.contacts.empty());
  // The trajectory goes through the file (the 1e-6 degree grid), as the electronics would get it.
  const std::string path = testing::temp_dir() + "/loop.csv";
  write_trajectory(path, r.trajectory, s.layout);
  const CheckResult c = check_trajectory(s, read_trajectory(path, s.layout));
  EXPECT_TRUE(c.collisions.empty());
  for (const auto& v : c.violations)
    ADD_FAILURE() << "positioner " << v.id << ": " << v.what << " at " << v.t_s << " s: " << v.value
                  << " vs " << v.limit;
  // The report names every fault and what became of it.
  const nlohmann::json report = nlohmann::json::parse(closed_loop_report_json(p, r, o));
  ASSERT_EQ(report["faults"].size(), o.faults.size());
  for (size_t k = 0; k < o.faults.size(); ++k) {
    EXPECT_EQ(report["faults"][k]["kind"], fault_kind_name(o.faults[k].kind));
    EXPECT_EQ(report["faults"][k]["id"], o.faults[k].id);
    EXPECT_FALSE(report["faults"][k]["what_happened"].get<std::string>().empty());
  }
  EXPECT_DOUBLE_EQ(report["noise_deg"].get<double>(), o.noise_deg);
  EXPECT_EQ(report["guard"], "asynchronous");
  for (size_t k = 0; k < o.faults.size(); ++k) {
    const FaultReport& f = r.faults[k];
    if (f.fault.kind == Fault::Kind::kDropped) {
      EXPECT_GT(f.commands_dropped, 0);
    }
    if (f.fault.kind == Fault::Kind::kDelayed) {
      EXPECT_GT(f.commands_delayed, 0);
      // A delay up to more than a step makes some commands arrive after their step.
      EXPECT_EQ(f.commands_late > 0, f.fault.delay_s > p.params.dt_s) << f.fault.delay_s;
    }
  }
  // Lost or late commands slow a move down but lose nothing: about as many targets are reached
  // as without faults (which ones may differ, as the DNF's deadlocks depend on the timing).
  static const ClosedLoopResult clean = run_closed_loop(p, ClosedLoopOptions{});
  bool link_only = true;
  for (const Fault& f : o.faults)
    link_only &= f.kind == Fault::Kind::kDropped || f.kind == Fault::Kind::kDelayed;
  if (link_only) {
    EXPECT_GE(r.converged, clean.converged - 2);
  }
  // What each fault does to its positioner, seen in the written trajectory.
  for (const Fault& f : o.faults) {
    size_t i = 0;
    while (s.layout.positioners[i].id != f.id) ++i;
    const Arm& arm = s.arms[i];
    const JointPose first = r.trajectory.pose(0, i);
    for (size_t k = 1; k < r.trajectory.samples(); ++k) {
      const JointPose q = r.trajectory.pose(k, i), prev = r.trajectory.pose(k - 1, i);
      const double dt = r.trajectory.times[k] - r.trajectory.times[k - 1];
      switch (f.kind) {
        case Fault::Kind::kDisabled:
          EXPECT_EQ(q.alpha, first.alpha);
          EXPECT_EQ(q.beta, first.beta);
          break;
        case Fault::Kind::kSlow:
          EXPECT_LE(std::abs(q.alpha - prev.alpha),
                    f.fraction * arm.alpha.max_speed * dt + 2e-6 * kDeg);
          EXPECT_LE(std::abs(q.beta - prev.beta),
                    f.fraction * arm.beta.max_speed * dt + 2e-6 * kDeg);
          break;
        case Fault::Kind::kStuck:
          // A stuck joint is held at zero speed by its motor: the other joint's reaction moves
          // it by the solver's residual only.
          if (r.trajectory.times[k - 1] >= f.t_s) {
            EXPECT_NEAR(f.joint == 0 ? q.alpha : q.beta, f.joint == 0 ? prev.alpha : prev.beta,
                        1e-4 * kDeg);
          }
          break;
        case Fault::Kind::kDropped:
        case Fault::Kind::kDelayed:
          break;  // the link: its counts are checked below
      }
    }
  }
}

Fault make_fault(Fault::Kind kind, const std::string& text) {
  return parse_fault_flag(kind, text);
}

INSTANTIATE_TEST_SUITE_P(
    Kinds, ClosedLoopFault,
    ::testing::Values(FaultCase{"stuck", {make_fault(Fault::Kind::kStuck, "1:beta:0.5")}},
                      FaultCase{"disabled", {make_fault(Fault::Kind::kDisabled, "1")}},
                      FaultCase{"slow", {make_fault(Fault::Kind::kSlow, "1:0.3")}},
                      FaultCase{"noise", {}, 0.02},
                      FaultCase{"dropped", {make_fault(Fault::Kind::kDropped, "1:0.4")}},
                      FaultCase{"delayed", {make_fault(Fault::Kind::kDelayed, "1:0.08")}},
                      FaultCase{"link",
                                {make_fault(Fault::Kind::kDropped, "1:0.3"),
                                 make_fault(Fault::Kind::kDropped, "2:0.3"),
                                 make_fault(Fault::Kind::kDelayed, "3:0.04"),
                                 make_fault(Fault::Kind::kDelayed, "4:0.06"),
                                 make_fault(Fault::Kind::kStuck, "5:beta:2")},
                                0.01},
                      FaultCase{"all",
                                {make_fault(Fault::Kind::kStuck, "2:alpha:1"),
                                 make_fault(Fault::Kind::kDisabled, "1"),
                                 make_fault(Fault::Kind::kSlow, "5:0.5")},
                                0.01}),
    [](const ::testing::TestParamInfo<FaultCase>& param) { return std::string(param.param.name); });

// Lost commands on every unit of a 91-positioner field: the synchronous guard (which assumes
// that both units of a pair execute their step) lets pairs touch, the asynchronous one never.
TEST(Twin, LostCommandsBreakTheSynchronousGuardButNotTheAsynchronousOne) {
  const Scene scene = testing::hex_scene(91, 1);
  ClosedLoopOptions o;
  for (const LayoutEntry& e : scene.layout.positioners)
    o.faults.push_back(make_fault(Fault::Kind::kDropped, std::to_string(e.id) + ":0.3"));
  PlannerParams params;
  params.async_guard = false;
  const ClosedLoopResult sync = run_closed_loop(make_problem(scene, params), o);
  EXPECT_FALSE(sync.contacts.empty()) << "the synchronous guard survived: pick a harder field";
  params.async_guard = true;
  const Problem async_problem = make_problem(scene, params);
  const ClosedLoopResult async = run_closed_loop(async_problem, o);
  EXPECT_TRUE(async.contacts.empty());
  EXPECT_TRUE(check_trajectory(scene, async.trajectory).collisions.empty());
  EXPECT_GT(async.converged, 0.85 * async.targets);
}

TEST(Twin, RealMoons2016FieldPlanValidatesWithoutContactAndAgreesWithTheChecker) {
  const Scene s = testing::moons_2016_scene(1);
  if (s.arms.empty()) GTEST_SKIP() << "shared/data/moons is absent";
  const PlanResult planned = plan(make_problem(s, PlannerParams{}));
  const CheckResult c = check_trajectory(s, planned.trajectory);
  ASSERT_TRUE(c.collisions.empty());
  const TwinOptions options;  // the default substep
  const ReplayResult r = replay(s, planned.trajectory, options);
  EXPECT_TRUE(r.contacts.empty());
  EXPECT_LT(r.max_tracking_error_rad, 0.01 * kDeg);
  // Agreement: the swept minimum bounds every distance the twin sees from below, and on a layer
  // whose swept clearance exceeds the margin the twin reports no near contact.
  for (const ContactEpisode& ep : r.near_contacts)
    for (size_t l = 0; l < c.layer_names.size(); ++l)
      if (c.layer_names[l] == s.model.layers[ep.layer].name) {
        EXPECT_GE(ep.deepest.distance_mm, c.min_clearance_mm[l] - 2e-4) << c.layer_names[l];
        EXPECT_LT(c.min_clearance_mm[l], options.near_margin_mm) << c.layer_names[l];
      }
  for (size_t i = 0; i < s.arms.size(); ++i)
    if (planned.outcome[i] == Outcome::kConverged) {
      EXPECT_LE(r.final_error_mm[i], s.model.positioning_tolerance_mm) << "positioner " << i;
    }
}

TEST(Twin, FaultFlagsAreParsedStrictly) {
  const Fault f = parse_fault_flag(Fault::Kind::kSlow, "12:0.5");
  EXPECT_EQ(f.id, 12);
  EXPECT_DOUBLE_EQ(f.fraction, 0.5);
  EXPECT_THROW(parse_fault_flag(Fault::Kind::kStuck, "3:gamma:1"), InputError);
  EXPECT_THROW(parse_fault_flag(Fault::Kind::kSlow, "3:1.5"), InputError);
  const Fault drop = parse_fault_flag(Fault::Kind::kDropped, "4:0.25");
  EXPECT_EQ(drop.kind, Fault::Kind::kDropped);
  EXPECT_DOUBLE_EQ(drop.probability, 0.25);
  EXPECT_DOUBLE_EQ(parse_fault_flag(Fault::Kind::kDelayed, "4:0.03").delay_s, 0.03);
  FIBERTWIN_EXPECT_THROWS_MESSAGE(parse_fault_flag(Fault::Kind::kDropped, "4:1.5"), InputError,
                                  "--drop 4:1.5: the probability must be in [0, 1]");
  FIBERTWIN_EXPECT_THROWS_MESSAGE(parse_fault_flag(Fault::Kind::kDelayed, "4"), InputError,
                                  "--delay 4: expected ID:SECONDS");
  FIBERTWIN_EXPECT_THROWS_MESSAGE(parse_fault_flag(Fault::Kind::kDelayed, "4.5:0.1"), InputError,
                                  "the id must be an integer");
}

TEST(Twin, FaultFilesNameTheEntryAndKey) {
  const std::string dir = testing::temp_dir();
  testing::write_text(dir + "/f.json",
                      R"({"faults": [{"kind": "dropped", "id": 3, "probability": 0.2},
                                     {"kind": "delayed", "id": 4, "delay_s": 0.02, "t_s": 1}]})");
  const std::vector<Fault> f = read_faults(dir + "/f.json");
  ASSERT_EQ(f.size(), 2u);
  EXPECT_DOUBLE_EQ(f[0].probability, 0.2);
  EXPECT_DOUBLE_EQ(f[1].delay_s, 0.02);
  EXPECT_DOUBLE_EQ(f[1].t_s, 1.0);
  testing::write_text(dir + "/g.json",
                      R"({"faults": [{"kind": "dropped", "id": 3, "fraction": 0.2}]})");
  FIBERTWIN_EXPECT_THROWS_MESSAGE(read_faults(dir + "/g.json"), InputError,
                                  "faults[0]: unknown key 'fraction' for a dropped fault");
  testing::write_text(dir + "/h.json", R"({"faults": [{"kind": "delayed", "id": 3}]})");
  FIBERTWIN_EXPECT_THROWS_MESSAGE(read_faults(dir + "/h.json"), InputError, "faults[0]");
  testing::write_text(dir + "/i.json", R"({"faults": [{"kind": "lost", "id": 3}]})");
  FIBERTWIN_EXPECT_THROWS_MESSAGE(read_faults(dir + "/i.json"), InputError,
                                  "expected stuck, disabled, slow, dropped or delayed");
}

}  // namespace
}  // namespace fibertwin
