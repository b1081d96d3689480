// The digital twin: a Bullet world with one articulated body per positioner (fixed base, alpha
// and beta on revolute joints about z, each driven at a velocity) and the beta arm's envelope as
// real 3-D capsules at the heights of the model's layers, or the model's 3-D bodies. It steps at
// a fixed substep and hands back, after each step, the joint angles it measures and an array of
// contact events (style.md: events after the step, nothing global).
#pragma once

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "scenes/as_built.h"
#include "scenes/trajectory.h"

namespace fibertwin {

struct TwinOptions {
  double substep_s = 0.01;      ///< fixed physics substep (sample intervals are split evenly)
  double near_margin_mm = 0.1;  ///< clearances in [0, margin) are near-contacts
  /// The drives' response to a change of command (the model's `dynamics`): each joint's
  /// velocity follows its command through a first-order lag and an acceleration limit. Empty:
  /// ideal drives, at the commanded velocity within a substep.
  std::optional<DriveDynamics> dynamics;
  /// Build each unit from the model's 3-D bodies (Model::bodies) instead of the envelope's
  /// capsules: every link meets every other unit's links in 3-D, and a contact names the two.
  bool bodies = false;
  /// Called by replay after each sample interval with (simulated s, trajectory s); for display.
  std::function<void(double, double)> progress;
};

/// One pair of positioners closer than zero (a contact) or than the margin (a near-contact) on
/// one layer at one substep.
struct ContactEvent {
  double t_s = 0;
  int id_a = 0, id_b = 0;  ///< layout ids, id_a < id_b
  int layer = 0;           ///< index into model.layers; -1 between 3-D bodies
  /// Between 3-D bodies (TwinOptions::bodies): the links of id_a's and id_b's unit, indices
  /// into model.bodies (model.bodies.size(): a fixed obstacle); -1 on the envelope.
  int link_a = -1, link_b = -1;
  double distance_mm = 0;               ///< signed: < 0 is a penetration of -distance
  double x_mm = 0, y_mm = 0, z_mm = 0;  ///< world point (on b's surface)
};

/// A joint that does not follow its commands: stuck from a time, or slow by a factor.
struct MotorFault {
  double stuck_from_s = -1;   ///< < 0: never stuck
  double speed_fraction = 1;  ///< the motor runs at this fraction of the commanded speed
};

/// The Bullet world of a scene. Not copyable; one per thread.
class Twin {
 public:
  /// Builds the world with every positioner at `start` (index-aligned with scene.arms).
  Twin(const Scene& scene, const std::vector<JointPose>& start, const TwinOptions& options);
  ~Twin();
  Twin(const Twin&) = delete;
  Twin& operator=(const Twin&) = delete;

  /// Sets the target joint velocities (rad/s) for the next steps; capped at the speed limits,
  /// and in every step at the ends of the joint ranges (the controller's travel limits).
  /// Disabled positioners (layout enabled = 0) ignore it and hold.
  void command(size_t index, double alpha_speed, double beta_speed);
  /// Per-joint faults (joint 0 = alpha, 1 = beta), applied by `command`.
  void set_fault(size_t index, int joint, const MotorFault& fault);

  /// Advances by `h` seconds (one physics step), then reads contacts into `events()`.
  void step(double h);
  /// The joint angles the encoders read now (rad, continuous, not wrapped).
  JointPose pose(size_t index) const;
  double time() const { return time_; }
  /// Sets the clock: a run resumed from a checkpoint goes on at the time it stopped.
  void set_time(double t) { time_ = t; }
  /// Contacts and near-contacts of the poses at the start of the last step, sorted by (time, a,
  /// b, layer); cleared by every step.
  const std::vector<ContactEvent>& events() const { return events_; }
  /// Reads the contacts of the current poses (after the last step) into `events()`.
  void detect_now();
  /// Pairs of colliders whose bounding boxes overlap now: what the broadphase hands on to contact
  /// detection, a few per unit and neighbour.
  size_t broadphase_pairs() const;

 private:
  struct World;
  void read_contacts(double t);
  const Scene& scene_;
  TwinOptions options_;
  std::unique_ptr<World> world_;
  std::vector<MotorFault> faults_;  ///< [index * 2 + joint]
  std::vector<double> commanded_;  ///< target velocities after caps and faults, [index * 2 + joint]
  std::vector<double> running_;    ///< the velocities the drives run at now
  /// Where each drive has counted its joint to (continuous); under motor steps the joint stands
  /// on the whole step nearest it, counted from `origin_`.
  std::vector<double> counted_, origin_;
  std::vector<ContactEvent> events_;
  double time_ = 0;
};

/// The events of one pair on one layer, merged over a move: when it began and ended, and the
/// deepest (smallest distance) event.
struct ContactEpisode {
  int id_a = 0, id_b = 0, layer = 0;
  int link_a = -1, link_b = -1;
  double first_s = 0, last_s = 0;
  ContactEvent deepest;
};

/// What touched: the envelope layer's name ("upper"), or between 3-D bodies the two links in id
/// order ("fiber_holder/beta_arm").
std::string contact_surfaces(const Model& model, const ContactEpisode& episode);

struct ReplayResult;
/// The episode of the least distance over contacts and near contacts (the deepest contact, or
/// the closest near contact); null when no pair came within the near margin.
const ContactEpisode* closest_episode(const ReplayResult& result);

/// Merges events into one episode per (pair, layer or links) and kind, sorted by (first_s, a, b,
/// layer). `contacts` gets the pairs with a distance < 0; `near` those that only came within the
/// margin.
void merge_events(const std::vector<ContactEvent>& events, std::vector<ContactEpisode>& contacts,
                  std::vector<ContactEpisode>& near);

/// Where the twin could not follow the trajectory: the first time, per unit, joint and kind.
struct FollowFault {
  int id = 0;
  std::string joint;  ///< "alpha", "beta" or "fiber"
  std::string what;   ///< "range", "speed", "tracking" or "final fiber"
  double t_s = 0;
  double value = 0, limit = 0;  ///< deg, deg/s or mm
};

/// One neighbour pair's clearance as built against the plan, over a replay's samples (the
/// reference envelope's capsules at the twin's measured poses on the built arms).
struct PairMargin {
  int id_a = 0, id_b = 0;               ///< layout ids, id_a < id_b
  double min_clearance_mm = 0;          ///< the least as built
  double planned_min_clearance_mm = 0;  ///< the least as planned (nominal arms and poses)
  /// The most clearance the build lost (planned less built) at a sample where the plan had the
  /// pair within kTightMm: a guard clearance of at least this keeps the pair apart as built.
  double max_loss_mm = 0;
};
/// Where a pair's loss of clearance counts: far apart, a pair's closest points are not the ones
/// a guard protects.
constexpr double kTightMm = 1.0;

/// The result of replaying a trajectory in the twin.
struct ReplayResult {
  std::vector<ContactEpisode> contacts;       ///< distance < 0
  std::vector<ContactEpisode> near_contacts;  ///< 0 <= distance < margin, never in contact
  /// The trajectory leaves a joint range or speed limit, a joint lags its interpolated angle by
  /// more than moves the fiber by the positioning tolerance (tolerance / lever arm), or a fiber
  /// ends further than the tolerance from where the trajectory puts it.
  std::vector<FollowFault> follow_faults;
  double max_tracking_error_rad = 0;   ///< over joints and substeps, vs linear interpolation
  std::vector<JointPose> final_pose;   ///< per positioner, measured at the end
  std::vector<double> final_error_mm;  ///< fiber to target (0 without a target)
  int substeps = 0;
  double simulated_s = 0;
  /// Replayed on a build (not nominal): per unit, how far its fiber ends from where the plan
  /// puts it (the build's zero errors, lengths and play together); per neighbour pair its
  /// margin, in pair order. Both empty for a nominal replay.
  std::vector<double> fiber_offset_mm;
  std::vector<PairMargin> margins;
  /// As built or on the bodies: the least clearance of the envelope's capsules at the twin's
  /// measured poses (on the built arms) over the samples, of any neighbour pair; 0 otherwise.
  double envelope_min_clearance_mm = 0;
  /// Under dynamics (TwinOptions::dynamics): per unit, the most a joint lagged where it should
  /// be (rad); a lag is then no following fault. Empty with ideal drives.
  std::vector<double> max_lag_rad;
  bool followed() const { return follow_faults.empty(); }
  /// No contact, and the move was followed: a move the twin could not follow is not clean.
  bool clean() const { return contacts.empty() && follow_faults.empty(); }
  /// "clean", "contact" or "not followed".
  const char* verdict() const {
    return !contacts.empty() ? "contact" : !follow_faults.empty() ? "not followed" : "clean";
  }
};

/// An as-built replay in a few numbers, over every neighbour pair and unit (all 0 for a nominal
/// replay, which has no margins).
struct BuildSummary {
  double min_clearance_mm = 0;          ///< the least as built
  double planned_min_clearance_mm = 0;  ///< the least as planned
  double max_loss_mm = 0;               ///< the most any pair lost where it was tight
  double max_fiber_offset_mm = 0;       ///< the fiber furthest from where the plan puts it
  size_t fibers_beyond_tolerance = 0;   ///< fibers further than `tolerance_mm` from it
};
BuildSummary summarise_build(const ReplayResult& result, double tolerance_mm);

/// Replays `trajectory` (design.md §2 linear interpolation): in every substep each motor is
/// commanded the velocity that brings its joint from the measured angle to the interpolated one
/// at the end of the substep (the velocity between samples, plus a correction of the lag).
ReplayResult replay(const Scene& scene, const Trajectory& trajectory, const TwinOptions& options);

/// With `options.dynamics` each drive gets there through its response (lag and acceleration
/// limit): the lag is reported per unit (max_lag_rad), and what it causes — a contact, a fiber
/// not ending where it should — is what counts.
///
/// The same on units built as `build` has them: the world's arms as built (built_arms), each
/// joint commanded to the trajectory's angle through its play (the output lags a reversal by
/// up to the backlash) plus its zero error. Tracking is measured against that, so a build's
/// offsets are no following fault; where they take a fiber is `fiber_offset_mm`.
ReplayResult replay(const Scene& scene, const Trajectory& trajectory, const TwinOptions& options,
                    const Build& build);

}  // namespace fibertwin
