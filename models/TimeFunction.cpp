#include "models/TimeFunction.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include "amr/Error.h"

namespace valveflow::models {

double interpolate_linear(const std::vector<double>& t, const std::vector<double>& v, double s) {
  if (std::isnan(s)) return s;
  if (s <= t.front()) return v.front();
  if (s >= t.back()) return v.back();
  const auto k = static_cast<std::size_t>(std::upper_bound(t.begin(), t.end(), s) - t.begin());
  const double a = (s - t[k - 1]) / (t[k] - t[k - 1]);
  return (1 - a) * v[k - 1] + a * v[k];
}

double wrap(double a, double b) {
  const double r = a - b * std::floor(a / b);
  return r >= b ? 0.0 : r;  // a/b just below an integer can round r up to b
}

TimeFunction TimeFunction::constant(double c) {
  TimeFunction f;
  f.kind_ = Kind::constant;
  f.c_ = c;
  return f;
}

TimeFunction TimeFunction::ramps(std::vector<double> t, std::vector<double> v, const std::string& what) {
  if (t.size() != v.size())
    throw InputError(fmt::format("{}: {} times but {} values", what, t.size(), v.size()));
  if (t.empty()) throw InputError(what + ": no points");
  for (std::size_t k = 0; k < t.size(); ++k) {
    if (!std::isfinite(t[k]) || !std::isfinite(v[k]))
      throw InputError(fmt::format("{}: point {} ({}, {}) is not finite", what, k, t[k], v[k]));
    if (k > 0 && !(t[k] > t[k - 1]))
      throw InputError(fmt::format("{}: the times must increase; point {} has t = {} after t = {}", what, k,
                                   t[k], t[k - 1]));
  }
  TimeFunction f;
  f.kind_ = Kind::ramps;
  f.rt_ = std::move(t);
  f.rv_ = std::move(v);
  return f;
}

TimeFunction TimeFunction::sine(double mean, double amplitude, double period, double phase) {
  if (!(period > 0)) throw InputError(fmt::format("sine: the period {} must be positive", period));
  TimeFunction f;
  f.kind_ = Kind::sine;
  f.c_ = mean;
  f.amp_ = amplitude;
  f.period_sine_ = period;
  f.phase_ = phase;
  return f;
}

TimeFunction TimeFunction::formula(std::function<double(double)> g, std::string text) {
  TimeFunction f;
  f.kind_ = Kind::formula;
  f.f_ = std::make_shared<std::function<double(double)>>(std::move(g));
  f.text_ = std::move(text);
  return f;
}

TimeFunction TimeFunction::table(const std::filesystem::path& file, const std::string& what) {
  std::ifstream in(file);
  if (!in || std::filesystem::is_directory(file))
    throw InputError(
        fmt::format("{}: cannot read the table '{}' (a CSV file of t,value rows)", what, file.string()));
  std::vector<double> t, v;
  std::string line;
  int n = 0;
  while (std::getline(in, line)) {
    ++n;
    const auto first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#') continue;
    std::replace(line.begin(), line.end(), ',', ' ');
    std::istringstream ss(line);
    double a = 0, b = 0;
    std::string rest;
    if (!(ss >> a >> b) || (ss >> rest)) {
      if (t.empty() && n == 1) continue;  // a header
      throw InputError(fmt::format("{}: line {} of '{}' must be two numbers t,value, got '{}'", what, n,
                                   file.string(), line));
    }
    if (!t.empty() && !(a > t.back()))
      throw InputError(fmt::format("{}: line {} of '{}': t = {} must exceed the previous t = {}", what, n,
                                   file.string(), a, t.back()));
    if (!std::isfinite(a) || !std::isfinite(b))
      throw InputError(fmt::format("{}: line {} of '{}' is not finite", what, n, file.string()));
    t.push_back(a);
    v.push_back(b);
  }
  if (t.empty())
    throw InputError(fmt::format("{}: the table '{}' holds no t,value rows", what, file.string()));
  TimeFunction f = ramps(std::move(t), std::move(v), what);
  f.text_ = "table " + file.filename().string();
  return f;
}

TimeFunction TimeFunction::shifted(double t0) const {
  TimeFunction f = *this;
  f.shift_ += t0;
  f.cached_ = false;
  return f;
}

TimeFunction TimeFunction::periodic(double T) const {
  if (!(T > 0)) throw InputError(fmt::format("a periodic time function needs a period above 0, got {}", T));
  TimeFunction f = *this;
  f.period_ = T;
  f.cached_ = false;
  return f;
}

double TimeFunction::base(double s) const {
  switch (kind_) {
    case Kind::constant:
      return c_;
    case Kind::ramps:
      return interpolate_linear(rt_, rv_, s);
    case Kind::sine:
      return c_ + amp_ * std::sin(2 * M_PI * s / period_sine_ + phase_);
    case Kind::formula:
      return (*f_)(s);
  }
  return 0.0;
}

double TimeFunction::operator()(double t) const {
  if (kind_ == Kind::constant) return c_;
  if (cached_ && t == last_t_) return last_v_;
  double s = t - shift_;
  if (period_ > 0) s = wrap(s, period_);
  last_v_ = base(s);
  last_t_ = t;
  cached_ = true;
  return last_v_;
}

std::string TimeFunction::describe() const {
  std::string d;
  switch (kind_) {
    case Kind::constant:
      d = fmt::format("constant {}", c_);
      break;
    case Kind::ramps:
      d = text_.empty() ? fmt::format("ramps of {} points", rt_.size()) : text_;
      break;
    case Kind::sine:
      d = fmt::format("sine {} + {}·sin(2πt/{} + {})", c_, amp_, period_sine_, phase_);
      break;
    case Kind::formula:
      d = text_;
      break;
  }
  if (shift_ != 0) d += fmt::format(", shifted by {} s", shift_);
  if (period_ > 0) d += fmt::format(", every {} s", period_);
  return d;
}

}  // namespace valveflow::models
