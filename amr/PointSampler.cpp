#include "amr/PointSampler.h"

#include "amr/BoxSearch.h"

#include <cmath>
#include <sstream>

#include "amr/GhostFill.h"

namespace valveflow::amr {

namespace {

template <int D>
std::string str(const std::array<double, D>& x) {
  std::ostringstream s;
  s << '(';
  for (int d = 0; d < D; ++d) s << (d ? ", " : "") << x[d];
  s << ')';
  return s.str();
}

// The cell of g containing x (a point on the upper domain side belongs to the last cell).
template <int D>
IntVect<D> containing_cell(const Geometry<D>& g, const std::array<double, D>& x) {
  IntVect<D> i;
  for (int d = 0; d < D; ++d) {
    const int k = static_cast<int>(std::floor((x[d] - g.prob_lo[d]) / g.dx(d)));
    i[d] = g.domain.lo[d] + std::clamp(k, 0, g.domain.size(d) - 1);
  }
  return i;
}

}  // namespace

template <int D>
double interpolate_linear(const CellData<D>& p, const Geometry<D>& g, const std::array<double, D>& x, int c) {
  // Along each axis: the lower stencil cell j and the weight t of the upper one, so that the
  // interpolant is (1 − t)·u_j + t·u_{j+1}; s is x in units of cells, 0 at the first cell centre.
  IntVect<D> j;
  std::array<double, D> t{};
  std::array<int, D> width{};
  for (int d = 0; d < D; ++d) {
    const int n = g.domain.size(d);
    const double s = (x[d] - g.prob_lo[d]) / g.dx(d) - 0.5;
    int k = static_cast<int>(std::floor(s));
    width[d] = 2;
    if (!g.periodic[d]) {
      if (n == 1) {
        width[d] = 1;  // one cell across: the value is constant along d
        k = 0;
      } else {
        k = std::clamp(k, 0, n - 2);  // inside half a cell of the side: extrapolate from the two inner cells
      }
    }
    j[d] = g.domain.lo[d] + k;
    t[d] = width[d] == 1 ? 0.0 : s - k;
  }
  const ConstCellView<D> v = p.view();
  double sum = 0;
  for (int corner = 0; corner < (1 << D); ++corner) {
    IntVect<D> q = j;
    double w = 1;
    bool used = true;
    for (int d = 0; d < D; ++d) {
      const int up = (corner >> d) & 1;
      if (up && width[d] == 1) used = false;
      q[d] += up;
      w *= up ? t[d] : 1 - t[d];
    }
    if (used) sum += w * v(q, c);
  }
  return sum;
}

template <int D>
PointSampler<D>::PointSampler(std::vector<const Level<D>*> levels, std::vector<Point> points)
    : levels_(std::move(levels)), points_(std::move(points)), where_(points_.size()) {
  if (levels_.empty()) throw Error("PointSampler: no levels");
  const Geometry<D>& g0 = levels_[0]->geom;
  std::vector<BoxSearch<D>> search;  // point → box without a walk over every box
  for (const Level<D>* lev : levels_) search.emplace_back(lev->layout.boxes());
  for (int p = 0; p < num_points(); ++p) {
    const Point& x = points_[p];
    for (int d = 0; d < D; ++d)
      if (!(x[d] >= g0.prob_lo[d] && x[d] <= g0.prob_hi[d]))
        throw InputError("PointSampler: point " + std::to_string(p) + " at " + str<D>(x) +
                         " is outside the domain " + str<D>(g0.prob_lo) + " .. " + str<D>(g0.prob_hi));
    bool found = false;
    for (int l = static_cast<int>(levels_.size()) - 1; l >= 0 && !found; --l) {
      const Level<D>& lev = *levels_[l];
      const int b = search[l].find(containing_cell<D>(lev.geom, x));
      if (b >= 0) {
        where_[p] = {l, b};
        found = true;
      }
    }
    if (!found)
      throw Error("PointSampler: point " + std::to_string(p) + " at " + str<D>(x) +
                  " lies in no box of level 0; level 0 must cover the domain");
  }
}

template <int D>
std::vector<double> PointSampler<D>::sample(const std::vector<const LevelData<D>*>& data, int c0,
                                            int nc) const {
  std::vector<double> values(points_.size() * nc, 0.0);
  if (points_.empty()) return values;
  int finest = 0;
  std::vector<bool> used(levels_.size(), false);
  for (const Site& s : where_) {
    finest = std::max(finest, s.level);
    used[s.level] = true;
  }
  if (static_cast<int>(data.size()) <= finest)
    throw Error("PointSampler::sample: " + std::to_string(data.size()) +
                " levels of data for points on level " + std::to_string(finest));
  // One-ghost copies of levels 0..finest: the coarse–fine fill of a level reads the valid cells of the
  // next coarser one, and the field's own ghosts (if any) are left as they are.
  std::vector<LevelData<D>> tmp(finest + 1);
  for (int l = 0; l <= finest; ++l) {
    const Level<D>& lev = *levels_[l];
    if (data[l]->ncomp() < c0 + nc)
      throw Error("PointSampler::sample: components [" + std::to_string(c0) + ", " + std::to_string(c0 + nc) +
                  ") of a field with " + std::to_string(data[l]->ncomp()));
    tmp[l].define(lev.layout, lev.owners, nc, 1, lev.comm);
    tmp[l].copy_from(*data[l], c0, 0, nc);
  }
  for (int l = 0; l <= finest; ++l)
    if (used[l])
      fill_ghosts<D>(tmp[l], *levels_[l], l > 0 ? &tmp[l - 1] : nullptr, l > 0 ? levels_[l - 1] : nullptr,
                     0.0, {}, 0, nc);
  for (int p = 0; p < num_points(); ++p) {
    const Site& s = where_[p];
    const int li = tmp[s.level].local_index(s.box);
    if (li < 0) continue;
    for (int c = 0; c < nc; ++c)
      // + 0.0 turns −0 into +0, which the sum over ranks below would do on more than one rank.
      values[p * nc + c] =
          interpolate_linear<D>(tmp[s.level].patch(li), levels_[s.level]->geom, points_[p], c) + 0.0;
  }
  // Exactly one rank holds a non-zero entry per value, so the sum is exact and rank-count independent.
  MPI_Allreduce(MPI_IN_PLACE, values.data(), static_cast<int>(values.size()), MPI_DOUBLE, MPI_SUM,
                levels_[0]->comm.get());
  return values;
}

#define VALVEFLOW_INSTANTIATE(D)                                                \
  template class PointSampler<D>;                                               \
  template double interpolate_linear<D>(const CellData<D>&, const Geometry<D>&, \
                                        const std::array<double, D>&, int);
VALVEFLOW_INSTANTIATE(2)
VALVEFLOW_INSTANTIATE(3)
#undef VALVEFLOW_INSTANTIATE

}  // namespace valveflow::amr
