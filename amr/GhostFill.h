// Ghost fill of one level, in one call: same-level copy (periodic images included), then
// coarse–fine interpolation from the next coarser level (quadratic, Martin–Colella; docs/numerics.md §8.1),
// then physical boundaries through a callback.
#pragma once

#include <functional>

#include "amr/Level.h"
#include "amr/LevelData.h"

namespace valveflow::amr {

// Fills the ghost cells of `patch` that lie outside the domain on a non-periodic side, for
// components [c0, c0+nc). Called once per local patch whose ghost box reaches past such a side, after the
// same-level and coarse–fine steps, so interior ghosts are current.
template <int D>
using PhysicalBoundaryFill =
    std::function<void(CellData<D>& patch, const Geometry<D>& geom, double time, int c0, int nc)>;

// A simple physical boundary: second-order extrapolation (ghost = 2·inside − next inside, and so on
// outwards), for scenes and tests that need some values there but no boundary condition.
template <int D>
void extrapolate_boundary(CellData<D>& patch, const Geometry<D>& geom, double time, int c0, int nc);

// The ghosts of components [c0, c0+nc): same-level copies, coarse–fine interpolation, then bc.
// coarse/coarse_level may be null on level 0. bc may be empty (ghosts outside the domain untouched).
// depth >= 0 fills the copies and the interpolation of the first `depth` layers only (a stencil of
// one cell each way needs one of a field's four): those layers get the same values as a fill of all;
// bc still runs over the whole ghost box, so its cells beyond `depth` may come from older values.
template <int D>
void fill_ghosts(LevelData<D>& data, const Level<D>& level, const LevelData<D>* coarse,
                 const Level<D>* coarse_level, double time, const PhysicalBoundaryFill<D>& bc, int c0, int nc,
                 int depth = -1);

}  // namespace valveflow::amr
