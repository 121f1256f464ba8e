#include "drivers/Progress.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace valveflow::driver {

std::string format_duration(double s) {
  if (!std::isfinite(s) || s < 0) return "?";
  if (s < 60) return fmt::format("{:.1f}s", s);
  const auto whole = static_cast<long long>(s);
  if (whole < 3600) return fmt::format("{}m{:02}s", whole / 60, whole % 60);
  return fmt::format("{}h{:02}m", whole / 3600, (whole % 3600) / 60);
}

Progress::Progress(double interval_s, double t_start, double t_end, std::int64_t max_steps, bool enabled,
                   std::FILE* out)
    : interval_s_(interval_s),
      t_start_(t_start),
      t_end_(t_end),
      max_steps_(max_steps),
      enabled_(enabled && interval_s > 0),
      out_(out) {}

double Progress::seconds_since_start() const {
  return std::chrono::duration<double>(Clock::now() - start_).count();
}

double Progress::fraction_done(double t, std::int64_t step) const {
  double done = t_end_ > t_start_ ? (t - t_start_) / (t_end_ - t_start_) : 0;
  if (max_steps_ > 0) done = std::max(done, static_cast<double>(step) / static_cast<double>(max_steps_));
  return std::min(done, 1.0);
}

void Progress::note(double t, std::int64_t step, double wall_s) {
  recent_[static_cast<std::size_t>(recent_next_)] = {wall_s, fraction_done(t, step)};
  recent_next_ = (recent_next_ + 1) % kRecent;
  recent_count_ = std::min(recent_count_ + 1, kRecent);
}

std::string Progress::line(double t, std::int64_t step, double dt, double wall_s) const {
  const double done = fraction_done(t, step);
  // The pace since the oldest note kept, else since the start.
  double wall0 = 0, done0 = 0;
  if (recent_count_ > 0) {
    const auto& oldest = recent_[static_cast<std::size_t>(recent_count_ < kRecent ? 0 : recent_next_)];
    if (oldest[0] < wall_s && oldest[1] < done) wall0 = oldest[0], done0 = oldest[1];
  }
  const std::string left =
      done > done0 ? format_duration((wall_s - wall0) * (1 - done) / (done - done0)) : std::string("?");
  return fmt::format("t = {:.6g} / {:.6g}  step {}  dt = {:.3e}  wall {}  left ~{}", t, t_end_, step, dt,
                     format_duration(wall_s), left);
}

void Progress::print(double t, std::int64_t step, double dt) {
  const double now = seconds_since_start();
  fmt::print(out_, "{}\n", line(t, step, dt, now));
  note(t, step, now);
  std::fflush(out_);
  last_print_ = now;
  ++printed_;
}

void Progress::update(double t, std::int64_t step, double dt) {
  if (enabled_ && seconds_since_start() - last_print_ >= interval_s_) print(t, step, dt);
}

void Progress::finish(double t, std::int64_t step, double dt) {
  if (enabled_) print(t, step, dt);
}

}  // namespace valveflow::driver
