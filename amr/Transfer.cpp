#include "amr/Transfer.h"

#include <algorithm>
#include <cmath>
#include <list>
#include <sstream>
#include <string>
#include <tuple>
#include <type_traits>
#include <vector>

#include "amr/CopyPlan.h"
#include "amr/Error.h"

namespace valveflow::amr {

namespace {

template <int D>
void check_pair(const Level<D>& fine_level, const Level<D>& coarse_level, const char* who,
                bool need_aligned) {
  const int R = fine_level.ratio;
  if (R < 2)
    throw Error(std::string(who) + ": the fine level's refinement ratio must be at least 2, got " +
                std::to_string(R));
  if (!(fine_level.geom.domain == coarse_level.geom.domain.refine(R)))
    throw Error(std::string(who) + ": the fine domain must be the coarse domain refined by the ratio " +
                std::to_string(R));
  if (!need_aligned) return;
  for (int b = 0; b < fine_level.size(); ++b)
    if (!fine_level.layout[b].coarsenable(R)) {
      std::ostringstream os;
      os << who << ": fine box " << b << " " << fine_level.layout[b]
         << " does not cover whole coarse cells; its lower corner and size must be multiples of " << R;
      throw Error(os.str());
    }
}

// Layouts derived from a fine layout by coarsening each box by r and growing it by g, cached by the
// fine layout's id so that the CopyPlan cache (keyed by layout ids) can reuse the plans built on them.
template <int D>
const Layout<D>& derived_layout(const Layout<D>& fine, int r, int g) {
  using Key = std::tuple<std::uint64_t, int, int>;
  static std::list<std::pair<Key, Layout<D>>> cache;
  constexpr std::size_t capacity = 32;
  const Key key{fine.id(), r, g};
  for (auto it = cache.begin(); it != cache.end(); ++it)
    if (it->first == key) {
      cache.splice(cache.begin(), cache, it);
      return cache.front().second;
    }
  BoxList<D> boxes;
  for (const auto& b : fine) boxes.push_back(b.coarsen(r).grow(g));
  cache.emplace_front(key, Layout<D>(std::move(boxes)));
  if (cache.size() > capacity) cache.pop_back();
  return cache.front().second;
}

void check_components(const char* who, int c0, int nc, int na, int nb) {
  if (c0 < 0 || nc < 1 || c0 + nc > na || c0 + nc > nb)
    throw Error(std::string(who) + ": components [" + std::to_string(c0) + ", " + std::to_string(c0 + nc) +
                ") out of range");
}

double minmod(double a, double b) {
  if (a * b <= 0) return 0;
  return std::abs(a) < std::abs(b) ? a : b;
}

// The slope of a coarse cell from its one-sided differences dl and dr, both neighbours present.
double limited_slope(double dl, double dr, RefineLimiter limiter) {
  switch (limiter) {
    case RefineLimiter::minmod:
      return minmod(dl, dr);
    case RefineLimiter::mc:
      return minmod(0.5 * (dl + dr), 2 * minmod(dl, dr));
    case RefineLimiter::none:
    case RefineLimiter::quadratic:
      break;
  }
  return 0.5 * (dl + dr);
}

}  // namespace

template <int D>
void average_down(const LevelData<D>& fine, const Level<D>& fine_level, LevelData<D>& coarse,
                  const Level<D>& coarse_level, int c0, int nc) {
  check_pair(fine_level, coarse_level, "average_down", true);
  check_components("average_down", c0, nc, fine.ncomp(), coarse.ncomp());
  const int R = fine_level.ratio;
  const Layout<D>& cl = derived_layout(fine.layout(), R, 0);
  LevelData<D> avg(cl, fine.owners(), nc, 0, fine.comm());
  double inv = 1;
  for (int d = 0; d < D; ++d) inv /= R;
  for (int li = 0; li < fine.num_local(); ++li) {
    const CellData<D>& f = fine.patch(li);
    CellData<D>& a = avg.patch(li);
    // Fine cells are summed in storage order, so the result does not depend on the distribution.
    // Row by row: a fine row's cells go R at a time into one coarse cell, in the order of a pass over
    // every fine cell (no division or offset per cell).
    // The ratio a compile-time constant where it is 2 or 4 (the inner sum unrolled), else R.
    const auto sum_rows = [&](int c, auto ratio) {
      const int RR = decltype(ratio)::value > 0 ? decltype(ratio)::value : R;
      for_each_row(f.box(), [&](const IntVect<D>& i, int n) {
        const double* __restrict fr = f.data() + f.offset(i, c0 + c);
        double* __restrict ar = &a(coarsen(i, R), c);
        for (int x = 0, cx = 0; x < n; x += RR, ++cx) {
          double s = ar[cx];
          for (int r = 0; r < RR; ++r) s += fr[x + r];
          ar[cx] = s;
        }
      });
    };
    for (int c = 0; c < nc; ++c) {
      if (R == 2)
        sum_rows(c, std::integral_constant<int, 2>{});
      else if (R == 4)
        sum_rows(c, std::integral_constant<int, 4>{});
      else
        sum_rows(c, std::integral_constant<int, 0>{});
      for_each_row(a.box(), [&](const IntVect<D>& i, int n) {
        double* __restrict ar = &a(i, c);
        for (int k = 0; k < n; ++k) ar[k] *= inv;
      });
    }
  }
  CopyPlan<D>::copy_plan(cl, fine.owners(), coarse.layout(), coarse.owners(), 0, nullptr, coarse.comm())
      .execute(avg, coarse, 0, c0, nc);
}

template <int D>
void interpolate_from_coarse(const LevelData<D>& coarse, const Level<D>& coarse_level, LevelData<D>& fine,
                             const Level<D>& fine_level, int c0, int nc, RefineLimiter limiter) {
  check_pair(fine_level, coarse_level, "interpolate_from_coarse", false);
  check_components("interpolate_from_coarse", c0, nc, fine.ncomp(), coarse.ncomp());
  const int R = fine_level.ratio;
  const Geometry<D>& geom = coarse_level.geom;
  // Each fine box's coarse cells plus one layer for the slopes, filled from coarse valid cells.
  const Layout<D>& tl = derived_layout(fine.layout(), R, 1);
  LevelData<D> tmp(tl, fine.owners(), nc, 0, fine.comm());
  CopyPlan<D>::copy_plan(coarse.layout(), coarse.owners(), tl, fine.owners(), 0, &geom, fine.comm())
      .execute(coarse, tmp, c0, 0, nc);
  const auto shifts = CopyPlan<D>::periodic_shifts(&geom);

  for (int li = 0; li < fine.num_local(); ++li) {
    const CellData<D>& t = tmp.patch(li);
    CellData<D>& f = fine.patch(li);
    const Box<D>& T = t.box();
    // Which cells of T the copy filled: coarse valid cells and their periodic images.
    CellData<D> filled(T, 1, 0);
    for (const auto& s : shifts)
      for (const auto& C : coarse.layout()) filled.fill(1.0, C.shift(s), 0, 1);
    const Box<D> cbox = f.box().coarsen(R);
    for_each_cell(cbox, [&](const IntVect<D>& ic) {
      if (filled(ic) == 0) {
        std::ostringstream os;
        os << "interpolate_from_coarse: coarse cell " << ic << " under fine box " << f.box()
           << " is not a valid cell of the coarse level";
        throw Error(os.str());
      }
    });
    // Offset of fine sub-cell k (0..R−1 along an axis) from the coarse centre, in coarse units; a
    // table, so that the fine cells' loop below divides nothing.
    const double xi0 = 0.5 / R - 0.5;
    std::vector<double> xt(R);
    for (int k = 0; k < R; ++k) xt[k] = xi0 + static_cast<double>(k) / R;
    std::vector<double> term(D * R), cross(D * D * R);
    // Where every cell of T was filled (the usual case: away from a non-periodic domain side and
    // from the edge of the coarse level), the neighbours are read through strides, with no test
    // per neighbour; the same arithmetic as the general path below.
    bool all_filled = true;
    for_each_row(T, [&](const IntVect<D>& i, int n) {
      const double* fr = &filled(i);
      for (int k = 0; k < n && all_filled; ++k) all_filled = fr[k] != 0;
    });
    std::array<std::ptrdiff_t, D> st;
    for (int d = 0; d < D; ++d) st[d] = t.stride(d);
    using Slopes = std::array<double, D>;
    using Mixed = std::array<std::array<double, D>, D>;
    // Slopes, curvatures and mixed terms where a neighbour may be missing: one-sided slopes, and no
    // curvature or mixed term that would need it.
    const auto general = [&](const IntVect<D>& ic, int c, double u, Slopes& slope, Slopes& curv,
                             Mixed& mixed) {
      for (int d = 0; d < D; ++d) {
        const IntVect<D> lo = ic - IntVect<D>::unit(d), hi = ic + IntVect<D>::unit(d);
        const bool has_lo = filled(lo) != 0, has_hi = filled(hi) != 0;
        const double dl = has_lo ? u - t(lo, c) : 0, dr = has_hi ? t(hi, c) - u : 0;
        if (has_lo && has_hi) {
          slope[d] = limited_slope(dl, dr, limiter);
        } else {
          slope[d] = has_lo ? dl : dr;  // one-sided beside a wall; zero if neither neighbour exists
        }
      }
      if (limiter == RefineLimiter::quadratic)
        for (int d = 0; d < D; ++d) {
          const IntVect<D> lo = ic - IntVect<D>::unit(d), hi = ic + IntVect<D>::unit(d);
          if (filled(lo) != 0 && filled(hi) != 0) curv[d] = t(hi, c) - 2 * u + t(lo, c);
          for (int e = d + 1; e < D; ++e) {
            const IntVect<D> ue = IntVect<D>::unit(e);
            const IntVect<D> pp = hi + ue, pm = hi - ue, mp = lo + ue, mm = lo - ue;
            if (filled(pp) != 0 && filled(pm) != 0 && filled(mp) != 0 && filled(mm) != 0)
              mixed[d][e] = 0.25 * (t(pp, c) - t(pm, c) - t(mp, c) + t(mm, c));
          }
        }
    };
    // Slopes, curvatures and mixed terms where every neighbour was filled, read through strides from
    // the coarse cell's value u at tp.
    const auto interior = [&](const double* tp, double u, Slopes& slope, Slopes& curv, Mixed& mixed) {
      for (int d = 0; d < D; ++d) {
        const double dl = u - tp[-st[d]], dr = tp[st[d]] - u;
        slope[d] = limited_slope(dl, dr, limiter);
      }
      if (limiter == RefineLimiter::quadratic)
        for (int d = 0; d < D; ++d) {
          curv[d] = tp[st[d]] - 2 * u + tp[-st[d]];
          for (int e = d + 1; e < D; ++e)
            mixed[d][e] =
                0.25 * (tp[st[d] + st[e]] - tp[st[d] - st[e]] - tp[-st[d] + st[e]] + tp[-st[d] - st[e]]);
        }
    };
    // Quadratic terms: the cell average of ½ u_dd ξ² over a fine cell is ½ u_dd (ξ² + 1/(12R²)),
    // over the coarse cell ½ u_dd / 12; their difference keeps the fine mean equal to u_c. The
    // mixed terms u_de ξ_d ξ_e have zero mean over the fine cells of a coarse cell.
    // v = u + Σ_d [slope_d ξ_d + ½ curv_d (ξ_d² + σ) + Σ_{e>d} mixed_de ξ_d ξ_e], the terms
    // tabulated per axis and sub-cell and added in this order.
    const double sub_var = 1.0 / (12.0 * R * R) - 1.0 / 12.0;
    // The ratio a compile-time constant where it is 2 or 4 (the loops over sub-cells unrolled), else R.
    const auto interpolate_cell = [&](const IntVect<D>& ic, int c, double u, const Slopes& slope,
                                      const Slopes& curv, const Mixed& mixed, auto ratio) {
      const int RR = decltype(ratio)::value > 0 ? decltype(ratio)::value : R;
      for (int d = 0; d < D; ++d)
        for (int k = 0; k < RR; ++k) {
          term[d * RR + k] = slope[d] * xt[k] + 0.5 * curv[d] * (xt[k] * xt[k] + sub_var);
          for (int e = d + 1; e < D; ++e) cross[(d * D + e) * RR + k] = mixed[d][e] * xt[k];
        }
      const Box<D> sub = Box<D>(ic, ic).refine(RR) & f.box();
      // Row by row along x; the same sums in the same order as cell by cell.
      for_each_row(sub, [&](const IntVect<D>& i, int n) {
        double* __restrict fr = f.data() + f.offset(i, c0 + c);
        std::array<int, D> k;
        for (int d = 0; d < D; ++d) k[d] = i[d] - ic[d] * RR;
        for (int x = 0; x < n; ++x, ++k[0]) {
          double v = u;
          for (int d = 0; d < D; ++d) {
            v += term[d * RR + k[d]];
            for (int e = d + 1; e < D; ++e) v += cross[(d * D + e) * RR + k[d]] * xt[k[e]];
          }
          fr[x] = v;
        }
      });
    };
    // A fine box of whole coarse cells whose T was filled everywhere (the usual case): the coarse
    // cells row by row and each one's R^D fine cells through strides, with no box per coarse cell —
    // the same slopes and terms, summed in the same order, as interpolate_cell (the same bits); that
    // cost 450 instructions per coarse cell of a 2D level refined by 2, 11 % of a 3-level hierarchy
    // step's (FAC's prolongations, callgrind).
    bool aligned = true;
    for (int d = 0; d < D; ++d)
      aligned = aligned && (f.box().lo[d] % R + R) % R == 0 && ((f.box().hi[d] + 1) % R + R) % R == 0;
    const auto strided = [&](auto ratio) {
      constexpr int RR = decltype(ratio)::value;
      std::array<std::ptrdiff_t, D> fs;
      for (int d = 0; d < D; ++d) fs[d] = f.stride(d);
      double tm[D][RR], cr[D][D][RR];
      for (int c = 0; c < nc; ++c)
        for_each_row(cbox, [&](const IntVect<D>& ic0, int n) {
          const double* tp = t.data() + t.offset(ic0, c);
          double* fp = f.data() + f.offset(ic0 * RR, c0 + c);
          for (int x = 0; x < n; ++x, ++tp, fp += RR) {
            const double u = *tp;
            Slopes slope, curv{};
            Mixed mixed{};
            interior(tp, u, slope, curv, mixed);
            for (int d = 0; d < D; ++d)
              for (int k = 0; k < RR; ++k) {
                tm[d][k] = slope[d] * xt[k] + 0.5 * curv[d] * (xt[k] * xt[k] + sub_var);
                for (int e = d + 1; e < D; ++e) cr[d][e][k] = mixed[d][e] * xt[k];
              }
            const auto cell = [&](const std::array<int, D>& k) {
              double v = u;
              for (int d = 0; d < D; ++d) {
                v += tm[d][k[d]];
                for (int e = d + 1; e < D; ++e) v += cr[d][e][k[d]] * xt[k[e]];
              }
              return v;
            };
            if constexpr (D == 2) {
              for (int k1 = 0; k1 < RR; ++k1)
                for (int k0 = 0; k0 < RR; ++k0) fp[k0 + k1 * fs[1]] = cell({k0, k1});
            } else {
              for (int k2 = 0; k2 < RR; ++k2)
                for (int k1 = 0; k1 < RR; ++k1)
                  for (int k0 = 0; k0 < RR; ++k0) fp[k0 + k1 * fs[1] + k2 * fs[2]] = cell({k0, k1, k2});
            }
          }
        });
    };
    if (all_filled && aligned && R == 2) {
      strided(std::integral_constant<int, 2>{});
      continue;
    }
    if (all_filled && aligned && R == 4) {
      strided(std::integral_constant<int, 4>{});
      continue;
    }
    for (int c = 0; c < nc; ++c)
      for_each_cell(cbox, [&](const IntVect<D>& ic) {
        const double u = t(ic, c);
        Slopes slope, curv{};
        Mixed mixed{};
        if (all_filled) {
          interior(t.data() + t.offset(ic, c), u, slope, curv, mixed);
        } else {
          general(ic, c, u, slope, curv, mixed);
        }
        if (R == 2)
          interpolate_cell(ic, c, u, slope, curv, mixed, std::integral_constant<int, 2>{});
        else if (R == 4)
          interpolate_cell(ic, c, u, slope, curv, mixed, std::integral_constant<int, 4>{});
        else
          interpolate_cell(ic, c, u, slope, curv, mixed, std::integral_constant<int, 0>{});
      });
  }
}

template void average_down<2>(const LevelData<2>&, const Level<2>&, LevelData<2>&, const Level<2>&, int, int);
template void average_down<3>(const LevelData<3>&, const Level<3>&, LevelData<3>&, const Level<3>&, int, int);
template void interpolate_from_coarse<2>(const LevelData<2>&, const Level<2>&, LevelData<2>&, const Level<2>&,
                                         int, int, RefineLimiter);
template void interpolate_from_coarse<3>(const LevelData<3>&, const Level<3>&, LevelData<3>&, const Level<3>&,
                                         int, int, RefineLimiter);

}  // namespace valveflow::amr
