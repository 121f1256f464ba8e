// VelocityBoundary<D>: the physical boundary conditions of the fluid (paper §2.1), per domain side
// and per region of a side. Every non-periodic side is a no-slip wall except inside the regions given
// for it — a disc or a rectangle in physical coordinates on the side, or the whole side — where the
// fluid has either
//   a prescribed velocity  u = u_b(x, t)            (profile × waveform, or an exact-solution callback)
//   a prescribed pressure  −n·σ·n = p_b(x, t), u_τ = 0 (normal traction −p_b, zero tangential velocity)
// From it come the scalar conditions of the Navier–Stokes step (docs/numerics.md §9):
//   velocity component c   Dirichlet u_b·e_c on wall and velocity faces and for the tangential
//                          components on traction faces; on a traction face the normal component gets
//                          ∂u_n/∂n = −∂u_τ/∂τ (divergence-free, §9.2), which is 0 because u_τ ≡ 0 there;
//                          on a free-slip face Dirichlet 0 for the normal component, Neumann 0 for the
//                          tangential ones;
//   projection φ, pressure Neumann 0 on wall, slip and velocity faces, Dirichlet (the pressure datum, or
//                          its increment) on traction faces (§9.1, §9.2 with ∂u_n/∂n = 0 on the face).
#pragma once

#include <array>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "amr/Geometry.h"
#include "fluid/BoundaryConditions.h"
#include "fluid/BoundaryModel.h"

namespace valveflow::fluid {

// slip: a free-slip wall, u_n = 0 and no tangential stress (∂u_τ/∂n = 0): the far field of an
// external flow.
enum class BoundaryKind { wall, velocity, traction, slip };

// Where a region lies on its side: the whole side, a disc (centre, radius) or an axis-aligned
// rectangle [lo, hi] — coordinates of the side's tangential axes in increasing order, the normal
// coordinate ignored.
template <int D>
struct RegionShape {
  enum class Kind { whole, disc, rectangle } kind = Kind::whole;
  std::array<double, D> center{}, lo{}, hi{};
  double radius = 0;
  bool contains(const std::array<double, D>& x, int axis) const;
  // 1 at the centre falling to 0 on the rim: 1 − (r/R)² in a disc, Π(1 − s²) over the tangential
  // axes of a rectangle (s ∈ [−1, 1] across it); 1 everywhere on the whole side.
  double parabola(const std::array<double, D>& x, int axis) const;
};

template <int D>
struct BoundaryRegion {
  BoundaryKind kind = BoundaryKind::velocity;
  RegionShape<D> shape;
  // Prescribed velocity: inflow speed `speed` into the domain times the profile (parabolic when
  // `parabolic`, else uniform) times waveform(t); or, when `velocity` is set, that callback for every
  // component (exact solutions).
  double speed = 0;
  bool parabolic = false;
  std::function<double(double)> waveform;  // empty: 1
  std::function<double(const std::array<double, D>& x, int comp, double t)> velocity;
  // Prescribed pressure: `pressure` or, when set, the callback.
  double pressure = 0;
  std::function<double(const std::array<double, D>& x, double t)> pressure_fn;
  // A stateful model fed by the flux through the region (BoundaryModel.h): when set, the pressure of
  // a traction region is model->value(t), and on a velocity region it replaces the waveform.
  std::shared_ptr<BoundaryModel> model;
  // Traction regions: stabilize inflow (docs/numerics.md §9.3). Where the fluid enters, the pressure
  // datum becomes the total pressure's, p_b − (ρ/2)(u·n)², so that what comes in carries no more
  // energy than p_b gives it (BoundaryState::add_backflow).
  bool stabilize_backflow = false;
  std::string key;  // the input key that made the region, for messages
};

template <int D>
class VelocityBoundary {
 public:
  VelocityBoundary() = default;
  explicit VelocityBoundary(const amr::Geometry<D>& geom) : geom_(geom) {}

  // Adds a region to side `side` (0 low, 1 high) of `axis`; later regions win where they overlap.
  void add(int axis, int side, BoundaryRegion<D> region);
  // Throws InputError (naming the region's key) for a region on a periodic axis or reaching outside
  // its side, and for a closed box (no traction region) whose prescribed velocity has a net flux.
  void validate(double time = 0.0) const;

  const amr::Geometry<D>& geometry() const { return geom_; }
  BoundaryKind kind(int axis, int side, const std::array<double, D>& x) const;
  bool has_traction() const;
  // Velocity component c on the face at x (0 on walls; on traction faces meaningful for u_τ only).
  double velocity(int axis, int side, const std::array<double, D>& x, int c, double t) const;
  // The pressure datum p_b on a traction face (0 elsewhere).
  double pressure(int axis, int side, const std::array<double, D>& x, double t) const;
  // ∫ u_b·n_out dA over all non-periodic sides at time t (midpoint rule on the cell faces).
  double net_outflow(double t) const;
  // ∫ profile dA over the cell faces of side (axis, side) that `shape` contains (midpoint rule): the
  // inflow through a region of that shape per unit `speed` — the factor that turns a prescribed flow
  // rate into a speed (drivers/BoundaryKeys.cpp, `flow_rate`).
  double profile_integral(int axis, int side, const RegionShape<D>& shape, bool parabolic) const;
  // The region that decides the face at x of side (axis, side): the last added that contains x, or
  // none (a wall).
  const BoundaryRegion<D>* region(int axis, int side, const std::array<double, D>& x) const;
  // f(axis, side, region) for every region, in the order they were added per side.
  template <class F>
  void for_each_region(F&& f) const {
    for (int a = 0; a < D; ++a)
      for (int s = 0; s < 2; ++s)
        for (const auto& r : regions_[a][s]) f(a, s, r);
  }

  // The scalar conditions derived from it.
  ScalarBc<D> velocity_bc(int c) const;
  // Neumann 0 on wall/velocity faces, Dirichlet value(x, t) on traction faces.
  ScalarBc<D> pressure_like_bc(
      std::function<double(int, int, const std::array<double, D>&, double)> value) const;

 private:
  // f(axis, side, x_face, area) for every cell face on the non-periodic sides of the domain.
  template <class F>
  void for_each_side_face(F&& f) const;
  amr::Geometry<D> geom_;
  std::array<std::array<std::vector<BoundaryRegion<D>>, 2>, D> regions_;
};

// Ghost cells outside the domain that fill_bc_ghosts leaves (layers beyond the first, edges and
// corners, and first-layer cells beside other boxes) by linear extrapolation along each non-periodic
// axis in turn, ghost_k = 2 ghost_{k−1} − ghost_{k−2}: second-order values for the wide stencils of the
// Godunov predictor (Advection.h) next to a wall. Interior and periodic ghosts must be current.
template <int D>
void extrapolate_outside_ghosts(amr::CellData<D>& q, const amr::Geometry<D>& geom, int c0, int nc);

// Ghosts of q outside `region` along non-periodic axes copied from the nearest cell of the region
// (face data next to a wall, which only upwinding reads); other ghosts must be current.
template <int D>
void clamp_outside_ghosts(amr::CellData<D>& q, const amr::Box<D>& region,
                          const std::array<bool, D>& periodic);

}  // namespace valveflow::fluid
