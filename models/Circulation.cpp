#include "models/Circulation.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "amr/Error.h"

namespace valveflow::models {

Windkessel3::Windkessel3(const Parameters& p) : par_(p), pwk_(p.P0), p_(p.P0) {}

double Windkessel3::value(double t) const {
  if (!ramping(t)) return p_;
  const double a = std::clamp((t - par_.ramp_start) / (par_.ramp_end - par_.ramp_start), 0.0, 1.0);
  return par_.P0 * a;
}

void Windkessel3::advance(double t, double dt, double Q) {
  if (ramping(t)) {  // pressurization: the capacitor waits at P_Wk(0)
    q_ = Q;
    p_ = pwk_;
    return;
  }
  const double a = par_.C / dt, b = 0.5 / par_.Rp;
  pwk_ = ((a - b) * pwk_ + 0.5 * (q_ + Q)) / (a + b);
  q_ = Q;
  p_ = pwk_ + par_.Rc * Q;
}

void Windkessel3::set_state(const std::vector<double>& s) {
  if (s.size() != 3)
    throw InputError(fmt::format("a windkessel3 model's state has 3 numbers (P_Wk, Q, P), got {}", s.size()));
  pwk_ = s[0];
  q_ = s[1];
  p_ = s[2];
}

PressureSource::PressureSource(const Parameters& p) : start_(p.start) {
  const double t1 = p.t_rise, t2 = t1 + p.t_hold, t3 = t2 + p.t_fall;
  std::vector<double> t = {0.0, t1, t2, t3}, v = {0.0, p.P_max, p.P_max, 0.0};
  if (p.t_hold == 0) {  // ramps need strictly increasing times
    t.erase(t.begin() + 2);
    v.erase(v.begin() + 2);
  }
  drive_ = TimeFunction::ramps(t, v, "ventricle").shifted(p.start);
  if (p.period > 0) drive_ = drive_.periodic(p.period);
}

PressureSource::PressureSource(TimeFunction drive, double start) : drive_(std::move(drive)), start_(start) {}

void PressureSource::advance(double /*t*/, double dt, double Q) { volume_ -= Q * dt; }

void PressureSource::set_state(const std::vector<double>& s) {
  if (s.size() != 1)
    throw InputError(
        fmt::format("a ventricle model's state has 1 number (the ejected volume), got {}", s.size()));
  volume_ = s[0];
}

std::string windkessel3_problem(const std::vector<double>& p) {
  for (std::size_t i = 0; i < p.size(); ++i)
    if (!std::isfinite(p[i])) return fmt::format("parameter {} is not finite", i + 1);
  if (p[0] < 0) return fmt::format("the proximal resistance R_c = {} must not be negative", p[0]);
  if (!(p[1] > 0)) return fmt::format("the distal resistance R_p = {} must be positive", p[1]);
  if (!(p[2] > 0)) return fmt::format("the compliance C = {} must be positive", p[2]);
  if (p[5] < p[4])
    return fmt::format("the pressurization ramp ends (ramp_end = {}) before it starts (ramp_start = {})",
                       p[5], p[4]);
  return {};
}

std::string ventricle_problem(const std::vector<double>& p) {
  for (std::size_t i = 0; i < p.size(); ++i)
    if (!std::isfinite(p[i])) return fmt::format("parameter {} is not finite", i + 1);
  if (!(p[1] > 0)) return fmt::format("the rise time t_rise = {} must be positive", p[1]);
  if (p[2] < 0) return fmt::format("the hold time t_hold = {} must not be negative", p[2]);
  if (!(p[3] > 0)) return fmt::format("the fall time t_fall = {} must be positive", p[3]);
  if (p[4] < 0) return fmt::format("the period {} must not be negative (0: once)", p[4]);
  if (p[4] > 0 && p[4] < p[1] + p[2] + p[3])
    return fmt::format("the period {} is shorter than the pulse t_rise + t_hold + t_fall = {}", p[4],
                       p[1] + p[2] + p[3]);
  return {};
}

}  // namespace valveflow::models
