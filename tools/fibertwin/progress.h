// The progress line of a long command: what is done of how much, the rate and the time left, on
// one line of stderr rewritten in place; only on a terminal and never under --quiet, so logs,
// pipes and tests see nothing of it. Safe to advance from several threads.
#pragma once

#include <chrono>
#include <mutex>
#include <string>

namespace fibertwin::cli {

class ProgressLine {
 public:
  /// `what` names the unit counted ("fields", "s of move"); `total` 0 when unknown. Shows
  /// itself only when `enabled` and stderr is a terminal.
  ProgressLine(std::string what, double total, bool enabled);
  ~ProgressLine();  ///< ends the line
  ProgressLine(const ProgressLine&) = delete;
  ProgressLine& operator=(const ProgressLine&) = delete;

  /// `done` of the total so far, with an optional note ("812/1051 converged"); redrawn at most
  /// five times a second. A `total` > 0 replaces the one given at construction (the renderer
  /// knows its frame count only once it starts).
  void update(double done, const std::string& note = "", double total = 0);
  /// One more done (fields of a campaign, from any thread).
  void advance(const std::string& note = "");
  /// Erases the line, before the command prints a line of its own (regress's table).
  void clear();
  bool shown() const { return shown_; }

 private:
  void draw(double done, const std::string& note);

  std::string what_;
  double total_;
  bool shown_;
  double count_ = 0;
  bool drawn_ = false;
  std::chrono::steady_clock::time_point start_, last_;
  std::mutex mutex_;
};

}  // namespace fibertwin::cli
