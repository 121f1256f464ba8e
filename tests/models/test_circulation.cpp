// The reduced models of models/Circulation.h against exact solutions (docs/models.md):
//  - windkessel3 driven by a constant outflow Q0 from P_Wk(0) = P0: P_Wk(t) = Q0 R_p + (P0 − Q0 R_p)
//    e^{−t/(R_p C)}; by Q0 sin ωt: the response P = P_Wk + R_c Q whose periodic part is Im(Z Q0 e^{iωt})
//    with the input impedance Z(ω) = R_c + R_p/(1 + iωR_pC). The trapezoidal rule's error at t = T is
//    fitted over four Δt: order 2.
//  - the pre-pressurization ramp, the ventricle's pulse (start, period), the checkpointed state, and the
//    refused parameters.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>

#include "amr/Error.h"
#include "models/BoundaryModels.h"
#include "models/Circulation.h"

using namespace valveflow;
using namespace valveflow::models;

namespace {

// The paper's aortic Windkessel (cgs): R_c = 44, R_p = 1053 dyn s/cm^5, C = 1.3126e-3 cm^5/dyn.
Windkessel3::Parameters aortic() {
  Windkessel3::Parameters p;
  p.Rc = 44.0;
  p.Rp = 1053.0;
  p.C = 1.3126e-3;
  p.P0 = 85 * 1333.224;
  return p;
}

// Runs the model to time T with n steps fed Q(t^{n+1}) from Q(0) = q(0) (the state's last flux);
// returns the capacitor pressure and p at T.
template <class Q>
std::pair<double, double> run(const Windkessel3::Parameters& par, Q q, double T, int n) {
  Windkessel3 w(par);
  w.set_state({par.P0, q(0.0), par.P0});
  const double dt = T / n;
  for (int k = 1; k <= n; ++k) w.advance(k * dt, dt, q(k * dt));
  return {w.capacitor_pressure(), w.value(T)};
}

double fitted_order(const std::vector<double>& e) {  // Δt halved each time
  return std::log2(e[e.size() - 2] / e.back());
}

}  // namespace

TEST(Windkessel3, TheStepResponseIsExactToSecondOrder) {
  const auto par = aortic();
  const double Q0 = 400.0, T = 0.8, tau = par.Rp * par.C;
  const double exact = Q0 * par.Rp + (par.P0 - Q0 * par.Rp) * std::exp(-T / tau);
  std::vector<double> err;
  for (int n : {10, 20, 40, 80}) {
    const auto [pwk, p] = run(
        par, [&](double) { return Q0; }, T, n);
    err.push_back(std::abs(pwk - exact));
    EXPECT_NEAR(p, pwk + par.Rc * Q0, 1e-9 * p);
  }
  const double order = fitted_order(err);
  std::printf("step response: errors %.3e %.3e %.3e %.3e dyn/cm^2, order %.3f\n", err[0], err[1], err[2],
              err[3], order);
  EXPECT_NEAR(order, 2.0, 0.1);
  EXPECT_LT(err.back() / exact, 5e-6);
}

TEST(Windkessel3, TheSineResponseHasTheInputImpedanceAndConvergesAtSecondOrder) {
  const auto par = aortic();
  const double Q0 = 300.0, w = 2 * M_PI / 0.8, tau = par.Rp * par.C;
  const std::complex<double> Zc = par.Rc + par.Rp / std::complex<double>(1.0, w * tau);
  // P_Wk = Im(Q0 R_p e^{iωt}/(1 + iωτ)) + (P0 − that at 0) e^{−t/τ}.
  const auto pwk_exact = [&](double t) {
    const std::complex<double> a = Q0 * par.Rp / std::complex<double>(1.0, w * tau);
    const double periodic = std::imag(a * std::exp(std::complex<double>(0, w * t)));
    return periodic + (par.P0 - std::imag(a)) * std::exp(-t / tau);
  };
  const double T = 12 * tau;  // e^{−12}: the transient is gone to 6e-6 of P0
  std::vector<double> err;
  for (int n : {1000, 2000, 4000, 8000}) {
    const auto [pwk, p] = run(
        par, [&](double t) { return Q0 * std::sin(w * t); }, T, n);
    err.push_back(std::abs(pwk - pwk_exact(T)));
  }
  const double order = fitted_order(err);
  std::printf("sine response: errors %.3e %.3e %.3e %.3e dyn/cm^2, order %.3f\n", err[0], err[1], err[2],
              err[3], order);
  EXPECT_NEAR(order, 2.0, 0.1);
  // The periodic part of p over the last period: its amplitude |Z| Q0 and its phase arg Z.
  // 21 periods of 1000 steps: the sums over the last period's samples are exact for sin·cos.
  Windkessel3 m(par);
  const int n = 21000;
  const double dt = 0.8 / 1000;
  double sin_part = 0, cos_part = 0;
  int samples = 0;
  for (int k = 1; k <= n; ++k) {
    const double t = k * dt;
    m.advance(t, dt, Q0 * std::sin(w * t));
    if (k > n - 1000) {  // one whole period: p = |Z|Q0 sin(ωt + arg Z) + mean 0
      sin_part += m.value(t) * std::sin(w * t);
      cos_part += m.value(t) * std::cos(w * t);
      ++samples;
    }
  }
  const std::complex<double> measured(2 * sin_part / samples, 2 * cos_part / samples);  // |Z|Q0 e^{i arg Z}
  EXPECT_NEAR(std::abs(measured) / (std::abs(Zc) * Q0), 1.0, 1e-3);
  EXPECT_NEAR(std::arg(measured), std::arg(Zc), 1e-3);
}

TEST(Windkessel3, ThePressurizationRampHoldsTheCapacitorThenTheWindkesselTakesOver) {
  auto par = aortic();
  par.ramp_start = 0.0;
  par.ramp_end = 0.05;
  Windkessel3 w(par);
  EXPECT_DOUBLE_EQ(w.value(0.0), 0.0);
  EXPECT_DOUBLE_EQ(w.value(0.025), 0.5 * par.P0);
  for (int k = 1; k <= 5; ++k) w.advance(0.01 * k, 0.01, 100.0);  // flux during the ramp is not integrated
  EXPECT_DOUBLE_EQ(w.capacitor_pressure(), par.P0);
  EXPECT_NEAR(w.value(0.05), par.P0, 1e-9 * par.P0);
  w.advance(0.06, 0.01, 0.0);
  // The first Windkessel step takes the ramp's last flux, 100, as its Q^n.
  const double a = par.C / 0.01, b = 0.5 / par.Rp;
  EXPECT_DOUBLE_EQ(w.capacitor_pressure(), ((a - b) * par.P0 + 0.5 * 100.0) / (a + b));
  Windkessel3 again(par);
  again.set_state(w.state());
  EXPECT_EQ(again.value(0.07), w.value(0.07));
  again.advance(0.07, 0.01, 5.0);
  w.advance(0.07, 0.01, 5.0);
  EXPECT_EQ(again.value(0.08), w.value(0.08));
  EXPECT_THROW(again.set_state({1.0}), InputError);
  ASSERT_EQ(w.records().size(), 1u);
  EXPECT_EQ(w.records()[0].first, "P_Wk");
}

TEST(Ventricle, ThePulseRisesHoldsFallsAndRepeatsFromItsStart) {
  PressureSource v({120.0, 0.1, 0.2, 0.1, 0.8, 0.05});
  EXPECT_DOUBLE_EQ(v.value(0.0), 0.0);   // before start
  EXPECT_DOUBLE_EQ(v.value(0.1), 60.0);  // half way up
  EXPECT_DOUBLE_EQ(v.value(0.3), 120.0);
  EXPECT_DOUBLE_EQ(v.value(0.4), 60.0);  // half way down
  EXPECT_DOUBLE_EQ(v.value(0.6), 0.0);
  EXPECT_NEAR(v.value(0.9), 60.0, 1e-9);  // the next beat
  PressureSource once({120.0, 0.1, 0.0, 0.1, 0.0, 0.0});
  EXPECT_DOUBLE_EQ(once.value(0.1), 120.0);
  EXPECT_DOUBLE_EQ(once.value(0.9), 0.0);
  v.advance(0.01, 0.01, -50.0);  // 50 cm^3/s into the domain for 0.01 s
  v.advance(0.02, 0.01, -50.0);
  EXPECT_DOUBLE_EQ(v.ejected_volume(), 1.0);
  PressureSource w({120.0, 0.1, 0.2, 0.1, 0.8, 0.05});
  w.set_state(v.state());
  EXPECT_DOUBLE_EQ(w.records()[0].second, 1.0);
}

TEST(CirculationModels, AreRegisteredAndRefuseNonPositiveParameters) {
  BoundaryModelInfo wk, lv;
  ASSERT_TRUE(find_boundary_model("windkessel3", wk));
  ASSERT_TRUE(find_boundary_model("ventricle", lv));
  ASSERT_EQ(wk.parameters.size(), 6u);
  ASSERT_EQ(lv.parameters.size(), 6u);
  EXPECT_EQ(wk.check({44, 1053, 1.3e-3, 1e5, 0, 0.05}), "");
  EXPECT_NE(wk.check({44, 0, 1.3e-3, 1e5, 0, 0.05}).find("R_p"), std::string::npos);
  EXPECT_NE(wk.check({44, 1053, -1, 1e5, 0, 0.05}).find("compliance"), std::string::npos);
  EXPECT_NE(wk.check({-1, 1053, 1e-3, 1e5, 0, 0.05}).find("R_c"), std::string::npos);
  EXPECT_NE(wk.check({44, 1053, 1e-3, 1e5, 0.1, 0.05}).find("ramp"), std::string::npos);
  EXPECT_EQ(lv.check({1.6e5, 0.1, 0.2, 0.1, 0.8, 0}), "");
  EXPECT_NE(lv.check({1.6e5, 0.0, 0.2, 0.1, 0.8, 0}).find("t_rise"), std::string::npos);
  EXPECT_NE(lv.check({1.6e5, 0.1, 0.2, 0.1, 0.3, 0}).find("period"), std::string::npos);
  EXPECT_NE(lv.check({1.6e5, NAN, 0.2, 0.1, 0.8, 0}).find("finite"), std::string::npos);
  auto m = wk.make({44, 1053, 1.3e-3, 1e5, 0, 0});
  EXPECT_DOUBLE_EQ(m->value(0.0), 1e5);
}
