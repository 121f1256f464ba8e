// LevelData<D>: a field on one level — one CellData per box of a (Layout, Owners) pair that this rank
// owns. The analogue of a distributed array; it knows nothing about the hierarchy.
#pragma once

#include <functional>
#include <vector>

#include "amr/CellData.h"
#include "amr/Comm.h"
#include "amr/Geometry.h"
#include "amr/Layout.h"

namespace valveflow::amr {

template <int D>
class LevelData {
 public:
  LevelData() = default;
  LevelData(const Layout<D>& layout, const Owners& owners, int ncomp, int ghost, Comm comm = Comm()) {
    define(layout, owners, ncomp, ghost, comm);
  }
  void define(const Layout<D>& layout, const Owners& owners, int ncomp, int ghost, Comm comm = Comm());

  const Layout<D>& layout() const { return layout_; }
  const Owners& owners() const { return owners_; }
  int ncomp() const { return ncomp_; }
  int ghost() const { return ghost_; }
  Comm comm() const { return comm_; }
  bool defined() const { return ncomp_ > 0; }

  // Patches owned by this rank, in increasing box index.
  int num_local() const { return static_cast<int>(local_.size()); }
  CellData<D>& patch(int li) { return patches_[li]; }
  const CellData<D>& patch(int li) const { return patches_[li]; }
  int box_index(int li) const { return local_[li]; }
  // Local index of global box b, or -1 when another rank owns it.
  int local_index(int b) const { return global_to_local_[b]; }

  void fill(double v) {
    for (auto& p : patches_) p.fill(v);
  }
  // Sets valid cells from f(x) -> value per component (x: cell centre).
  void set(const Geometry<D>& geom, const std::function<double(const std::array<double, D>&, int)>& f,
           bool include_ghosts = false);

  // Copies src's valid cells into this field's cells of `region` kind: valid cells, or valid plus
  // ghosts (ghost = true). Layouts may differ; periodic images come from geom when given.
  void copy_from(const LevelData& src, int sc, int dc, int nc, bool into_ghosts = false,
                 const Geometry<D>* geom = nullptr);
  // Fills ghost cells covered by other boxes of the same level, periodic images included: components
  // [c0, c0+nc) (all when nc < 0), the first `depth` layers (all when depth < 0). Collective.
  void fill_boundary(const Geometry<D>& geom, int c0 = 0, int nc = -1, int depth = -1);
  // The reverse, the additive exchange that spreading needs: adds the value of every ghost cell
  // covered by another box (or a periodic image, or the box itself across a period) into that valid
  // cell, components [c0, c0+nc) (all when nc < 0). Each cell takes its contributions in a fixed
  // order, so the result does not depend on the number of ranks; ghost cells keep their values, and
  // ghosts no box covers (beyond a wall, at a coarse–fine interface) are dropped. Collective.
  void sum_boundary(const Geometry<D>& geom, int c0 = 0, int nc = -1);

  // Reductions over valid cells, in box order, so they do not depend on the number of ranks (each
  // box's rows in the fixed lane order of amr/Reduce.h); sum_squares is Σ u².
  double sum(int c) const;
  double sum_squares(int c) const;
  double max_abs(int c) const;

 private:
  Layout<D> layout_;
  Owners owners_;
  int ncomp_ = 0;
  int ghost_ = 0;
  Comm comm_;
  std::vector<int> local_;
  std::vector<int> global_to_local_;
  std::vector<CellData<D>> patches_;
};

}  // namespace valveflow::amr
