// The 3-D bodies against the reference envelope (issue 13, item 2): a plan that `check` finds
// clear of the envelope is clear of every body the envelope contains.
#include <cmath>
#include <numbers>
#include <random>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "models/bodies.h"
#include "models/envelope.h"
#include "models/error.h"
#include "models/internal/builtin_models.h"
#include "models/model.h"
#include "tests/testing/helpers.h"

namespace fibertwin {
namespace {

using nlohmann::json;

json builtin_json(const std::string& name) {
  for (const BuiltinModel& b : builtin_models())
    if (b.name == name) return json::parse(b.json);
  return {};
}

// The one shape of a built-in model no zone contains: MOONS's curve from the lower layer's height
// to the upper's (its beta_arm's third shape). Its reference envelope leaves the arm uncovered
// between s = 10.0 mm (the lower capsule's end) and 11.0 mm (the upper's start), so no connected
// arm reaching both heights fits it: the twin's 3-D bodies are what checks that piece.
bool known_uncovered(const Model& m, const ShapeCover& c) {
  return m.name == "moons" && m.bodies[c.link].name == "beta_arm" && c.shape == 2;
}

TEST(Bodies, EveryBuiltinModelStatesItsLinks) {
  for (const std::string& name : builtin_model_names()) {
    const Model m = load_model(name);
    std::vector<std::string> links;
    for (const BodyLink& l : m.bodies) links.push_back(l.name);
    EXPECT_EQ(links, (std::vector<std::string>{"base", "alpha_arm", "beta_arm", "fiber_holder"}))
        << name;
  }
}

TEST(Bodies, EveryShapeOfEveryBuiltinModelLiesInsideTheEnvelopeOfItsZone) {
  for (const std::string& name : builtin_model_names()) {
    const Model m = load_model(name);
    size_t contained = 0;
    for (const ShapeCover& c : body_cover(m)) {
      if (known_uncovered(m, c)) continue;
      EXPECT_TRUE(c.contained()) << name << " " << m.bodies[c.link].name << " shape " << c.shape
                                 << ": zone '" << c.zone << "', " << c.excess_mm << " mm out";
      contained += c.contained();
    }
    EXPECT_GE(contained, 5u) << name;
  }
}

TEST(Bodies, MoonsCurveBetweenItsLayersLiesInNoZone) {
  const Model m = load_model("moons");
  size_t uncovered = 0;
  for (const ShapeCover& c : body_cover(m)) {
    if (!known_uncovered(m, c)) continue;
    ++uncovered;
    EXPECT_EQ(c.zone, "");
    EXPECT_NEAR(c.excess_mm, 1.0, 1e-12);  // the gap between the bands, 6 to 7 mm
  }
  EXPECT_EQ(uncovered, 1u);
}

// An independent check of the vertex argument: points drawn inside every contained shape of a
// beta-frame link (convex combinations of its points) lie inside its zone's capsules and bands.
TEST(Bodies, PointsSampledInsideContainedShapesLieInsideTheirCapsules) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(0, 1);
  for (const std::string& name : builtin_model_names())
    for (const Model& m : {load_model(name), with_body_layers(load_model(name))}) {
      for (const ShapeCover& c : body_cover(m)) {
        const BodyLink& link = m.bodies[c.link];
        if (!c.contained() || link.frame != BodyFrame::kBeta || c.zone == "base") continue;
        const std::vector<Eigen::Vector3d> pts = shape_points(link.shapes[c.shape], 64);
        for (int k = 0; k < 2000; ++k) {
          Eigen::Vector3d p = Eigen::Vector3d::Zero();
          double total = 0;
          for (const auto& v : pts) {
            const double w = -std::log(u(rng) + 1e-300);  // Dirichlet weights
            p += w * v, total += w;
          }
          p /= total;
          bool inside = false;
          for (const EnvelopeLayer& l : m.layers) {
            if (p.z() < l.z_min_mm || p.z() > l.z_max_mm) continue;
            const Vec2 q(p.x(), p.y());
            EXPECT_LE(segment_distance(q, q, {l.s0_mm, 0}, {l.s1_mm, 0}), l.radius_mm + 1e-9)
                << name << " " << link.name << " in " << l.name;
            inside = true;
          }
          EXPECT_TRUE(inside) << name << " " << link.name << " at z " << p.z();
        }
      }
    }
}

// --guard-bodies: MOONS gains one layer over its curve, between its bands, and every shape of
// every built-in model is then contained; a model without gaps keeps its layers.
TEST(Bodies, ALayerOverEachGapTheBodiesSpanContainsThemAll) {
  for (const std::string& name : builtin_model_names()) {
    const Model plain = load_model(name), m = with_body_layers(plain);
    for (const ShapeCover& c : body_cover(m))
      EXPECT_TRUE(c.contained()) << name << " " << m.bodies[c.link].name << " shape " << c.shape
                                 << ": zone '" << c.zone << "', " << c.excess_mm << " mm out";
    ASSERT_EQ(m.layers.size(), plain.layers.size() + (name == "moons")) << name;
  }
  const Model m = with_body_layers(load_model("moons"));
  const EnvelopeLayer& curve = m.layers.back();
  EXPECT_EQ(curve.name, "beta_arm_z6_7");
  EXPECT_DOUBLE_EQ(curve.z_min_mm, 6.0);
  EXPECT_DOUBLE_EQ(curve.z_max_mm, 7.0);
  EXPECT_NEAR(curve.s0_mm, 9.25, 1e-12);  // the curve's hull, 1 mm wide, + 0.05 mm
  EXPECT_NEAR(curve.s1_mm, 11.75, 1e-12);
  EXPECT_NEAR(curve.radius_mm, 0.55, 1e-12);
  for (const ShapeCover& c : body_cover(m))
    if (m.bodies[c.link].name == "beta_arm" && c.shape == 2) {
      // It spans the new band, and ends on the planes it shares with the lower and upper bands:
      // its faces there lie inside their capsules.
      EXPECT_EQ(c.zone, "beta_arm_z6_7+lower+upper");
      EXPECT_NEAR(c.excess_mm, -0.05, 1e-9);
    }
  json j = builtin_json("moons");
  j.erase("bodies");
  FIBERTWIN_EXPECT_THROWS_MESSAGE(with_body_layers(parse_model(j.dump(), "m.json")), InputError,
                                  "states no bodies");
}

// Where two bands meet, the plane belongs to one of them, and every part ending there must lie
// inside that band's capsule: the curve's top face, 7 mm high, pulled back to 10.9 mm along the
// arm, is outside the upper capsule (which starts at 11.06 mm half a millimetre off the axis),
// and the new layer's capsule cannot hold the fiber holder's base either.
TEST(Bodies, APartEndingOnASharedPlaneMustLieInsideThePlanesBand) {
  json j = builtin_json("moons");
  for (auto& p : j["bodies"][2]["shapes"][2]["hull"])
    if (p[2] == 7) p[0] = p[0].get<double>() - 0.25;
  const Model plain = parse_model(j.dump(), "m.json");
  Model m = plain;
  EnvelopeLayer curve;
  curve.name = "curve";
  curve.s0_mm = 9.0, curve.s1_mm = 11.75, curve.radius_mm = 0.55;
  curve.z_min_mm = 6, curve.z_max_mm = 7;
  m.layers.push_back(curve);
  bool found = false;
  for (const ShapeCover& c : body_cover(m))
    if (m.bodies[c.link].name == "beta_arm" && c.shape == 2) {
      found = true;
      EXPECT_EQ(c.zone, "curve+lower+upper");
      EXPECT_FALSE(c.contained());
      // (10.9, 0.5) against the upper capsule's end circle about (13, 0), radius 2.
      EXPECT_NEAR(c.excess_mm, std::hypot(13 - 10.9, 0.5) - 2.0, 1e-9);
    } else {
      EXPECT_TRUE(c.contained()) << m.bodies[c.link].name << " shape " << c.shape;
    }
  EXPECT_TRUE(found);
  FIBERTWIN_EXPECT_THROWS_MESSAGE(with_body_layers(plain), InputError, "beta_arm shape 2");
}

TEST(Bodies, AShapeOutsideItsCapsuleIsFoundAndByHowMuch) {
  json j = builtin_json("moons");
  // The fiber holder's round end: 1.9 mm about the fiber; at 2.1 it passes the 2.0 mm capsule.
  j["bodies"][3]["shapes"][1]["cylinder"][2] = 2.1;
  const Model m = parse_model(j.dump(), "m.json");
  bool found = false;
  for (const ShapeCover& c : body_cover(m))
    if (m.bodies[c.link].name == "fiber_holder" && c.shape == 1) {
      found = true;
      EXPECT_EQ(c.zone, "upper");
      EXPECT_FALSE(c.contained());
      // 0.1 mm, and at most the rim's sampling bound more (2.1 sin(pi / 720) mm).
      EXPECT_GE(c.excess_mm, 0.1 - 1e-12);
      EXPECT_LE(c.excess_mm, 0.1 + 2.1 * std::sin(std::numbers::pi / 720) + 1e-12);
    }
  EXPECT_TRUE(found);
  // An alpha arm longer than half the pitch can meet its neighbour's.
  j = builtin_json("moons");
  j["bodies"][1]["shapes"][1]["cylinder"][2] = 5.0;
  for (const ShapeCover& c : body_cover(parse_model(j.dump(), "m.json"))) {
    if (c.link == 1 && c.shape == 1) {
      EXPECT_GE(c.excess_mm, 13 - 25.2587 / 2 - 1e-12);
      EXPECT_LE(c.excess_mm, 13 - 25.2587 / 2 + 5 * std::sin(std::numbers::pi / 720) + 1e-12);
    }
  }
}

TEST(Bodies, BadBodiesAreRefusedByKey) {
  const auto refused = [](json j, const char* message) {
    FIBERTWIN_EXPECT_THROWS_MESSAGE(parse_model(j.dump(), "m.json"), InputError, message);
  };
  json j = builtin_json("moons");
  j["bodies"][1]["shapes"][0]["box"] = {1, 0, -1, 1, 0, 1};
  refused(j, "key 'bodies[1].shapes[0].box'");
  j = builtin_json("moons");
  j["bodies"][0]["frame"] = "gamma";
  refused(j, "bodies[0].frame");
  j = builtin_json("moons");
  j["bodies"][2]["shapes"][1]["hull"] = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}};
  refused(j, "no volume");
  j = builtin_json("moons");
  j["bodies"][2]["source"] = "folklore";
  refused(j, "source 'folklore' is not declared");
  j = builtin_json("moons");
  j["bodies"][3]["link"] = "beta_arm";
  refused(j, "repeated link name 'beta_arm'");
  j = builtin_json("moons");
  j["bodies"][3]["shapes"][1] = {{"cone", {1, 2}}};
  refused(j, "unknown key");
  j = builtin_json("moons");
  j["bodies"][3]["shapes"][1]["cylinder"][0] = 1e9;
  refused(j, "at most 1000 mm");
}

}  // namespace
}  // namespace fibertwin
