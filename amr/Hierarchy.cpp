#include "amr/Hierarchy.h"

#include <algorithm>
#include <string>

#include "amr/Cluster.h"
#include "amr/LoadBalance.h"
#include "amr/Loop.h"
#include "amr/Nesting.h"

namespace valveflow::amr {

template <int D>
Hierarchy<D>::Hierarchy(const Geometry<D>& level0, const HierarchyParams<D>& params, Comm comm)
    : geom0_(level0), params_(params), comm_(comm) {
  check_params();
  geoms_.push_back(geom0_);
  for (int l = 1; l < params_.max_levels; ++l) geoms_.push_back(geoms_.back().refine(params_.ratios[l - 1]));
}

template <int D>
void Hierarchy<D>::check_params() const {
  const auto& p = params_;
  auto bad = [](const std::string& what) { throw InputError("AMR parameters: " + what); };
  if (p.max_levels < 1) bad("the number of levels must be at least 1, got " + std::to_string(p.max_levels));
  if (static_cast<int>(p.ratios.size()) < p.max_levels - 1)
    bad("need a refinement ratio for each of the " + std::to_string(p.max_levels - 1) + " finer levels");
  for (int l = 0; l + 1 < p.max_levels; ++l) {
    const int r = p.ratios[l];
    if (r != 2 && r != 4) bad("refinement ratio must be 2 or 4, got " + std::to_string(r));
    if (p.blocking_factor % r != 0)
      bad("blocking factor " + std::to_string(p.blocking_factor) +
          " must be a multiple of the refinement ratio " + std::to_string(r));
  }
  if (p.blocking_factor < 1) bad("blocking factor must be positive");
  if (p.max_box_size < p.blocking_factor || p.max_box_size % p.blocking_factor != 0)
    bad("max box size " + std::to_string(p.max_box_size) +
        " must be a positive multiple of the blocking factor " + std::to_string(p.blocking_factor));
  if (p.nesting_buffer < 1)
    bad("nesting buffer must be at least 1 cell, got " + std::to_string(p.nesting_buffer));
  if (p.tag_buffer < 0) bad("tag buffer must not be negative, got " + std::to_string(p.tag_buffer));
  if (!(p.efficiency > 0 && p.efficiency <= 1))
    bad("efficiency must be in (0, 1], got " + std::to_string(p.efficiency));
  if (static_cast<int>(p.fixed_boxes.size()) > p.max_levels)
    bad("refine boxes are given for " + std::to_string(p.fixed_boxes.size()) + " levels but there are only " +
        std::to_string(p.max_levels));
  Geometry<D> g = geom0_;
  for (int l = 1; l < static_cast<int>(p.fixed_boxes.size()); ++l) {
    g = g.refine(p.ratios[l - 1]);
    for (const auto& b : p.fixed_boxes[l]) {
      if (!g.domain.contains(b))
        throw InputError("AMR refine box on level " + std::to_string(l) +
                         " lies outside the level's domain: box " +
                         "covers cells outside [0, n) on some axis");
      if (!b.coarsenable(p.ratios[l - 1]))
        throw InputError("AMR refine box on level " + std::to_string(l) +
                         " is not aligned to the refinement ratio " + std::to_string(p.ratios[l - 1]));
    }
  }
}

template <int D>
std::int64_t Hierarchy<D>::num_cells() const {
  std::int64_t n = 0;
  for (const auto& L : levels_) n += L.num_cells();
  return n;
}

template <int D>
Owners Hierarchy<D>::balance_boxes(const BoxList<D>& boxes, const std::vector<double>& extra_work) const {
  return balance(boxes, comm_.size(), extra_work);
}

template <int D>
const Level<D>& Hierarchy<D>::set_level(int l, const BoxList<D>& boxes,
                                        const std::vector<double>& extra_work) {
  if (l > num_levels()) throw Error("Hierarchy::set_level: level " + std::to_string(l) + " skips a level");
  if (l >= params_.max_levels)
    throw InputError("Hierarchy: level " + std::to_string(l) + " exceeds the maximum of " +
                     std::to_string(params_.max_levels) + " levels");
  Level<D> L;
  L.geom = geoms_[l];
  L.layout = Layout<D>(boxes);
  L.owners = balance_boxes(boxes, extra_work);
  L.ratio = ratio(l);
  L.comm = comm_;
  if (l == num_levels())
    levels_.push_back(L);
  else
    levels_[l] = L;
  return levels_[l];
}

template <int D>
const Level<D>& Hierarchy<D>::set_level_owned(int l, const BoxList<D>& boxes, const Owners& owners) {
  if (owners.size() != boxes.size())
    throw Error("Hierarchy::set_level_owned: " + std::to_string(owners.size()) + " owners for " +
                std::to_string(boxes.size()) + " boxes");
  for (int o : owners)
    if (o < 0 || o >= comm_.size())
      throw Error("Hierarchy::set_level_owned: owner " + std::to_string(o) + " is not a rank of " +
                  std::to_string(comm_.size()));
  set_level(l, boxes);
  levels_[l].owners = owners;
  return levels_[l];
}

template <int D>
void Hierarchy<D>::truncate(int finest) {
  while (finest_level() > finest) levels_.pop_back();
}

namespace {
// Wraps periodic axes and drops cells outside the domain on the others.
template <int D>
bool wrap_into(const Geometry<D>& g, IntVect<D>& p) {
  for (int d = 0; d < D; ++d) {
    const int lo = g.domain.lo[d], n = g.domain.size(d);
    if (g.periodic[d])
      p[d] = lo + ((p[d] - lo) % n + n) % n;
    else if (p[d] < lo || p[d] > g.domain.hi[d])
      return false;
  }
  return true;
}

// All ranks' tags, sorted and unique.
template <int D>
std::vector<IntVect<D>> gather_tags(const std::vector<IntVect<D>>& mine, Comm comm) {
  const int n = static_cast<int>(mine.size()) * D;
  std::vector<int> counts(comm.size()), displs(comm.size());
  MPI_Allgather(&n, 1, MPI_INT, counts.data(), 1, MPI_INT, comm.get());
  int total = 0;
  for (int r = 0; r < comm.size(); ++r) {
    displs[r] = total;
    total += counts[r];
  }
  std::vector<int> all(total);
  MPI_Allgatherv(mine.empty() ? nullptr : mine.front().v.data(), n, MPI_INT, all.data(), counts.data(),
                 displs.data(), MPI_INT, comm.get());
  std::vector<IntVect<D>> tags(total / D);
  for (int i = 0; i < total / D; ++i)
    for (int d = 0; d < D; ++d) tags[i][d] = all[i * D + d];
  std::sort(tags.begin(), tags.end());
  tags.erase(std::unique(tags.begin(), tags.end()), tags.end());
  return tags;
}
}  // namespace

// New boxes of level l+1 (in level-(l+1) index space) from tags on level l.
template <int D>
BoxList<D> Hierarchy<D>::boxes_from_tags(HierarchyHooks<D>& hooks, int l, const BoxList<D>* finer_new,
                                         double time) const {
  const bool fixed =
      l + 1 < static_cast<int>(params_.fixed_boxes.size()) && !params_.fixed_boxes[l + 1].empty();
  const Geometry<D>& g = geoms_[l];
  const int r = params_.ratios[l];
  std::vector<IntVect<D>> mine;
  hooks.tag_cells(l, mine, time);
  // Unique before they are gathered: the supports of neighbouring structure nodes tag the same
  // cells many times over.
  std::sort(mine.begin(), mine.end());
  mine.erase(std::unique(mine.begin(), mine.end()), mine.end());
  std::vector<IntVect<D>> tags = gather_tags(mine, comm_);
  if (fixed) {
    // Exactly the fixed boxes, unless the hooks tag cells too: then the boxes' cells are tags as well,
    // and the level covers both.
    if (tags.empty()) return params_.fixed_boxes[l + 1];
    for (const Box<D>& b : params_.fixed_boxes[l + 1])
      for_each_cell(b.coarsen(r), [&](const IntVect<D>& c) { tags.push_back(c); });
    std::sort(tags.begin(), tags.end());
    tags.erase(std::unique(tags.begin(), tags.end()), tags.end());
  }
  // Tag buffer: grow each tag by tag_buffer cells.
  if (params_.tag_buffer > 0 && !tags.empty()) {
    std::vector<IntVect<D>> grown;
    grown.reserve(tags.size() * 3);
    const Box<D> nb(IntVect<D>::constant(-params_.tag_buffer), IntVect<D>::constant(params_.tag_buffer));
    for (const auto& t : tags)
      for_each_cell(nb, [&](const IntVect<D>& o) {
        IntVect<D> p = t + o;
        if (wrap_into(g, p)) grown.push_back(p);
      });
    std::sort(grown.begin(), grown.end());
    grown.erase(std::unique(grown.begin(), grown.end()), grown.end());
    tags.swap(grown);
  }
  // Level l+1 must contain level l+2 with a buffer of nesting_buffer level-(l+1) cells.
  if (finer_new && !finer_new->empty()) {
    const int rf = params_.ratios[l + 1];
    for (const auto& b : *finer_new) {
      const Box<D> need = b.coarsen(rf).grow(params_.nesting_buffer).coarsen(r);
      for_each_cell(need, [&](const IntVect<D>& c) {
        IntVect<D> p = c;
        if (wrap_into(g, p)) tags.push_back(p);
      });
    }
    std::sort(tags.begin(), tags.end());
    tags.erase(std::unique(tags.begin(), tags.end()), tags.end());
  }
  if (tags.empty()) return {};
  ClusterParams cp;
  cp.efficiency = params_.efficiency;
  cp.blocking_factor = params_.blocking_factor / r;
  cp.max_box_size = params_.max_box_size / r;
  cp.max_box_size -= cp.max_box_size % cp.blocking_factor;
  cp.max_box_size = std::max(cp.max_box_size, cp.blocking_factor);
  const BoxList<D> coarse = cluster(tags, g.domain, cp);
  return refine(coarse, r);
}

// Keeps only the blocks of fine level l+1 whose coarsening lies in the nesting domain of the level-l
// boxes `coarse`, so that every fine level sits nesting_buffer cells inside the next coarser one.
template <int D>
BoxList<D> Hierarchy<D>::clip_to_nesting(const BoxList<D>& fine, int l, const BoxList<D>& coarse) const {
  const Geometry<D>& g = geoms_[l];
  const BoxList<D> nd = nesting_domain(coarse, g.domain, g.periodic, params_.nesting_buffer);
  if (nd.size() == 1 && nd[0] == g.domain) return fine;  // level l covers the domain
  const int bf = params_.blocking_factor;
  const BoxList<D> allowed = refine(nd, params_.ratios[l]);
  BoxList<D> blocked;  // allowed cells, shrunk inwards to whole blocks
  for (const auto& b : allowed) {
    Box<D> in = b;
    for (int d = 0; d < D; ++d) {
      in.lo[d] = floor_div(b.lo[d] + bf - 1, bf) * bf;
      in.hi[d] = floor_div(b.hi[d] + 1, bf) * bf - 1;
    }
    if (!in.empty()) blocked.push_back(in);
  }
  BoxList<D> kept = intersect(fine, blocked);
  if (amr::num_cells(kept) == amr::num_cells(fine)) return kept;
  // Each piece of the nesting domain was shrunk to whole blocks on its own, which drops a block that
  // lies in the union of two pieces but in neither alone (a seam): keep every block of `fine` that
  // the allowed cells cover, whichever pieces cover it.
  kept.clear();
  for (const auto& b : fine) {
    IntVect<D> lo, hi;
    for (int d = 0; d < D; ++d) lo[d] = floor_div(b.lo[d], bf), hi[d] = floor_div(b.hi[d], bf);
    for_each_cell(Box<D>(lo, hi), [&](const IntVect<D>& k) {
      Box<D> block(k * bf, k * bf + IntVect<D>::constant(bf - 1));
      block = block & b;
      if (!block.empty() && covers(allowed, block)) kept.push_back(block);
    });
  }
  return simplify(kept);
}

template <int D>
BoxList<D> Hierarchy<D>::for_ranks(BoxList<D> boxes) const {
  if (!params_.split_for_ranks || boxes.empty()) return boxes;
  return split_to_count(std::move(boxes), comm_.size(), params_.blocking_factor);
}

template <int D>
void Hierarchy<D>::init_from_scratch(HierarchyHooks<D>& hooks, double time) {
  levels_.clear();
  const BoxList<D> base =
      for_ranks(chop(BoxList<D>{geom0_.domain}, params_.max_box_size, params_.blocking_factor));
  std::vector<double> extra;
  for (const auto& b : base) extra.push_back(hooks.extra_work(0, b));
  hooks.make_level_from_scratch(0, set_level(0, base, extra), time);
  for (int l = 0; l + 1 < params_.max_levels; ++l) {
    const BoxList<D> fine =
        for_ranks(clip_to_nesting(boxes_from_tags(hooks, l, nullptr, time), l, levels_[l].layout.boxes()));
    if (fine.empty()) break;
    extra.clear();
    for (const auto& b : fine) extra.push_back(hooks.extra_work(l + 1, b));
    hooks.make_level_from_scratch(l + 1, set_level(l + 1, fine, extra), time);
  }
  // Tags that fell outside a nesting domain at first are picked up once coarser levels grow.
  for (int pass = 1; pass < params_.max_levels; ++pass) regrid(hooks, 0, time);
}

template <int D>
void Hierarchy<D>::regrid(HierarchyHooks<D>& hooks, int lbase, double time) {
  if (params_.max_levels <= 1 || lbase >= params_.max_levels - 1) return;
  // 1. New boxes, from the finest possible level down to lbase+1.
  const int top = std::min(params_.max_levels - 1, num_levels());  // finest level that could exist
  std::vector<BoxList<D>> fresh(top + 1);
  for (int l = top - 1; l >= lbase; --l) {
    if (l >= num_levels()) continue;  // no tags on a level that does not exist
    fresh[l + 1] = boxes_from_tags(hooks, l, l + 2 <= top ? &fresh[l + 2] : nullptr, time);
  }
  // Bottom-up, each new level is clipped to the nesting domain of the one below it (the fixed base
  // level first); cluster output already nests by construction except where that clip bites.
  for (int l = lbase + 1; l <= top; ++l) {
    if (fresh[l].empty()) break;
    fresh[l] =
        clip_to_nesting(fresh[l], l - 1, l - 1 == lbase ? levels_[lbase].layout.boxes() : fresh[l - 1]);
  }
  for (int l = lbase + 1; l <= top; ++l) fresh[l] = for_ranks(std::move(fresh[l]));
  int new_finest = lbase;
  for (int l = lbase + 1; l <= top; ++l)
    if (!fresh[l].empty())
      new_finest = l;
    else
      break;
  // 2-3. Coarse to fine: balance, then make or remake through the hooks.
  for (int l = lbase + 1; l <= new_finest; ++l) {
    std::vector<double> extra;
    for (const auto& b : fresh[l]) extra.push_back(hooks.extra_work(l, b));
    Level<D> L;
    L.geom = geoms_[l];
    L.layout = Layout<D>(fresh[l]);
    L.owners = balance_boxes(fresh[l], extra);
    L.ratio = ratio(l);
    L.comm = comm_;
    if (l >= num_levels()) {
      levels_.push_back(L);  // the hook reads coarser levels only
      hooks.make_level_from_coarse(l, levels_[l], time);
    } else if (levels_[l].layout.same_boxes(L.layout) && levels_[l].owners == L.owners) {
      continue;
    } else {
      hooks.remake_level(l, L, time);
      levels_[l] = L;
    }
  }
  // 4. Levels above the new finest go away, finest first.
  for (int l = finest_level(); l > new_finest; --l) {
    hooks.clear_level(l);
    levels_.pop_back();
  }
}

template class Hierarchy<2>;
template class Hierarchy<3>;

}  // namespace valveflow::amr
