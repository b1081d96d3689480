#include "twin/closed_loop.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <numbers>
#include <random>
#include <sstream>

#include <nlohmann/json.hpp>

#include "models/error.h"

namespace fibertwin {

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

// The recorded trajectory is the contract with the motor electronics (design.md §2): after
// rounding to the file's grid every sample-to-sample move must be within the speed limit
// (planner/check.h allows two grid steps of slack). The planner may ask for exactly the limit,
// and what a joint then executes exceeds the command by the motors' solver residual (measured up
// to 3e-6 degrees per 1.125-degree step, about 3e-6 relative, before this margin) while the
// rounding of both ends adds up to one grid step. So each step's command stays below the limit
// by one grid step plus 1e-5 of the step: a 0.001% slower top speed, never a violation.
constexpr double kGrid = 1e-6 * kDeg;
double speed_margin(double max_step) {
  return kGrid + 1e-5 * max_step;
}

int parse_joint(const std::string& s, const std::string& where) {
  if (s == "alpha" || s == "0") return 0;
  if (s == "beta" || s == "1") return 1;
  throw InputError(where + ": joint '" + s + "': expected alpha or beta", ExitCode::kUsage);
}

double parse_number(const std::string& s, const std::string& where) {
  size_t used = 0;
  double v = 0;
  try {
    v = std::stod(s, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != s.size() || !std::isfinite(v))
    throw InputError(where + ": '" + s + "' is not a number", ExitCode::kUsage);
  return v;
}

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> parts;
  std::stringstream in(s);
  std::string part;
  while (std::getline(in, part, sep)) parts.push_back(part);
  return parts;
}

}  // namespace

const char* fault_kind_name(Fault::Kind kind) {
  switch (kind) {
    case Fault::Kind::kStuck:
      return "stuck";
    case Fault::Kind::kDisabled:
      return "disabled";
    case Fault::Kind::kSlow:
      return "slow";
  }
  return "?";
}

Fault parse_fault_flag(Fault::Kind kind, const std::string& text) {
  const std::string where = std::string("--") + fault_kind_name(kind) + " " + text;
  const std::vector<std::string> p = split(text, ':');
  const size_t expected = kind == Fault::Kind::kStuck ? 3 : kind == Fault::Kind::kSlow ? 2 : 1;
  if (p.size() != expected)
    throw InputError(where + ": expected " +
                         (kind == Fault::Kind::kStuck  ? std::string("ID:JOINT:T")
                          : kind == Fault::Kind::kSlow ? std::string("ID:FRACTION")
                                                       : std::string("ID")),
                     ExitCode::kUsage);
  Fault f;
  f.kind = kind;
  f.id = static_cast<int>(parse_number(p[0], where));
  if (kind == Fault::Kind::kStuck) {
    f.joint = parse_joint(p[1], where);
    f.t_s = parse_number(p[2], where);
    if (f.t_s < 0) throw InputError(where + ": the time must be >= 0", ExitCode::kUsage);
  }
  if (kind == Fault::Kind::kSlow) {
    f.fraction = parse_number(p[1], where);
    if (!(f.fraction >= 0 && f.fraction <= 1))
      throw InputError(where + ": the fraction must be in [0, 1]", ExitCode::kUsage);
  }
  return f;
}

std::vector<Fault> read_faults(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, 0, "cannot open the faults file");
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw InputError(path, 0, std::string("not valid JSON: ") + e.what());
  }
  if (!j.is_object() || !j.contains("faults") || !j["faults"].is_array())
    throw InputError(path, 0, "expected {\"faults\": [...]}");
  std::vector<Fault> faults;
  int k = 0;
  for (const auto& e : j["faults"]) {
    const std::string where = path + ": faults[" + std::to_string(k++) + "]";
    try {
      const std::string kind = e.at("kind").get<std::string>();
      Fault f;
      f.id = e.at("id").get<int>();
      for (const auto& [key, value] : e.items())
        if (key != "kind" && key != "id" && key != "joint" && key != "t_s" && key != "fraction")
          throw InputError(where + ": unknown key '" + key + "'");
      if (kind == "stuck") {
        f.kind = Fault::Kind::kStuck;
        f.joint = parse_joint(e.at("joint").get<std::string>(), where);
        f.t_s = e.at("t_s").get<double>();
      } else if (kind == "disabled") {
        f.kind = Fault::Kind::kDisabled;
      } else if (kind == "slow") {
        f.kind = Fault::Kind::kSlow;
        f.fraction = e.at("fraction").get<double>();
        if (!(f.fraction >= 0 && f.fraction <= 1))
          throw InputError(where + ": fraction must be in [0, 1]");
      } else {
        throw InputError(where + ": kind '" + kind + "': expected stuck, disabled or slow");
      }
      if (!(f.t_s >= 0) || !std::isfinite(f.t_s)) throw InputError(where + ": t_s must be >= 0");
      faults.push_back(f);
    } catch (const nlohmann::json::exception& ex) {
      throw InputError(where + ": " + ex.what());
    }
  }
  return faults;
}

ClosedLoopResult run_closed_loop(const Problem& p, const ClosedLoopOptions& o) {
  const Scene& s = *p.scene;
  const size_t n = p.size();
  const double dt = p.params.dt_s;
  if (o.substeps_per_step < 1 || !(o.noise_deg >= 0))
    throw InputError("twin: substeps per step must be >= 1 and the noise >= 0", ExitCode::kUsage);
  std::map<int, size_t> index_of;
  for (size_t i = 0; i < n; ++i) index_of[s.layout.positioners[i].id] = i;

  std::vector<JointPose> start(n);
  for (size_t i = 0; i < n; ++i)
    start[i] = {quantize_angle(s.start[i].alpha), quantize_angle(s.start[i].beta)};
  TwinOptions to = o.twin;
  to.substep_s = dt / o.substeps_per_step;
  Twin twin(s, start, to);

  // Faults: the motors get them; the planner only knows what it is told (disabled) or detects.
  ClosedLoopResult r;
  std::vector<bool> frozen(n, false);
  std::vector<int> fault_of(n, -1);
  for (const Fault& f : o.faults) {
    auto it = index_of.find(f.id);
    if (it == index_of.end())
      throw InputError("fault on positioner " + std::to_string(f.id) +
                       ": no such id in the layout");
    const size_t i = it->second;
    FaultReport fr;
    fr.fault = f;
    switch (f.kind) {
      case Fault::Kind::kStuck:
        twin.set_fault(i, f.joint, {f.t_s, 1});
        break;
      case Fault::Kind::kDisabled:
        twin.set_fault(i, 0, {0, 1});
        twin.set_fault(i, 1, {0, 1});
        frozen[i] = true;
        fr.known_at_start = true;
        break;
      case Fault::Kind::kSlow:
        twin.set_fault(i, 0, {-1, f.fraction});
        twin.set_fault(i, 1, {-1, f.fraction});
        break;
    }
    fault_of[i] = static_cast<int>(r.faults.size());
    r.faults.push_back(fr);
  }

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
  };
  record();

  std::mt19937_64 rng(o.seed);
  std::normal_distribution<double> noise(0.0, o.noise_deg * kDeg);
  auto measure = [&](size_t i) {
    JointPose q = twin.pose(i);
    if (o.noise_deg > 0) q.alpha += noise(rng), q.beta += noise(rng);
    return JointPose{quantize_angle(q.alpha), quantize_angle(q.beta)};
  };
  // A joint is stuck when it moved less than a quarter of a command that is clearly above the
  // measurement noise (a slow motor still moves, and is left to the planner's feedback).
  const double detect = std::max(o.detect_deg * kDeg, 6 * o.noise_deg * kDeg);

  const double max_time = p.params.max_time_s > 0 ? p.params.max_time_s : 3 * p.lower_bound_s + 20;
  const long max_steps = static_cast<long>(std::ceil(max_time / dt));
  const long stall_steps = std::max(1L, static_cast<long>(std::ceil(p.params.stall_time_s / dt)));
  std::vector<double> best(n);
  for (size_t i = 0; i < n; ++i) best[i] = move_time(s.arms[i], start[i], p.goal[i]);
  long last_progress = 0, last_motion = 0;
  std::vector<ContactEvent> events;
  std::vector<JointPose> measured(n), next;
  DnfStepper stepper(p);
  r.stop_reason = "time limit";
  for (long step = 1; step <= max_steps; ++step) {
    for (size_t i = 0; i < n; ++i) measured[i] = measure(i);
    next = stepper.step(measured, frozen);
    // Hardware-like: one velocity command per joint for the whole step, below the speed limit
    // by the margin of the written file (speed_margin).
    for (size_t i = 0; i < n; ++i) {
      const Arm& arm = s.arms[i];
      const double cap_alpha = arm.alpha.max_speed * dt - speed_margin(arm.alpha.max_speed * dt);
      const double cap_beta = arm.beta.max_speed * dt - speed_margin(arm.beta.max_speed * dt);
      twin.command(i, std::clamp(next[i].alpha - measured[i].alpha, -cap_alpha, cap_alpha) / dt,
                   std::clamp(next[i].beta - measured[i].beta, -cap_beta, cap_beta) / dt);
    }
    std::vector<JointPose> before(n);
    for (size_t i = 0; i < n; ++i) before[i] = twin.pose(i);
    for (int k = 0; k < o.substeps_per_step; ++k) {
      twin.step(to.substep_s);
      events.insert(events.end(), twin.events().begin(), twin.events().end());
    }
    record();
    bool moved = false, improved = false;
    const double t = twin.time();
    for (size_t i = 0; i < n; ++i) {
      const JointPose q = twin.pose(i);
      const double cmd[2] = {next[i].alpha - measured[i].alpha, next[i].beta - measured[i].beta};
      const double got[2] = {q.alpha - before[i].alpha, q.beta - before[i].beta};
      if (got[0] != 0 || got[1] != 0) moved = true;
      for (int j = 0; j < 2; ++j) {
        const double err = std::abs(got[j] - cmd[j]);
        const bool stuck = std::abs(cmd[j]) > detect && std::abs(got[j]) < 0.25 * std::abs(cmd[j]);
        if (stuck && !frozen[i]) {
          frozen[i] = true;  // from now on an obstacle for its neighbours
          if (fault_of[i] >= 0) {
            r.faults[fault_of[i]].detected = true;
            r.faults[fault_of[i]].detected_s = t;
          }
        }
        if (fault_of[i] < 0) r.max_tracking_error_rad = std::max(r.max_tracking_error_rad, err);
      }
      const double ttg = move_time(s.arms[i], q, p.goal[i]);
      if (!frozen[i] && ttg < best[i] - 0.1 * dt) best[i] = ttg, improved = true;
    }
    r.steps = static_cast<int>(step);
    if (moved) last_motion = step;
    if (improved) last_progress = step;
    bool done = true;
    for (size_t i = 0; i < n && done; ++i)
      done = frozen[i] || p.kind[i] != GoalKind::kTarget || fiber_on_target(s, i, twin.pose(i));
    if (done) {
      r.stop_reason = "converged";
      break;
    }
    if (step - last_progress >= stall_steps) {
      r.stop_reason = "stalled";
      break;
    }
  }
  twin.detect_now();
  events.insert(events.end(), twin.events().begin(), twin.events().end());
  merge_events(events, r.contacts, r.near_contacts);
  // Trailing samples in which nothing moved carry no information (as in plan()).
  const size_t keep = static_cast<size_t>(last_motion) + 1;
  if (keep < r.trajectory.samples()) {
    r.trajectory.times.resize(keep);
    r.trajectory.alpha.resize(keep * n);
    r.trajectory.beta.resize(keep * n);
  }
  r.makespan_s = r.trajectory.times.back();

  r.outcome.assign(n, Outcome::kHeld);
  r.final_error_mm.assign(n, 0);
  for (size_t i = 0; i < n; ++i) {
    const JointPose q = twin.pose(i);
    const int t = s.target_of[i];
    if (t >= 0) {
      ++r.targets;
      r.final_error_mm[i] = (fiber_position(s.arms[i], q) - s.targets.targets[t].position).norm();
    }
    const bool on = fiber_on_target(s, i, q);
    r.converged += on;
    switch (p.kind[i]) {
      case GoalKind::kDisabled:
        r.outcome[i] = Outcome::kDisabled;
        break;
      case GoalKind::kUnreachable:
        r.outcome[i] = Outcome::kUnreachable;
        break;
      case GoalKind::kInfeasible:
        r.outcome[i] = Outcome::kInfeasible;
        break;
      case GoalKind::kHold:
        r.outcome[i] = Outcome::kHeld;
        break;
      case GoalKind::kTarget:
        r.outcome[i] = on ? Outcome::kConverged : Outcome::kDeadlocked;
        break;
    }
    if (fault_of[i] >= 0) {
      r.faults[fault_of[i]].outcome = r.outcome[i];
      r.faults[fault_of[i]].final_error_mm = r.final_error_mm[i];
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
  j["dt_s"] = p.params.dt_s;
  j["substeps_per_step"] = o.substeps_per_step;
  j["noise_deg"] = o.noise_deg;
  j["seed"] = o.seed;
  j["max_tracking_error_deg"] = r.max_tracking_error_rad / kDeg;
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
      e["detected"] = f.detected;
      if (f.detected) {
        e["detected_s"] = f.detected_s;
        what = "stuck from " + std::to_string(f.fault.t_s) + " s; detected at " +
               std::to_string(f.detected_s) +
               " s and frozen: an obstacle for its neighbours from then on";
      } else {
        what = "stuck, never detected (the joint was not commanded to move after the fault)";
      }
    } else if (f.fault.kind == Fault::Kind::kDisabled) {
      e["known_at_start"] = true;
      what = "disabled from the start: frozen, an obstacle for its neighbours";
    } else {
      e["fraction"] = f.fault.fraction;
      what = "motors at " + std::to_string(f.fault.fraction) +
             " of the commanded speed; the planner "
             "re-planned every step from the measured angles";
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
