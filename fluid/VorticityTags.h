// Refinement tags from the vorticity magnitude: the criterion of the Taylor–Green vortex and of the
// scenes with physical boundaries (the lid cavity's corners, the shear layers next to walls).
#pragma once

#include <vector>

#include "amr/Geometry.h"
#include "amr/IntVect.h"
#include "amr/LevelData.h"

namespace valveflow::fluid {

// Appends to `tags` the cells of u's local patches where |ω| = |∇×u| > threshold, ω from centred
// differences inside each patch (one-sided in a patch's edge cells, so no ghosts are read and the
// tags do not depend on the state of the ghost cells). In 2D |ω| = |∂v/∂x − ∂u/∂y|.
template <int D>
void tag_vorticity(const amr::LevelData<D>& u, const amr::Geometry<D>& g, double threshold,
                   std::vector<amr::IntVect<D>>& tags);

// The vorticity ω = ∇×u by the same differences, into w on u's layout: in 2D one component,
// ω = ∂v/∂x − ∂u/∂y; in 3D four, (ω_x, ω_y, ω_z, |ω|). For pictures and probes (second order
// inside a patch, first order in its edge cells).
template <int D>
constexpr int vorticity_components() {
  return D == 2 ? 1 : 4;
}
template <int D>
void vorticity(const amr::LevelData<D>& u, const amr::Geometry<D>& g, amr::LevelData<D>& w);

}  // namespace valveflow::fluid
