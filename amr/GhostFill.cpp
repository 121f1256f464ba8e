#include "amr/GhostFill.h"

#include <algorithm>
#include <list>
#include <memory>
#include <tuple>

#include "amr/CoarseFineInterp.h"

namespace valveflow::amr {

template <int D>
void extrapolate_boundary(CellData<D>& patch, const Geometry<D>& geom, double /*time*/, int c0, int nc) {
  const Box<D>& dom = geom.domain;
  // Cells already holding values: the ghost box inside the domain (periodic axes extended). It grows
  // face by face, so edges and corners are extrapolated from values set just before.
  Box<D> filled = patch.ghost_box();
  for (int d = 0; d < D; ++d)
    if (!geom.periodic[d]) {
      filled.lo[d] = std::max(filled.lo[d], dom.lo[d]);
      filled.hi[d] = std::min(filled.hi[d], dom.hi[d]);
    }
  for (int d = 0; d < D; ++d) {
    if (geom.periodic[d]) continue;
    for (int side = 0; side < 2; ++side) {
      const int depth = side == 0 ? dom.lo[d] - patch.ghost_box().lo[d] : patch.ghost_box().hi[d] - dom.hi[d];
      if (depth <= 0) continue;
      const IntVect<D> in = IntVect<D>::unit(d) * (side == 0 ? 1 : -1);  // one cell inwards
      for (int layer = 1; layer <= depth; ++layer) {
        Box<D> slab = filled;
        slab.lo[d] = slab.hi[d] = side == 0 ? dom.lo[d] - layer : dom.hi[d] + layer;
        for (int c = c0; c < c0 + nc; ++c)
          for_each_cell(
              slab, [&](const IntVect<D>& i) { patch(i, c) = 2 * patch(i + in, c) - patch(i + in + in, c); });
      }
      if (side == 0)
        filled.lo[d] -= depth;
      else
        filled.hi[d] += depth;
    }
  }
}

namespace {
// CoarseFineInterp objects depend only on the two layouts and the ghost width: keep the recent ones.
template <int D>
const CoarseFineInterp<D>& cf_interp(const Level<D>& coarse, const Level<D>& fine, int ghost) {
  using Key = std::tuple<std::uint64_t, std::uint64_t, Owners, Owners, int>;
  static std::list<std::pair<Key, std::unique_ptr<CoarseFineInterp<D>>>> cache;
  const Key key{coarse.layout.id(), fine.layout.id(), coarse.owners, fine.owners, ghost};
  for (auto it = cache.begin(); it != cache.end(); ++it)
    if (it->first == key) {
      cache.splice(cache.begin(), cache, it);
      return *cache.front().second;
    }
  cache.emplace_front(key, std::make_unique<CoarseFineInterp<D>>(coarse, fine, ghost));
  if (cache.size() > 16) cache.pop_back();
  return *cache.front().second;
}
}  // namespace

template <int D>
void fill_ghosts(LevelData<D>& data, const Level<D>& level, const LevelData<D>* coarse,
                 const Level<D>* coarse_level, double time, const PhysicalBoundaryFill<D>& bc, int c0, int nc,
                 int depth) {
  if (data.ghost() == 0) return;
  const int g = depth < 0 ? data.ghost() : std::min(depth, data.ghost());
  if (g > 0) {
    data.fill_boundary(level.geom, c0, nc, g);  // the components asked for (all: 3× the copies of u's one)
    if (coarse && coarse_level) cf_interp(*coarse_level, level, g).fill(*coarse, data, c0, nc);
  }
  if (!bc) return;
  const Box<D>& dom = level.geom.domain;
  for (int li = 0; li < data.num_local(); ++li) {
    CellData<D>& p = data.patch(li);
    bool outside = false;  // some ghost cell lies beyond a non-periodic side
    for (int d = 0; d < D; ++d)
      if (!level.geom.periodic[d] && (p.ghost_box().lo[d] < dom.lo[d] || p.ghost_box().hi[d] > dom.hi[d]))
        outside = true;
    if (outside) bc(p, level.geom, time, c0, nc);
  }
}

#define VALVEFLOW_INSTANTIATE(D)                                                                             \
  template void extrapolate_boundary<D>(CellData<D>&, const Geometry<D>&, double, int, int);                 \
  template void fill_ghosts<D>(LevelData<D>&, const Level<D>&, const LevelData<D>*, const Level<D>*, double, \
                               const PhysicalBoundaryFill<D>&, int, int, int);
VALVEFLOW_INSTANTIATE(2)
VALVEFLOW_INSTANTIATE(3)
#undef VALVEFLOW_INSTANTIATE

}  // namespace valveflow::amr
