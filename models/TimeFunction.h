// TimeFunction: a scalar function of time f(t), the one primitive behind every time-dependent datum of
// a scene — a boundary pressure or inflow, a flow rate, a reduced model's drive, a target's motion —
// instead of one waveform mechanism per key (docs/scenes.md, "Time functions"). Its kinds:
//   constant   f = c
//   ramps      piecewise linear through points (t_k, v_k), t_k increasing, the end values held
//              outside them (a table read from a CSV file is this kind)
//   sine       mean + amplitude·sin(2π t/period + phase)
//   formula    any callable of t (a scene's muParser formula, drivers/Expression.h)
// and two modifiers, applied to the argument: shifted(t₀) gives f(t − t₀), periodic(T) gives f of
// t − t₀ wrapped into [0, T) (so periodic(T).shifted(t₀) repeats what f does on [0, T) every T from t₀).
// Evaluation of the last time asked is cached: a boundary datum asked for every boundary face at one
// time costs one evaluation (the cache is per object and not thread-safe, like the formulas).
#pragma once

#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace valveflow::models {

class TimeFunction {
 public:
  TimeFunction() = default;  // the constant 0

  static TimeFunction constant(double c);
  // Piecewise linear through (t[k], v[k]); InputError (naming `what`) when the sizes differ, there
  // are no points, a value is not finite or t does not increase strictly.
  static TimeFunction ramps(std::vector<double> t, std::vector<double> v, const std::string& what = "ramps");
  static TimeFunction sine(double mean, double amplitude, double period, double phase = 0.0);
  static TimeFunction formula(std::function<double(double)> f, std::string text = "formula");
  // A CSV file of rows "t,value" (or "t value"; an optional header line, `#` comments and blank lines
  // skipped), as ramps. InputError naming the file and the line for anything else, and naming `what`
  // (the key that gave the file) when the file cannot be read.
  static TimeFunction table(const std::filesystem::path& file, const std::string& what = "table");

  // f(t − t0).
  TimeFunction shifted(double t0) const;
  // f(mod(t − t0, T)) with t0 the current shift: InputError unless T > 0.
  TimeFunction periodic(double T) const;

  double operator()(double t) const;

  // What it is, for logs: "constant 3", "ramps of 4 points", "sine", the formula's text, with
  // ", shifted by 0.05 s, every 0.8 s" as it applies.
  std::string describe() const;
  // The points of a ramps function (empty for the other kinds).
  const std::vector<double>& ramp_times() const { return rt_; }
  const std::vector<double>& ramp_values() const { return rv_; }

 private:
  enum class Kind { constant, ramps, sine, formula };
  double base(double s) const;
  Kind kind_ = Kind::constant;
  double c_ = 0, amp_ = 0, period_sine_ = 1, phase_ = 0;
  std::vector<double> rt_, rv_;
  std::shared_ptr<std::function<double(double)>> f_;
  std::string text_;
  double shift_ = 0, period_ = 0;  // period 0: not periodic
  mutable double last_t_ = 0, last_v_ = 0;
  mutable bool cached_ = false;
};

// Linear interpolation in the increasing points (t[k], v[k]) at s, the end values held outside.
double interpolate_linear(const std::vector<double>& t, const std::vector<double>& v, double s);

// a − b·floor(a/b), in [0, b) for b > 0.
double wrap(double a, double b);

}  // namespace valveflow::models
