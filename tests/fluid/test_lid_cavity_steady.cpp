// The lid-driven cavity at Re 400 on 32² cells with xsPPM7 at CFL 0.8 reaches a steady state: a limited
// scheme whose edge values jump across a limiter switch has no fixed point there and settled into a
// bounded oscillation instead (max|Δu|/Δt stuck at 0.013–0.05 with period 4; docs/verification.md
// § Lid-driven cavity). PPM and the centred scheme were steady on the same run all along.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "hypre_env.h"
#include "one_level_ins.h"

using namespace valveflow;
using namespace valveflow::amr;
using namespace valveflow::fluid;

namespace {
// Steps until max|u^{n+1} − u^n|/Δt < tol (or max_steps), and the last such change.
struct Settling {
  int steps = 0;
  double change = 0;
};

Settling settle(AdvectionScheme scheme, double Re, int n, double cfl, double tol, int max_steps) {
  Level<2> L;
  L.geom = Geometry<2>(Box<2>({0, 0}, {n - 1, n - 1}), {0, 0}, {1, 1}, {false, false});
  L.layout = Layout<2>(BoxList<2>{L.geom.domain});
  L.owners.assign(1, 0);
  VelocityBoundary<2> bc(L.geom);  // walls, except the lid y = 1 moving in x at speed 1
  BoundaryRegion<2> lid;
  lid.velocity = [](const std::array<double, 2>&, int c, double) { return c == 0 ? 1.0 : 0.0; };
  lid.key = "lid";
  bc.add(1, 1, lid);
  INSOptions opts;
  opts.scheme = scheme;
  opts.solver.rel_tol = 1e-10;
  valveflow::fluid::testing::OneLevelINS<2> ins(L, FluidProperties{1.0, 1.0 / Re}, opts, bc);
  ins.initialize([](const auto&, int) { return 0.0; });
  const double dt = cfl / n;  // lid speed 1, h = 1/n
  LevelData<2> prev(L.layout, L.owners, 2, 0, L.comm);
  Settling s;
  for (s.steps = 1; s.steps <= max_steps; ++s.steps) {
    prev.copy_from(ins.velocity(), 0, 0, 2);
    ins.step((s.steps - 1) * dt, dt);
    s.change = 0;
    for_each_cell(L.geom.domain, [&](const IntVect<2>& i) {
      for (int c = 0; c < 2; ++c)
        s.change = std::max(s.change, std::abs(ins.velocity().patch(0)(i, c) - prev.patch(0)(i, c)) / dt);
    });
    if (s.change < tol) break;
  }
  return s;
}
}  // namespace

TEST(LidCavity, XsPpm7ReachesSteadyStateAtRe400On32SquaredAtCfl08) {
  const Settling s = settle(AdvectionScheme::godunov_xsppm7, 400.0, 32, 0.8, 1e-6, 3000);
  std::printf("xsPPM7 lid cavity Re 400, 32^2, CFL 0.8: max|du|/dt = %.3e after %d steps\n", s.change,
              s.steps);
  EXPECT_LT(s.change, 1e-6);
  EXPECT_LE(s.steps, 3000);
}
