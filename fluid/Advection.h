// Explicit second-order Godunov advection on one level (paper §2.5, N^{n+½} in (2.52) and (2.54)):
// face states q^{n+½} by a normal predictor (xsPPM7 or PPM edge values traced with the cell-centred
// normal velocity, docs/numerics.md §7) plus the transverse corrections of corner transport upwind (Colella
// 1990), upwinded with the advective face velocity u_adv at t^{n+½}; then the advection term
// N = ∇·(u_adv q) or (u_adv·∇) q as a cell-centred array. A centred second-order scheme and `none`
// share the entry point.
//
// Ghost cells of q and u are filled by the caller (amr::fill_ghosts); advection_ghost_width() says how
// many are needed. u_adv must hold values on the faces of every patch and one face layer beyond it
// (FaceData ghost ≥ 1), because the transverse corrections reach one cell outside the patch.
#pragma once

#include <array>
#include <vector>

#include "amr/CellData.h"
#include "amr/Level.h"
#include "amr/LevelData.h"

namespace valveflow::fluid {

enum class AdvectionScheme { godunov_xsppm7, godunov_ppm, centered, none };

// conservative: N = ∇·(u_adv q); advective: N = (u_adv·∇) q with cell-averaged face velocities.
enum class AdvectionForm { conservative, advective };

// Ghost cells of q and u that a scheme reads: 4 for xsPPM7, 3 for PPM, 1 for centred, 0 for none.
int advection_ghost_width(AdvectionScheme scheme);

// Face states q^{n+½} on every face of one patch (q_face on q.box(), q.ncomp() components, any ghost).
// u: cell-centred velocity (D components) used to trace; u_adv: advective velocity on faces, the
// upwind direction. Also the predictor of the advective velocity itself: with q = u and u_adv the
// face average of u it extrapolates u to faces at t^{n+½}, before the MAC projection.
template <int D>
void predict_face_states(AdvectionScheme scheme, const amr::CellData<D>& q, const amr::CellData<D>& u,
                         const amr::FaceData<D>& u_adv, double dt, const std::array<double, D>& dx,
                         amr::FaceData<D>& q_face);

// The Godunov prediction in two parts, for callers that predict the same q with two advective
// velocities (the integrator: the advective velocity before its MAC projection, then the advected
// velocity after it). The normal predictor depends on q and u only: for each axis d, normal[d] holds, on
// the patch grown by one cell, the states traced from each cell to its low face along d (component 2c)
// and to its high face (2c + 1). trace_normal_states (re)defines normal for q's patch; Godunov schemes
// only. upwind_face_states adds the transverse corrections and the upwind choice with u_adv; together
// they give exactly predict_face_states.
template <int D>
using NormalStates = std::array<amr::CellData<D>, D>;
template <int D>
void trace_normal_states(AdvectionScheme scheme, const amr::CellData<D>& q, const amr::CellData<D>& u,
                         double dt, const std::array<double, D>& dx, NormalStates<D>& normal);
template <int D>
void upwind_face_states(const NormalStates<D>& normal, const amr::FaceData<D>& u_adv, double dt,
                        const std::array<double, D>& dx, amr::FaceData<D>& q_face);

// N on the valid cells of one patch from face velocities and face states.
template <int D>
void advection_term(AdvectionForm form, const amr::FaceData<D>& u_adv, const amr::FaceData<D>& q_face,
                    const std::array<double, D>& dx, amr::CellData<D>& N);

// The entry point of the integrator: N for all components of q on every local patch of a level.
// u_adv[li] belongs to local patch li. For `none` N is set to zero and nothing else is done.
template <int D>
void advect(AdvectionScheme scheme, AdvectionForm form, const amr::Level<D>& level,
            const amr::LevelData<D>& q, const amr::LevelData<D>& u,
            const std::vector<amr::FaceData<D>>& u_adv, double dt, amr::LevelData<D>& N);

}  // namespace valveflow::fluid
