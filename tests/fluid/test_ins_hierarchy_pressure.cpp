// The pressure of the one Navier–Stokes integrator at moderate viscosity, where the hybrid pressure
// update (2.56), p^{n+½} = φ̃ − (Δt/ρ)(μ/2) L φ̃, matters: dropping its viscous term leaves an
// O(νΔt k²) error in p (k the pressure's wavenumber), first order. The Taylor–Green vortex of
// taylor_green_exact.h at ν = 0.1 on two levels (ratio 2, the middle half refined) and on one.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "amr/Composite.h"
#include "hypre_env.h"
#include "ins_hierarchy_setup.h"

using namespace valveflow;
using namespace valveflow::amr;
using namespace valveflow::fluid;
using namespace valveflow::fluid::testing;

namespace {

constexpr double kNu = 0.1;
double F(double t) { return std::exp(-8 * M_PI * M_PI * kNu * t); }

struct Errors {
  Norms u, p;
};

Errors run(const Config<2>& c, int scale) {
  const double T = 0.1;
  auto h = make_hierarchy(periodic(c), scale);
  INSHierarchyIntegrator<2> ins(*h, FluidProperties{1.0, kNu}, tg_options(AdvectionScheme::centered));
  ins.initialize([](const auto& x, int comp) { return tg_u(x, comp, 0.0); });
  const int steps = static_cast<int>(std::ceil(T / (0.5 * finest_h(c, scale)) - 1e-9));
  const double dt = T / steps;
  for (int s = 0; s < steps; ++s) ins.step(s * dt, dt);
  const double tp = T - 0.5 * dt;
  const FlowErrors e = flow_errors<2>(
      *h, ins.fields(), ins.velocity_field(), ins.pressure_field(),
      [&](const std::array<double, 2>& x, int comp) { return tg_u(x, comp, 0.0) * F(T); },
      [&](const std::array<double, 2>& x) { return tg_p(x, 0.0) * F(tp) * F(tp); });
  return {e.u, e.p};
}

void expect_second_order_pressure(const Config<2>& c, const char* what) {
  const Errors a = run(c, 1), b = run(c, 2), d = run(c, 4);
  const double o1 = std::log2(a.p.L2 / b.p.L2), o2 = std::log2(b.p.L2 / d.p.L2);
  std::printf("%s: p L2 %.3e %.3e %.3e (orders %.2f %.2f), u L2 %.3e %.3e %.3e\n", what, a.p.L2, b.p.L2,
              d.p.L2, o1, o2, a.u.L2, b.u.L2, d.u.L2);
  // Measured: p L2 orders 1.99, 2.10 (2 levels) and 2.09, 2.08 (1 level); without the viscous term of
  // (2.56) 1.26, 1.24 and 1.24, 1.14.
  EXPECT_GE(o2, 1.8) << what;
  EXPECT_GE(std::log2(b.u.L2 / d.u.L2), 1.8) << what;
}

}  // namespace

TEST(INSHierarchyPressure, SecondOrderPressureAtModerateViscosityOnTwoLevels) {
  Config<2> c;
  c.n0 = 16;
  c.ratios = {2};
  c.boxes = {{Box<2>({4, 4}, {11, 11})}};
  expect_second_order_pressure(c, "2 levels");
}

TEST(INSHierarchyPressure, SecondOrderPressureAtModerateViscosityOnOneLevel) {
  Config<2> c;
  c.n0 = 16;
  expect_second_order_pressure(c, "1 level");
}
