// CoarseFineInterp<D>: fills the coarse-fine (CF) ghost cells of a fine level from the next coarser
// level by quadratic interpolation after Martin & Colella 2000 (docs/numerics.md §8.1). Everything that
// depends only on the two layouts (the copy plan that brings coarse data next to each fine box, the
// list of CF ghost cells and the stencil of each) is built once by the constructor; fill() is then a
// copy followed by one weighted sum per ghost cell.
#pragma once

#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

#include "amr/CopyPlan.h"
#include "amr/Level.h"
#include "amr/LevelData.h"

namespace valveflow::amr {

template <int D>
class CoarseFineInterp {
 public:
  // coarse = level l-1, fine = level l; fine.ratio (R) is 2 or 4 and every fine box is aligned to R.
  // `ghost` is the fine ghost depth to fill (>= 1). Collective over the levels' communicator.
  CoarseFineInterp(const Level<D>& coarse, const Level<D>& fine, int ghost);

  // Fills every ghost cell (depth <= ghost) of fine_data, components [c0, c0+nc), that is inside the
  // domain (or is a periodic image inside it) and not covered by a fine box or its periodic image.
  // Fine valid data and coarse valid data must be current; coarse ghost cells are not read. Other
  // ghost cells are left untouched.
  void fill(const LevelData<D>& coarse_data, LevelData<D>& fine_data, int c0, int nc) const;

  // The stencil of one CF ghost cell as fill() applies it: value = Σ w·coarse(c) + Σ w·fine(f). Coarse
  // cells are coarse-level indices (across a periodic side they may lie outside the domain: their
  // images are meant); fine cells are valid cells of the ghost cell's own fine box.
  struct GhostStencil {
    IntVect<D> cell;
    std::vector<std::pair<IntVect<D>, double>> coarse;
    std::vector<std::pair<IntVect<D>, double>> fine;
  };
  // The stencils of the CF ghost cells of locally owned fine box li (local order), in fill() order.
  // For matrix assembly (composite solvers), which needs the ghosts as linear combinations.
  std::vector<GhostStencil> stencils(int li) const;

  int ratio() const { return ratio_; }
  int ghost() const { return ghost_; }
  // CF ghost cells filled by fill(), and those of them whose stencil had to drop below quadratic
  // (linear or constant) because no usable quadratic stencil exists, both summed over all ranks.
  std::int64_t num_cf_cells() const { return num_cf_cells_; }
  std::int64_t num_degraded() const { return num_degraded_; }

 private:
  // One ghost cell: its value is the sum of the terms [begin, end) over the temporary coarse patch
  // and fine terms [fbegin, fend) over the fine patch.
  struct Target {
    IntVect<D> cell;
    int begin, end;
    int fbegin, fend;
  };
  struct CoarseTerm {
    std::ptrdiff_t offset;  // into the temporary coarse patch, component 0
    double w;
  };
  struct FineTerm {
    IntVect<D> cell;
    double w;
  };
  struct BoxStencils {
    std::vector<Target> targets;
    std::vector<CoarseTerm> coarse;
    std::vector<FineTerm> fine;
  };

  void build_box(int b, const Level<D>& coarse, const Level<D>& fine, BoxStencils& out,
                 std::int64_t& degraded) const;

  int ratio_;
  int ghost_;
  Layout<D> coarse_layout_;
  Layout<D> fine_layout_;
  Layout<D> temp_layout_;  // per fine box: coarsen(box grown by ghost) grown by 2 coarse cells
  Owners fine_owners_;
  Comm comm_;
  CopyPlan<D> plan_;                // coarse valid cells -> temporary coarse patches
  std::vector<BoxStencils> local_;  // per locally owned fine box, in local order
  // The temporary coarse patches, kept between fills (components grow to the most asked for): the
  // stencils read only cells the plan writes, so older values elsewhere are never read.
  mutable LevelData<D> tmp_;
  std::int64_t num_cf_cells_ = 0;
  std::int64_t num_degraded_ = 0;
};

}  // namespace valveflow::amr
