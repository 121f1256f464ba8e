// VelocityBoundary: the scalar conditions it derives per face region, its input checks, and the
// integrator's refusal of a time step past the advective CFL limit before any NaN is written.
#include <gtest/gtest.h>

#include <cmath>

#include "amr/Error.h"
#include "hypre_env.h"
#include "one_level_ins.h"

using namespace valveflow;
using namespace valveflow::amr;
using namespace valveflow::fluid;

namespace {
Geometry<2> box16() { return Geometry<2>(Box<2>({0, 0}, {15, 15}), {0, 0}, {1, 1}, {false, false}); }

BoundaryRegion<2> disc_inflow(double cy, double r, double speed) {
  BoundaryRegion<2> in;
  in.kind = BoundaryKind::velocity;
  in.shape.kind = RegionShape<2>::Kind::disc;
  in.shape.center = {0, cy};
  in.shape.radius = r;
  in.speed = speed;
  in.parabolic = true;
  in.key = "boundary.inlet";
  return in;
}
}  // namespace

TEST(VelocityBoundary, DerivesDirichletVelocityAndNeumannPhiOnInflowDiscAndDirichletPhiOnTraction) {
  VelocityBoundary<2> bc(box16());
  bc.add(0, 0, disc_inflow(0.5, 0.25, 2.0));
  BoundaryRegion<2> out;
  out.kind = BoundaryKind::traction;
  out.pressure = 3.0;
  out.key = "boundary.outlet";
  bc.add(0, 1, out);
  EXPECT_NO_THROW(bc.validate());
  // Parabolic inflow into the domain: 2 (1 − (r/R)²) at the face, zero tangential velocity.
  const FaceBc u_in = bc.velocity_bc(0)(0, 0, {0, 0.6}, 0.0);
  EXPECT_EQ(u_in.type, BcType::dirichlet);
  EXPECT_DOUBLE_EQ(u_in.value, 2.0 * (1 - 0.01 / 0.0625));
  EXPECT_DOUBLE_EQ(bc.velocity_bc(0)(0, 0, {0, 0.9}, 0.0).value, 0.0);  // the wall outside the disc
  EXPECT_DOUBLE_EQ(bc.velocity_bc(1)(0, 0, {0, 0.6}, 0.0).value, 0.0);
  // Traction side: normal component Neumann, tangential Dirichlet 0; φ Dirichlet there, Neumann elsewhere.
  EXPECT_EQ(bc.velocity_bc(0)(0, 1, {1, 0.5}, 0.0).type, BcType::neumann);
  EXPECT_EQ(bc.velocity_bc(1)(0, 1, {1, 0.5}, 0.0).type, BcType::dirichlet);
  const auto phi =
      bc.pressure_like_bc([&](int a, int s, const auto& x, double t) { return bc.pressure(a, s, x, t); });
  EXPECT_EQ(phi(0, 1, {1, 0.5}, 0.0).type, BcType::dirichlet);
  EXPECT_DOUBLE_EQ(phi(0, 1, {1, 0.5}, 0.0).value, 3.0);
  EXPECT_EQ(phi(0, 0, {0, 0.5}, 0.0).type, BcType::neumann);
  EXPECT_EQ(phi(1, 0, {0.5, 0}, 0.0).type, BcType::neumann);
}

TEST(VelocityBoundary, RejectsARegionOutsideItsSideAndANetFluxThroughAClosedBox) {
  VelocityBoundary<2> bad(box16());
  bad.add(0, 0, disc_inflow(0.9, 0.25, 1.0));  // reaches y = 1.15 > 1
  try {
    bad.validate();
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("boundary.inlet"), std::string::npos) << e.what();
  }
  VelocityBoundary<2> closed(box16());
  closed.add(0, 0, disc_inflow(0.5, 0.25, 1.0));  // inflow with nowhere to go
  EXPECT_THROW(closed.validate(), InputError);
  // Balanced by an equal outflow disc on the far side: accepted.
  BoundaryRegion<2> out = disc_inflow(0.5, 0.25, 1.0);
  out.shape.center = {1, 0.5};
  out.speed = -1.0;  // speed is along the inward normal: negative is outflow
  out.key = "boundary.outlet";
  closed.add(0, 1, out);
  EXPECT_NO_THROW(closed.validate());
}

TEST(OneLevelStability, ReportsADtPastTheCflLimitBeforeAnyNaN) {
  Level<2> L;
  L.geom = box16();
  L.layout = Layout<2>(BoxList<2>{L.geom.domain});
  L.owners.assign(1, 0);
  VelocityBoundary<2> lid(L.geom);
  BoundaryRegion<2> top;
  top.velocity = [](const std::array<double, 2>&, int c, double) { return c == 0 ? 1.0 : 0.0; };
  top.key = "lid";
  lid.add(1, 1, top);
  valveflow::fluid::testing::OneLevelINS<2> ins(L, FluidProperties{1.0, 0.01}, INSOptions{}, lid);
  ins.initialize([](const std::array<double, 2>& x, int c) { return c == 0 ? x[1] : 0.0; });
  EXPECT_NO_THROW(ins.step(0.0, 0.01));
  try {
    ins.step(0.01, 1.0);  // Courant number ~16
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("time.dt"), std::string::npos) << e.what();
  }
  for (int c = 0; c < 2; ++c) EXPECT_TRUE(std::isfinite(ins.velocity().max_abs(c)));
  EXPECT_THROW((valveflow::fluid::testing::OneLevelINS<2>(L, FluidProperties{0.0, 0.01}, INSOptions{}, lid)),
               InputError);
  EXPECT_THROW((valveflow::fluid::testing::OneLevelINS<2>(L, FluidProperties{1.0, -1.0}, INSOptions{}, lid)),
               InputError);
}
