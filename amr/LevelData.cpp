#include "amr/LevelData.h"

#include <cmath>

#include "amr/CopyPlan.h"
#include "amr/Loop.h"
#include "amr/Reduce.h"

namespace valveflow::amr {

template <int D>
void LevelData<D>::define(const Layout<D>& layout, const Owners& owners, int ncomp, int ghost, Comm comm) {
  if (static_cast<int>(owners.size()) != layout.size())
    throw Error("LevelData: owners has " + std::to_string(owners.size()) + " entries for " +
                std::to_string(layout.size()) + " boxes");
  layout_ = layout;
  owners_ = owners;
  ncomp_ = ncomp;
  ghost_ = ghost;
  comm_ = comm;
  local_.clear();
  patches_.clear();
  global_to_local_.assign(layout.size(), -1);
  const int me = comm.rank();
  for (int b = 0; b < layout.size(); ++b)
    if (owners[b] == me) {
      global_to_local_[b] = static_cast<int>(local_.size());
      local_.push_back(b);
    }
  patches_.resize(local_.size());
  for (std::size_t i = 0; i < local_.size(); ++i) patches_[i].define(layout[local_[i]], ncomp, ghost);
}

template <int D>
void LevelData<D>::set(const Geometry<D>& geom,
                       const std::function<double(const std::array<double, D>&, int)>& f,
                       bool include_ghosts) {
  for (auto& p : patches_) {
    const Box<D> b = include_ghosts ? p.ghost_box() : p.box();
    for (int c = 0; c < ncomp_; ++c)
      for_each_cell(b, [&](const IntVect<D>& i) { p(i, c) = f(geom.center(i), c); });
  }
}

template <int D>
void LevelData<D>::copy_from(const LevelData& src, int sc, int dc, int nc, bool into_ghosts,
                             const Geometry<D>* geom) {
  const auto& plan = CopyPlan<D>::copy_plan(src.layout(), src.owners(), layout_, owners_,
                                            into_ghosts ? ghost_ : 0, geom, comm_);
  plan.execute(src, *this, sc, dc, nc);
}

template <int D>
void LevelData<D>::fill_boundary(const Geometry<D>& geom, int c0, int nc, int depth) {
  const int g = depth < 0 ? ghost_ : std::min(depth, ghost_);
  if (g == 0) return;
  if (nc < 0) nc = ncomp_ - c0;
  CopyPlan<D>::ghost_plan(layout_, owners_, g, geom, comm_).execute(*this, *this, c0, c0, nc);
}

template <int D>
void LevelData<D>::sum_boundary(const Geometry<D>& geom, int c0, int nc) {
  if (ghost_ == 0) return;
  CopyPlan<D>::ghost_plan(layout_, owners_, ghost_, geom, comm_)
      .execute_add_reverse(*this, c0, nc < 0 ? ncomp_ - c0 : nc);
}

namespace {
// Gathers one value per box (owned values from every rank) so reductions run in box order.
template <int D>
std::vector<double> per_box(const LevelData<D>& f, const std::function<double(const CellData<D>&)>& g) {
  const int n = f.layout().size();
  std::vector<double> mine(n, 0.0), all(n, 0.0);
  for (int li = 0; li < f.num_local(); ++li) mine[f.box_index(li)] = g(f.patch(li));
  // Exactly one rank contributes a non-zero entry per box, so the sum is exact.
  MPI_Allreduce(mine.data(), all.data(), n, MPI_DOUBLE, MPI_SUM, f.comm().get());
  return all;
}

// Σ u (or Σ u²) of component c: each box's rows in LaneSum's lanes, the boxes' partials in box order.
template <int D>
double box_ordered_sum(const LevelData<D>& f, int c, bool squares) {
  const auto v = per_box<D>(f, [&](const CellData<D>& p) {
    LaneSum s;
    for_each_row(p.box(), [&](const IntVect<D>& i, int n) {
      const double* x = p.data() + p.offset(i, c);
      if (squares)
        s.add_squares(x, n);
      else
        s.add(x, n);
    });
    return s.total();
  });
  double s = 0;
  for (double x : v) s += x;
  return s;
}
}  // namespace

template <int D>
double LevelData<D>::sum(int c) const {
  return box_ordered_sum(*this, c, false);
}

template <int D>
double LevelData<D>::sum_squares(int c) const {
  return box_ordered_sum(*this, c, true);
}

template <int D>
double LevelData<D>::max_abs(int c) const {
  const auto v = per_box<D>(*this, [&](const CellData<D>& p) {
    double m = 0;
    for_each_row(p.box(),
                 [&](const IntVect<D>& i, int n) { m = amr::max_abs(p.data() + p.offset(i, c), n, m); });
    return m;
  });
  double m = 0;
  for (double x : v) m = std::max(m, x);
  return m;
}

template class LevelData<2>;
template class LevelData<3>;

}  // namespace valveflow::amr
