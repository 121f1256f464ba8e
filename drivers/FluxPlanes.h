// The volume flux through planar regions of a `fluid` scene (key flow.flux_planes): each region is
// a segment (2D) or a rectangle (3D) normal to an axis, given as [axis, position, tangential lower
// corner, tangential upper corner] (2 + 2(dim − 1) numbers; several regions one after the other).
// Q_k = ∫ u·e_axis dA by the midpoint rule at half the finest spacing, each sample the multi-linear
// interpolant of the finest level that holds it (amr::PointSampler: the same on any number of ranks).
// The time series and summary.json get flux_plane_<k> (cm²/s in 2D, cm³/s in 3D).
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "drivers/FluidScene.h"
#include "drivers/Scene.h"
#include "drivers/SceneKeys.h"
#include "fluid/INSHierarchyIntegrator.h"

namespace valveflow::driver {

KeyDecl flux_planes_key();
// flow.pressure_planes: regions of the same form whose mean pressure is recorded (pressure_plane_<k>).
KeyDecl pressure_planes_key();

// A planar region normal to `axis` at `at`, with its tangential extent [lo, hi] (axes in increasing
// order).
struct FluxPlane {
  int axis = 0;
  double at = 0;
  std::vector<double> lo, hi;
  // 3D: > 0 makes the region the disc of this radius about the rectangle's centre (a vessel's
  // cross-section), each sample weighted by the part of its square inside (4 × 4 sub-points).
  double radius = 0;
};
// The regions of the doubles key `key` of scene (2 + 2(dim − 1) numbers each), InputError naming the
// key as validate_flux_planes says.
std::vector<FluxPlane> parse_flux_planes(const Scene& scene, const std::string& key);
// The volume fluxes Q_k = ∫ u·e_axis dA through the planes (the midpoint rule at half the finest
// spacing on the finest level that holds each sample; collective, the same on every rank).
template <int D>
std::function<std::vector<double>()> plane_fluxes(const std::vector<FluxPlane>& planes,
                                                  const fluid::INSHierarchyIntegrator<D>& ins);
// The mean pressure p^{n+½} over each region (the flux's samples and weights; collective).
template <int D>
std::function<std::vector<double>()> plane_pressures(const std::vector<FluxPlane>& planes,
                                                     const fluid::INSHierarchyIntegrator<D>& ins);
// InputError naming the key (flow.flux_planes, flow.pressure_planes): a wrong count of numbers, an axis that
// is not 0 … dim − 1, a position or region outside the domain, an empty region.
void validate_flux_planes(const Scene& scene);

template <int D>
FluidExtras flux_planes(const Scene& scene, const fluid::INSHierarchyIntegrator<D>& ins);
template <int D>
FluidExtras pressure_planes(const Scene& scene, const fluid::INSHierarchyIntegrator<D>& ins);

}  // namespace valveflow::driver
