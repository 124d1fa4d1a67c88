#include "graspmap/core/progress.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

namespace graspmap {

ProgressLine::ProgressLine(std::string unit, std::string label, bool enabled, std::FILE* out, Clock::time_point start)
    : unit_(std::move(unit)), label_(std::move(label)), enabled_(enabled && out != nullptr), out_(out), start_(start) {}

std::string ProgressLine::text(std::size_t done, std::size_t total, double seconds) const {
  const std::size_t shown = std::min(done, total);
  const double rate = seconds > 0 ? static_cast<double>(shown) / seconds : 0.0;
  const double left = rate > 0 ? static_cast<double>(total - shown) / rate : 0.0;
  const double percent = total ? 100.0 * static_cast<double>(shown) / static_cast<double>(total) : 100.0;
  // Rates below 10 per second keep two decimals (a physics check runs a few poses a second).
  const int decimals = rate < 10.0 ? 2 : 1;
  char buf[256];
  std::snprintf(buf, sizeof buf, "%s%s %zu/%zu (%.0f%%)  %.*f %s/s  ETA %.0f s", label_.c_str(), unit_.c_str(), shown,
                total, std::floor(percent), decimals, rate, unit_.c_str(), std::ceil(left));
  return buf;
}

void ProgressLine::operator()(std::size_t done, std::size_t total) {
  if (!enabled_ || finished_) return;
  const auto now = Clock::now();
  const bool complete = done >= total;
  if (!complete && now - last_ < std::chrono::milliseconds(200)) return;
  last_ = now;
  const std::string line = text(done, total, std::chrono::duration<double>(now - start_).count());
  std::fprintf(out_, "\r%s   %s", line.c_str(), complete ? "\n" : "");
  std::fflush(out_);
  drawn_ = true;
  finished_ = complete;
}

void ProgressLine::finish() {
  if (!enabled_ || !drawn_ || finished_) return;
  std::fputc('\n', out_);
  std::fflush(out_);
  finished_ = true;
}

}  // namespace graspmap
