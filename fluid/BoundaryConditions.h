// Scalar physical boundary conditions, evaluated per boundary face so that regions of one domain side
// (a disc where a vessel meets the wall, a rectangle) can carry different conditions. Periodic axes
// come from the Geometry and are never asked. Cell-centred ghosts are set at second order from the
// face-centred datum g (docs/numerics.md §9):
//   Dirichlet  φ(face) = g          ghost = 2g − φ_inside
//   Neumann    ∂φ/∂n (outward) = g  ghost = φ_inside + h g
#pragma once

#include <array>
#include <functional>
#include <type_traits>

#include "amr/CellData.h"
#include "amr/Geometry.h"
#include "amr/GhostFill.h"

namespace valveflow::fluid {

enum class BcType { dirichlet, neumann };  // value at the face / outward normal derivative

struct FaceBc {
  BcType type;
  double value;
};

// bc(axis, side, x_face, time): the condition on the boundary face centred at x_face, on side
// `side` (0 low, 1 high) of `axis`.
template <int D>
using ScalarBc = std::function<FaceBc(int axis, int side, const std::array<double, D>& x_face, double time)>;

// Centre of the face on side `side` of `axis` of cell i.
template <int D>
std::array<double, D> face_center(const amr::Geometry<D>& geom, const amr::IntVect<D>& i, int axis,
                                  int side) {
  std::array<double, D> x = geom.center(i);
  x[axis] += (side == 0 ? -0.5 : 0.5) * geom.dx(axis);
  return x;
}

// Calls f(axis, side, cell) for every cell of `box` with a face on a non-periodic domain side, once
// per such face (a corner cell is visited once per side it touches), in a fixed order: axis, side,
// then cells x fastest.
template <int D, typename F>
void for_each_boundary_face(const amr::Box<D>& box, const amr::Geometry<D>& geom, F&& f) {
  for (int d = 0; d < D; ++d) {
    if (geom.periodic[d]) continue;
    for (int side = 0; side < 2; ++side) {
      const int edge = side == 0 ? geom.domain.lo[d] : geom.domain.hi[d];
      if ((side == 0 ? box.lo[d] : box.hi[d]) != edge) continue;
      amr::Box<D> layer = box;
      layer.lo[d] = layer.hi[d] = edge;
      amr::for_each_cell(layer, [&](const amr::IntVect<D>& i) { f(d, side, i); });
    }
  }
}

// Sets the first ghost layer outside the non-periodic domain sides of `patch` (component c) from bc
// at `time`; the valid cells next to those sides must be current. Edge and corner ghosts are left
// alone (the cell-centred 2D+1-point stencil does not read them).
template <int D>
void fill_bc_ghosts(amr::CellData<D>& patch, int c, const amr::Geometry<D>& geom,
                    const std::type_identity_t<ScalarBc<D>>& bc, double time);

// The same as an amr::PhysicalBoundaryFill, for amr::fill_ghosts (every component gets the same bc).
template <int D>
amr::PhysicalBoundaryFill<D> as_boundary_fill(std::type_identity_t<ScalarBc<D>> bc);

}  // namespace valveflow::fluid
