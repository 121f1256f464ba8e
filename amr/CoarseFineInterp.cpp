#include "amr/CoarseFineInterp.h"

#include <algorithm>
#include <array>
#include <sstream>
#include <string>
#include <tuple>

#include "amr/Error.h"

namespace valveflow::amr {

namespace {

// One-dimensional stencil candidates along one axis, in coarse cells relative to the coarse cell
// that contains the ghost cell: nodes first, first+1, ..., first+n-1. `level` grades them:
// 0 centred quadratic, 1 one-sided quadratic, 2 linear, 3 constant.
struct Candidate {
  int first;
  int n;
  int level;
};

// The six candidates of an axis; "toward" is the side of the ghost cell's offset xi from the coarse
// centre, which is never zero for even R.
std::array<Candidate, 6> candidates(double xi) {
  const bool up = xi > 0;
  return {{{-1, 3, 0},
           {up ? 0 : -2, 3, 1},
           {up ? -2 : 0, 3, 1},
           {up ? 0 : -1, 2, 2},
           {up ? -1 : 0, 2, 2},
           {0, 1, 3}}};
}

// All combinations of candidate indices over k axes, best first: lowest worst level, then fewest
// axes away from the centred stencil, then lowest total level. Computed once per k.
const std::vector<std::array<int, 3>>& combinations(int k) {
  static const auto make = [](int n) {
    static constexpr int level[6] = {0, 1, 1, 2, 2, 3};
    std::vector<std::array<int, 3>> all;
    const int total = n == 0 ? 1 : (n == 1 ? 6 : (n == 2 ? 36 : 216));
    for (int m = 0; m < total; ++m) {
      std::array<int, 3> c{0, 0, 0};
      for (int a = 0, r = m; a < n; ++a, r /= 6) c[a] = r % 6;
      all.push_back(c);
    }
    auto key = [n](const std::array<int, 3>& c) {
      int worst = 0, moved = 0, sum = 0;
      for (int a = 0; a < n; ++a) {
        worst = std::max(worst, level[c[a]]);
        moved += level[c[a]] > 0;
        sum += level[c[a]];
      }
      return std::make_tuple(worst, moved, sum);
    };
    std::stable_sort(all.begin(), all.end(), [&](const auto& a, const auto& b) { return key(a) < key(b); });
    return all;
  };
  static const std::vector<std::array<int, 3>> table[4] = {make(0), make(1), make(2), make(3)};
  return table[k];
}

// Lagrange weights of the nodes first, ..., first+n-1 evaluated at xi.
std::array<double, 3> lagrange(const Candidate& c, double xi) {
  std::array<double, 3> w{0, 0, 0};
  for (int j = 0; j < c.n; ++j) {
    double v = 1;
    for (int m = 0; m < c.n; ++m)
      if (m != j) v *= (xi - (c.first + m)) / static_cast<double>(j - m);
    w[j] = v;
  }
  return w;
}

template <int D>
void check_levels(const Level<D>& coarse, const Level<D>& fine, int ghost) {
  const int R = fine.ratio;
  if (R != 2 && R != 4)
    throw Error("CoarseFineInterp: refinement ratio " + std::to_string(R) + " is not supported; use 2 or 4");
  if (ghost < 1)
    throw Error("CoarseFineInterp: ghost depth must be at least 1, got " + std::to_string(ghost));
  if (!(fine.geom.domain == coarse.geom.domain.refine(R)) || fine.geom.periodic != coarse.geom.periodic)
    throw Error("CoarseFineInterp: the fine domain must be the coarse domain refined by the ratio " +
                std::to_string(R) + ", with the same periodicity");
  for (int b = 0; b < fine.size(); ++b) {
    const Box<D>& B = fine.layout[b];
    bool wide = true;
    for (int d = 0; d < D; ++d) wide = wide && B.size(d) >= 2;
    if (!B.coarsenable(R) || !wide || !fine.geom.domain.contains(B)) {
      std::ostringstream os;
      os << "CoarseFineInterp: fine box " << b << " " << B
         << " must lie in the domain, be at least 2 cells wide "
         << "and have its lower corner and size multiples of the ratio " << R;
      throw Error(os.str());
    }
  }
}

// Marks the cells of T that hold a usable coarse value: a coarse valid cell (or its periodic image)
// that is not covered by the coarsened fine level.
template <int D>
std::vector<char> usable_mask(const Box<D>& T, const Level<D>& coarse, const Level<D>& fine,
                              const std::vector<IntVect<D>>& shifts) {
  std::vector<char> m(static_cast<std::size_t>(T.num_cells()), 0);
  auto paint = [&](const Box<D>& region, char v) {
    const Box<D> r = region & T;
    for_each_cell(r, [&](const IntVect<D>& i) {
      std::ptrdiff_t o = 0, s = 1;
      for (int d = 0; d < D; ++d) {
        o += (i[d] - T.lo[d]) * s;
        s *= T.size(d);
      }
      m[o] = v;
    });
  };
  for (const auto& s : shifts)
    for (const auto& C : coarse.layout) paint(C.shift(s), 1);
  for (const auto& s : shifts)
    for (const auto& F : fine.layout) paint(F.coarsen(fine.ratio).shift(s), 0);
  return m;
}

}  // namespace

template <int D>
CoarseFineInterp<D>::CoarseFineInterp(const Level<D>& coarse, const Level<D>& fine, int ghost)
    : ratio_(fine.ratio),
      ghost_(ghost),
      coarse_layout_(coarse.layout),
      fine_layout_(fine.layout),
      fine_owners_(fine.owners),
      comm_(fine.comm) {
  check_levels(coarse, fine, ghost);
  BoxList<D> temp;
  for (const auto& B : fine.layout) temp.push_back(B.grow(ghost).coarsen(ratio_).grow(2));
  temp_layout_ = Layout<D>(temp);
  std::vector<BoxList<D>> regions(temp.size());
  for (std::size_t b = 0; b < temp.size(); ++b) regions[b] = {temp[b]};
  plan_ = CopyPlan<D>(coarse.layout, coarse.owners, temp_layout_, fine.owners, regions, &coarse.geom, comm_);

  std::int64_t cells = 0, degraded = 0;
  for (int b = 0; b < fine.size(); ++b) {
    if (!fine.owns(b)) continue;
    BoxStencils& s = local_.emplace_back();
    build_box(b, coarse, fine, s, degraded);
    cells += static_cast<std::int64_t>(s.targets.size());
  }
  num_cf_cells_ = comm_.sum(cells);
  num_degraded_ = comm_.sum(degraded);
}

template <int D>
void CoarseFineInterp<D>::build_box(int b, const Level<D>& coarse, const Level<D>& fine, BoxStencils& out,
                                    std::int64_t& degraded) const {
  const int R = ratio_;
  const Box<D>& B = fine.layout[b];
  const Box<D>& T = temp_layout_[b];
  const auto fine_shifts = CopyPlan<D>::periodic_shifts(&fine.geom);
  const auto mask = usable_mask(T, coarse, fine, CopyPlan<D>::periodic_shifts(&coarse.geom));
  std::array<std::ptrdiff_t, D> tstride;
  for (std::ptrdiff_t d = 0, s = 1; d < D; ++d) {
    tstride[d] = s;
    s *= T.size(static_cast<int>(d));
  }
  auto toff = [&](const IntVect<D>& c) {
    std::ptrdiff_t o = 0;
    for (int d = 0; d < D; ++d) o += (c[d] - T.lo[d]) * tstride[d];
    return o;
  };
  auto usable = [&](const IntVect<D>& c) { return T.contains(c) && mask[toff(c)]; };

  // CF ghost cells: the ghost layers minus every fine box and periodic image, inside the domain
  // extended across periodic sides.
  BoxList<D> region = subtract(B.grow(ghost_), B);
  for (const auto& s : fine_shifts)
    for (const auto& F : fine.layout) region = subtract(region, F.shift(s));
  Box<D> ext = fine.geom.domain;
  for (int d = 0; d < D; ++d)
    if (fine.geom.periodic[d]) ext = ext.grow(d, ghost_);
  region = intersect(region, ext);

  for (const auto& rb : region)
    for_each_cell(rb, [&](const IntVect<D>& g) {
      int nout = 0, dn = 0, depth = 0, side = 0;
      for (int d = 0; d < D; ++d) {
        if (g[d] < B.lo[d] || g[d] > B.hi[d]) {
          ++nout;
          dn = d;
          side = g[d] > B.hi[d];
          depth = side ? g[d] - B.hi[d] : B.lo[d] - g[d];
        }
      }
      // Normal step (docs/numerics.md §8.1 step 2) for ghosts in the first coarse layer beside one face;
      // full coarse interpolation elsewhere (deeper layers, edges, corners).
      const bool normal = nout == 1 && depth <= R;
      const IntVect<D> cg = coarsen(g, R);
      std::array<int, 3> axes{};
      std::array<double, 3> xi{};
      int k = 0;
      for (int d = 0; d < D; ++d) {
        if (normal && d == dn) continue;
        axes[k] = d;
        xi[k] = (g[d] + 0.5) / R - (cg[d] + 0.5);  // offset from the coarse centre, in coarse cells
        ++k;
      }
      std::array<std::array<Candidate, 6>, 3> cand;
      for (int a = 0; a < k; ++a) cand[a] = candidates(xi[a]);

      const std::array<int, 3>* chosen = nullptr;
      for (const auto& combo : combinations(k)) {
        bool ok = true;
        std::array<int, 3> n{1, 1, 1};
        for (int a = 0; a < k; ++a) n[a] = cand[a][combo[a]].n;
        for (int i2 = 0; i2 < n[2] && ok; ++i2)
          for (int i1 = 0; i1 < n[1] && ok; ++i1)
            for (int i0 = 0; i0 < n[0] && ok; ++i0) {
              const int idx[3] = {i0, i1, i2};
              IntVect<D> c = cg;
              for (int a = 0; a < k; ++a) c[axes[a]] += cand[a][combo[a]].first + idx[a];
              ok = usable(c);
            }
        if (ok) {
          chosen = &combo;
          break;
        }
      }
      if (!chosen) {
        std::ostringstream os;
        os << "CoarseFineInterp: no usable coarse cell under fine ghost cell " << g << " of fine box " << b
           << " " << B << "; the fine level must be properly nested in the coarse level";
        throw Error(os.str());
      }
      int worst = 0;
      for (int a = 0; a < k; ++a) worst = std::max(worst, cand[a][(*chosen)[a]].level);
      if (worst >= 2) ++degraded;

      Target t{g, static_cast<int>(out.coarse.size()), 0, static_cast<int>(out.fine.size()), 0};
      double wc = 1;
      if (normal) {
        // Quadratic through the tangentially interpolated coarse value at R/2 fine cells outside the
        // face and the first two fine interior cells at 1/2 and 3/2 inside, evaluated at t.
        const double tt = depth - 0.5;
        wc = (2 * tt + 1) * (2 * tt + 3) / ((R + 1.0) * (R + 3.0));
        const double w1 = (R - 2 * tt) * (2 * tt + 3) / (2.0 * (R + 1));
        const double w2 = -(R - 2 * tt) * (2 * tt + 1) / (2.0 * (R + 3));
        IntVect<D> f1 = g, f2 = g;
        f1[dn] = side ? B.hi[dn] : B.lo[dn];
        f2[dn] = side ? B.hi[dn] - 1 : B.lo[dn] + 1;
        out.fine.push_back({f1, w1});
        out.fine.push_back({f2, w2});
      }
      std::array<std::array<double, 3>, 3> w1d{};
      std::array<int, 3> n{1, 1, 1};
      for (int a = 0; a < k; ++a) {
        const Candidate& c = cand[a][(*chosen)[a]];
        w1d[a] = lagrange(c, xi[a]);
        n[a] = c.n;
      }
      for (int a = k; a < 3; ++a) w1d[a] = {1, 0, 0};
      for (int i2 = 0; i2 < n[2]; ++i2)
        for (int i1 = 0; i1 < n[1]; ++i1)
          for (int i0 = 0; i0 < n[0]; ++i0) {
            const int idx[3] = {i0, i1, i2};
            IntVect<D> c = cg;
            for (int a = 0; a < k; ++a) c[axes[a]] += cand[a][(*chosen)[a]].first + idx[a];
            out.coarse.push_back({toff(c), wc * w1d[0][i0] * w1d[1][i1] * w1d[2][i2]});
          }
      t.end = static_cast<int>(out.coarse.size());
      t.fend = static_cast<int>(out.fine.size());
      out.targets.push_back(t);
    });
}

template <int D>
void CoarseFineInterp<D>::fill(const LevelData<D>& coarse_data, LevelData<D>& fine_data, int c0,
                               int nc) const {
  if (!coarse_data.layout().same_boxes(coarse_layout_) || !fine_data.layout().same_boxes(fine_layout_) ||
      fine_data.owners() != fine_owners_)
    throw Error("CoarseFineInterp::fill: data is not defined on the layouts this interpolator was built for");
  if (fine_data.ghost() < ghost_)
    throw Error("CoarseFineInterp::fill: fine data has " + std::to_string(fine_data.ghost()) +
                " ghost layers, the interpolator fills " + std::to_string(ghost_));
  if (c0 < 0 || nc < 1 || c0 + nc > fine_data.ncomp() || c0 + nc > coarse_data.ncomp())
    throw Error("CoarseFineInterp::fill: components [" + std::to_string(c0) + ", " + std::to_string(c0 + nc) +
                ") out of range");
  if (!tmp_.defined() || tmp_.ncomp() < nc) tmp_.define(temp_layout_, fine_owners_, nc, 0, comm_);
  plan_.execute(coarse_data, tmp_, c0, 0, nc);
  // Up to four components at once: each its own sum, in the same order of terms, so the chains of
  // adds are independent (the bits are those of one component at a time).
  constexpr int kBlock = 4;
  for (int li = 0; li < fine_data.num_local(); ++li) {
    const BoxStencils& s = local_[li];
    const double* t = tmp_.patch(li).data();
    const std::ptrdiff_t cs = tmp_.patch(li).comp_stride();
    CellData<D>& f = fine_data.patch(li);
    double* const fd = f.data();
    const std::ptrdiff_t fcs = f.comp_stride();
    for (const Target& g : s.targets)
      for (int cb = 0; cb < nc; cb += kBlock) {
        const int m = std::min(kBlock, nc - cb);
        double v[kBlock] = {0, 0, 0, 0};
        for (int i = g.begin; i < g.end; ++i) {
          const double w = s.coarse[i].w;
          const double* tc = t + s.coarse[i].offset + cb * cs;
          for (int c = 0; c < m; ++c) v[c] += w * tc[c * cs];
        }
        for (int i = g.fbegin; i < g.fend; ++i) {
          const double w = s.fine[i].w;
          const double* fc = fd + f.offset(s.fine[i].cell, c0 + cb);
          for (int c = 0; c < m; ++c) v[c] += w * fc[c * fcs];
        }
        double* out = fd + f.offset(g.cell, c0 + cb);
        for (int c = 0; c < m; ++c) out[c * fcs] = v[c];
      }
  }
}

template <int D>
std::vector<typename CoarseFineInterp<D>::GhostStencil> CoarseFineInterp<D>::stencils(int li) const {
  // Box index of local box li, and the strides of its temporary coarse patch (offsets -> cells).
  int b = -1;
  for (int k = 0, seen = 0; k < static_cast<int>(fine_owners_.size()); ++k)
    if (fine_owners_[k] == comm_.rank() && seen++ == li) {
      b = k;
      break;
    }
  if (b < 0 || li >= static_cast<int>(local_.size()))
    throw Error("CoarseFineInterp::stencils: local box " + std::to_string(li) +
                " does not exist on this rank");
  const Box<D>& T = temp_layout_[b];
  const BoxStencils& s = local_[li];
  std::vector<GhostStencil> out;
  out.reserve(s.targets.size());
  for (const Target& t : s.targets) {
    GhostStencil& g = out.emplace_back();
    g.cell = t.cell;
    for (int i = t.begin; i < t.end; ++i) {
      IntVect<D> c;
      std::ptrdiff_t o = s.coarse[i].offset;
      for (int d = 0; d < D; ++d) {
        c[d] = T.lo[d] + static_cast<int>(o % T.size(d));
        o /= T.size(d);
      }
      g.coarse.emplace_back(c, s.coarse[i].w);
    }
    for (int i = t.fbegin; i < t.fend; ++i) g.fine.emplace_back(s.fine[i].cell, s.fine[i].w);
  }
  return out;
}

template class CoarseFineInterp<2>;
template class CoarseFineInterp<3>;

}  // namespace valveflow::amr
