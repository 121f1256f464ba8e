// The side flux of a hierarchy (composite_boundary_flux) on 2 ranks is the one on 1 rank to the last
// bit: per-box partial sums added in box order. A boundary model's state is made of these fluxes,
// so state_digest depends on it.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "amr/Hierarchy.h"
#include "fluid/BoundaryConditions.h"
#include "fluid/BoundaryFlux.h"
#include "fluid/CompositeOperators.h"
#include "tests/fluid/composite_setup.h"

using namespace valveflow;
using namespace valveflow::fluid;
using namespace valveflow::fluid::testing;
using amr::Box;

namespace {

double u_smooth(const std::array<double, 2>& x, int c) {
  return c == 0 ? 1.0 + 0.5 * x[1] + std::sin(1.3 * x[0]) * std::cos(2.1 * x[1])
                : 0.3 - x[0] * x[1] + std::cos(0.7 * x[0] + 1.1 * x[1]);
}

std::array<double, 4> side_fluxes(Comm comm) {
  // Level 0 in boxes of 8 (8 along each side, owners alternating between the ranks), level 1 over
  // part of the sides x = 0 and y = 0: a sum over the ranks' partials would add them in another order.
  amr::HierarchyParams<2> params;
  params.max_levels = 2;
  params.ratios = {2};
  const Box<2> dom({0, 0}, {63, 63});
  auto h = std::make_unique<amr::Hierarchy<2>>(amr::Geometry<2>(dom, {0, 0}, {1, 1}, {false, false}), params,
                                               comm);
  h->set_level(0, amr::tile(dom, 8));
  h->set_level(1, amr::tile(Box<2>({0, 0}, {47, 79}), 16));
  amr::FieldSet<2> fs(*h);
  const int u = fs.add({"u", 2, 1, amr::RefineLimiter::none, {}});
  const int div = fs.add({"div", 1, 0, amr::RefineLimiter::none, {}});
  for (int l = 0; l < h->num_levels(); ++l) {
    fs.make_level(l, h->level(l));
    fs(u, l).set(h->level(l).geom, u_smooth);
  }
  const amr::PhysicalBoundaryFill<2> fill = [](amr::CellData<2>& p, const amr::Geometry<2>& g, double t,
                                               int c0, int nc) {
    for (int k = c0; k < c0 + nc; ++k)
      fill_bc_ghosts(
          p, k, g,
          [k](int, int, const std::array<double, 2>& x, double) {
            return FaceBc{BcType::dirichlet, u_smooth(x, k)};
          },
          t);
  };
  composite_divergence<2>(*h, level_fields(fs, u), 0, level_fields(fs, div), 0, fill, 0.0);  // fills ghosts
  std::array<double, 4> q{};
  for (int a = 0; a < 2; ++a)
    for (int s = 0; s < 2; ++s) q[2 * a + s] = composite_boundary_flux<2>(*h, fs, u, a, s);
  return q;
}

}  // namespace

TEST(BoundaryFlux, TwoRanksGiveTheSideFluxesOfOneRankBitForBit) {
  ASSERT_EQ(Comm().size(), 2);
  const auto two = side_fluxes(Comm()), one = side_fluxes(Comm::self());
  for (int k = 0; k < 4; ++k) {
    EXPECT_GT(std::abs(one[k]), 1e-2);
    EXPECT_EQ(std::memcmp(&two[k], &one[k], sizeof(double)), 0)
        << "side " << k << ": " << two[k] << " vs " << one[k];
  }
}
