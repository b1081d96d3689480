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
  for (const std::string& name : builtin_model_names()) {
    const Model m = load_model(name);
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
