// Passive markers (keys markers.*, docs/scenes.md): points seeded on a lattice in a box of the domain
// and carried by the flow, the paper's Fig. 11 streaks. They exert no force and do not keep any level
// around them. Each step moves them by Heun's rule (second order in Δt):
//   X* = Xⁿ + Δt u(Xⁿ, tⁿ),   Xⁿ⁺¹ = Xⁿ + ½Δt (u(Xⁿ, tⁿ) + u(X*, tⁿ⁺¹)),
// u the multi-linear interpolant of the finest level holding the point (amr::PointSampler: the same
// on any number of ranks). A marker that leaves through a side that is not periodic stops there and is
// no longer counted (markers_inside); across a periodic side it comes back on the other.
//
// Records: timeseries.csv gets markers_inside and markers_centroid_x, … (of the markers inside);
// viz/markers_<step>.xmf beside each fluid picture (the markers as points, with `inside`) and
// viz/markers.xmf their time series; DIR/markers.csv the last positions. The positions are a
// checkpoint participant ("markers"): a restart continues them bit for bit.
#pragma once

#include <vector>

#include "drivers/FluidScene.h"
#include "drivers/Run.h"
#include "drivers/Scene.h"
#include "drivers/SceneKeys.h"
#include "fluid/INSHierarchyIntegrator.h"

namespace valveflow::driver {

std::vector<KeyDecl> marker_keys();
bool has_markers(const Scene& scene);
// InputError naming the key: a region that is not 2·dim numbers, lies outside the domain or is
// empty; more than a million markers.
void validate_markers(const Scene& scene);

// Seeds the markers (or restores them), joins the integrator as a step observer and checkpoint
// participant, and returns the records.
template <int D>
FluidExtras passive_markers(const Scene& scene, RunContext& ctx, fluid::INSHierarchyIntegrator<D>& ins,
                            double finest_dx);

}  // namespace valveflow::driver
