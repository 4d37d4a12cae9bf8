// kiln/core/progress.h — progress callbacks that can cancel, and the reporter that draws them.
//
// Long-running library functions take a ProgressFn and call it with the stage they are in and the
// fraction of that stage done; a callback that returns false asks the work to stop (the function then
// returns ErrorCode::cancelled). ProgressReporter is the standard callback of the command line: a bar
// with an ETA when stderr is a terminal, a plain line per 10% otherwise (logs, CI), nothing with --quiet.
#pragma once

#include <unistd.h>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <mutex>
#include <ostream>
#include <string>
#include <string_view>

namespace kiln {

// fraction in [0, 1]; return false to cancel.
using ProgressFn = std::function<bool(std::string_view stage, double fraction)>;

// Forwards to fn when it is set; true ("go on") otherwise.
inline bool report(const ProgressFn& fn, std::string_view stage, double fraction) {
  return fn ? fn(stage, fraction) : true;
}

class ProgressReporter {
 public:
  enum class Style { bar, plain, quiet };
  using Clock = std::chrono::steady_clock;

  // The style a command-line tool should use on stderr.
  static Style style_for_stderr(bool quiet) {
    if (quiet) return Style::quiet;
    return ::isatty(STDERR_FILENO) ? Style::bar : Style::plain;
  }

  ProgressReporter(std::ostream& out, Style style) : out_(out), style_(style) {}
  ~ProgressReporter() { finish(); }
  ProgressReporter(const ProgressReporter&) = delete;
  ProgressReporter& operator=(const ProgressReporter&) = delete;

  // Returns !cancelled(); safe to call from several threads.
  bool update(std::string_view stage, double fraction, Clock::time_point now = Clock::now()) {
    std::lock_guard lock(mutex_);
    fraction = std::clamp(std::isfinite(fraction) ? fraction : 0.0, 0.0, 1.0);
    if (stage != stage_) {
      end_line();
      stage_ = std::string(stage);
      start_ = now;
      last_step_ = -1;
      last_draw_ = Clock::time_point{};
    }
    if (style_ == Style::plain) {
      int step = static_cast<int>(fraction * 10.0 + 1e-9);
      if (step > last_step_) {
        last_step_ = step;
        out_ << "kiln: " << stage_ << ": " << step * 10 << "%";
        if (step > 0 && step < 10) out_ << " (ETA " << format_eta(eta(fraction, now)) << ")";
        out_ << '\n' << std::flush;
      }
    } else if (style_ == Style::bar) {
      // Redraw at most ~10 times a second, always at the end.
      if (fraction >= 1.0 || now - last_draw_ > std::chrono::milliseconds(100)) {
        last_draw_ = now;
        draw(fraction, now);
      }
    }
    return !cancelled_;
  }

  ProgressFn callback() {
    return [this](std::string_view stage, double fraction) { return update(stage, fraction); };
  }

  void cancel() { cancelled_ = true; }
  bool cancelled() const { return cancelled_; }

  // Ends the current bar line, if any.
  void finish() {
    std::lock_guard lock(mutex_);
    end_line();
  }

  // Seconds left from the average rate so far; negative when unknown.
  double eta(double fraction, Clock::time_point now) const {
    double elapsed = std::chrono::duration<double>(now - start_).count();
    if (fraction <= 0.0 || elapsed <= 0.0) return -1.0;
    return elapsed * (1.0 - fraction) / fraction;
  }

  static std::string format_eta(double seconds) {
    if (seconds < 0.0) return "--:--";
    long s = std::lround(seconds);
    char buf[32];
    if (s >= 3600) {
      std::snprintf(buf, sizeof buf, "%ld:%02ld:%02ld", s / 3600, (s / 60) % 60, s % 60);
    } else {
      std::snprintf(buf, sizeof buf, "%02ld:%02ld", s / 60, s % 60);
    }
    return buf;
  }

 private:
  void draw(double fraction, Clock::time_point now) {
    constexpr int kWidth = 30;
    int filled = static_cast<int>(fraction * kWidth);
    std::string bar(filled, '#');
    bar.resize(kWidth, '.');
    char pct[16];
    std::snprintf(pct, sizeof pct, "%5.1f%%", fraction * 100.0);
    out_ << "\r" << stage_ << " [" << bar << "] " << pct << " ETA " << format_eta(eta(fraction, now)) << "\x1b[K"
         << std::flush;
    open_line_ = true;
  }

  void end_line() {
    if (open_line_) {
      out_ << '\n' << std::flush;
      open_line_ = false;
    }
  }

  std::ostream& out_;
  Style style_;
  std::mutex mutex_;
  std::string stage_;
  Clock::time_point start_{};
  Clock::time_point last_draw_{};
  int last_step_ = -1;
  bool open_line_ = false;
  std::atomic<bool> cancelled_{false};  // may be set from a signal handler
};

}  // namespace kiln
