// The volume flux through a physical side of the domain (or a region of it): Σ u·n A over its faces,
// on one level or over the composite grid of a hierarchy — the flow-rate record of a vessel's inlet or
// outlet (the paper's Figs. of flow rate, §4). The face value of the normal velocity is the average
// of the cell beside the face and its ghost, filled by the physical conditions: the boundary value on
// a velocity side, the divergence-free extrapolation on a traction side (docs/numerics.md §9).
#pragma once

#include <array>
#include <functional>

#include "amr/BoxList.h"
#include "amr/FieldSet.h"
#include "amr/Geometry.h"
#include "amr/LevelData.h"

namespace valveflow::fluid {

// Picks the faces by the position of their centre; empty: the whole side.
template <int D>
using FaceRegion = std::function<bool(const std::array<double, D>&)>;

// Σ over this level's valid cells on side `side` (0 low, 1 high) of axis `axis`, except those in
// `covered` (the cells under a finer level), of u_axis at the face times the face area, signed along
// +axis, summed over the ranks. The ghosts of u (component `axis`) across that side must be filled.
template <int D>
double level_boundary_flux(const amr::LevelData<D>& u, const amr::Geometry<D>& geom, int axis, int side,
                           const amr::BoxList<D>& covered = {}, const FaceRegion<D>& region = {});

// The same over the composite grid of h: every level's faces not under a finer level, for field `u`
// of `fields` (its ghosts across the side filled on every level).
template <int D>
double composite_boundary_flux(const amr::Hierarchy<D>& h, const amr::FieldSet<D>& fields, int u, int axis,
                               int side, const FaceRegion<D>& region = {});

}  // namespace valveflow::fluid
