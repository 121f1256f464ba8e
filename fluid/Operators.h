// Cell-centred finite-difference operators of the paper §2.4 on one level: the gradient G, the
// divergence D·, the Laplacian L (L ≠ D·G), and the face ("MAC") divergence. Every operator reads
// ghost cells, which the caller fills first (amr::fill_ghosts); every one is a free function that
// loops over the valid cells of each local patch.
#pragma once

#include "amr/Level.h"
#include "amr/LevelData.h"

namespace valveflow::fluid {

// (Gψ)_d = (ψ_{i+e_d} − ψ_{i−e_d}) / 2h_d, into components [gc, gc+D) of g. Needs 1 ghost.
template <int D>
void gradient(const amr::LevelData<D>& psi, int pc, amr::LevelData<D>& g, int gc, const amr::Level<D>& level);

// (D·u) = Σ_d (u_d,{i+e_d} − u_d,{i−e_d}) / 2h_d, i.e. the difference of face averages
// ½(u_i + u_{i±e_d}); components [uc, uc+D) of u into component dc of div. Needs 1 ghost.
template <int D>
void divergence(const amr::LevelData<D>& u, int uc, amr::LevelData<D>& div, int dc,
                const amr::Level<D>& level);

// (Lψ) = Σ_d (ψ_{i+e_d} − 2ψ_i + ψ_{i−e_d}) / h_d², for ncomp components from pc into lc. Needs 1 ghost.
template <int D>
void laplacian(const amr::LevelData<D>& psi, int pc, amr::LevelData<D>& lap, int lc, int ncomp,
               const amr::Level<D>& level);

// out = a·x + b·y on valid cells, component by component (x, y, out may alias).
template <int D>
void axpby(double a, const amr::LevelData<D>& x, int xc, double b, const amr::LevelData<D>& y, int yc,
           amr::LevelData<D>& out, int oc, int ncomp);

// out = (a·x + b·y) + c·z on valid cells, rounded as axpby(a, x, b, y) then axpby(1, ·, c, z) would
// (z and out may alias: the integrator forms its right side in the field that holds N).
template <int D>
void axpbypcz(double a, const amr::LevelData<D>& x, int xc, double b, const amr::LevelData<D>& y, int yc,
              double c, const amr::LevelData<D>& z, int zc, amr::LevelData<D>& out, int oc, int ncomp);

}  // namespace valveflow::fluid
