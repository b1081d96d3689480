#include "twin/internal/checkpoint.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <utility>

#include <nlohmann/json.hpp>

#include "models/error.h"
#include "models/input_file.h"
#include "models/json_integer.h"
#include "scenes/atomic_file.h"
#include "twin/internal/fault_fields.h"

namespace fibertwin {

namespace {

using Json = nlohmann::json;
constexpr const char* kFormat = "fibertwin-twin-checkpoint/2";
constexpr char kMagic[8] = {'F', 'T', 'J', 'R', 'N', 'L', '0', '1'};

template <typename T, typename F>
Json column(const std::vector<T>& items, F&& field) {
  Json a = Json::array();
  for (const T& item : items) a.push_back(field(item));
  return a;
}

// Reads an array of `n` values of type V from j[key], each finite when V is a double.
template <typename V>
std::vector<V> read_column(const std::string& path, const Json& j, const char* key, size_t n) {
  if (!j.contains(key) || !j.at(key).is_array() || j.at(key).size() != n)
    throw InputError(path, 0, std::string(key) + ": expected " + std::to_string(n) + " values");
  std::vector<V> out;
  out.reserve(n);
  for (const Json& v : j.at(key)) {
    if constexpr (std::is_floating_point_v<V>) {
      out.push_back(v.get<V>());
      if (!std::isfinite(out.back()))
        throw InputError(path, 0, std::string(key) + ": a value is not finite");
    } else {
      out.push_back(json_integer<V>(v, path + ": " + key));
    }
  }
  return out;
}

}  // namespace

void write_checkpoint(const std::string& path, const std::string& inputs, const LoopState& s) {
  Json j;
  j["format"] = kFormat;
  j["inputs"] = inputs;
  j["step"] = s.step;
  j["time_s"] = s.time_s;
  j["samples"] = s.samples;
  j["last_progress"] = s.last_progress;
  j["last_motion"] = s.last_motion;
  j["max_tracking_error_rad"] = s.max_tracking_error_rad;
  j["stop_reason"] = s.stop_reason;
  j["hardware"] = {{"alpha", column(s.hardware, [](const JointPose& q) { return q.alpha; })},
                   {"beta", column(s.hardware, [](const JointPose& q) { return q.beta; })}};
  j["units"] = {
      {"frozen", column(s.units, [](const UnitLoopState& u) { return u.frozen ? 1 : 0; })},
      {"misses_alpha", column(s.units, [](const UnitLoopState& u) { return u.misses[0]; })},
      {"misses_beta", column(s.units, [](const UnitLoopState& u) { return u.misses[1]; })},
      {"retry_at", column(s.units, [](const UnitLoopState& u) { return u.retry_at; })},
      {"backoff", column(s.units, [](const UnitLoopState& u) { return u.backoff; })},
      {"best", column(s.units, [](const UnitLoopState& u) { return u.best; })}};
  const DnfStepper::State& st = s.stepper;
  j["stepper"] = {{"heading_alpha", column(st.heading, [](const JointPose& q) { return q.alpha; })},
                  {"heading_beta", column(st.heading, [](const JointPose& q) { return q.beta; })},
                  {"escaping", st.escaping},
                  {"escapes", st.escapes},
                  {"stalled_steps", st.stalled_steps},
                  {"best", st.best},
                  {"yields", st.yields},
                  {"escapes_total", st.escapes_total},
                  {"yields_total", st.yields_total},
                  {"steps", st.steps}};
  j["faults"] = column(s.faults, [](const FaultReport& f) {
    Json e = Json::object();
    for (const FaultField& field : kFaultFields)
      std::visit([&](auto m) { e[field.name] = f.*m; }, field.member);
    return e;
  });
  j["events"] = column(s.events, [](const ContactEvent& e) {
    return Json::array({e.t_s, e.id_a, e.id_b, e.layer, e.distance_mm, e.x_mm, e.y_mm, e.z_mm});
  });
  write_file_atomically(path, [&](std::ostream& out) { out << j.dump() << "\n"; });
}

LoopState read_checkpoint(const std::string& path, const std::string& inputs, size_t n,
                          const std::vector<Fault>& faults) {
  if (!std::filesystem::exists(path))
    throw InputError(path, 0, "cannot open the checkpoint (nothing to resume)");
  const std::string text = read_input_file(path);
  LoopState s;
  try {
    const Json j = Json::parse(text);
    if (!j.is_object() || j.value("format", "") != kFormat)
      throw InputError(path, 0,
                       std::string("not a checkpoint: expected format \"") + kFormat + "\"");
    if (j.at("inputs").get<std::string>() != inputs)
      throw InputError(path, 0,
                       "the checkpoint was written for other inputs (scene, planner parameters, "
                       "faults or loop options differ): resume with the command that started it");
    auto integer = [&](const Json& v, const char* key) {
      return json_integer<long>(v.at(key), path + ": " + key);
    };
    s.step = integer(j, "step");
    s.time_s = j.at("time_s").get<double>();
    s.samples = json_integer<size_t>(j.at("samples"), path + ": samples");
    s.last_progress = integer(j, "last_progress");
    s.last_motion = integer(j, "last_motion");
    s.max_tracking_error_rad = j.at("max_tracking_error_rad").get<double>();
    s.stop_reason = j.at("stop_reason").get<std::string>();
    if (!s.stop_reason.empty() && s.stop_reason != "converged" && s.stop_reason != "stalled" &&
        s.stop_reason != "time limit")
      throw InputError(path, 0, "stop_reason: '" + s.stop_reason + "' is not a way a run ends");
    if (s.step < 0 || s.samples != static_cast<size_t>(s.step) + 1 || !std::isfinite(s.time_s))
      throw InputError(path, 0, "step, samples and time_s do not agree");
    const Json& hw = j.at("hardware");
    const auto alpha = read_column<double>(path, hw, "alpha", n);
    const auto beta = read_column<double>(path, hw, "beta", n);
    s.hardware.resize(n);
    for (size_t i = 0; i < n; ++i) s.hardware[i] = {alpha[i], beta[i]};
    const Json& u = j.at("units");
    const auto frozen = read_column<int>(path, u, "frozen", n);
    const auto ma = read_column<int>(path, u, "misses_alpha", n);
    const auto mb = read_column<int>(path, u, "misses_beta", n);
    const auto retry_at = read_column<long>(path, u, "retry_at", n);
    const auto backoff = read_column<long>(path, u, "backoff", n);
    const auto best = read_column<double>(path, u, "best", n);
    s.units.resize(n);
    for (size_t i = 0; i < n; ++i)
      s.units[i] = {frozen[i] != 0, {ma[i], mb[i]}, retry_at[i], backoff[i], best[i]};
    const Json& st = j.at("stepper");
    const auto ha = read_column<double>(path, st, "heading_alpha", n);
    const auto hb = read_column<double>(path, st, "heading_beta", n);
    s.stepper.heading.resize(n);
    for (size_t i = 0; i < n; ++i) s.stepper.heading[i] = {ha[i], hb[i]};
    s.stepper.escaping = read_column<uint8_t>(path, st, "escaping", n);
    s.stepper.escapes = read_column<int>(path, st, "escapes", n);
    s.stepper.stalled_steps = read_column<int>(path, st, "stalled_steps", n);
    s.stepper.best = read_column<double>(path, st, "best", n);
    s.stepper.yields = read_column<int>(path, st, "yields", n);
    s.stepper.escapes_total = json_integer<int>(st.at("escapes_total"), path + ": escapes_total");
    s.stepper.yields_total = json_integer<int>(st.at("yields_total"), path + ": yields_total");
    s.stepper.steps = integer(st, "steps");
    const Json& fs = j.at("faults");
    if (!fs.is_array() || fs.size() != faults.size())
      throw InputError(path, 0, "faults: expected " + std::to_string(faults.size()) + " entries");
    for (size_t k = 0; k < faults.size(); ++k) {
      FaultReport f;
      f.fault = faults[k];
      for (const FaultField& field : kFaultFields) {
        const Json& v = fs[k].at(field.name);
        const std::string where = path + ": faults: " + field.name;
        if (auto b = std::get_if<bool FaultReport::*>(&field.member)) f.*(*b) = v.get<bool>();
        if (auto i = std::get_if<int FaultReport::*>(&field.member))
          f.*(*i) = json_integer<int>(v, where);
        if (auto d = std::get_if<double FaultReport::*>(&field.member)) {
          f.*(*d) = v.get<double>();
          if (!std::isfinite(f.*(*d))) throw InputError(path, 0, where + ": not finite");
        }
      }
      s.faults.push_back(f);
    }
    for (const Json& e : j.at("events")) {
      if (!e.is_array() || e.size() != 8) throw InputError(path, 0, "events: expected 8 values");
      const std::string where = path + ": events";
      ContactEvent ev;  // the closed loop's: on the envelope, so no links
      ev.t_s = e[0].get<double>();
      ev.id_a = json_integer<int>(e[1], where);
      ev.id_b = json_integer<int>(e[2], where);
      ev.layer = json_integer<int>(e[3], where);
      ev.distance_mm = e[4].get<double>();
      ev.x_mm = e[5].get<double>(), ev.y_mm = e[6].get<double>(), ev.z_mm = e[7].get<double>();
      s.events.push_back(ev);
    }
  } catch (const Json::exception& e) {
    throw InputError(path, 0, std::string("malformed checkpoint: ") + e.what());
  }
  return s;
}

Journal::Journal(std::string path, size_t positioners) : path_(std::move(path)), n_(positioners) {}

Journal::~Journal() {
  if (file_) std::fclose(file_);
}

void Journal::start() {
  file_ = std::fopen(path_.c_str(), "wb");
  if (!file_)
    throw InputError(path_, 0, std::string("cannot write the journal: ") + strerror(errno));
  const uint64_t n = n_;
  std::fwrite(kMagic, 1, sizeof kMagic, file_);
  std::fwrite(&n, sizeof n, 1, file_);
  std::fflush(file_);
}

Trajectory Journal::resume(size_t samples) {
  // Through the gate's checks first: a FIFO would block the read below, and a journal longer
  // than its header and one sample more than the checkpoint counts is not this run's.
  const size_t record_bytes = (1 + 2 * n_) * sizeof(double);
  check_input_file(path_, sizeof kMagic + sizeof(uint64_t) + (samples + 1) * record_bytes);
  file_ = std::fopen(path_.c_str(), "r+b");
  if (!file_)
    throw InputError(path_, 0, std::string("cannot open the journal: ") + strerror(errno));
  char magic[8];
  uint64_t n = 0;
  if (std::fread(magic, 1, sizeof magic, file_) != sizeof magic ||
      std::memcmp(magic, kMagic, sizeof magic) != 0 || std::fread(&n, sizeof n, 1, file_) != 1 ||
      n != n_)
    throw InputError(path_, 0, "not the journal of this run (header)");
  Trajectory tr;
  tr.positioners = n_;
  std::vector<double> record(1 + 2 * n_);
  for (size_t k = 0; k < samples; ++k) {
    if (std::fread(record.data(), sizeof(double), record.size(), file_) != record.size())
      throw InputError(path_, 0,
                       "the journal holds " + std::to_string(k) + " samples, the checkpoint " +
                           std::to_string(samples));
    for (double v : record)
      if (!std::isfinite(v)) throw InputError(path_, 0, "a sample is not finite");
    tr.times.push_back(record[0]);
    tr.alpha.insert(tr.alpha.end(), record.begin() + 1, record.begin() + 1 + static_cast<long>(n_));
    tr.beta.insert(tr.beta.end(), record.begin() + 1 + static_cast<long>(n_), record.end());
  }
  // A sample written after the last checkpoint belongs to a step the resumed run does again.
  const long end = std::ftell(file_);
  if (end < 0 || ::ftruncate(::fileno(file_), end) != 0)
    throw InputError(path_, 0, std::string("cannot truncate the journal: ") + strerror(errno));
  std::fseek(file_, end, SEEK_SET);
  return tr;
}

void Journal::append(const Trajectory& tr, size_t k) {
  FIBERTWIN_DEMAND(file_ != nullptr && tr.positioners == n_, "journal: not open");
  std::fwrite(&tr.times[k], sizeof(double), 1, file_);
  std::fwrite(&tr.alpha[k * n_], sizeof(double), n_, file_);
  std::fwrite(&tr.beta[k * n_], sizeof(double), n_, file_);
  // On disk before the checkpoint that counts this sample is renamed into place.
  if (std::fflush(file_) != 0 || ::fdatasync(::fileno(file_)) != 0)
    throw InputError(path_, 0, std::string("cannot write the journal: ") + strerror(errno));
}

void Journal::remove() {
  if (file_) std::fclose(file_);
  file_ = nullptr;
  std::remove(path_.c_str());
}

}  // namespace fibertwin
