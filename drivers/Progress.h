// Progress: the progress line of a run on stderr (rank 0 only), at most once per interval of wall
// time: simulated time / end time, steps, dt, wall time and the estimated time left, extrapolated
// from the fraction done (of simulated time, or of time.max_steps when that comes first) at the pace
// of the last few lines (a run whose steps grow dearer, as a refined wake grows, is not judged by its
// cheap start), or of the whole run before there are any.
#pragma once

#include <array>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <string>

namespace valveflow::driver {

class Progress {
 public:
  Progress() = default;
  // interval_s <= 0 or enabled = false: silent.
  // The fraction done is (t − t_start)/(t_end − t_start) (or step/max_steps when that is larger).
  Progress(double interval_s, double t_start, double t_end, std::int64_t max_steps, bool enabled,
           std::FILE* out = stderr);

  // Called after every step; prints when the interval has passed since the last line.
  void update(double t, std::int64_t step, double dt);
  // Prints a last line regardless of the interval (when enabled).
  void finish(double t, std::int64_t step, double dt);

  // The line update() would print, for a run that has taken wall_s seconds so far.
  std::string line(double t, std::int64_t step, double dt, double wall_s) const;
  // Records that the run was at (t, step) after wall_s seconds: the pace of the estimate (print does it).
  void note(double t, std::int64_t step, double wall_s);
  std::int64_t lines_printed() const { return printed_; }

 private:
  using Clock = std::chrono::steady_clock;
  double seconds_since_start() const;
  double fraction_done(double t, std::int64_t step) const;
  void print(double t, std::int64_t step, double dt);

  double interval_s_ = 0, t_start_ = 0, t_end_ = 0;
  std::int64_t max_steps_ = 0;
  bool enabled_ = false;
  std::FILE* out_ = stderr;
  Clock::time_point start_ = Clock::now();
  double last_print_ = 0;
  std::int64_t printed_ = 0;
  // The last kRecent (wall, fraction done) notes, oldest first once full.
  static constexpr int kRecent = 4;
  std::array<std::array<double, 2>, kRecent> recent_{};
  int recent_count_ = 0, recent_next_ = 0;
};

// "1h02m", "3m05s", "12.3s".
std::string format_duration(double s);

}  // namespace valveflow::driver
