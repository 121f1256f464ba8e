// The one Navier–Stokes integrator, INSHierarchyIntegrator, on a one-level hierarchy whose boxes the
// test chooses (an amr::Level: geometry and layout), with the accessors of a uniform grid: velocity()
// and pressure() on level 0. For the tests of the step on one level (Taylor–Green, Poiseuille,
// fringe, velocity boundaries, lid cavity).
#pragma once

#include <memory>
#include <utility>

#include "amr/Hierarchy.h"
#include "amr/Level.h"
#include "fluid/INSHierarchyIntegrator.h"

namespace valveflow::fluid::testing {

template <int D>
class OneLevelINS {
 public:
  OneLevelINS(const amr::Level<D>& L, const FluidProperties& props, const INSOptions& options,
              VelocityBoundary<D> bc)
      : h_(std::make_unique<amr::Hierarchy<D>>(L.geom, amr::HierarchyParams<D>{}, L.comm)) {
    h_->set_level(0, L.layout.boxes());
    ins_ = std::make_unique<INSHierarchyIntegrator<D>>(*h_, props, options, std::move(bc));
  }
  // Walls on every non-periodic side.
  OneLevelINS(const amr::Level<D>& L, const FluidProperties& props, const INSOptions& options)
      : OneLevelINS(L, props, options, VelocityBoundary<D>(L.geom)) {}

  void initialize(const typename INSHierarchyIntegrator<D>::VectorFunction& u0,
                  const typename INSHierarchyIntegrator<D>::ScalarFunction& p0 = {}) {
    ins_->initialize(u0, p0);
  }
  void step(double t, double dt) { ins_->step(t, dt); }
  amr::LevelData<D>& velocity() { return ins_->fields()(ins_->velocity_field(), 0); }
  amr::LevelData<D>& pressure() { return ins_->fields()(ins_->pressure_field(), 0); }  // p^{n+½} after a step
  double max_divergence() { return ins_->max_divergence(); }
  INSHierarchyIntegrator<D>& integrator() { return *ins_; }
  const amr::Level<D>& level() const { return h_->level(0); }

 private:
  std::unique_ptr<amr::Hierarchy<D>> h_;
  std::unique_ptr<INSHierarchyIntegrator<D>> ins_;
};

}  // namespace valveflow::fluid::testing
