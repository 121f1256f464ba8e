// INSLevelIntegrator<D>: the incompressible Navier–Stokes time step of the paper §2.5 on one level
// (a uniform grid), cell-centred u and p:
//   N^{n+½}   explicit Godunov advection (§2.6; xsPPM7, PPM, centred or none), advective face
//             velocities predicted to t^{n+½} and made discretely divergence-free by a MAC projection;
//   u*        Crank–Nicolson with the lagged pressure gradient                          (2.52)
//   u^{n+1} = P̃ u*, the approximate projection of Lai                                   (2.53), (2.48)
//   ũ*        the same momentum solve without any pressure gradient                     (2.54)
//   p^{n+½}   from L φ̃ = (ρ/Δt) D·ũ* and p = (I − (Δt/ρ)(μ/2) L) φ̃                    (2.55), (2.56)
// (2.55) is written in the paper without the factor ρ/Δt, which makes φ̃ a pressure; (2.56) needs it.
// Physical boundaries (VelocityBoundary.h, NUMERICS §9): velocity ghosts from the Dirichlet/traction
// data; u* and ũ* get the Brown–Cortez–Minion tangential correction u*·τ = u_b·τ + (Δt/ρ) ∂φ/∂τ from
// the lagged φ of their projection; φ is Neumann on velocity faces and Dirichlet on traction faces
// (the increment p_b^{n+½} − p_b^{n−½} for (2.53), p_b^{n+½} for (2.55): Yang–Prosperetti with
// ∂u_n/∂n = 0 on a zero-tangential-velocity face); boundary face states of the advection are the
// boundary values; optional fringe forcing (2.58)–(2.61). The composite AMR operators come next.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <unordered_map>

#include "amr/Checkpoint.h"
#include "amr/Level.h"
#include "amr/LevelData.h"
#include "fluid/Advection.h"
#include "fluid/BoundaryFlux.h"
#include "fluid/BoundaryState.h"
#include "fluid/CellPoisson.h"
#include "fluid/FaceField.h"
#include "fluid/VelocityBoundary.h"

namespace valveflow::fluid {

struct FluidProperties {
  double rho = 1.0;  // density
  double mu = 0.01;  // dynamic viscosity
};

struct INSOptions {
  AdvectionScheme scheme = AdvectionScheme::godunov_xsppm7;
  PoissonOptions solver;                // every Poisson and Helmholtz solve
  int initial_pressure_iterations = 2;  // first step repeated with the last p^{1/2} as p^{-1/2}
  // Fringe forcing (2.58)–(2.61): κ = ρ/(2Δt) in this many cells next to Dirichlet sides (0: none).
  int fringe_width = 0;
  // Largest advective Courant number max|u|Δt/h a step accepts (the Godunov scheme is stable to 1).
  double max_cfl = 1.0;
  // Viscous number νΔt/h² above which the predictor's viscous term (the q of the face-state tracing)
  // comes from a backward-Euler half step, (I − (Δt/2)νL) w = u, q = w + (Δt/2ρ)(−Gp + f), instead of
  // the explicit q = u + (Δt/2ρ)(−Gp + μLu + f), which multiplies the grid-scale modes of q by
  // 1 − 2DνΔt/h²: in the lid cavity it leaves a non-decaying oscillation at νΔt/h² = 1.3 and blows the
  // first step up from about 4 (docs/verification.md § Stability). Both are O(Δt²) at t^{n+½} and give
  // the same convergence (measured there); the implicit one costs D Helmholtz solves per step, so the
  // explicit one is kept where it was measured to be harmless. 0: always implicit.
  double implicit_predictor_above = 1.0;
  // On a hierarchy of 2+ levels, the composite solves that diagonal scaling does not take are
  // preconditioned by the geometric composite multigrid (CompositeFAC.h); false: by BoomerAMG (for
  // comparisons; docs/performance.md, "Composite multigrid").
  bool composite_multigrid = true;
};

// Solver iterations and time of one step, by stage. The stages do not overlap: advection_s includes the
// prediction of the advective velocity, mac_s its projection, projection_s the projection (2.53).
// ghost_s is the time of the cell ghost fills, which is also counted in the stage each fill belongs to.
struct StepStats {
  int mac_iterations = 0, helmholtz_iterations = 0, projection_iterations = 0, pressure_iterations = 0;
  double advection_s = 0, mac_s = 0, helmholtz_s = 0, projection_s = 0, pressure_s = 0, ghost_s = 0;
};

template <int D>
class INSLevelIntegrator {
 public:
  // Walls on every non-periodic side.
  INSLevelIntegrator(const amr::Level<D>& level, const FluidProperties& props, const INSOptions& options);
  // The boundary's geometry must be the level's; InputError when its validation fails.
  INSLevelIntegrator(const amr::Level<D>& level, const FluidProperties& props, const INSOptions& options,
                     VelocityBoundary<D> boundary);
  ~INSLevelIntegrator();
  INSLevelIntegrator(const INSLevelIntegrator&) = delete;
  INSLevelIntegrator& operator=(const INSLevelIntegrator&) = delete;

  amr::LevelData<D>& velocity() { return u_; }  // D components
  amr::LevelData<D>& pressure() { return p_; }  // p^{n−½} before a step, p^{n+½} after
  const amr::LevelData<D>& velocity() const { return u_; }
  const amr::LevelData<D>& pressure() const { return p_; }
  // Eulerian body force f^{n+½} for the next step (D components), or none.
  void set_force(const amr::LevelData<D>* f) { force_ = f; }
  // Sets u^0; when p0 is empty the first step finds the initial pressure iteratively (§2.5).
  void initialize(const std::function<double(const std::array<double, D>&, int)>& u0,
                  const std::function<double(const std::array<double, D>&)>& p0 = {});
  // Throws InputError (time.dt/time.cfl) before touching the state when max|u|Δt/h exceeds
  // options.max_cfl, and Error when the new velocity is not finite.
  void step(double t, double dt);
  const VelocityBoundary<D>& boundary() const { return bs_.boundary(); }
  const StepStats& stats() const { return stats_; }
  // max over cells of |D·u| for the current velocity (ghosts refreshed).
  double max_divergence();
  // Volume flux Σ u·n A (along +axis) of the current velocity through the side (axis, side), or the
  // faces of it whose centres `region` accepts (fluid/BoundaryFlux.h; ghosts refreshed).
  double boundary_flux(int axis, int side, const FaceRegion<D>& region = {});
  const amr::Level<D>& level() const { return level_; }
  // max|u|Δt/h of the current velocity (smallest spacing); the step refuses Δt when it exceeds max_cfl().
  double courant_number(double dt) const;
  double max_cfl() const { return options_.max_cfl; }
  double density() const { return props_.rho; }
  // νΔt/h² (smallest spacing) and whether the predictor takes its viscous term implicitly for it.
  double viscous_number(double dt) const;
  bool implicit_predictor(double dt) const;

  // Checkpoint (docs/checkpoint-format.md, "Fluid state"): adds level 0 and everything the next step
  // reads — u, p^{n−½}, the lagged φ of both projections (the Brown–Cortez–Minion correction and the
  // initial guesses of their solves), N^{n−1} with the centred scheme — and the flags, Δt and time to
  // meta. restore() reads them back (any rank count); InputError naming the file when the checkpoint
  // holds no one-level fluid state or its level 0 has other boxes than this level.
  void save(amr::CheckpointWriter<D>& out, amr::CheckpointMeta& meta) const;
  void restore(const amr::CheckpointReader<D>& in);

 private:
  void advance(double t, double dt);
  void fill_velocity_ghosts(amr::LevelData<D>& q, double time);
  void fill_scalar_ghosts(amr::LevelData<D>& q, const ScalarBc<D>& bc, double time);
  void build_tangential_correction(amr::LevelData<D>& phi_lag, double dt);
  CellPoisson<D>& helmholtz(int c, double dt);
  CellPoisson<D>& predictor_helmholtz(int c, double dt);

  using PhiData = typename BoundaryState<D>::PhiData;

  amr::Level<D> level_;
  FluidProperties props_;
  INSOptions options_;
  const amr::LevelData<D>* force_ = nullptr;
  bool have_pressure_ = false;
  bool have_previous_N_ = false;  // N^{n−1} is known (centred scheme: Adams–Bashforth)
  StepStats stats_;
  // State and scratch.
  amr::LevelData<D> u_, p_, u_star_, u_tilde_, rhs_, q_pred_, N_, N_now_, N_prev_, grad_, lap_, div_, phi_;
  FaceField<D> u_adv_, u_guess_;
  // Godunov normal states of q_pred_ per local patch, traced once and upwinded twice: with the guess
  // of the advective velocity and with the projected one.
  std::vector<NormalStates<D>> normal_;
  std::unique_ptr<CellPoisson<D>> poisson_;
  std::array<std::unique_ptr<CellPoisson<D>>, D> helmholtz_;
  double helmholtz_dt_ = -1;
  std::array<std::unique_ptr<CellPoisson<D>>, D> predictor_;  // (2ρ/Δt − μL), implicit predictor
  double predictor_dt_ = -1;
  // Boundary conditions (shared with INSHierarchyIntegrator).
  BoundaryState<D> bs_;
  double time_ = 0;
  amr::LevelData<D> phi_inc_, phi_full_, fringe_;  // lagged φ of (2.53) and (2.55); fringe force
};

}  // namespace valveflow::fluid
