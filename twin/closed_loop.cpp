#include "twin/closed_loop.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <numbers>
#include <tuple>

#include <nlohmann/json.hpp>

#include "models/error.h"
#include "models/random.h"
#include "models/units.h"
#include "scenes/generate.h"
#include "twin/internal/checkpoint.h"

namespace fibertwin {

namespace {

// The recorded trajectory is the contract with the motor electronics (design.md §2): after
// rounding to the file's grid every sample-to-sample move must be within the speed limit
// (planner/check.h allows two grid steps of slack). The planner may ask for exactly the limit,
// and what a joint then executes exceeds the command by the motors' solver residual (measured up
// to 3e-6 degrees per 1.125-degree step, about 3e-6 relative, before this margin) while the
// rounding of both ends adds up to one grid step. So each step's command stays below the limit
// by one grid step plus 1e-5 of the step: a 0.001% slower top speed, never a violation.
double speed_margin(double max_step) {
  return kAngleGridRad + 1e-5 * max_step;
}

// Keeps per (pair, layer) the first, the last and the (first) deepest event: all merge_events
// reads, so the episodes are the same and the list stays bounded over a long run.
void compact_events(std::vector<ContactEvent>& events) {
  std::map<std::tuple<int, int, int>, std::tuple<size_t, size_t, size_t>> keep;
  for (size_t k = 0; k < events.size(); ++k) {
    const ContactEvent& e = events[k];
    auto [it, fresh] = keep.try_emplace({e.id_a, e.id_b, e.layer}, k, k, k);
    if (fresh) continue;
    auto& [first, last, deepest] = it->second;
    if (e.t_s < events[first].t_s) first = k;
    if (e.t_s >= events[last].t_s) last = k;
    if (e.distance_mm < events[deepest].distance_mm) deepest = k;
  }
  std::vector<uint8_t> wanted(events.size(), 0);
  for (const auto& [key, idx] : keep)
    wanted[std::get<0>(idx)] = wanted[std::get<1>(idx)] = wanted[std::get<2>(idx)] = 1;
  size_t out = 0;
  for (size_t k = 0; k < events.size(); ++k)
    if (wanted[k]) events[out++] = events[k];
  events.resize(out);
}

// FNV-1a over every input the run depends on, printed exactly (%a): a checkpoint resumes only
// the run that wrote it.
std::string inputs_digest(const Problem& p, const ClosedLoopOptions& o) {
  std::string text;
  auto add = [&text](double v) {
    char buffer[40];
    std::snprintf(buffer, sizeof buffer, "%a,", v);
    text += buffer;
  };
  const Scene& s = *p.scene;
  text += s.model.name + ";";
  for (size_t i = 0; i < p.size(); ++i) {
    text += std::to_string(s.layout.positioners[i].id) + ":";
    text += s.layout.positioners[i].enabled ? "1," : "0,";
    for (double v : {s.arms[i].base.x(), s.arms[i].base.y(), s.arms[i].orient, s.start[i].alpha,
                     s.start[i].beta, p.goal[i].alpha, p.goal[i].beta})
      add(v);
    text += std::to_string(static_cast<int>(p.kind[i])) + ";";
  }
  const PlannerParams& q = p.params;
  for (double v : {q.dt_s, q.repulsion_gain, q.zone_margin_mm, q.avoid_min, q.avoid_max,
                   q.guard_clearance_mm, q.stall_time_s, q.max_time_s, q.final_approach_s,
                   q.escape_time_s, double(q.escape_to_goal_alpha), double(q.max_escapes),
                   double(q.joint_parities), double(q.priorities), double(q.async_guard)})
    add(v);
  for (double v : {o.twin.substep_s, o.twin.near_margin_mm, o.twin.motor_torque,
                   double(o.twin.solver_iterations), double(o.substeps_per_step), o.noise_deg,
                   double(o.seed), o.detect_deg, double(o.detect_steps), o.retry_s})
    add(v);
  for (const Fault& f : o.faults) {
    text += fault_kind_name(f.kind);
    for (double v : {double(f.id), double(f.joint), f.t_s, f.fraction, f.probability, f.delay_s})
      add(v);
  }
  uint64_t h = 14695981039346656037ull;
  for (const char c : text) h = (h ^ static_cast<unsigned char>(c)) * 1099511628211ull;
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(h));
  return hex;
}

}  // namespace

ClosedLoopResult run_closed_loop(const Problem& p, const ClosedLoopOptions& o) {
  const Scene& s = *p.scene;
  const size_t n = p.size();
  const double dt = p.params.dt_s;
  if (o.substeps_per_step < 1 || !(o.noise_deg >= 0) || o.detect_steps < 1 || !(o.retry_s > 0))
    throw InputError(
        "twin: substeps and detect steps must be >= 1, the noise >= 0 and the retry "
        "time > 0",
        ExitCode::kUsage);
  if (o.resume && o.checkpoint.empty())
    throw InputError("twin: resuming needs a checkpoint file", ExitCode::kUsage);
  std::map<int, size_t> index_of;
  for (size_t i = 0; i < n; ++i) index_of[s.layout.positioners[i].id] = i;

  // Faults: the motors get them; the planner only knows what it is told (disabled) or detects.
  std::vector<std::vector<size_t>> faults_of(n);
  std::vector<MotorFault> motor(2 * n);
  std::vector<bool> known_disabled(n, false);
  std::vector<FaultReport> reports;
  for (const Fault& f : o.faults) {
    auto it = index_of.find(f.id);
    if (it == index_of.end())
      throw InputError("fault on positioner " + std::to_string(f.id) +
                       ": no such id in the layout");
    const size_t i = it->second;
    FaultReport fr;
    fr.fault = f;
    if (f.kind == Fault::Kind::kStuck) motor[2 * i + f.joint].stuck_from_s = f.t_s;
    if (f.kind == Fault::Kind::kDisabled) {
      motor[2 * i].stuck_from_s = motor[2 * i + 1].stuck_from_s = 0;
      known_disabled[i] = fr.known_at_start = true;
    }
    if (f.kind == Fault::Kind::kSlow)
      motor[2 * i].speed_fraction = motor[2 * i + 1].speed_fraction = f.fraction;
    faults_of[i].push_back(reports.size());
    reports.push_back(fr);
  }

  const std::string digest = inputs_digest(p, o);
  TwinOptions to = o.twin;
  to.substep_s = dt / o.substeps_per_step;
  ClosedLoopResult r;
  LoopState st;
  std::unique_ptr<Journal> journal;
  if (!o.checkpoint.empty()) journal = std::make_unique<Journal>(o.checkpoint + ".journal", n);
  if (o.resume) {
    // The hardware is where the checkpoint found it, its drives stopped by their watchdogs when
    // the controller died (zero velocity); what the loop knew (frozen units, escapes) goes on.
    st = read_checkpoint(o.checkpoint, digest, n, o.faults);
    for (size_t k = 0; k < reports.size(); ++k)
      st.faults[k].known_at_start = reports[k].known_at_start;
    r.trajectory = journal->resume(st.samples);
    r.resumed_at_step = st.step;
  } else {
    st.hardware.resize(n);
    st.units.resize(n);
    for (size_t i = 0; i < n; ++i) {
      st.hardware[i] = {quantize_angle(s.start[i].alpha), quantize_angle(s.start[i].beta)};
      st.units[i].frozen = known_disabled[i];
      st.units[i].best = move_time(s.arms[i], st.hardware[i], p.goal[i]);
    }
    st.faults = reports;
  }
  Twin twin(s, st.hardware, to);
  twin.set_time(st.time_s);
  for (size_t i = 0; i < n; ++i)
    for (int j = 0; j < 2; ++j) twin.set_fault(i, j, motor[2 * i + j]);
  DnfStepper stepper(p);
  if (o.resume) stepper.restore(st.stepper);

  r.trajectory.positioners = n;
  auto record = [&] {
    r.trajectory.times.push_back(twin.time());
    for (size_t i = 0; i < n; ++i) {
      const JointPose q = twin.pose(i);
      FIBERTWIN_DEMAND(std::isfinite(q.alpha) && std::isfinite(q.beta),
                       "twin: a joint angle became non-finite");
      r.trajectory.alpha.push_back(quantize_angle(q.alpha));
      r.trajectory.beta.push_back(quantize_angle(q.beta));
    }
    if (journal) journal->append(r.trajectory, r.trajectory.samples() - 1);
  };
  auto save = [&] {
    if (o.checkpoint.empty()) return;
    st.time_s = twin.time();
    st.samples = r.trajectory.samples();
    for (size_t i = 0; i < n; ++i) st.hardware[i] = twin.pose(i);
    st.stepper = stepper.state();
    write_checkpoint(o.checkpoint, digest, st);
  };
  if (!o.resume) {
    if (journal) journal->start();
    record();
    save();
  }

  auto measure = [&](long step, size_t i) {
    JointPose q = twin.pose(i);
    if (o.noise_deg > 0) {
      q.alpha += o.noise_deg * kRadPerDeg * gaussian_at(o.seed, step, i, 0);
      q.beta += o.noise_deg * kRadPerDeg * gaussian_at(o.seed, step, i, 1);
    }
    return JointPose{quantize_angle(q.alpha), quantize_angle(q.beta)};
  };
  // A joint does not follow when it moved less than a quarter of a command that is clearly
  // above the measurement noise (a slow motor still moves, and is left to the planner's
  // feedback); `detect_steps` in a row freeze it, so that one lost command does not.
  const double detect = std::max(o.detect_deg * kRadPerDeg, 6 * o.noise_deg * kRadPerDeg);
  const long retry_steps = std::max(1L, static_cast<long>(std::ceil(o.retry_s / dt)));

  const double max_time = p.params.max_time_s > 0 ? p.params.max_time_s : 3 * p.lower_bound_s + 20;
  const long max_steps = static_cast<long>(std::ceil(max_time / dt));
  const long stall_steps = std::max(1L, static_cast<long>(std::ceil(p.params.stall_time_s / dt)));
  std::vector<JointPose> measured(n), next, before(n);
  std::vector<bool> frozen(n);
  std::vector<int> arrival(n);  // substep at which this step's command reaches the drive
  const long first_step = st.step + 1;
  r.stop_reason = "time limit";
  // A checkpoint of a run that had ended (killed before its outputs were final) only finishes.
  const long last_step = st.stop_reason.empty() ? max_steps : st.step;
  if (!st.stop_reason.empty()) r.stop_reason = st.stop_reason;
  for (long step = first_step; step <= last_step; ++step) {
    if (o.interrupt_after_steps > 0 && step - first_step >= o.interrupt_after_steps) {
      r.interrupted = true;
      r.stop_reason = "interrupted";
      break;
    }
    const double t0 = twin.time();
    for (size_t i = 0; i < n; ++i) {
      measured[i] = measure(step, i);
      UnitLoopState& u = st.units[i];
      if (u.frozen && !known_disabled[i] && u.retry_at >= 0 && step >= u.retry_at) {
        u.frozen = false;  // quarantine over: command it again, and watch
        u.retry_at = -1;
        u.misses[0] = u.misses[1] = 0;
        st.last_progress = step;  // a fresh chance: not a stall
        for (size_t k : faults_of[i]) ++st.faults[k].retries;
      }
      frozen[i] = u.frozen;
    }
    next = stepper.step(measured, frozen);
    // The command link: each drive gets one velocity command per joint for the whole step, below
    // the speed limit by the margin of the written file (speed_margin), unless a fault loses it
    // or makes it late. A drive without a valid command for its step holds (its watchdog).
    for (size_t i = 0; i < n; ++i) {
      arrival[i] = 0;
      for (size_t k : faults_of[i]) {
        const Fault& f = st.faults[k].fault;
        if (t0 + 1e-12 < f.t_s) continue;
        if (f.kind == Fault::Kind::kDropped &&
            uniform_at(o.seed, step, 1000 + k, 0) < f.probability) {
          arrival[i] = o.substeps_per_step;
          ++st.faults[k].commands_dropped;
        } else if (f.kind == Fault::Kind::kDelayed && f.delay_s > 0) {
          const double late = f.delay_s * uniform_at(o.seed, step, 1000 + k, 1);
          const int at = static_cast<int>(std::ceil(late / to.substep_s - 1e-9));
          if (at >= o.substeps_per_step) {
            ++st.faults[k].commands_late;  // past its step: the drive discards it
          } else if (at > 0) {
            ++st.faults[k].commands_delayed;
          }
          arrival[i] = std::max(arrival[i], std::min(at, o.substeps_per_step));
        }
      }
    }
    std::vector<double> speed(2 * n);
    for (size_t i = 0; i < n; ++i) {
      const Arm& arm = s.arms[i];
      const double cap_alpha = arm.alpha.max_speed * dt - speed_margin(arm.alpha.max_speed * dt);
      const double cap_beta = arm.beta.max_speed * dt - speed_margin(arm.beta.max_speed * dt);
      speed[2 * i] = std::clamp(next[i].alpha - measured[i].alpha, -cap_alpha, cap_alpha) / dt;
      speed[2 * i + 1] = std::clamp(next[i].beta - measured[i].beta, -cap_beta, cap_beta) / dt;
      before[i] = twin.pose(i);
    }
    std::vector<ContactEvent>& events = st.events;
    for (int k = 0; k < o.substeps_per_step; ++k) {
      for (size_t i = 0; i < n; ++i) {
        if (k == 0 && arrival[i] > 0) twin.command(i, 0, 0);
        if (arrival[i] == k) twin.command(i, speed[2 * i], speed[2 * i + 1]);
      }
      twin.step(to.substep_s);
      events.insert(events.end(), twin.events().begin(), twin.events().end());
    }
    compact_events(events);
    record();
    bool moved = false, improved = false;
    const double t = twin.time();
    for (size_t i = 0; i < n; ++i) {
      const JointPose q = twin.pose(i);
      UnitLoopState& u = st.units[i];
      const double cmd[2] = {next[i].alpha - measured[i].alpha, next[i].beta - measured[i].beta};
      const double got[2] = {q.alpha - before[i].alpha, q.beta - before[i].beta};
      if (got[0] != 0 || got[1] != 0) moved = true;
      for (int j = 0; j < 2; ++j) {
        const double err = std::abs(got[j] - cmd[j]);
        const bool behind = std::abs(cmd[j]) > detect && std::abs(got[j]) < 0.25 * std::abs(cmd[j]);
        u.misses[j] = behind ? u.misses[j] + 1 : 0;
        if (u.misses[j] >= o.detect_steps && !u.frozen) {
          u.frozen = true;  // from now on an obstacle for its neighbours, until the retry
          u.backoff = u.backoff == 0 ? retry_steps : 2 * u.backoff;
          u.retry_at = step + u.backoff;
          for (size_t k : faults_of[i])
            if (!st.faults[k].detected) st.faults[k].detected = true, st.faults[k].detected_s = t;
        }
        if (faults_of[i].empty())
          st.max_tracking_error_rad = std::max(st.max_tracking_error_rad, err);
      }
      const double ttg = move_time(s.arms[i], q, p.goal[i]);
      if (!u.frozen && ttg < u.best - 0.1 * dt) {
        u.best = ttg;
        u.backoff = 0;  // it follows again: a later freeze starts with the short quarantine
        improved = true;
      }
    }
    st.step = step;
    if (moved) st.last_motion = step;
    if (improved) st.last_progress = step;
    save();
    bool done = true;
    for (size_t i = 0; i < n && done; ++i)
      done = st.units[i].frozen || p.kind[i] != GoalKind::kTarget ||
             fiber_on_target(s, i, twin.pose(i));
    if (done) {
      r.stop_reason = "converged";
      break;
    }
    if (step - st.last_progress >= stall_steps) {
      r.stop_reason = "stalled";
      break;
    }
  }
  r.steps = static_cast<int>(st.step);
  r.max_tracking_error_rad = st.max_tracking_error_rad;
  r.faults = st.faults;
  if (r.interrupted) return r;  // the checkpoint holds the run: nothing else is final
  st.stop_reason = r.stop_reason;
  save();
  twin.detect_now();
  std::vector<ContactEvent> events = st.events;
  events.insert(events.end(), twin.events().begin(), twin.events().end());
  merge_events(events, r.contacts, r.near_contacts);
  // Trailing samples in which nothing moved carry no information (as in plan()).
  r.trajectory.keep_samples(static_cast<size_t>(st.last_motion) + 1);
  r.makespan_s = r.trajectory.times.back();

  std::vector<JointPose> final_poses(n);
  for (size_t i = 0; i < n; ++i) final_poses[i] = twin.pose(i);
  classify_outcomes(p, final_poses, r.outcome, r.final_error_mm);
  for (size_t i = 0; i < n; ++i) {
    r.targets += s.target_of[i] >= 0;
    r.converged += fiber_on_target(s, i, final_poses[i]);
    for (size_t k : faults_of[i]) {
      r.faults[k].outcome = r.outcome[i];
      r.faults[k].final_error_mm = r.final_error_mm[i];
    }
  }
  return r;
}

std::string closed_loop_report_json(const Problem& p, const ClosedLoopResult& r,
                                    const ClosedLoopOptions& o) {
  const Scene& s = *p.scene;
  auto episode = [&](const ContactEpisode& ep) {
    return nlohmann::json{{"id_a", ep.id_a},
                          {"id_b", ep.id_b},
                          {"layer", s.model.layers[ep.layer].name},
                          {"first_s", ep.first_s},
                          {"last_s", ep.last_s},
                          {"t_s", ep.deepest.t_s},
                          {"distance_mm", ep.deepest.distance_mm},
                          {"point_mm", {ep.deepest.x_mm, ep.deepest.y_mm, ep.deepest.z_mm}}};
  };
  nlohmann::json j;
  j["verdict"] = r.contacts.empty() ? "clean" : "contact";
  j["positioners"] = p.size();
  j["targets"] = r.targets;
  j["converged"] = r.converged;
  j["steps"] = r.steps;
  j["makespan_s"] = r.makespan_s;
  j["lower_bound_s"] = p.lower_bound_s;
  j["stop_reason"] = r.stop_reason;
  j["resumed_at_step"] = r.resumed_at_step;
  j["guard"] = p.params.async_guard ? "asynchronous" : "synchronous";
  j["dt_s"] = p.params.dt_s;
  j["substeps_per_step"] = o.substeps_per_step;
  j["noise_deg"] = o.noise_deg;
  j["seed"] = o.seed;
  j["max_tracking_error_deg"] = r.max_tracking_error_rad / kRadPerDeg;
  j["contacts"] = nlohmann::json::array();
  for (const auto& ep : r.contacts) j["contacts"].push_back(episode(ep));
  j["near_contacts"] = nlohmann::json::array();
  for (const auto& ep : r.near_contacts) j["near_contacts"].push_back(episode(ep));
  j["faults"] = nlohmann::json::array();
  for (const FaultReport& f : r.faults) {
    nlohmann::json e = {{"kind", fault_kind_name(f.fault.kind)},
                        {"id", f.fault.id},
                        {"outcome", outcome_name(f.outcome)},
                        {"final_error_mm", f.final_error_mm}};
    std::string what;
    if (f.fault.kind == Fault::Kind::kStuck) {
      e["joint"] = f.fault.joint == 0 ? "alpha" : "beta";
      e["t_s"] = f.fault.t_s;
      if (f.detected) {
        e["detected_s"] = f.detected_s;
        what = "stuck from " + std::to_string(f.fault.t_s) + " s; detected at " +
               std::to_string(f.detected_s) +
               " s and frozen: an obstacle for its neighbours (retried " +
               std::to_string(f.retries) + " times)";
      } else {
        what = "stuck, never detected (the joint was not commanded to move after the fault)";
      }
    } else if (f.fault.kind == Fault::Kind::kDisabled) {
      e["known_at_start"] = true;
      what = "disabled from the start: frozen, an obstacle for its neighbours";
    } else if (f.fault.kind == Fault::Kind::kSlow) {
      e["fraction"] = f.fault.fraction;
      what = "motors at " + std::to_string(f.fault.fraction) +
             " of the commanded speed; the planner "
             "re-planned every step from the measured angles";
    } else {
      if (f.fault.kind == Fault::Kind::kDropped) e["probability"] = f.fault.probability;
      if (f.fault.kind == Fault::Kind::kDelayed) e["delay_s"] = f.fault.delay_s;
      e["t_s"] = f.fault.t_s;
      e["commands_dropped"] = f.commands_dropped;
      e["commands_delayed"] = f.commands_delayed;
      e["commands_late"] = f.commands_late;
      what = std::to_string(f.commands_dropped + f.commands_late) +
             " commands lost (the drive held for those steps), " +
             std::to_string(f.commands_delayed) + " started late";
    }
    if (f.fault.kind != Fault::Kind::kDisabled) {
      e["detected"] = f.detected;
      e["retries"] = f.retries;
      if (f.detected && f.fault.kind != Fault::Kind::kStuck) {
        e["detected_s"] = f.detected_s;
        what += "; seen not to follow at " + std::to_string(f.detected_s) + " s and frozen, " +
                std::to_string(f.retries) + " retries";
      }
    }
    e["what_happened"] = what + "; " + outcome_name(f.outcome);
    j["faults"].push_back(e);
  }
  nlohmann::json outcomes = nlohmann::json::object();
  for (size_t i = 0; i < p.size(); ++i) {
    const std::string name = outcome_name(r.outcome[i]);
    if (!outcomes.contains(name)) outcomes[name] = nlohmann::json::array();
    outcomes[name].push_back(s.layout.positioners[i].id);
  }
  j["outcomes"] = outcomes;
  return j.dump(1) + "\n";
}

}  // namespace fibertwin
