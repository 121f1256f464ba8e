// The reduced models of the circulation that load and drive a valve (docs/models.md):
//   Windkessel3     the three-element Windkessel at an outlet: C dP_Wk/dt = Q − P_Wk/R_p,
//                   P = P_Wk + R_c·Q, with an optional pre-pressurization ramp to P_Wk(0);
//   PressureSource  a prescribed pressure of piecewise linear ramps (a ventricle: rise, hold, fall),
//                   optionally repeated every beat, that keeps the volume it has ejected.
// Both are fluid::BoundaryModel: the integrator feeds them the outflow through their region after every
// step, lagged by one step (fluid/BoundaryModel.h), and checkpoints their state. They are registered
// as the boundary models "windkessel3" and "ventricle" (models/BoundaryModels.h).
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "fluid/BoundaryModel.h"
#include "models/TimeFunction.h"

namespace valveflow::models {

// The three-element Windkessel (docs/models.md, "Windkessel"), discretized by the trapezoidal rule,
// second order in Δt for a given Q(t) (test_circulation fits it):
//   P_Wk^{n+1} = ((C/Δt − 1/(2R_p)) P_Wk^n + (Q^n + Q^{n+1})/2) / (C/Δt + 1/(2R_p)),
//   P^{n+1}   = P_Wk^{n+1} + R_c Q^{n+1}.
// Q is the outflow (out of the domain, into the model). With ramp_end > ramp_start the pressure is
// P_Wk(0)·ramp(t) until ramp_end (0 before ramp_start), the capacitor held at P_Wk(0) — the paper's
// 0 → 85 mmHg over 0.05 s before the Windkessel takes over.
class Windkessel3 : public fluid::BoundaryModel {
 public:
  struct Parameters {
    double Rc = 0, Rp = 1, C = 1;  // dyn s/cm^5, dyn s/cm^5, cm^5/dyn
    double P0 = 0;                 // initial capacitor pressure (dyn/cm^2)
    double ramp_start = 0, ramp_end = 0;
  };
  explicit Windkessel3(const Parameters& p);

  double value(double t) const override;
  void advance(double t, double dt, double Q) override;
  std::vector<double> state() const override { return {pwk_, q_, p_}; }
  void set_state(const std::vector<double>& s) override;
  std::vector<std::pair<std::string, double>> records() const override { return {{"P_Wk", pwk_}}; }

  double capacitor_pressure() const { return pwk_; }
  const Parameters& parameters() const { return par_; }

 private:
  bool ramping(double t) const { return par_.ramp_end > par_.ramp_start && t <= par_.ramp_end; }
  Parameters par_;
  double pwk_, q_ = 0, p_;
};

// A pressure of ramps: P_max times 0 → 1 over t_rise, 1 for t_hold, 1 → 0 over t_fall, 0 until the
// period ends; from `start` on, every `period` (period 0: once). The ventricle of the paper's aortic
// run is P_max = 120 mmHg, t_rise = 0.1 s, t_hold = 0.2 s, t_fall = 0.1 s. It integrates the volume
// it has ejected into the domain (the inflow, −∫Q dt) and records it.
class PressureSource : public fluid::BoundaryModel {
 public:
  struct Parameters {
    double P_max = 0, t_rise = 0.1, t_hold = 0.2, t_fall = 0.1, period = 0, start = 0;
  };
  explicit PressureSource(const Parameters& p);
  // Any time function of t (a table, a formula): the same model with that drive.
  PressureSource(TimeFunction drive, double start);

  double value(double t) const override { return t < start_ ? 0.0 : drive_(t); }
  void advance(double t, double dt, double Q) override;
  std::vector<double> state() const override { return {volume_}; }
  void set_state(const std::vector<double>& s) override;
  std::vector<std::pair<std::string, double>> records() const override {
    return {{"ejected_volume", volume_}};
  }
  double ejected_volume() const { return volume_; }

 private:
  TimeFunction drive_;
  double start_;
  double volume_ = 0;
};

// Why these parameters are refused ("" when they are fine), in the order the registry gives them:
// windkessel3 [R_c, R_p, C, P_Wk0, ramp_start, ramp_end], ventricle [P_max, t_rise, t_hold, t_fall,
// period, start].
std::string windkessel3_problem(const std::vector<double>& p);
std::string ventricle_problem(const std::vector<double>& p);

}  // namespace valveflow::models
