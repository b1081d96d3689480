// `fibertwin validate`: replays a trajectory in the Bullet twin and reports rigid-body contacts.
#include <algorithm>
#include <cstdio>
#include <memory>
#include <numbers>

#include "models/bodies.h"
#include "models/error.h"
#include "models/units.h"
#include "scenes/atomic_file.h"
#include "tools/fibertwin/commands.h"
#include "tools/fibertwin/progress.h"
#include "tools/fibertwin/scene_options.h"
#include "twin/report.h"
#include "twin/twin.h"

namespace fibertwin::cli {

namespace {

struct ValidateOptions {
  SceneOptions scene;
  std::string traj, report;
  TwinOptions twin;
  bool quiet = false;
  std::string as_built, as_built_layout, spread;
  long trials = 0;
  int64_t seed = 1;
  int threads = 1;
  bool dynamics = false;
};

// The build the units have before any draw: from --as-built-layout, then --as-built on top.
Build base_build(const ValidateOptions& o, const Scene& scene) {
  Build build = nominal_build(scene);
  if (!o.as_built_layout.empty())
    build = build_from_layout(read_any_layout(o.as_built_layout, scene.model), scene);
  if (!o.as_built.empty()) {
    const Build listed = read_build(o.as_built, scene);
    for (size_t i = 0; i < build.units.size(); ++i) build.units[i] += listed.units[i];
  }
  return build;
}

// --trials: the Monte Carlo over builds drawn from the spread.
int run_trials_command(const ValidateOptions& o, const Scene& scene, const Trajectory& tr,
                       const Build& base) {
  BuildSpread spread;
  if (!o.spread.empty())
    spread = load_build_spread(o.spread);
  else if (scene.model.as_built)
    spread = *scene.model.as_built;
  else
    throw InputError("validate --trials: the model '" + scene.model.name +
                         "' states no as_built spread; give one with --build-spread FILE",
                     ExitCode::kUsage);
  TrialOptions t;
  t.trials = o.trials;
  t.seed = static_cast<uint64_t>(o.seed);
  t.threads = o.threads;
  MonteCarloResult mc;
  {
    ProgressLine line("trials", static_cast<double>(o.trials), !o.quiet);
    if (line.shown()) t.progress = [&line](long done) { line.update(static_cast<double>(done)); };
    mc = run_trials(scene, tr, o.twin, base, spread, t);
  }
  if (!o.report.empty())
    write_file_atomically(o.report, [&](std::ostream& out) {
      out << monte_carlo_report_json(scene, mc, o.twin, spread, t);
    });
  if (!o.quiet) {
    std::printf("%s: %zu positioners, %ld as-built trials (seed %lld)\n", o.traj.c_str(),
                scene.arms.size(), o.trials, static_cast<long long>(o.seed));
    std::printf("trials in contact: %ld (%.1f %%)\n", mc.trials_in_contact,
                100.0 * static_cast<double>(mc.trials_in_contact) / static_cast<double>(o.trials));
    double least = 1e300, loss = 0, offset = 0;
    for (const TrialOutcome& r : mc.trials) {
      least = std::min(least, r.min_clearance_mm);
      loss = std::max(loss, r.max_loss_mm);
      offset = std::max(offset, r.max_fiber_offset_mm);
    }
    std::printf("min clearance: planned %.4f mm, as built %.4f mm (largest loss %.4f mm)\n",
                mc.planned_min_clearance_mm, least, loss);
    std::printf("largest fiber offset as built: %.4f mm (tolerance %.4f mm)\n", offset,
                scene.model.positioning_tolerance_mm);
    size_t listed = 0;
    for (const PairRisk& p : mc.pairs) {
      if (p.trials_in_contact == 0 || ++listed > 10) break;
      std::printf("  positioners %d and %d: in contact in %ld trials (p = %.3f), min %.4f mm\n",
                  p.id_a, p.id_b, p.trials_in_contact, p.contact_probability, p.min_clearance_mm);
    }
    std::printf("recommended guard clearance: %.3f mm (plan --guard-clearance)\n",
                mc.recommended_clearance_mm);
  }
  return mc.trials_in_contact == 0 ? 0 : static_cast<int>(ExitCode::kCollision);
}

int run_validate(const ValidateOptions& options) {
  ValidateOptions o = options;
  const Scene scene = load_scene(o.scene);
  o.twin.dynamics = drive_dynamics(scene.model, o.dynamics, "validate");
  const Trajectory tr = read_trajectory(o.traj, scene.layout);
  const Build build = base_build(o, scene);
  if (o.trials > 0) return run_trials_command(o, scene, tr, build);
  if (!o.spread.empty())
    throw InputError("validate: --build-spread draws builds for --trials N; give --trials",
                     ExitCode::kUsage);
  ReplayResult r;
  {
    ProgressLine line("s of move replayed", tr.times.back() - tr.times.front(), !o.quiet);
    TwinOptions twin = o.twin;
    if (line.shown()) twin.progress = [&line](double t, double) { line.update(t); };
    r = replay(scene, tr, twin, build);
  }
  if (!o.report.empty())
    write_file_atomically(o.report,
                          [&](std::ostream& out) { out << replay_report_json(scene, r, o.twin); });
  if (!o.quiet) {
    std::printf("%s: %zu positioners, %.2f s simulated in %d substeps\n", o.traj.c_str(),
                scene.arms.size(), r.simulated_s, r.substeps);
    std::printf("max tracking error %.6f deg\n", r.max_tracking_error_rad * kDegPerRad);
    if (!r.max_lag_rad.empty()) {
      const auto worst = std::max_element(r.max_lag_rad.begin(), r.max_lag_rad.end());
      std::printf("drives with the model's dynamics: the largest lag %.4f deg (positioner %d)\n",
                  *worst * kDegPerRad,
                  scene.layout.positioners[static_cast<size_t>(worst - r.max_lag_rad.begin())].id);
    }
    if (!r.margins.empty()) {
      const BuildSummary b = summarise_build(r, scene.model.positioning_tolerance_mm);
      std::printf(
          "as built: min clearance %.4f mm (planned %.4f mm, largest loss %.4f mm), "
          "largest fiber offset %.4f mm\n",
          b.min_clearance_mm, b.planned_min_clearance_mm, b.max_loss_mm, b.max_fiber_offset_mm);
    }
    if (o.twin.bodies) {
      // The bodies' least distance is known where a pair came within the near margin.
      if (const ContactEpisode* least = closest_episode(r))
        std::printf("3-D bodies: least distance %.4f mm; the envelope at the same poses: %.4f mm\n",
                    least->deepest.distance_mm, r.envelope_min_clearance_mm);
      else
        std::printf("3-D bodies: no pair within %.3f mm; the envelope at the same poses: %.4f mm\n",
                    o.twin.near_margin_mm, r.envelope_min_clearance_mm);
    }
    std::printf("contacts: %zu, near contacts (< %.3f mm): %zu\n", r.contacts.size(),
                o.twin.near_margin_mm, r.near_contacts.size());
    for (const auto& c : r.contacts)
      std::printf("  positioners %d and %d, %s %s, from t = %.3f s, depth %.4f mm\n", c.id_a,
                  c.id_b, c.layer >= 0 ? "layer" : "links",
                  contact_surfaces(scene.model, c).c_str(), c.first_s, -c.deepest.distance_mm);
    for (const FollowFault& f : r.follow_faults) {
      if (f.joint == "fiber")
        std::printf(
            "  not followed: positioner %d's fiber ends %.4f mm from the trajectory's "
            "(limit %.4f mm)\n",
            f.id, f.value, f.limit);
      else
        std::printf("  not followed: positioner %d %s %s at t = %.3f s: %.6g (limit %.6g %s)\n",
                    f.id, f.joint.c_str(), f.what.c_str(), f.t_s, f.value, f.limit,
                    f.what == "speed" ? "deg/s" : "deg");
    }
    std::printf("%s\n", !r.contacts.empty() ? "CONTACT"
                        : !r.followed() ? "NOT FOLLOWED: the twin could not follow the trajectory"
                                        : "clean: no contact");
    // Contacts between bodies the envelope does not hold: what the planner could not see.
    if (o.twin.bodies && !r.contacts.empty() && !bodies_outside_envelope(scene.model).empty())
      std::printf(
          "the envelope does not hold every body (fibertwin model): plan and check with "
          "--guard-bodies to keep them apart\n");
  }
  return r.clean() ? 0 : static_cast<int>(ExitCode::kCollision);
}

}  // namespace

void add_validate_command(CLI::App& app, int& exit_code) {
  auto o = std::make_shared<ValidateOptions>();
  CLI::App* cmd =
      app.add_subcommand("validate",
                         "replay a trajectory in the Bullet twin (velocity-driven hinges) "
                         "and report rigid-body contacts");
  add_scene_options(*cmd, o->scene);
  cmd->add_option("--traj", o->traj, "trajectory CSV to replay")->required();
  cmd->add_option("--report", o->report, "write the result as JSON");
  cmd->add_option("--near-margin", o->twin.near_margin_mm,
                  "report pairs closer than this (mm) as near contacts")
      ->check(CLI::Range(0.0, 10.0));
  cmd->add_option("--substep", o->twin.substep_s, "physics substep, s")
      ->check(CLI::Range(1e-5, 1.0));
  cmd->add_option("--as-built", o->as_built,
                  "replay on units as built: a CSV of per-unit deviations (id, dx_mm, dy_mm, "
                  "alpha_length_delta_mm, beta_length_delta_mm, alpha_offset_deg, "
                  "beta_offset_deg, alpha_backlash_deg, beta_backlash_deg)");
  cmd->add_option("--as-built-layout", o->as_built_layout,
                  "replay on units as a measured layout has them (bases, orients, arm lengths; "
                  "any layout format, e.g. DESI's fp-metrology.csv+calib.csv)");
  cmd->add_option("--trials", o->trials,
                  "a Monte Carlo of N builds drawn from the spread (the model's as_built, or "
                  "--build-spread): contact probability per pair, recommended guard clearance")
      ->check(CLI::Range(1L, 100000L));
  cmd->add_option("--build-spread", o->spread,
                  "the spread the trials draw from (fibertwin-build-spread/1 JSON)");
  cmd->add_option("--seed", o->seed, "the trials' seed")->check(CLI::NonNegativeNumber);
  add_threads_option(*cmd, o->threads, "trials run side by side (the same result for any count)");
  cmd->add_flag("--dynamics", o->dynamics,
                "drives with the model's response (acceleration limit, time constant), running "
                "the trajectory's velocities open loop as a stepper driver runs a waveform");
  cmd->add_flag("--bodies", o->twin.bodies,
                "replay on the model's 3-D bodies (its links at their heights, all meeting in "
                "3-D) instead of the envelope's capsules: contacts name the two links");
  cmd->add_flag("--quiet", o->quiet, "print nothing; the exit code says it");
  cmd->callback(guarded(exit_code, [o] { return run_validate(*o); }));
}

}  // namespace fibertwin::cli
