// The 2D Taylor–Green vortex of docs/numerics.md §2.2 on the unit square with walls on the cell edges of
// its cells: u = (−cos πx sin πy, sin πx cos πy) F(t), p = −¼(cos 2πx + cos 2πy) F(t)², F = e^{−2π²νt},
// and the boundary that prescribes this velocity on every side; the channel of the fringe tests.
#pragma once

#include <cmath>

#include "fluid/VelocityBoundary.h"

namespace valveflow::fluid::testing {

constexpr double tg_walls_nu = 0.05;

inline double tg_walls_F(double t) { return std::exp(-2 * M_PI * M_PI * tg_walls_nu * t); }
inline double tg_walls_u(const std::array<double, 2>& x, int c, double t) {
  return c == 0 ? -std::cos(M_PI * x[0]) * std::sin(M_PI * x[1]) * tg_walls_F(t)
                : std::sin(M_PI * x[0]) * std::cos(M_PI * x[1]) * tg_walls_F(t);
}
inline double tg_walls_p(const std::array<double, 2>& x, double t) {
  return -0.25 * (std::cos(2 * M_PI * x[0]) + std::cos(2 * M_PI * x[1])) * tg_walls_F(t) * tg_walls_F(t);
}

// The exact velocity prescribed on all four sides.
inline VelocityBoundary<2> tg_walls_boundary(const amr::Geometry<2>& g) {
  VelocityBoundary<2> bc(g);
  for (int a = 0; a < 2; ++a)
    for (int s = 0; s < 2; ++s) {
      BoundaryRegion<2> r;
      r.kind = BoundaryKind::velocity;
      r.velocity = tg_walls_u;
      r.key = "taylor_green";
      bc.add(a, s, r);
    }
  return bc;
}

// The fringe tests' channel [0,2]×[0,1]: a parabolic inflow of peak 1 over the whole side x = 0, zero
// traction on x = 2, walls in y.
inline VelocityBoundary<2> fringe_channel_boundary(const amr::Geometry<2>& g) {
  VelocityBoundary<2> bc(g);
  BoundaryRegion<2> in;
  in.kind = BoundaryKind::velocity;
  in.shape.kind = RegionShape<2>::Kind::rectangle;
  in.shape.lo = {0.0, 0.0};
  in.shape.hi = {2.0, 1.0};
  in.speed = 1.0;
  in.parabolic = true;
  in.key = "inflow";
  bc.add(0, 0, in);
  BoundaryRegion<2> out;
  out.kind = BoundaryKind::traction;
  out.key = "outflow";
  bc.add(0, 1, out);
  return bc;
}

}  // namespace valveflow::fluid::testing
