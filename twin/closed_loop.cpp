#include "twin/closed_loop.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <tuple>

#include "models/error.h"
#include "models/random.h"
#include "models/units.h"
#include "planner/param_table.h"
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
  std::map<std::tuple<int, int, int, int, int>, std::tuple<size_t, size_t, size_t>> keep;
  for (size_t k = 0; k < events.size(); ++k) {
    const ContactEvent& e = events[k];
    auto [it, fresh] = keep.try_emplace({e.id_a, e.id_b, e.layer, e.link_a, e.link_b}, k, k, k);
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
  // Every planner parameter: one that changes between the runs changes the plan.
  for (const ParamEntry& e : planner_param_table()) add(planner_param_value(p.params, e));
  for (double v : {o.twin.substep_s, o.twin.near_margin_mm, double(o.substeps_per_step),
                   o.noise_deg, double(o.seed), o.detect_deg, double(o.detect_steps), o.retry_s})
    add(v);
  // The drives' response: a resume under other dynamics would continue another run.
  if (o.twin.dynamics) {
    const DriveDynamics& d = *o.twin.dynamics;
    text += "dynamics:";
    for (double v : {d.alpha.max_acceleration, d.alpha.time_constant_s, d.alpha.step,
                     d.beta.max_acceleration, d.beta.time_constant_s, d.beta.step})
      add(v);
  }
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

// The faults as the loop holds them: the motors get theirs from the start; the planner knows only
// the disabled units (obstacles from t = 0) and must detect the rest.
struct InjectedFaults {
  std::vector<std::vector<size_t>> of;  ///< per positioner, indices into `reports`
  std::vector<MotorFault> motor;        ///< per joint: 2 i + j
  std::vector<bool> known_disabled;
  std::vector<FaultReport> reports;
};

InjectedFaults inject_faults(const Scene& s, const std::vector<Fault>& faults) {
  const size_t n = s.arms.size();
  std::map<int, size_t> index_of;
  for (size_t i = 0; i < n; ++i) index_of[s.layout.positioners[i].id] = i;
  InjectedFaults in;
  in.of.resize(n);
  in.motor.resize(2 * n);
  in.known_disabled.assign(n, false);
  for (const Fault& f : faults) {
    auto it = index_of.find(f.id);
    if (it == index_of.end())
      throw InputError("fault on positioner " + std::to_string(f.id) +
                       ": no such id in the layout");
    const size_t i = it->second;
    FaultReport fr;
    fr.fault = f;
    if (f.kind == Fault::Kind::kStuck) in.motor[2 * i + f.joint].stuck_from_s = f.t_s;
    if (f.kind == Fault::Kind::kDisabled) {
      in.motor[2 * i].stuck_from_s = in.motor[2 * i + 1].stuck_from_s = 0;
      in.known_disabled[i] = fr.known_at_start = true;
    }
    if (f.kind == Fault::Kind::kSlow)
      in.motor[2 * i].speed_fraction = in.motor[2 * i + 1].speed_fraction = f.fraction;
    in.of[i].push_back(in.reports.size());
    in.reports.push_back(fr);
  }
  return in;
}

// One run of the loop, in its phases: start or resume, then per step measure, plan, the command
// link, drive, detect who does not follow, and the stop rule; last the outcome.
class ClosedLoop {
 public:
  ClosedLoop(const Problem& p, const ClosedLoopOptions& o)
      : p_(p),
        o_(o),
        s_(*p.scene),
        n_(p.size()),
        dt_(p.params.dt_s),
        faults_(inject_faults(s_, o.faults)),
        stepper_(p) {
    to_ = o.twin;
    to_.substep_s = dt_ / o.substeps_per_step;
    // A joint does not follow when it moved less than a quarter of a command that is clearly
    // above the measurement noise (a slow motor still moves, and is left to the planner's
    // feedback); `detect_steps` in a row freeze it, so that one lost command does not.
    detect_ = std::max(o.detect_deg * kRadPerDeg, 6 * o.noise_deg * kRadPerDeg);
    retry_steps_ = std::max(1L, static_cast<long>(std::ceil(o.retry_s / dt_)));
  }

  ClosedLoopResult run() {
    start_or_resume();
    const long max_steps = max_move_steps(p_);
    const long stall_steps =
        std::max(1L, static_cast<long>(std::ceil(p_.params.stall_time_s / dt_)));
    const long first_step = st_.step + 1;
    r_.stop_reason = "time limit";
    // A checkpoint of a run that had ended (killed before its outputs were final) only finishes.
    const long last_step = st_.stop_reason.empty() ? max_steps : st_.step;
    if (!st_.stop_reason.empty()) r_.stop_reason = st_.stop_reason;
    for (long step = first_step; step <= last_step; ++step) {
      if (o_.interrupt_after_steps > 0 && step - first_step >= o_.interrupt_after_steps) {
        r_.interrupted = true;
        r_.stop_reason = "interrupted";
        break;
      }
      const double t0 = twin_->time();
      measure(step);
      next_ = stepper_.step(measured_, frozen_);
      command_link(step, t0);
      drive();
      record();
      detect_following(step);
      save();
      if (o_.progress) o_.progress(step, last_step, on_target());
      if (everyone_done()) {
        r_.stop_reason = "converged";
        break;
      }
      if (step - st_.last_progress >= stall_steps) {
        r_.stop_reason = "stalled";
        break;
      }
    }
    r_.steps = static_cast<int>(st_.step);
    r_.max_tracking_error_rad = st_.max_tracking_error_rad;
    r_.faults = st_.faults;
    if (!r_.interrupted) finish();  // interrupted: the checkpoint holds the run, nothing is final
    return std::move(r_);
  }

 private:
  void start_or_resume() {
    digest_ = inputs_digest(p_, o_);
    if (!o_.checkpoint.empty())
      journal_ = std::make_unique<Journal>(o_.checkpoint + ".journal", n_);
    if (o_.resume) {
      // The hardware is where the checkpoint found it, its drives stopped by their watchdogs
      // when the controller died (zero velocity); what the loop knew (frozen units, escapes)
      // goes on.
      st_ = read_checkpoint(o_.checkpoint, digest_, n_, o_.faults);
      for (size_t k = 0; k < faults_.reports.size(); ++k)
        st_.faults[k].known_at_start = faults_.reports[k].known_at_start;
      r_.trajectory = journal_->resume(st_.samples);
      r_.resumed_at_step = st_.step;
    } else {
      st_.hardware.resize(n_);
      st_.units.resize(n_);
      for (size_t i = 0; i < n_; ++i) {
        st_.hardware[i] = {quantize_angle(s_.start[i].alpha), quantize_angle(s_.start[i].beta)};
        st_.units[i].frozen = faults_.known_disabled[i];
        st_.units[i].best = move_time(s_.arms[i], st_.hardware[i], p_.goal[i]);
      }
      st_.faults = faults_.reports;
    }
    twin_ = std::make_unique<Twin>(s_, st_.hardware, to_);
    twin_->set_time(st_.time_s);
    for (size_t i = 0; i < n_; ++i)
      for (int j = 0; j < 2; ++j) twin_->set_fault(i, j, faults_.motor[2 * i + j]);
    if (o_.resume) stepper_.restore(st_.stepper);
    r_.trajectory.positioners = n_;
    measured_.resize(n_);
    before_.resize(n_);
    frozen_.resize(n_);
    arrival_.resize(n_);
    if (!o_.resume) {
      if (journal_) journal_->start();
      record();
      save();
    }
  }

  void record() {
    r_.trajectory.times.push_back(twin_->time());
    for (size_t i = 0; i < n_; ++i) {
      const JointPose q = twin_->pose(i);
      FIBERTWIN_DEMAND(std::isfinite(q.alpha) && std::isfinite(q.beta),
                       "twin: a joint angle became non-finite");
      r_.trajectory.alpha.push_back(quantize_angle(q.alpha));
      r_.trajectory.beta.push_back(quantize_angle(q.beta));
    }
    if (journal_) journal_->append(r_.trajectory, r_.trajectory.samples() - 1);
  }

  void save() {
    if (o_.checkpoint.empty()) return;
    st_.time_s = twin_->time();
    st_.samples = r_.trajectory.samples();
    for (size_t i = 0; i < n_; ++i) st_.hardware[i] = twin_->pose(i);
    st_.stepper = stepper_.state();
    write_checkpoint(o_.checkpoint, digest_, st_);
  }

  // The angles the planner sees (with the noise of the encoders), and who is frozen; a frozen
  // unit whose quarantine is over is commanded again.
  void measure(long step) {
    for (size_t i = 0; i < n_; ++i) {
      JointPose q = twin_->pose(i);
      if (o_.noise_deg > 0) {
        q.alpha += o_.noise_deg * kRadPerDeg * gaussian_at(o_.seed, step, i, 0);
        q.beta += o_.noise_deg * kRadPerDeg * gaussian_at(o_.seed, step, i, 1);
      }
      measured_[i] = {quantize_angle(q.alpha), quantize_angle(q.beta)};
      UnitLoopState& u = st_.units[i];
      if (u.frozen && !faults_.known_disabled[i] && u.retry_at >= 0 && step >= u.retry_at) {
        u.frozen = false;  // quarantine over: command it again, and watch
        u.retry_at = -1;
        u.misses[0] = u.misses[1] = 0;
        st_.last_progress = step;  // a fresh chance: not a stall
        for (size_t k : faults_.of[i]) ++st_.faults[k].retries;
      }
      frozen_[i] = u.frozen;
    }
  }

  // The command link: each drive gets one velocity command per joint for the whole step, unless
  // a fault loses it or makes it late; `arrival_` is the substep at which it reaches the drive.
  void command_link(long step, double t0) {
    for (size_t i = 0; i < n_; ++i) {
      arrival_[i] = 0;
      for (size_t k : faults_.of[i]) {
        const Fault& f = st_.faults[k].fault;
        if (t0 + 1e-12 < f.t_s) continue;
        if (f.kind == Fault::Kind::kDropped &&
            uniform_at(o_.seed, step, 1000 + k, 0) < f.probability) {
          arrival_[i] = o_.substeps_per_step;
          ++st_.faults[k].commands_dropped;
        } else if (f.kind == Fault::Kind::kDelayed && f.delay_s > 0) {
          const double late = f.delay_s * uniform_at(o_.seed, step, 1000 + k, 1);
          const int at = static_cast<int>(std::ceil(late / to_.substep_s - 1e-9));
          if (at >= o_.substeps_per_step) {
            ++st_.faults[k].commands_late;  // past its step: the drive discards it
          } else if (at > 0) {
            ++st_.faults[k].commands_delayed;
          }
          arrival_[i] = std::max(arrival_[i], std::min(at, o_.substeps_per_step));
        }
      }
    }
  }

  // One planner step of physics. Each command is below the speed limit by the margin of the
  // written file (speed_margin); a drive without a valid command for its step holds (its
  // watchdog).
  void drive() {
    std::vector<double> speed(2 * n_);
    for (size_t i = 0; i < n_; ++i) {
      const Arm& arm = s_.arms[i];
      const double cap_alpha = arm.alpha.max_speed * dt_ - speed_margin(arm.alpha.max_speed * dt_);
      const double cap_beta = arm.beta.max_speed * dt_ - speed_margin(arm.beta.max_speed * dt_);
      speed[2 * i] = std::clamp(next_[i].alpha - measured_[i].alpha, -cap_alpha, cap_alpha) / dt_;
      speed[2 * i + 1] = std::clamp(next_[i].beta - measured_[i].beta, -cap_beta, cap_beta) / dt_;
      before_[i] = twin_->pose(i);
    }
    for (int k = 0; k < o_.substeps_per_step; ++k) {
      for (size_t i = 0; i < n_; ++i) {
        if (k == 0 && arrival_[i] > 0) twin_->command(i, 0, 0);
        if (arrival_[i] == k) twin_->command(i, speed[2 * i], speed[2 * i + 1]);
      }
      twin_->step(to_.substep_s);
      st_.events.insert(st_.events.end(), twin_->events().begin(), twin_->events().end());
    }
    compact_events(st_.events);
  }

  // Who did not follow its command: `detect_steps` misses in a row freeze a unit (an obstacle
  // for its neighbours) for a quarantine that doubles each time; and who made progress.
  void detect_following(long step) {
    bool moved = false, improved = false;
    const double t = twin_->time();
    for (size_t i = 0; i < n_; ++i) {
      const JointPose q = twin_->pose(i);
      UnitLoopState& u = st_.units[i];
      const double cmd[2] = {next_[i].alpha - measured_[i].alpha,
                             next_[i].beta - measured_[i].beta};
      const double got[2] = {q.alpha - before_[i].alpha, q.beta - before_[i].beta};
      if (got[0] != 0 || got[1] != 0) moved = true;
      for (int j = 0; j < 2; ++j) {
        const double err = std::abs(got[j] - cmd[j]);
        const bool behind =
            std::abs(cmd[j]) > detect_ && std::abs(got[j]) < 0.25 * std::abs(cmd[j]);
        u.misses[j] = behind ? u.misses[j] + 1 : 0;
        if (u.misses[j] >= o_.detect_steps && !u.frozen) {
          u.frozen = true;
          u.backoff = u.backoff == 0 ? retry_steps_ : 2 * u.backoff;
          u.retry_at = step + u.backoff;
          for (size_t k : faults_.of[i])
            if (!st_.faults[k].detected)
              st_.faults[k].detected = true, st_.faults[k].detected_s = t;
        }
        if (faults_.of[i].empty())
          st_.max_tracking_error_rad = std::max(st_.max_tracking_error_rad, err);
      }
      const double ttg = move_time(s_.arms[i], q, p_.goal[i]);
      if (!u.frozen && ttg < u.best - 0.1 * dt_) {
        u.best = ttg;
        u.backoff = 0;  // it follows again: a later freeze starts with the short quarantine
        improved = true;
      }
    }
    st_.step = step;
    if (moved) st_.last_motion = step;
    if (improved) st_.last_progress = step;
  }

  int on_target() const {
    int count = 0;
    for (size_t i = 0; i < n_; ++i)
      count += p_.kind[i] == GoalKind::kTarget && fiber_on_target(s_, i, twin_->pose(i));
    return count;
  }

  bool everyone_done() const {
    for (size_t i = 0; i < n_; ++i)
      if (!st_.units[i].frozen && p_.targeted(i) && !fiber_on_target(s_, i, twin_->pose(i)))
        return false;
    return true;
  }

  // The outcome: the last checkpoint, the contact episodes, the trajectory without its still
  // tail, and what became of every unit and fault.
  void finish() {
    st_.stop_reason = r_.stop_reason;
    save();
    twin_->detect_now();
    std::vector<ContactEvent> events = st_.events;
    events.insert(events.end(), twin_->events().begin(), twin_->events().end());
    merge_events(events, r_.contacts, r_.near_contacts);
    // Trailing samples in which nothing moved carry no information (as in plan()).
    r_.trajectory.keep_samples(static_cast<size_t>(st_.last_motion) + 1);
    r_.makespan_s = r_.trajectory.times.back();
    std::vector<JointPose> final_poses(n_);
    for (size_t i = 0; i < n_; ++i) final_poses[i] = twin_->pose(i);
    classify_outcomes(p_, final_poses, r_.outcome, r_.final_error_mm);
    for (size_t i = 0; i < n_; ++i) {
      r_.targets += s_.target_of[i] >= 0;
      r_.converged += fiber_on_target(s_, i, final_poses[i]);
      for (size_t k : faults_.of[i]) {
        r_.faults[k].outcome = r_.outcome[i];
        r_.faults[k].final_error_mm = r_.final_error_mm[i];
      }
    }
  }

  const Problem& p_;
  const ClosedLoopOptions& o_;
  const Scene& s_;
  const size_t n_;
  const double dt_;
  const InjectedFaults faults_;
  TwinOptions to_;
  double detect_ = 0;
  long retry_steps_ = 1;
  std::string digest_;
  LoopState st_;
  std::unique_ptr<Journal> journal_;
  std::unique_ptr<Twin> twin_;
  DnfStepper stepper_;
  std::vector<JointPose> measured_, next_, before_;
  std::vector<bool> frozen_;
  std::vector<int> arrival_;
  ClosedLoopResult r_;
};

}  // namespace

ClosedLoopResult run_closed_loop(const Problem& p, const ClosedLoopOptions& o) {
  if (o.substeps_per_step < 1 || !(o.noise_deg >= 0) || o.detect_steps < 1 || !(o.retry_s > 0))
    throw InputError(
        "twin: substeps and detect steps must be >= 1, the noise >= 0 and the retry "
        "time > 0",
        ExitCode::kUsage);
  if (o.resume && o.checkpoint.empty())
    throw InputError("twin: resuming needs a checkpoint file", ExitCode::kUsage);
  // Its checkpoints and contact rules are the envelope's: the 3-D bodies are validate's.
  if (o.twin.bodies)
    throw InputError("twin: the closed loop runs on the envelope, not the 3-D bodies",
                     ExitCode::kUsage);
  return ClosedLoop(p, o).run();
}

}  // namespace fibertwin
