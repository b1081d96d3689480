// Generated scenes follow the paper's assumptions and design.md's feasibility rule.
#include <map>
#include <set>

#include <gtest/gtest.h>

#include "models/envelope.h"
#include "scenes/generate.h"
#include "scenes/neighbours.h"

namespace fibertwin {
namespace {

TEST(Generate, HexLayoutIsTheNearestSitesOfAHexGrid) {
  const Layout l = hex_layout(1051, 25.2587);
  ASSERT_EQ(l.positioners.size(), 1051u);
  EXPECT_EQ(l.positioners[0].base.norm(), 0.0);
  std::set<std::pair<long, long>> seen;
  double max_r = 0;
  for (const LayoutEntry& e : l.positioners) {
    EXPECT_TRUE(seen.insert({std::lround(e.base.x() * 1e3), std::lround(e.base.y() * 1e3)}).second);
    max_r = std::max(max_r, e.base.norm());
  }
  // The six nearest neighbours of the centre are one pitch away.
  for (int i = 1; i <= 6; ++i) EXPECT_NEAR(l.positioners[i].base.norm(), 25.2587, 1e-9);
  EXPECT_LT(max_r, 25.2587 * 19);
}

TEST(Generate, NeighbourPairsOfMoonsAreEighteenInTheBulk) {
  const Model model = load_model("moons");
  const Layout l = hex_layout(400, model.pitch_mm);
  std::vector<Arm> arms;
  for (const LayoutEntry& e : l.positioners) arms.push_back(make_arm(model, e.base, 0));
  std::vector<int> count(arms.size(), 0);
  for (auto [i, j] : neighbour_pairs(arms, model)) ++count[i], ++count[j];
  EXPECT_EQ(count[0], 18);  // the paper: up to 18 neighbours on MOONS
}

TEST(Generate, RandomFieldsRespectSeparationAnnulusAndFinalClearance) {
  const Model model = load_model("moons");
  const Layout l = hex_layout(300, model.pitch_mm);
  FieldOptions o;
  o.seed = 5;
  const TargetSet t = random_field(model, l, o);
  EXPECT_GT(t.targets.size(), 280u);
  std::vector<Arm> arms;
  for (const LayoutEntry& e : l.positioners) arms.push_back(make_arm(model, e.base, 0));
  std::vector<int> index(l.positioners.size() + 1, -1);
  for (size_t k = 0; k < t.targets.size(); ++k) index[t.targets[k].id] = static_cast<int>(k);
  std::vector<JointPose> pose(arms.size(), JointPose{model.alpha.datum, model.beta.datum});
  for (size_t i = 0; i < arms.size(); ++i) {
    const int k = index[l.positioners[i].id];
    if (k < 0) continue;
    const Target& target = t.targets[k];
    ASSERT_TRUE(target.parity.has_value());
    const double r = (target.position - arms[i].base).norm();
    EXPECT_GE(r, model.patrol_inner_mm());
    EXPECT_LE(r, model.patrol_outer_mm());
    pose[i] = *inverse_kinematics(arms[i], target.position, *target.parity, pose[i].alpha);
  }
  for (auto [i, j] : neighbour_pairs(arms, model)) {
    const int ki = index[l.positioners[i].id], kj = index[l.positioners[j].id];
    if (ki >= 0 && kj >= 0) {
      EXPECT_GE((t.targets[ki].position - t.targets[kj].position).norm(),
                model.min_fiber_separation_mm);
    }
    for (const EnvelopeLayer& layer : model.layers)
      EXPECT_GT(capsule_clearance(layer_capsule(arms[i], layer, pose[i]),
                                  layer_capsule(arms[j], layer, pose[j])),
                0);
  }
  // Deterministic: the same seed gives the same field.
  const TargetSet again = random_field(model, l, o);
  ASSERT_EQ(again.targets.size(), t.targets.size());
  for (size_t k = 0; k < t.targets.size(); ++k)
    EXPECT_EQ(again.targets[k].position, t.targets[k].position);
}

TEST(Generate, ACalibratedUnitsTargetsLieInItsOwnAnnulus) {
  // DESI's calibrated arms differ from the model's 3 mm by up to 0.9 mm: a target drawn in the
  // model's annulus could lie outside the unit's (refused by make_scene).
  const Model model = load_model("desi");
  Layout l = hex_layout(61, model.pitch_mm);
  for (size_t i = 0; i < l.positioners.size(); ++i) {
    l.positioners[i].arm.alpha_length = i % 2 ? 3.4 : 2.6;
    l.positioners[i].arm.beta_length = i % 3 ? 2.7 : 3.3;
  }
  for (uint64_t seed = 1; seed <= 5; ++seed) {
    FieldOptions o;
    o.seed = seed;
    const TargetSet t = random_field(model, l, o);
    EXPECT_GT(t.targets.size(), 50u);
    std::map<int, const LayoutEntry*> unit;
    for (const LayoutEntry& e : l.positioners) unit[e.id] = &e;
    for (const Target& target : t.targets) {
      const LayoutEntry& e = *unit.at(target.id);
      const double r = (target.position - e.base).norm();
      EXPECT_GE(r, std::abs(*e.arm.beta_length - *e.arm.alpha_length) - 1e-9) << target.id;
      EXPECT_LE(r, *e.arm.beta_length + *e.arm.alpha_length + 1e-9) << target.id;
    }
    // And the scene accepts every one of them.
    EXPECT_NO_THROW(make_scene(model, l, t)) << seed;
  }
}

TEST(Generate, UnitsNotDrawnParkOnTheirSpotsAndTheTargetsKeepClearOfThem) {
  const Model model = load_model("pfs");
  const Layout layout = hex_layout(200, model.pitch_mm);
  FieldOptions field;
  field.seed = 4;
  field.fill_fraction = 0.5;
  std::map<int, Vec2> spot;
  for (const LayoutEntry& e : layout.positioners) {
    spot[e.id] = e.base + Vec2(2.0, 1.0);  // inside every cobra's patrol disc
    field.parking.emplace_back(e.id, spot[e.id]);
  }
  const TargetSet t = random_field(model, layout, field);
  int parked = 0, drawn = 0;
  for (const Target& g : t.targets) {
    const bool on_spot = g.position == spot.at(g.id);
    parked += on_spot;
    drawn += !on_spot;
    EXPECT_EQ(g.priority, on_spot ? -1.0 : 0.0);
  }
  EXPECT_EQ(parked + drawn, 200);  // every unit: a target or its spot
  EXPECT_GT(parked, 60);
  EXPECT_GT(drawn, 60);
  for (size_t a = 0; a < t.targets.size(); ++a)
    for (size_t b = a + 1; b < t.targets.size(); ++b)
      EXPECT_GE((t.targets[a].position - t.targets[b].position).norm(),
                model.min_fiber_separation_mm);
  // Without spots the same seed draws a field of its own, as before.
  FieldOptions plain = field;
  plain.parking.clear();
  EXPECT_LT(random_field(model, layout, plain).targets.size(), 200u);
}

}  // namespace
}  // namespace fibertwin
