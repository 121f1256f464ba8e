// Geometry and AMR parameters of a scene's hierarchy, from the common keys (dim, domain.*, grid.n,
// amr.*). Every scene kind with a grid builds its hierarchy through these.
#pragma once

#include "amr/Hierarchy.h"
#include "drivers/Scene.h"

namespace valveflow::driver {

template <int D>
amr::Geometry<D> scene_geometry(const Scene& scene);

// domain extent along x / (grid.n · amr.ratio^(amr.levels − 1)): the spacing of the finest level.
double finest_spacing(const Scene& scene);

// amr.refine_boxes (physical corners) become level index boxes, grown outwards to the blocking factor.
template <int D>
amr::HierarchyParams<D> scene_hierarchy_params(const Scene& scene);

}  // namespace valveflow::driver
