#include "tools/fibertwin/progress.h"

#include <unistd.h>

#include <cstdio>

namespace fibertwin::cli {

ProgressLine::ProgressLine(std::string what, double total, bool enabled)
    : what_(std::move(what)),
      total_(total),
      shown_(enabled && ::isatty(STDERR_FILENO)),
      start_(std::chrono::steady_clock::now()),
      last_(start_) {}

ProgressLine::~ProgressLine() {
  if (drawn_) std::fprintf(stderr, "\n");
}

void ProgressLine::update(double done, const std::string& note, double total) {
  if (!shown_) return;
  std::lock_guard<std::mutex> lock(mutex_);
  if (total > 0) total_ = total;
  draw(done, note);
}

void ProgressLine::advance(const std::string& note) {
  if (!shown_) return;
  std::lock_guard<std::mutex> lock(mutex_);
  draw(++count_, note);
}

void ProgressLine::clear() {
  if (!shown_) return;
  std::lock_guard<std::mutex> lock(mutex_);
  if (drawn_) std::fprintf(stderr, "\r\33[K");
  std::fflush(stderr);
  drawn_ = false;
}

void ProgressLine::draw(double done, const std::string& note) {
  const auto now = std::chrono::steady_clock::now();
  const bool last = total_ > 0 && done >= total_;
  if (drawn_ && !last && now - last_ < std::chrono::milliseconds(200)) return;
  last_ = now;
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  const double rate = elapsed > 0 ? done / elapsed : 0;
  char line[256];
  if (total_ > 0) {
    const double left = rate > 0 ? (total_ - done) / rate : 0;
    std::snprintf(line, sizeof line, "  %.0f/%.0f %s (%3.0f %%), %.1f/s, %.0f s left", done, total_,
                  what_.c_str(), 100 * done / total_, rate, left);
  } else {
    std::snprintf(line, sizeof line, "  %.0f %s, %.1f/s", done, what_.c_str(), rate);
  }
  // \33[K clears what a longer earlier line left on the right.
  std::fprintf(stderr, "\r%s%s%s\33[K", line, note.empty() ? "" : "  ", note.c_str());
  std::fflush(stderr);
  drawn_ = true;
}

}  // namespace fibertwin::cli
