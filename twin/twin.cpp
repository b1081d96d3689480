#include "twin/twin.h"

#include <algorithm>
#include <cmath>
#include <tuple>
#include <utility>

#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <BulletDynamics/Featherstone/btMultiBodyLinkCollider.h>
#include <LinearMath/btConvexHullComputer.h>
#include <btBulletDynamicsCommon.h>

#include "models/error.h"

// Lengths are millimetres and the envelope must be resolved to a micrometre over a 500 mm focal
// plane: single precision would lose it. pkg-config bullet-float64 sets BT_USE_DOUBLE_PRECISION.
static_assert(sizeof(btScalar) == 8, "fibertwin's twin needs Bullet built with double precision");

namespace fibertwin {

namespace {

// A shape that reports near-contacts: the envelope's capsule along the body's x axis, or one of
// the 3-D bodies' hulls and cylinders. Two overrides, both local to the shape (no global
// threshold): the contact breaking threshold is the near margin, so pairs closer than it keep
// manifold points, and the AABB grows by half the margin so that such pairs reach the narrow
// phase. Bullet's capsule keeps its radius as the collision margin, so its surface is exactly the
// reference capsule and the distance Bullet computes (capsuleCapsuleDistance, analytic) is the
// reference clearance; no margin has to be subtracted.
template <class Shape>
class Near : public Shape {
 public:
  template <class... Args>
  explicit Near(btScalar near_margin, Args&&... args)
      : Shape(std::forward<Args>(args)...), near_margin_(near_margin) {}
  btScalar getContactBreakingThreshold(btScalar) const override { return near_margin_; }
  void getAabb(const btTransform& t, btVector3& aabb_min, btVector3& aabb_max) const override {
    Shape::getAabb(t, aabb_min, aabb_max);
    const btVector3 grow(near_margin_ / 2, near_margin_ / 2, near_margin_ / 2);
    aabb_min -= grow;
    aabb_max += grow;
  }

 private:
  btScalar near_margin_;
};
using NearCapsule = Near<btCapsuleShapeX>;

// GJK needs a margin on a hull; Bullet adds it outside the hull. The hull is shrunk by the margin
// first, so its surface with the margin lies within the stated hull and on it but at the edges
// and corners, rounded inwards by at most the margin: one micrometre.
constexpr double kBodyMarginMm = 1e-3;

std::unique_ptr<btConvexShape> body_shape(const BodyShape& b, double near_margin) {
  if (b.kind == BodyShape::Kind::kCylinder) {
    const double half = (b.z_max - b.z_min) / 2;
    // The cylinder keeps its margin inside its dimensions (btCylinderShape).
    auto c =
        std::make_unique<Near<btCylinderShapeZ>>(near_margin, btVector3(b.radius, b.radius, half));
    c->setMargin(kBodyMarginMm);
    return c;
  }
  std::vector<double> coords;
  for (const Eigen::Vector3d& p : b.points) coords.insert(coords.end(), {p.x(), p.y(), p.z()});
  btConvexHullComputer hull;
  hull.compute(coords.data(), 3 * static_cast<int>(sizeof(double)),
               static_cast<int>(b.points.size()), kBodyMarginMm, 0);
  auto h = std::make_unique<Near<btConvexHullShape>>(near_margin);
  for (int k = 0; k < hull.vertices.size(); ++k) h->addPoint(hull.vertices[k], false);
  h->recalcLocalAabb();
  h->setMargin(kBodyMarginMm);
  return h;
}

// Where a shape's collider sits in its link's frame: a hull's points are in the link's frame, a
// cylinder is centred on its own.
btVector3 body_offset(const BodyShape& b) {
  if (b.kind == BodyShape::Kind::kHull) return btVector3(0, 0, 0);
  return btVector3(b.center.x(), b.center.y(), (b.z_min + b.z_max) / 2);
}

constexpr int kAlphaLink = 0, kBetaLink = 1, kFirstPartLink = 2;

}  // namespace

// Why btMultiBody: in reduced (joint) coordinates the joint angle is the state, so the hinge
// cannot drift apart and the encoder reading is the joint coordinate itself, continuous through
// ±180° without unwrapping. Each part (a layer's capsule, a body's shape) is a fixed link of its
// own, so that it has its own collider and filter group.
//
// Why no dynamics: the twin drives each hinge at a velocity (the controller's command, through
// the drive's response when the model states one) and integrates its angle, then lets Bullet find
// the contacts. Bullet's joint motors did the same at 80 % of the step (its articulated-body
// dynamics and constraint solver, perf at 1051 positioners) and tracked the command to within
// 0.00005° at best: with no contact response and no gravity there is nothing for dynamics to
// add. So the world is a collision world, and the multibodies only carry the kinematic chain.
struct Twin::World {
  btDefaultCollisionConfiguration config;
  btCollisionDispatcher dispatcher{&config};
  btDbvtBroadphase broadphase;
  btCollisionWorld world{&dispatcher, &broadphase, &config};
  std::vector<std::unique_ptr<btCollisionShape>> shapes;  ///< shared, then per obstacle
  std::vector<std::unique_ptr<btMultiBody>> bodies;
  std::vector<std::unique_ptr<btMultiBodyLinkCollider>> colliders;
  btAlignedObjectArray<btQuaternion> scratch_q;  ///< forward kinematics' working space
  btAlignedObjectArray<btVector3> scratch_v;

  ~World() {
    // The pairs first, each in O(1): removing an object scans every pair for its own (Bullet's
    // removeCollisionObject and its destructor alike), O(N^2) over the world (13 of 35 s at
    // 20 000 DESI units on their bodies).
    btOverlappingPairCache& pairs = *broadphase.getOverlappingPairCache();
    while (pairs.getNumOverlappingPairs() > 0) {
      const btBroadphasePair& last =
          pairs.getOverlappingPairArray()[pairs.getNumOverlappingPairs() - 1];
      pairs.removeOverlappingPair(last.m_pProxy0, last.m_pProxy1, &dispatcher);
    }
    for (auto& c : colliders) world.removeCollisionObject(c.get());
  }
};

namespace {

// One collider of a unit: a shape fixed to a link (-1 the base, else kAlphaLink or kBetaLink) at
// `at` in that link's frame, in the filter group `bit`; `part` is its layer or body link.
struct Part {
  const btCollisionShape* shape;
  int parent;
  btVector3 at;
  int bit;
  int part;
};

}  // namespace

Twin::Twin(const Scene& scene, const std::vector<JointPose>& start, const TwinOptions& options)
    : scene_(scene), options_(options), world_(std::make_unique<World>()) {
  const Model& model = scene.model;
  const size_t n = scene.arms.size(), layers = model.layers.size();
  if (start.size() != n)
    throw InputError("twin: expected " + std::to_string(n) + " start poses, got " +
                     std::to_string(start.size()));
  if (!(options.substep_s > 0) || !(options.near_margin_mm >= 0))
    throw InputError("twin: the substep must be positive, the margin >= 0", ExitCode::kUsage);
  if (layers == 0 || layers > 30)
    throw InputError("twin: expected 1 to 30 envelope layers (one filter bit each), got " +
                     std::to_string(layers));
  if (options.bodies && std::none_of(model.bodies.begin(), model.bodies.end(),
                                     [](const BodyLink& l) { return l.frame != BodyFrame::kBase; }))
    throw InputError("twin: the model '" + model.name + "' states no 3-D bodies on its arms",
                     ExitCode::kUsage);
  World& w = *world_;
  const double margin = options.near_margin_mm;
  // The shapes every unit shares: the layers' capsules, or the bodies' shapes (by link, shape).
  std::vector<std::vector<const btCollisionShape*>> shared;
  double z_lo = 1e300, z_hi = -1e300;  // the bodies' heights, for an obstacle among them
  if (options.bodies) {
    for (const BodyLink& link : model.bodies) {
      shared.emplace_back();
      if (link.frame == BodyFrame::kBase) continue;  // not collided: see below
      for (const BodyShape& b : link.shapes) {
        w.shapes.push_back(body_shape(b, margin));
        shared.back().push_back(w.shapes.back().get());
        for (const Eigen::Vector3d& p : shape_points(b, 4))
          z_lo = std::min(z_lo, p.z()), z_hi = std::max(z_hi, p.z());
      }
    }
  } else {
    for (const EnvelopeLayer& layer : model.layers) {
      w.shapes.push_back(
          std::make_unique<NearCapsule>(margin, layer.radius_mm, layer.s1_mm - layer.s0_mm));
      shared.push_back({w.shapes.back().get()});
    }
  }

  std::vector<Part> parts;
  for (size_t i = 0; i < n; ++i) {
    const Arm& arm = scene.arms[i];
    parts.clear();
    if (arm.fixed()) {
      // Its own disc: the same on every layer, or one cylinder through the bodies' heights.
      if (options.bodies) {
        w.shapes.push_back(std::make_unique<Near<btCylinderShapeZ>>(
            margin, btVector3(arm.fixed_radius, arm.fixed_radius, (z_hi - z_lo) / 2)));
        w.shapes.back()->setMargin(kBodyMarginMm);
        parts.push_back({w.shapes.back().get(), kBetaLink, btVector3(0, 0, (z_lo + z_hi) / 2), 1,
                         static_cast<int>(model.bodies.size())});
      } else {
        w.shapes.push_back(std::make_unique<NearCapsule>(margin, arm.fixed_radius, 0.0));
        for (size_t l = 0; l < layers; ++l) {
          const EnvelopeLayer& layer = model.layers[l];
          parts.push_back({w.shapes.back().get(), kBetaLink,
                           btVector3(0, 0, (layer.z_min_mm + layer.z_max_mm) / 2), 1 << l,
                           static_cast<int>(l)});
        }
      }
    } else if (options.bodies) {
      for (size_t l = 0; l < model.bodies.size(); ++l) {
        const BodyLink& link = model.bodies[l];
        // A base sits in its bore under the focal plate, where nothing moves: it can meet only
        // another base, and a layout that packs bases closer than their width is not a move's
        // fault. It is drawn, not collided.
        if (link.frame == BodyFrame::kBase) continue;
        const int parent = link.frame == BodyFrame::kAlpha ? kAlphaLink : kBetaLink;
        for (size_t k = 0; k < link.shapes.size(); ++k)
          parts.push_back(
              {shared[l][k], parent, body_offset(link.shapes[k]), 1, static_cast<int>(l)});
      }
    } else {
      for (size_t l = 0; l < layers; ++l) {
        const EnvelopeLayer& layer = model.layers[l];
        parts.push_back(
            {shared[l][0], kBetaLink,
             btVector3((layer.s0_mm + layer.s1_mm) / 2, 0, (layer.z_min_mm + layer.z_max_mm) / 2),
             1 << l, static_cast<int>(l)});
      }
    }
    const btVector3 z(0, 0, 1);
    const btQuaternion none = btQuaternion::getIdentity();
    // Masses and inertias are nominal: nothing integrates forces (see World), they only have to
    // be valid. A fixed obstacle is built like a positioner that never moves, so every index of
    // the scene has a body.
    const double m = 1.0;
    const double lever = arm.fixed() ? 1.0 : arm.l2;
    auto mb = std::make_unique<btMultiBody>(static_cast<int>(kFirstPartLink + parts.size()), 0.0,
                                            btVector3(0, 0, 0), true, false);
    mb->setBaseWorldTransform(
        btTransform(btQuaternion(z, arm.orient), btVector3(arm.base.x(), arm.base.y(), 0)));
    mb->setupRevolute(kAlphaLink, 100 * m, btVector3(1, 1, 100 * m * lever * lever), -1, none, z,
                      btVector3(0, 0, 0), btVector3(arm.l1 / 2, 0, 0), true);
    mb->setupRevolute(kBetaLink, m, btVector3(1, 1, m * lever * lever / 3), kAlphaLink, none, z,
                      btVector3(arm.l1 / 2, 0, 0), btVector3(arm.l2 / 2, 0, 0), true);
    // Each part a fixed link of its own, so that it has its own collider and filter group; its
    // offset is from the parent's centre of mass (the base's origin, mid-arm on the arms).
    for (size_t k = 0; k < parts.size(); ++k) {
      const Part& part = parts[k];
      const double com = part.parent == kAlphaLink  ? arm.l1 / 2
                         : part.parent == kBetaLink ? arm.l2 / 2
                                                    : 0.0;
      mb->setupFixed(static_cast<int>(kFirstPartLink + k), 0.01, btVector3(0.01, 0.01, 0.01),
                     part.parent, none, part.at - btVector3(com, 0, 0), btVector3(0, 0, 0));
    }
    mb->finalizeMultiDof();
    mb->setHasSelfCollision(false);  // nothing of a positioner touches itself
    mb->setJointPos(kAlphaLink, start[i].alpha);
    mb->setJointPos(kBetaLink, start[i].beta);
    // Filter group and mask are the same bit: on the envelope, a layer only meets the same layer
    // (and, setHasSelfCollision above, only of other positioners); the bodies all meet in 3-D.
    for (size_t k = 0; k < parts.size(); ++k) {
      const int link = static_cast<int>(kFirstPartLink + k);
      auto col = std::make_unique<btMultiBodyLinkCollider>(mb.get(), link);
      col->setCollisionShape(const_cast<btCollisionShape*>(parts[k].shape));
      // Contacts are reported, not resolved: a collision must not deflect the replay.
      col->setCollisionFlags(col->getCollisionFlags() | btCollisionObject::CF_NO_CONTACT_RESPONSE);
      col->setUserIndex(static_cast<int>(i));
      col->setUserIndex2(parts[k].part);
      col->setActivationState(DISABLE_DEACTIVATION);
      mb->getLink(link).m_collider = col.get();
      w.colliders.push_back(std::move(col));
    }
    mb->forwardKinematics(w.scratch_q, w.scratch_v);
    mb->updateCollisionObjectWorldTransforms(w.scratch_q, w.scratch_v);
    // Into the world only where they stand: added at the origin, every collider of a layer
    // overlapped every other in the broadphase until the first update (O(N^2) pairs: 915 MB at
    // 5000 DESI units).
    for (size_t k = 0; k < parts.size(); ++k)
      w.world.addCollisionObject(mb->getLink(static_cast<int>(kFirstPartLink + k)).m_collider,
                                 parts[k].bit, parts[k].bit);
    w.bodies.push_back(std::move(mb));
  }
  faults_.assign(2 * n, MotorFault{});
  commanded_.assign(2 * n, 0.0);
  running_.assign(2 * n, 0.0);  // the drives start from rest
  for (size_t i = 0; i < n; ++i) origin_.insert(origin_.end(), {start[i].alpha, start[i].beta});
  counted_ = origin_;
}

Twin::~Twin() = default;

size_t Twin::broadphase_pairs() const {
  return static_cast<size_t>(
      world_->broadphase.getOverlappingPairCache()->getNumOverlappingPairs());
}

void Twin::set_fault(size_t index, int joint, const MotorFault& fault) {
  faults_.at(index * 2 + static_cast<size_t>(joint)) = fault;
}

void Twin::command(size_t index, double alpha_speed, double beta_speed) {
  const Arm& arm = scene_.arms[index];
  const bool enabled = scene_.layout.positioners[index].enabled;
  const double speed[2] = {alpha_speed, beta_speed};
  const double limit[2] = {arm.alpha.max_speed, arm.beta.max_speed};
  for (int j = 0; j < 2; ++j) {
    const MotorFault& f = faults_[index * 2 + j];
    double v = std::isfinite(speed[j]) ? std::clamp(speed[j], -limit[j], limit[j]) : 0.0;
    if (!enabled || (f.stuck_from_s >= 0 && time_ >= f.stuck_from_s - 1e-12)) v = 0;
    v *= f.speed_fraction;
    commanded_[index * 2 + j] = v;
  }
}

void Twin::step(double h) {
  FIBERTWIN_DEMAND(h > 0 && std::isfinite(h), "twin: the step must be positive");
  World& w = *world_;
  const double t = time_;
  w.world.performDiscreteCollisionDetection();  // the contacts of the poses at t
  read_contacts(t);
  // The controllers stop at the ends of travel: no command takes a joint past its range within
  // this step, whatever the planner measured (noise) or asked for.
  for (size_t i = 0; i < w.bodies.size(); ++i) {
    btMultiBody& mb = *w.bodies[i];
    const Arm& arm = scene_.arms[i];
    const JointLimits* range[2] = {&arm.alpha, &arm.beta};
    for (int j = 0; j < 2; ++j) {
      const int link = j == 0 ? kAlphaLink : kBetaLink;
      double& counted = counted_[i * 2 + j];
      const double q = counted;
      double want = commanded_[i * 2 + j];
      const JointDynamics* d = !options_.dynamics ? nullptr
                               : j == 0           ? &options_.dynamics->alpha
                                                  : &options_.dynamics->beta;
      if (d) {
        // The drive's velocity moves towards the command through its lag, no faster than its
        // acceleration allows.
        const double now = running_[i * 2 + j];
        if (d->time_constant_s > 0)
          want = now + (want - now) * -std::expm1(-h / d->time_constant_s);
        if (d->max_acceleration > 0)
          want = std::clamp(want, now - d->max_acceleration * h, now + d->max_acceleration * h);
      }
      const double v = std::clamp(want, std::min(0.0, (range[j]->min - q) / h),
                                  std::max(0.0, (range[j]->max - q) / h));
      running_[i * 2 + j] = v;  // at a hard stop the drive stops
      counted = q + v * h;
      const double step = d ? d->step : 0.0;
      const double origin = origin_[i * 2 + j];
      const double stands =
          step > 0 ? std::clamp(origin + std::round((counted - origin) / step) * step,
                                std::min(range[j]->min, origin), std::max(range[j]->max, origin))
                   : counted;
      mb.setJointPos(link, stands);
    }
    mb.forwardKinematics(w.scratch_q, w.scratch_v);
    mb.updateCollisionObjectWorldTransforms(w.scratch_q, w.scratch_v);
  }
  time_ += h;
}

void Twin::detect_now() {
  world_->world.performDiscreteCollisionDetection();
  read_contacts(time_);
}

JointPose Twin::pose(size_t index) const {
  const btMultiBody& mb = *world_->bodies[index];
  return {mb.getJointPos(kAlphaLink), mb.getJointPos(kBetaLink)};
}

void Twin::read_contacts(double t) {
  events_.clear();
  btCollisionDispatcher& d = world_->dispatcher;
  const int manifolds = d.getNumManifolds();
  for (int k = 0; k < manifolds; ++k) {
    const btPersistentManifold* m = d.getManifoldByIndexInternal(k);
    const int points = m->getNumContacts();
    if (points == 0) continue;
    // Points that persist from earlier steps keep a distance projected on their old normal;
    // only the freshest (the smallest lifetime) is this step's exact capsule distance.
    int best = 0;
    for (int p = 1; p < points; ++p) {
      const btManifoldPoint &q = m->getContactPoint(p), &b = m->getContactPoint(best);
      if (q.getLifeTime() < b.getLifeTime() ||
          (q.getLifeTime() == b.getLifeTime() && q.getDistance() < b.getDistance()))
        best = p;
    }
    const btManifoldPoint& pt = m->getContactPoint(best);
    if (pt.getDistance() >= options_.near_margin_mm) continue;
    const btCollisionObject *body_a = m->getBody0(), *body_b = m->getBody1();
    if (body_a->getUserIndex() == body_b->getUserIndex()) continue;  // self-collision is off
    if (scene_.layout.positioners[static_cast<size_t>(body_a->getUserIndex())].id >
        scene_.layout.positioners[static_cast<size_t>(body_b->getUserIndex())].id)
      std::swap(body_a, body_b);
    const btVector3 at = pt.getPositionWorldOnB();
    ContactEvent e;
    e.t_s = t;
    e.id_a = scene_.layout.positioners[static_cast<size_t>(body_a->getUserIndex())].id;
    e.id_b = scene_.layout.positioners[static_cast<size_t>(body_b->getUserIndex())].id;
    if (options_.bodies) {
      e.layer = -1;
      e.link_a = body_a->getUserIndex2(), e.link_b = body_b->getUserIndex2();
    } else {
      e.layer = body_a->getUserIndex2();
    }
    e.distance_mm = pt.getDistance();
    e.x_mm = at.x(), e.y_mm = at.y(), e.z_mm = at.z();
    events_.push_back(e);
  }
  std::sort(events_.begin(), events_.end(), [](const ContactEvent& x, const ContactEvent& y) {
    if (x.id_a != y.id_a) return x.id_a < y.id_a;
    if (x.id_b != y.id_b) return x.id_b < y.id_b;
    return std::tie(x.layer, x.link_a, x.link_b) < std::tie(y.layer, y.link_a, y.link_b);
  });
}

}  // namespace fibertwin
