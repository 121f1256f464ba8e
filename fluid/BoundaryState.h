// BoundaryState<D>: the physical boundary logic of the Navier–Stokes step (paper §2.1, §2.5;
// docs/numerics.md §9), applied by INSHierarchyIntegrator on every level of a hierarchy. It holds a
// VelocityBoundary and the scalar conditions derived from it:
//   velocity   per component, Dirichlet u_b·e_c (Neumann for u_n on traction faces);
//   pressure   Neumann 0, Dirichlet p_b on traction faces (§9.2);
//   φ          the same types; on traction faces the datum depends on the projection solved
//              (0 for the MAC projection, p_b^{n+½} − p_b^{n−½} for (2.53), p_b^{n+½} for (2.55));
// and the Brown–Cortez–Minion tangential correction of the momentum solves (§9.1), kept per boundary
// face of every level. Faces are told apart by their centres: in units of half the finest spacing a
// face centre of level l has the tangential coordinates (2j+1)·(R_l·…·R_{L−1}), different on every
// level, so one table serves all levels and the Helmholtz conditions (which see x only) find them.
// Every kernel takes the geometry of the level it works on, so a fine patch that touches a side gets
// the same conditions as a coarse one and a patch away from the sides is left alone.
#pragma once

#include <array>
#include <cstdint>
#include <unordered_map>

#include "amr/GhostFill.h"
#include "amr/LevelData.h"
#include "fluid/BoundaryConditions.h"
#include "fluid/FaceField.h"
#include "fluid/VelocityBoundary.h"

namespace valveflow::fluid {

template <int D>
class BoundaryState {
 public:
  enum class PhiData { zero, increment, full };  // what the φ Dirichlet datum on traction faces is

  // The conditions capture this object: it is neither copied nor moved.
  explicit BoundaryState(VelocityBoundary<D> boundary);
  BoundaryState(const BoundaryState&) = delete;
  BoundaryState& operator=(const BoundaryState&) = delete;

  const VelocityBoundary<D>& boundary() const { return boundary_; }
  // True when some axis is not periodic.
  bool any_physical() const;
  const ScalarBc<D>& velocity_bc(int c) const { return vel_bc_[c]; }
  const ScalarBc<D>& pressure_bc() const { return p_bc_; }  // p^{n−½}: Dirichlet p_b on traction faces
  const ScalarBc<D>& phi_bc() const { return phi_bc_; }     // its datum as set by set_phi_data
  // The φ datum from now on; `dt` is the step of the increment p_b(t) − p_b(t − dt).
  void set_phi_data(PhiData data, double dt) {
    phi_data_ = data;
    dt_ = dt;
  }
  // The condition of the momentum solve of component c: velocity_bc(c) plus, on Dirichlet faces
  // tangential to c, the tangential correction while one is active (set_correction).
  ScalarBc<D> helmholtz_bc(int c) const;

  // Velocity ghosts of components [c0, c0+nc) of a patch (component k under velocity_bc(k)), the
  // first layer from the conditions, the rest by linear extrapolation (extrapolate_outside_ghosts).
  void fill_velocity_patch(amr::CellData<D>& q, const amr::Geometry<D>& geom, double time, int c0,
                           int nc) const;
  // A scalar's ghosts of component c under bc, extrapolated the same way.
  static void fill_scalar_patch(amr::CellData<D>& q, const amr::Geometry<D>& geom, const ScalarBc<D>& bc,
                                double time, int c);
  // The same as amr::PhysicalBoundaryFill (for amr::fill_ghosts and the composite operators).
  amr::PhysicalBoundaryFill<D> velocity_fill() const;
  static amr::PhysicalBoundaryFill<D> scalar_fill(ScalarBc<D> bc);

  // Advective face velocities: the boundary velocity on Dirichlet faces normal to the component, ghost
  // faces outside the domain copied from the nearest face (read by the transverse upwinding only).
  // Fills the same-level ghost faces first.
  void set_face_velocities(FaceField<D>& u, const amr::Level<D>& level, double time) const;
  // Advected face states of the cells of `box` (all components): the boundary values on the faces of
  // Dirichlet components.
  void set_face_states(amr::FaceData<D>& q_face, const amr::Box<D>& box, const amr::Geometry<D>& geom,
                       double time) const;

  // Brown–Cortez–Minion: begin a new correction for hierarchies whose finest spacing is `finest`
  // (clears the table), add the faces of one level from its lagged φ (ghosts current), end it.
  void begin_correction(const amr::Geometry<D>& finest);
  void add_correction(const amr::LevelData<D>& phi_lag, const amr::Geometry<D>& geom, double dt, double rho);
  void end_correction() { use_correction_ = false; }

  // Backflow stabilization (docs/numerics.md §9.3) on the traction faces of regions with
  // stabilize_backflow: the pressure datum (of p and of the full φ) there is p_b − (ρ/2) min(u·n, 0)²,
  // u·n the outward normal velocity of the cell inside the face. Begin a new table for hierarchies whose
  // finest spacing is `finest`, add every level's faces from its u at the step's start (valid cells
  // only); the table holds until the next begin. False when no region asks for it.
  bool has_backflow() const { return has_backflow_; }
  void begin_backflow(const amr::Geometry<D>& finest);
  void add_backflow(const amr::LevelData<D>& u, const amr::Geometry<D>& geom, double rho);

  // Fringe force (2.58)–(2.61) on one level into f (D components): κ (u_b − u^n), κ = ρ/(2Δt), in the
  // cells within `width` cells of this level of a side where the component is Dirichlet; 0 elsewhere.
  void fringe_force(amr::LevelData<D>& f, const amr::LevelData<D>& u, const amr::Geometry<D>& geom, double t,
                    double dt, double rho, int width) const;

 private:
  std::int64_t key(int axis, int side, const std::array<double, D>& x) const;
  void set_keys(const amr::Geometry<D>& finest);
  double backflow(int axis, int side, const std::array<double, D>& x) const;

  VelocityBoundary<D> boundary_;
  std::array<ScalarBc<D>, D> vel_bc_;
  ScalarBc<D> p_bc_, phi_bc_;
  PhiData phi_data_ = PhiData::zero;
  double dt_ = 0;
  bool use_correction_ = false;
  std::array<double, D> key_lo_{}, key_q_{};  // origin and quantum (half the finest spacing) of the keys
  std::array<std::int64_t, D> key_n_{};       // keys per axis
  std::array<std::unordered_map<std::int64_t, double>, D> correction_;  // per component, per face
  bool has_backflow_ = false;
  std::unordered_map<std::int64_t, double> backflow_;  // the pressure datum's change, per face
};

}  // namespace valveflow::fluid
