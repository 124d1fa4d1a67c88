#pragma once
/// One progress line for every long command (generate, batch, physics, arm reach): items done of
/// the total, the percentage, the rate and the time left, redrawn in place (carriage return) at
/// most every 200 ms and ended with a newline when the work is done. Only for a terminal: a
/// command in a script passes `enabled = false` (--quiet, --json, stderr not a tty) and the line
/// prints nothing.

#include <chrono>
#include <cstddef>
#include <cstdio>
#include <string>

namespace graspmap {

class ProgressLine {
 public:
  using Clock = std::chrono::steady_clock;
  /// `unit`: what is counted ("voxels", "poses", "cells"); `label`: printed first (may be empty).
  /// The rate is measured from `start` (by default now).
  ProgressLine(std::string unit, std::string label, bool enabled, std::FILE* out = stderr,
               Clock::time_point start = Clock::now());
  /// Reports `done` of `total` (drawn when 200 ms have passed since the last line, or when done).
  void operator()(std::size_t done, std::size_t total);
  /// Ends a line that was drawn but never reached its total (an interrupted or re-estimated run).
  void finish();
  /// The line for `done` of `total` after `seconds` (no carriage return): what operator() draws.
  [[nodiscard]] std::string text(std::size_t done, std::size_t total, double seconds) const;
  /// Measures the rate from `start` on (a command whose set-up comes first restarts the line
  /// when the counted work begins).
  void restart(Clock::time_point start = Clock::now()) { start_ = start; }
  [[nodiscard]] bool enabled() const { return enabled_; }

 private:
  std::string unit_, label_;
  bool enabled_ = false;
  std::FILE* out_ = nullptr;
  Clock::time_point start_, last_{};
  bool drawn_ = false, finished_ = false;
};

}  // namespace graspmap
