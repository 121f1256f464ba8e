#include "fluid/INSLevelIntegrator.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "fluid/Operators.h"
#include "fluid/Stopwatch.h"

namespace valveflow::fluid {

using amr::CellData;
using amr::IntVect;
using amr::LevelData;

template <int D>
INSLevelIntegrator<D>::INSLevelIntegrator(const amr::Level<D>& level, const FluidProperties& props,
                                          const INSOptions& options)
    : INSLevelIntegrator(level, props, options, VelocityBoundary<D>(level.geom)) {}

template <int D>
INSLevelIntegrator<D>::INSLevelIntegrator(const amr::Level<D>& level, const FluidProperties& props,
                                          const INSOptions& options, VelocityBoundary<D> boundary)
    : level_(level), props_(props), options_(options), boundary_(std::move(boundary)) {
  const auto& bg = boundary_.geometry();
  if (!(bg.domain == level.geom.domain) || bg.prob_lo != level.geom.prob_lo ||
      bg.prob_hi != level.geom.prob_hi || bg.periodic != level.geom.periodic)
    throw InputError(
        "INSLevelIntegrator: the boundary conditions were made for another geometry than the level's");
  boundary_.validate(0.0);
  if (options.fringe_width < 0)
    throw InputError("fluid fringe width must be >= 0 cells, got " + std::to_string(options.fringe_width));
  if (!(props.rho > 0)) throw InputError("fluid density must be positive, got " + std::to_string(props.rho));
  if (!(props.mu > 0)) throw InputError("fluid viscosity must be positive, got " + std::to_string(props.mu));
  const int g = std::max(1, advection_ghost_width(options.scheme));
  const auto& L = level.layout;
  const auto& o = level.owners;
  u_.define(L, o, D, g, level.comm);
  q_pred_.define(L, o, D, g, level.comm);
  p_.define(L, o, 1, 1, level.comm);
  u_star_.define(L, o, D, 1, level.comm);
  u_tilde_.define(L, o, D, 1, level.comm);
  rhs_.define(L, o, D, 0, level.comm);
  N_.define(L, o, D, 0, level.comm);
  if (options.scheme == AdvectionScheme::centered) {
    N_now_.define(L, o, D, 0, level.comm);
    N_prev_.define(L, o, D, 0, level.comm);
  }
  grad_.define(L, o, D, 0, level.comm);
  lap_.define(L, o, D, 0, level.comm);
  div_.define(L, o, 1, 0, level.comm);
  phi_.define(L, o, 1, 1, level.comm);
  phi_inc_.define(L, o, 1, 1, level.comm);
  phi_full_.define(L, o, 1, 1, level.comm);
  phi_inc_.fill(0.0);
  phi_full_.fill(0.0);
  if (options.fringe_width > 0) fringe_.define(L, o, D, 0, level.comm);
  u_adv_.define(level, 1, 1);
  u_guess_.define(level, 1, 1);
  for (int c = 0; c < D; ++c) vel_bc_[c] = boundary_.velocity_bc(c);
  // p^{n−½} is Dirichlet p_b on traction faces (§9.2).
  p_bc_ = boundary_.pressure_like_bc([this](int a, int s, const std::array<double, D>& x, double t) {
    return boundary_.pressure(a, s, x, t);
  });
  // φ: the datum depends on which projection is solved (§9.1); the types do not.
  phi_bc_ = boundary_.pressure_like_bc([this](int a, int s, const std::array<double, D>& x, double t) {
    switch (phi_data_) {
      case PhiData::zero:
        return 0.0;
      case PhiData::increment:
        return boundary_.pressure(a, s, x, t) - boundary_.pressure(a, s, x, t - dt_);
      case PhiData::full:
        return boundary_.pressure(a, s, x, t);
    }
    return 0.0;
  });
  // −Lφ = f: symmetric positive semi-definite; singular without traction faces (CellPoisson fixes the mean).
  poisson_ = std::make_unique<CellPoisson<D>>(level, 0.0, 1.0, phi_bc_, options.solver);
}

template <int D>
INSLevelIntegrator<D>::~INSLevelIntegrator() = default;

template <int D>
void INSLevelIntegrator<D>::initialize(const std::function<double(const std::array<double, D>&, int)>& u0,
                                       const std::function<double(const std::array<double, D>&)>& p0) {
  u_.set(level_.geom, u0);
  if (p0) {
    p_.set(level_.geom, [&](const std::array<double, D>& x, int) { return p0(x); });
    have_pressure_ = true;
  } else {
    p_.fill(0.0);
    have_pressure_ = false;
  }
}

template <int D>
void INSLevelIntegrator<D>::fill_velocity_ghosts(LevelData<D>& q, double time) {
  Stopwatch w(stats_.ghost_s);
  q.fill_boundary(level_.geom);
  for (int li = 0; li < q.num_local(); ++li) {
    for (int c = 0; c < D; ++c) fill_bc_ghosts(q.patch(li), c, level_.geom, vel_bc_[c], time);
    extrapolate_outside_ghosts(q.patch(li), level_.geom, 0, D);
  }
}

template <int D>
void INSLevelIntegrator<D>::fill_scalar_ghosts(LevelData<D>& q, const ScalarBc<D>& bc, double time) {
  Stopwatch w(stats_.ghost_s);
  q.fill_boundary(level_.geom);
  for (int li = 0; li < q.num_local(); ++li) {
    fill_bc_ghosts(q.patch(li), 0, level_.geom, bc, time);
    extrapolate_outside_ghosts(q.patch(li), level_.geom, 0, 1);
  }
}

template <int D>
void INSLevelIntegrator<D>::set_face_boundary_values(FaceField<D>& u, double time) {
  // At a Dirichlet side the normal face velocity is the boundary value; ghost faces outside the domain
  // (read by the transverse upwinding only) copy the nearest face.
  u.fill_boundary(level_.geom);
  const auto& geom = level_.geom;
  for (int d = 0; d < D; ++d) {
    amr::Box<D> region = geom.domain;
    region.hi[d] += 1;
    for (int li = 0; li < u.num_local(); ++li) {
      CellData<D>& f = u[d].patch(li);
      if (!geom.periodic[d])
        for_each_boundary_face(level_.layout[u[d].box_index(li)], geom,
                               [&](int a, int side, const IntVect<D>& i) {
                                 if (a != d) return;
                                 const auto x = face_center(geom, i, a, side);
                                 const FaceBc b = vel_bc_[d](a, side, x, time);
                                 if (b.type == BcType::dirichlet) f(i + IntVect<D>::unit(d) * side) = b.value;
                               });
      clamp_outside_ghosts<D>(f, region, geom.periodic);
    }
  }
}

template <int D>
std::int64_t INSLevelIntegrator<D>::face_key(int axis, int side, const IntVect<D>& i) const {
  const auto& dom = level_.geom.domain;
  std::int64_t k = 0;
  for (int d = D - 1; d >= 0; --d) k = k * (dom.size(d) + 2) + (i[d] - dom.lo[d] + 1);
  return (k * D + axis) * 2 + side;
}

template <int D>
void INSLevelIntegrator<D>::build_tangential_correction(LevelData<D>& phi_lag, double dt) {
  // Brown–Cortez–Minion (NUMERICS §9.1): u*·τ = u_b·τ + (Δt/ρ) ∂φ/∂τ, the centred tangential difference
  // of the lagged φ in the cell next to the face, so that u^{n+1} = u* − (Δt/ρ)Gφ keeps u·τ ≈ u_b·τ.
  for (auto& m : correction_) m.clear();
  use_correction_ = true;
  const auto& geom = level_.geom;
  for (int li = 0; li < phi_lag.num_local(); ++li) {
    const CellData<D>& phi = phi_lag.patch(li);
    for_each_boundary_face(phi.box(), geom, [&](int a, int side, const IntVect<D>& i) {
      const auto x = face_center(geom, i, a, side);
      for (int c = 0; c < D; ++c) {
        if (c == a || vel_bc_[c](a, side, x, 0.0).type != BcType::dirichlet) continue;
        const IntVect<D> e = IntVect<D>::unit(c);
        correction_[c][face_key(a, side, i)] =
            dt / props_.rho * (phi(i + e) - phi(i - e)) / (2.0 * geom.dx(c));
      }
    });
  }
}

template <int D>
void INSLevelIntegrator<D>::add_fringe_force(double t, double dt) {
  // (2.58)–(2.61): κ (u_presc − u^n), κ = ρ/(2Δt), in the cells within fringe_width of a side where the
  // component is Dirichlet. u_presc is the side's velocity evaluated at the cell centre: a profile
  // depends on the tangential coordinates only, and an exact-solution callback then gives the exact
  // interior value, so the fringe does not pull the O(h) face-to-centre difference into the solution.
  const auto& geom = level_.geom;
  const double kappa = 0.5 * props_.rho / dt;
  const int w = options_.fringe_width;
  fringe_.fill(0.0);
  for (int li = 0; li < fringe_.num_local(); ++li) {
    CellData<D>& f = fringe_.patch(li);
    const CellData<D>& u = u_.patch(li);
    amr::for_each_cell(f.box(), [&](const IntVect<D>& i) {
      for (int a = 0; a < D; ++a) {
        if (geom.periodic[a]) continue;
        for (int side = 0; side < 2; ++side) {
          const int dist = side == 0 ? i[a] - geom.domain.lo[a] : geom.domain.hi[a] - i[a];
          if (dist >= w) continue;
          const auto x = geom.center(i);
          for (int c = 0; c < D; ++c) {
            const FaceBc b = vel_bc_[c](a, side, x, t + dt);
            if (b.type == BcType::dirichlet) f(i, c) = kappa * (b.value - u(i, c));
          }
        }
      }
    });
  }
}

template <int D>
CellPoisson<D>& INSLevelIntegrator<D>::helmholtz(int c, double dt) {
  // (ρ/Δt − (μ/2) L) u_c = rhs with the conditions of component c plus the tangential correction:
  // rebuilt only when Δt changes.
  if (!helmholtz_[c] || dt != helmholtz_dt_) {
    for (int k = 0; k < D; ++k) {
      ScalarBc<D> bc = [this, k](int a, int s, const std::array<double, D>& x, double t) {
        FaceBc b = vel_bc_[k](a, s, x, t);
        if (use_correction_ && b.type == BcType::dirichlet && a != k) {
          const auto& geom = level_.geom;
          IntVect<D> i;
          for (int d = 0; d < D; ++d)
            i[d] = d == a ? (s == 0 ? geom.domain.lo[d] : geom.domain.hi[d])
                          : geom.domain.lo[d] +
                                static_cast<int>(std::floor((x[d] - geom.prob_lo[d]) / geom.dx(d)));
          const auto it = correction_[k].find(face_key(a, s, i));
          if (it != correction_[k].end()) b.value += it->second;
        }
        return b;
      };
      helmholtz_[k] =
          std::make_unique<CellPoisson<D>>(level_, props_.rho / dt, 0.5 * props_.mu, bc, options_.solver);
    }
    helmholtz_dt_ = dt;
  }
  return *helmholtz_[c];
}

template <int D>
CellPoisson<D>& INSLevelIntegrator<D>::predictor_helmholtz(int c, double dt) {
  // (2ρ/Δt − μL) w_c = rhs with the velocity conditions of component c (at t^{n+½}), for the predictor.
  if (!predictor_[c] || dt != predictor_dt_) {
    for (int k = 0; k < D; ++k)
      predictor_[k] = std::make_unique<CellPoisson<D>>(level_, 2.0 * props_.rho / dt, props_.mu, vel_bc_[k],
                                                       options_.solver);
    predictor_dt_ = dt;
  }
  return *predictor_[c];
}

template <int D>
void INSLevelIntegrator<D>::step(double t, double dt) {
  stats_ = StepStats{};
  {
    // Advective CFL limit, checked before the state is touched: a step past it would blow up.
    double umax = 0;
    for (int c = 0; c < D; ++c) umax = std::max(umax, u_.max_abs(c));
    if (!std::isfinite(umax))
      throw Error("INSLevelIntegrator: the velocity is not finite at t = " + std::to_string(t));
    const double cfl = courant_number(dt), dt_max = options_.max_cfl * dt / std::max(cfl, 1e-300);
    if (!(dt > 0) || cfl > options_.max_cfl)
      throw InputError("time.dt = " + std::to_string(dt) + " at t = " + std::to_string(t) +
                       " gives an advective Courant number max|u| dt/h = " + std::to_string(cfl) + " above " +
                       std::to_string(options_.max_cfl) + "; lower time.dt or time.cfl below " +
                       std::to_string(dt_max) + " s (time.dt), or set time.cfl_violation = \"reduce\"");
  }
  if (!have_pressure_) {
    // The initial pressure (§2.5): take the first step with the latest p^{1/2} as p^{-1/2}, a few times.
    LevelData<D> u0(level_.layout, level_.owners, D, 0, level_.comm);
    u0.copy_from(u_, 0, 0, D);
    for (int k = 0; k < options_.initial_pressure_iterations; ++k) {
      advance(t, dt);
      u_.copy_from(u0, 0, 0, D);
    }
    have_pressure_ = true;
  }
  advance(t, dt);
  have_previous_N_ = true;
  time_ = t + dt;
  for (int c = 0; c < D; ++c)
    if (!std::isfinite(u_.max_abs(c)))
      throw Error(
          "INSLevelIntegrator: the velocity became non-finite in the step to t = " + std::to_string(t + dt) +
          " (dt = " + std::to_string(dt) + "); lower time.dt/time.cfl or check the boundary data");
}

template <int D>
void INSLevelIntegrator<D>::advance(double t, double dt) {
  const double rho = props_.rho, mu = props_.mu;
  const auto dx = level_.geom.spacing();
  const double th = t + 0.5 * dt;
  dt_ = dt;
  // The divergences the projections remove are O(h²) small: their solves stop at a residual that is
  // rel_tol of the natural size of a divergence, |u|/h per cell, rather than of the divergence itself.
  double umax = 0, hmin = dx[0];
  for (int c = 0; c < D; ++c) umax = std::max(umax, u_.max_abs(c));
  for (int d = 1; d < D; ++d) hmin = std::min(hmin, dx[d]);
  const double div_scale = std::max(umax, 1e-30) / hmin * std::sqrt(static_cast<double>(level_.num_cells()));
  fill_velocity_ghosts(u_, t);
  fill_scalar_ghosts(p_, p_bc_, t - 0.5 * dt);
  gradient(p_, 0, grad_, 0, level_);     // G p^{n−½}
  laplacian(u_, 0, lap_, 0, D, level_);  // L u^n
  if (options_.fringe_width > 0) add_fringe_force(t, dt);
  // The body force of this step: f^{n+½} plus the fringe force.
  auto force = [&](int li, const IntVect<D>& i, int c) {
    double f = force_ ? force_->patch(li)(i, c) : 0.0;
    if (options_.fringe_width > 0) f += fringe_.patch(li)(i, c);
    return f;
  };
  const bool godunov =
      options_.scheme == AdvectionScheme::godunov_xsppm7 || options_.scheme == AdvectionScheme::godunov_ppm;
  {
    Stopwatch w(stats_.advection_s);
    // Cell values pushed half a step by the non-advective terms, so the traced face states are at
    // t^{n+½} to second order: q = u + (Δt/2ρ)(−Gp + μLu + f), or with the viscous term implicit
    // (INSOptions::implicit_predictor_above) (2ρ/Δt − μL) w = (2ρ/Δt) u and q = w + (Δt/2ρ)(−Gp + f).
    const bool implicit = implicit_predictor(dt);
    for (int li = 0; li < u_.num_local(); ++li) {
      const CellData<D>& u = u_.patch(li);
      CellData<D>& q = q_pred_.patch(li);
      CellData<D>& r = rhs_.patch(li);
      for (int c = 0; c < D; ++c)
        amr::for_each_cell(u.box(), [&](const IntVect<D>& i) {
          if (implicit) {
            r(i, c) = 2.0 * rho / dt * u(i, c);
            q(i, c) = u(i, c);
          } else {
            const double s = -grad_.patch(li)(i, c) + mu * lap_.patch(li)(i, c) + force(li, i, c);
            q(i, c) = u(i, c) + 0.5 * dt / rho * s;
          }
        });
    }
  }
  if (implicit_predictor(dt)) {
    {
      Stopwatch w(stats_.helmholtz_s);
      for (int c = 0; c < D; ++c)
        stats_.helmholtz_iterations += predictor_helmholtz(c, dt).solve(q_pred_, rhs_, th, c, c).iterations;
    }
    // The pressure gradient and force stay explicit: inside the solve, L would act on the O(h)
    // boundary layer of the lagged pressure gradient (NUMERICS §2.2) and cost accuracy at the sides.
    for (int li = 0; li < u_.num_local(); ++li)
      for (int c = 0; c < D; ++c)
        amr::for_each_cell(u_.patch(li).box(), [&](const IntVect<D>& i) {
          q_pred_.patch(li)(i, c) += 0.5 * dt / rho * (-grad_.patch(li)(i, c) + force(li, i, c));
        });
  }
  fill_velocity_ghosts(q_pred_, th);
  {
    Stopwatch w(stats_.advection_s);
    if (options_.scheme != AdvectionScheme::none) {
      // Advective velocity at t^{n+½}: normal face states, upwinded by the face average of u^n ...
      normal_.resize(u_.num_local());
      average_to_faces(u_, 0, u_guess_);
      set_face_boundary_values(u_guess_, t);
      for (int li = 0; li < u_.num_local(); ++li) {
        const amr::FaceData<D> guess = u_guess_.patch(li);
        amr::FaceData<D> faces(u_.patch(li).box(), D, 0);
        if (godunov) {
          trace_normal_states<D>(options_.scheme, q_pred_.patch(li), u_.patch(li), dt, dx, normal_[li]);
          upwind_face_states<D>(normal_[li], guess, dt, dx, faces);
        } else {
          predict_face_states<D>(options_.scheme, q_pred_.patch(li), u_.patch(li), guess, dt, dx, faces);
        }
        for (int d = 0; d < D; ++d) {
          CellData<D>& out = u_adv_[d].patch(li);
          amr::for_each_cell(out.box(), [&](const IntVect<D>& i) { out(i) = faces[d](i, d); });
        }
      }
      set_face_boundary_values(u_adv_, th);
    }
  }
  if (options_.scheme != AdvectionScheme::none) {
    Stopwatch w(stats_.mac_s);
    // ... made discretely divergence-free: L φ = D·u_adv, u_adv −= G_face φ (φ = 0 on traction faces).
    face_divergence(u_adv_, div_, 0, level_);
    axpby(-1.0, div_, 0, 0.0, div_, 0, div_, 0, 1);
    poisson_->set_abs_tol(options_.solver.rel_tol * div_scale);
    phi_data_ = PhiData::zero;
    phi_.fill(0.0);
    stats_.mac_iterations = poisson_->solve(phi_, div_, th).iterations;
    fill_scalar_ghosts(phi_, phi_bc_, th);
    subtract_face_gradient(u_adv_, 1.0, phi_, level_);
    set_face_boundary_values(u_adv_, th);
  }
  {
    Stopwatch w(stats_.advection_s);
    // N^{n+½} patch by patch; at a side where a component is Dirichlet its face state is the boundary
    // value (the face velocity there is the boundary velocity, set above).
    const bool centered = options_.scheme == AdvectionScheme::centered;
    LevelData<D>& N_out = centered ? N_now_ : N_;
    if (options_.scheme == AdvectionScheme::none) {
      N_.fill(0.0);
    } else {
      const auto& geom = level_.geom;
      const double tq = centered ? t : th;
      for (int li = 0; li < u_.num_local(); ++li) {
        const amr::FaceData<D> adv = u_adv_.patch(li);
        const CellData<D>& q = centered ? u_.patch(li) : q_pred_.patch(li);
        amr::FaceData<D> q_face(q.box(), D, 0);
        if (godunov)  // the normal states of q_pred traced above, upwinded with the projected u_adv
          upwind_face_states<D>(normal_[li], adv, dt, dx, q_face);
        else
          predict_face_states<D>(options_.scheme, q, u_.patch(li), adv, dt, dx, q_face);
        for_each_boundary_face(q.box(), geom, [&](int a, int side, const IntVect<D>& i) {
          const auto x = face_center(geom, i, a, side);
          const IntVect<D> f = i + IntVect<D>::unit(a) * side;
          for (int c = 0; c < D; ++c) {
            const FaceBc b = vel_bc_[c](a, side, x, tq);
            if (b.type == BcType::dirichlet) q_face[a](f, c) = b.value;
          }
        });
        advection_term<D>(AdvectionForm::advective, adv, q_face, dx, N_out.patch(li));
      }
    }
    if (centered) {
      // The centred term has no time extrapolation: N^{n+½} = (3/2) N^n − (1/2) N^{n−1} (Adams–Bashforth).
      if (have_previous_N_)
        axpby(1.5, N_now_, 0, -0.5, N_prev_, 0, N_, 0, D);
      else
        N_.copy_from(N_now_, 0, 0, D);
      N_prev_.copy_from(N_now_, 0, 0, D);
    }
  }
  // (2.52): (ρ/Δt − (μ/2)L) u* = (ρ/Δt) u^n + (μ/2) L u^n − ρ N − G p^{n−½} + f.
  for (int li = 0; li < u_.num_local(); ++li) {
    CellData<D>& r = rhs_.patch(li);
    for (int c = 0; c < D; ++c)
      amr::for_each_cell(r.box(), [&](const IntVect<D>& i) {
        r(i, c) = rho / dt * u_.patch(li)(i, c) + 0.5 * mu * lap_.patch(li)(i, c) - rho * N_.patch(li)(i, c) -
                  grad_.patch(li)(i, c) + force(li, i, c);
      });
  }
  {
    Stopwatch w(stats_.helmholtz_s);
    phi_data_ = PhiData::increment;
    fill_scalar_ghosts(phi_inc_, phi_bc_, t - 0.5 * dt);  // the lagged increment, at its own time
    build_tangential_correction(phi_inc_, dt);
    u_star_.copy_from(u_, 0, 0, D);
    for (int c = 0; c < D; ++c)
      stats_.helmholtz_iterations += helmholtz(c, dt).solve(u_star_, rhs_, t + dt, c, c).iterations;
    // (2.54): the same without the pressure gradient, corrected with the lagged φ̃ of (2.55).
    for (int li = 0; li < rhs_.num_local(); ++li) {
      CellData<D>& r = rhs_.patch(li);
      for (int c = 0; c < D; ++c)
        amr::for_each_cell(r.box(), [&](const IntVect<D>& i) { r(i, c) += grad_.patch(li)(i, c); });
    }
    phi_data_ = PhiData::full;
    fill_scalar_ghosts(phi_full_, phi_bc_, t - 0.5 * dt);
    build_tangential_correction(phi_full_, dt);
    u_tilde_.copy_from(u_star_, 0, 0, D);
    for (int c = 0; c < D; ++c)
      stats_.helmholtz_iterations += helmholtz(c, dt).solve(u_tilde_, rhs_, t + dt, c, c).iterations;
    use_correction_ = false;
  }
  {
    Stopwatch w(stats_.projection_s);
    // (2.53), (2.48): L φ = (ρ/Δt) D·u*, u^{n+1} = u* − (Δt/ρ) G φ; φ = p_b^{n+½} − p_b^{n−½} on traction
    // faces.
    fill_velocity_ghosts(u_star_, t + dt);
    divergence(u_star_, 0, div_, 0, level_);
    axpby(-rho / dt, div_, 0, 0.0, div_, 0, div_, 0, 1);
    poisson_->set_abs_tol(options_.solver.rel_tol * div_scale * rho / dt);
    phi_data_ = PhiData::increment;
    stats_.projection_iterations = poisson_->solve(phi_inc_, div_, th).iterations;
    fill_scalar_ghosts(phi_inc_, phi_bc_, th);
    gradient(phi_inc_, 0, grad_, 0, level_);
    axpby(1.0, u_star_, 0, -dt / rho, grad_, 0, u_, 0, D);
  }
  {
    Stopwatch w(stats_.pressure_s);
    // (2.55), (2.56): L φ̃ = (ρ/Δt) D·ũ*, p^{n+½} = (I − (Δt/ρ)(μ/2) L) φ̃; φ̃ = p_b^{n+½} on traction faces.
    fill_velocity_ghosts(u_tilde_, t + dt);
    divergence(u_tilde_, 0, div_, 0, level_);
    axpby(-rho / dt, div_, 0, 0.0, div_, 0, div_, 0, 1);
    phi_data_ = PhiData::full;
    stats_.pressure_iterations = poisson_->solve(phi_full_, div_, th).iterations;
    fill_scalar_ghosts(phi_full_, phi_bc_, th);
    laplacian(phi_full_, 0, lap_, 0, 1, level_);
    axpby(1.0, phi_full_, 0, -0.5 * dt * mu / rho, lap_, 0, p_, 0, 1);
  }
}

template <int D>
double INSLevelIntegrator<D>::max_divergence() {
  fill_velocity_ghosts(u_, time_);
  divergence(u_, 0, div_, 0, level_);
  return div_.max_abs(0);
}

template <int D>
double INSLevelIntegrator<D>::courant_number(double dt) const {
  double umax = 0, hmin = level_.geom.dx(0);
  for (int c = 0; c < D; ++c) umax = std::max(umax, u_.max_abs(c));
  for (int d = 1; d < D; ++d) hmin = std::min(hmin, level_.geom.dx(d));
  return umax * dt / hmin;
}

template <int D>
double INSLevelIntegrator<D>::viscous_number(double dt) const {
  double hmin = level_.geom.dx(0);
  for (int d = 1; d < D; ++d) hmin = std::min(hmin, level_.geom.dx(d));
  return props_.mu / props_.rho * dt / (hmin * hmin);
}

template <int D>
bool INSLevelIntegrator<D>::implicit_predictor(double dt) const {
  return options_.scheme != AdvectionScheme::none && viscous_number(dt) > options_.implicit_predictor_above;
}

template class INSLevelIntegrator<2>;
template class INSLevelIntegrator<3>;

}  // namespace valveflow::fluid
