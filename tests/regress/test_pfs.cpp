// The PFS importer on the real files in ../shared/data (pfs_utils' fibermap and fiducials,
// pfs_instdata's measured fiducials and black dots), and on broken copies made at test time.
#include <map>
#include <regex>

#include <gtest/gtest.h>

#include "models/error.h"
#include "planner/check.h"
#include "planner/planner.h"
#include "planner/problem.h"
#include "scenes/generate.h"
#include "scenes/pfs.h"
#include "tests/testing/helpers.h"

namespace fibertwin {
namespace {

#define REQUIRE_SHARED_DATA() \
  if (testing::shared_dir().empty()) GTEST_SKIP() << "../shared/data is absent: skipping"

const std::string kFibermap = "pfs/pfs_utils/data/fiberids/grandfibermap.txt";
const std::string kFiducials =
    "pfs/pfs_instdata/data/pfi/fiducials/fiducial_positions_20240513.csv";
const std::string kDots = "pfs/pfs_instdata/data/pfi/dot/black_dots_mm-2024-11-05.csv";
const std::string kInterference =
    "pfs/pfs_instdata/data/pfi/fiducials/cobraInterference_20260731.csv";

std::map<int, const LayoutEntry*> by_id(const Layout& l) {
  std::map<int, const LayoutEntry*> m;
  for (const LayoutEntry& e : l.positioners) m[e.id] = &e;
  return m;
}

TEST(Pfs, ReadsTheCobrasAndTheFiducialsAsFixedObstacles) {
  REQUIRE_SHARED_DATA();
  const Layout l =
      read_pfs_layout(testing::shared_data(kFibermap), {testing::shared_data(kFiducials)});
  int cobras = 0, fiducials = 0;
  for (const LayoutEntry& e : l.positioners) {
    if (e.obstacle_radius) {
      ++fiducials;
      EXPECT_FALSE(e.enabled);
      EXPECT_EQ(*e.obstacle_radius, kPfsFiducialRadiusMm);
    } else {
      ++cobras;
      EXPECT_TRUE(e.enabled);
    }
  }
  EXPECT_EQ(cobras, 2394);
  EXPECT_EQ(fiducials, 96);
  const auto m = by_id(l);
  // Cobra 172 is the fibermap's first cobra row; fiducial 3 is measured, 58 only nominal.
  EXPECT_NEAR(m.at(172)->base.x(), -48.497, 1e-9);
  EXPECT_NEAR(m.at(172)->base.y(), 28.000, 1e-9);
  EXPECT_NEAR(m.at(kPfsFiducialIdBase + 3)->base.x(), -43.553, 1e-9);
  EXPECT_NEAR(m.at(kPfsFiducialIdBase + 3)->base.y(), 24.875, 1e-9);
  ASSERT_TRUE(m.count(kPfsFiducialIdBase + 58));
  // Without the measured file: the nominal positions of fiducials.txt.
  const Layout nominal = read_pfs_layout(testing::shared_data(kFibermap), {});
  EXPECT_NEAR(by_id(nominal).at(kPfsFiducialIdBase + 3)->base.x(), -43.301, 1e-9);
  // The interference table: 87 cobras with a keep-out, PFS's phi (from the folded arm) turned
  // into fibertwin's beta (from the extended one).
  const Layout ruled =
      read_pfs_layout(testing::shared_data(kFibermap),
                      {testing::shared_data(kInterference), testing::shared_data(kFiducials)});
  int keep_outs = 0;
  for (const LayoutEntry& e : ruled.positioners) keep_outs += e.keep_out.has_value();
  EXPECT_EQ(keep_outs, 87);
  const auto r = by_id(ruled);
  ASSERT_TRUE(r.at(7)->keep_out);  // 7: 5.34, 26.95, 141
  EXPECT_NEAR(r.at(7)->keep_out->from * 180 / 3.14159265358979323846, 5.34, 1e-9);
  EXPECT_NEAR(r.at(7)->keep_out->to * 180 / 3.14159265358979323846, 26.95, 1e-9);
  EXPECT_NEAR(r.at(7)->keep_out->beta_min * 180 / 3.14159265358979323846, 180 - 141, 1e-9);
  EXPECT_FALSE(r.at(8)->keep_out);
  EXPECT_NEAR(by_id(ruled).at(kPfsFiducialIdBase + 3)->base.x(), -43.553, 1e-9);
  // read_any_layout knows the fibermap, alone or with its measured fiducials.
  const Model pfs = load_model("pfs");
  EXPECT_EQ(read_any_layout(testing::shared_data(kFibermap), pfs).positioners.size(), 2490u);
  EXPECT_EQ(
      read_any_layout(testing::shared_data(kFibermap) + "+" + testing::shared_data(kFiducials), pfs)
          .positioners.size(),
      2490u);
}

TEST(Pfs, ABrokenFibermapOrDotFileIsNamedByFileLineAndColumn) {
  REQUIRE_SHARED_DATA();
  const std::string dir = testing::temp_dir();
  const std::string map = dir + "/grandfibermap.txt";
  std::string text = testing::read_text(testing::shared_data(kFibermap));
  // Line 3 is cobra 172's: its x made a word.
  testing::write_text(map, std::regex_replace(text, std::regex("-48\\.497"), "x48",
                                              std::regex_constants::format_first_only));
  FIBERTWIN_EXPECT_THROWS_MESSAGE(read_pfs_layout(map, {}), InputError, "grandfibermap.txt:3");
  FIBERTWIN_EXPECT_THROWS_MESSAGE(read_pfs_layout(map, {}), InputError, "'x'");
  const std::string dots = dir + "/dots.csv";
  testing::write_text(dots, "spotId,x,y,r\n1,0,0,0.75\n1,1,1,0.75\n");
  FIBERTWIN_EXPECT_THROWS_MESSAGE(read_black_dots(dots), InputError,
                                  "dots.csv:3: column 'spotId': dot 1 again (first on line 2)");
  testing::write_text(dots, "spotId,x,y,r\n1,0,0,-1\n");
  FIBERTWIN_EXPECT_THROWS_MESSAGE(read_black_dots(dots), InputError, "dots.csv:2: column 'r'");
  const std::string table = dir + "/cobraInterference.csv";
  testing::write_text(table, "cobra_id,theta_limit_1,theta_limit_2,max_phi_angle\n7,5.3,,141\n");
  FIBERTWIN_EXPECT_THROWS_MESSAGE(
      read_pfs_layout(testing::shared_data(kFibermap), {table}), InputError,
      "cobraInterference.csv:2: cobra 7: give theta_limit_1, theta_limit_2 and max_phi_angle");
  testing::write_text(table, "cobra_id,theta_limit_1,theta_limit_2,max_phi_angle\n9999,1,2,3\n");
  FIBERTWIN_EXPECT_THROWS_MESSAGE(read_pfs_layout(testing::shared_data(kFibermap), {table}),
                                  InputError, "cobra 9999 is not in the fibermap");
  testing::write_text(table, "a,b\n1,2\n");
  FIBERTWIN_EXPECT_THROWS_MESSAGE(read_pfs_layout(testing::shared_data(kFibermap), {table}),
                                  InputError, "column 'fiducialId') or a cobraInterference");
}

// The PFS focal plane with a random field of `fill` and the rest behind their black dots.
Scene pfs_field(uint64_t seed, double fill) {
  const Model model = load_model("pfs");
  Layout layout =
      read_pfs_layout(testing::shared_data(kFibermap),
                      {testing::shared_data(kFiducials), testing::shared_data(kInterference)});
  const std::vector<BlackDot> dots = read_black_dots(testing::shared_data(kDots));
  FieldOptions field;
  field.seed = seed;
  field.fill_fraction = fill;
  for (const BlackDot& d : dots) field.parking.emplace_back(d.id, d.center);
  TargetSet targets = random_field(model, layout, field);
  targets = park_behind_dots(dots, model, layout, std::move(targets));
  return make_scene(model, std::move(layout), std::move(targets), "pfs");
}

TEST(Pfs, CobrasWithoutATargetParkBehindTheirDotsAndTheFieldIsPlannedAroundTheFiducials) {
  REQUIRE_SHARED_DATA();
  const std::vector<BlackDot> dots = read_black_dots(testing::shared_data(kDots));
  ASSERT_EQ(dots.size(), 2394u);
  std::map<int, Vec2> dot;
  for (const BlackDot& d : dots) dot[d.id] = d.center;
  const Scene s = pfs_field(3, 0.7);
  // Every cobra has a target: its own or its dot; no fiducial has one.
  int parked = 0;
  for (size_t i = 0; i < s.arms.size(); ++i) {
    const LayoutEntry& e = s.layout.positioners[i];
    if (e.obstacle_radius) {
      EXPECT_LT(s.target_of[i], 0);
      continue;
    }
    ASSERT_GE(s.target_of[i], 0) << e.id;
    parked += s.targets.targets[static_cast<size_t>(s.target_of[i])].position == dot.at(e.id);
  }
  EXPECT_GT(parked, 500);
  EXPECT_LT(parked, 1000);
  // Planned: never closer to a fiducial than the guard clearance, and checked clean.
  const PlannerParams params;
  const Problem p = make_problem(s, params);
  const PlanResult r = plan(p);
  const CheckResult c = check_trajectory(s, r.trajectory);
  EXPECT_TRUE(c.ok());  // no collision, and no cobra inside its keep-out
  EXPECT_GE(c.converged, c.targets * 99 / 100);
  int fiducial_pairs = 0;
  for (const auto& [i, j] : p.pairs) {
    if (!s.arms[static_cast<size_t>(j)].fixed()) continue;
    ++fiducial_pairs;
    const Capsule disc = layer_capsule(s.arms[static_cast<size_t>(j)], s.model.layers[0], {});
    for (size_t k = 0; k < r.trajectory.samples(); ++k)
      ASSERT_GE(capsule_clearance(layer_capsule(s.arms[static_cast<size_t>(i)], s.model.layers[0],
                                                r.trajectory.pose(k, static_cast<size_t>(i))),
                                  disc),
                params.guard_clearance_mm - 1e-9);
  }
  EXPECT_GT(fiducial_pairs, 40);  // the fiducials sit among the cobras (50 pairs)
}

}  // namespace
}  // namespace fibertwin
