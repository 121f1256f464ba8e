// Spreading (2.12) and interpolation (2.13) between Lagrangian nodes and the cell-centred fields of a
// hierarchy, with the same weights (ib/Kernel.h, Eqs. (2.14)–(2.15)):
//   f(x_c) += Σ_q F_q δ_h(x_c, X_q)                  (F_q a nodal force: the density times Δq Δr Δs)
//   U(X_q)  = Σ_c u(x_c) δ_h(x_c, X_q) h_x h_y h_z
// Each node acts on one level: the finest whose boxes hold its whole kernel support (level 0 always
// does). Nodes are replicated: every rank has every node. Each rank spreads into and interpolates from
// the valid cells of its own patches only — a cell belongs to one patch, so no ghost cell is written
// and nothing needs summing afterwards — and interpolation adds up the ranks' parts (MPI_Allreduce).
// The support box is found by the level's BoxSearch, so the work is O(nodes × support), not
// O(nodes × boxes). Periodic axes wrap the support; a walled axis takes the boundary-modified weights
// (Peskin4) or refuses a support that would leave it (the other kernels).
//
// spread and interpolate are adjoint: Σ_c f_c u_c h^D = Σ_q F_q · U_q for any F and u (tested).
#pragma once

#include <mpi.h>

#include <array>
#include <cmath>
#include <vector>

#include "amr/BoxList.h"
#include "amr/BoxSearch.h"
#include "amr/Hierarchy.h"
#include "amr/LevelData.h"
#include "amr/Loop.h"
#include "ib/Kernel.h"

namespace valveflow::ib {

template <int D>
using Point = std::array<double, D>;

template <int D, class K>
class Transfer {
 public:
  explicit Transfer(const amr::Hierarchy<D>& h) : h_(h) {
    for (int l = 0; l < h.num_levels(); ++l) search_.emplace_back(h.level(l).layout.boxes());
  }

  // The support of X on level l: per axis the first cell (level index) and the weights.
  struct Support {
    std::array<AxisWeights<K>, D> axis;
    amr::Box<D> box;  // unwrapped: may reach beyond a periodic side
  };
  Support support(const Point<D>& X, int l) const {
    const amr::Geometry<D>& g = h_.geometry(l);
    Support s;
    for (int d = 0; d < D; ++d) {
      double x = X[d];
      if (g.periodic[d]) {  // into [lo, hi): positions are not wrapped (ib/Structure.h)
        const double L = g.prob_hi[d] - g.prob_lo[d];
        x = g.prob_lo[d] + std::fmod(std::fmod(x - g.prob_lo[d], L) + L, L);
      }
      s.axis[d] = axis_weights<K>(x, g.prob_lo[d], g.dx(d), g.domain.size(d), g.periodic[d]);
      s.box.lo[d] = g.domain.lo[d] + s.axis[d].first;
      s.box.hi[d] = s.box.lo[d] + K::support - 1;
    }
    return s;
  }

  // A node's level (the finest whose boxes hold its whole support; level 0 always does) and its
  // support there.
  struct Placement {
    int level = 0;
    Support support;
  };
  Placement place(const Point<D>& X) const {
    for (int l = h_.num_levels() - 1; l > 0; --l) {
      Placement p{l, support(X, l)};
      bool inside = true;
      for_each_piece(l, p.support.box, [&](const amr::Box<D>& piece, const amr::IntVect<D>&) {
        inside = inside && covered(l, piece);
      });
      if (inside) return p;
    }
    return {0, support(X, 0)};
  }
  int level_of(const Point<D>& X) const { return place(X).level; }

  // f[l] (D components, valid cells of this rank's patches) += the spread nodal forces F.
  void spread(const std::vector<Point<D>>& X, const std::vector<Point<D>>& F,
              const std::vector<amr::LevelData<D>*>& f) const {
    for (std::size_t q = 0; q < X.size(); ++q) {
      const Placement p = place(X[q]);
      const amr::Geometry<D>& g = h_.geometry(p.level);
      double vol = 1;
      for (int d = 0; d < D; ++d) vol *= g.dx(d);
      visit(
          p,
          [&](amr::CellData<D>& c, const amr::IntVect<D>& i, double w) {
            for (int k = 0; k < D; ++k) c(i, k) += F[q][k] * w / vol;
          },
          *f[p.level]);
    }
  }

  // U_q: the fields u[l] (D components) at the nodes, on every rank.
  std::vector<Point<D>> interpolate(const std::vector<Point<D>>& X,
                                    const std::vector<const amr::LevelData<D>*>& u) const {
    std::vector<double> sum(X.size() * D, 0.0);
    for (std::size_t q = 0; q < X.size(); ++q) {
      const Placement p = place(X[q]);
      visit(
          p,
          [&](const amr::CellData<D>& c, const amr::IntVect<D>& i, double w) {
            for (int k = 0; k < D; ++k) sum[q * D + k] += c(i, k) * w;
          },
          *u[p.level]);
    }
    MPI_Allreduce(MPI_IN_PLACE, sum.data(), static_cast<int>(sum.size()), MPI_DOUBLE, MPI_SUM,
                  h_.comm().get());
    std::vector<Point<D>> U(X.size());
    for (std::size_t q = 0; q < X.size(); ++q)
      for (int k = 0; k < D; ++k) U[q][k] = sum[q * D + k];
    return U;
  }

 private:
  // The pieces of an unwrapped box inside the domain of level l, each with the shift that takes its
  // cells back to the unwrapped index (periodic images; on walled axes the box is inside already).
  template <class Fn>
  void for_each_piece(int l, const amr::Box<D>& b, Fn&& fn) const {
    const amr::Geometry<D>& g = h_.geometry(l);
    amr::IntVect<D> lo = amr::IntVect<D>::constant(0), hi = amr::IntVect<D>::constant(0);
    for (int d = 0; d < D; ++d)
      if (g.periodic[d]) lo[d] = -1, hi[d] = 1;
    amr::for_each_cell(amr::Box<D>(lo, hi), [&](const amr::IntVect<D>& m) {
      amr::IntVect<D> shift;
      for (int d = 0; d < D; ++d) shift[d] = m[d] * g.domain.size(d);
      const amr::Box<D> piece = b.shift(shift) & g.domain;
      if (!piece.empty()) fn(piece, shift);
    });
  }

  bool covered(int l, const amr::Box<D>& piece) const {
    std::vector<int> near;
    search_[l].intersecting(piece, near);
    amr::BoxList<D> list;
    for (int b : near) list.push_back(h_.level(l).layout[b]);
    return amr::covers(list, piece);
  }

  // fn(patch, cell, w) for the cells of a node's support on its level in this rank's patches of q, w
  // the product of the axis weights.
  template <class Data, class Fn>
  void visit(const Placement& p, Fn&& fn, Data& q) const {
    const int l = p.level;
    const Support& s = p.support;
    const amr::Level<D>& level = h_.level(l);
    std::vector<int> near;
    for_each_piece(l, s.box, [&](const amr::Box<D>& piece, const amr::IntVect<D>& shift) {
      near.clear();
      search_[l].intersecting(piece, near);
      for (int b : near) {
        if (!level.owns(b)) continue;
        auto& patch = q.patch(q.local_index(b));
        amr::for_each_cell(piece & level.layout[b], [&](const amr::IntVect<D>& i) {
          double w = 1;
          for (int d = 0; d < D; ++d) w *= s.axis[d].w[i[d] - shift[d] - s.box.lo[d]];
          fn(patch, i, w);
        });
      }
    });
  }

  const amr::Hierarchy<D>& h_;
  std::vector<amr::BoxSearch<D>> search_;
};

}  // namespace valveflow::ib
