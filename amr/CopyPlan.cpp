#include "amr/CopyPlan.h"

#include <algorithm>
#include <list>
#include <map>
#include <tuple>

#include "amr/BoxSearch.h"
#include "amr/LevelData.h"

namespace valveflow::amr {

template <int D>
std::vector<IntVect<D>> CopyPlan<D>::periodic_shifts(const Geometry<D>* geom) {
  std::vector<IntVect<D>> shifts{IntVect<D>::zero()};
  if (!geom) return shifts;
  for (int d = 0; d < D; ++d) {
    if (!geom->periodic[d]) continue;
    const int L = geom->domain.size(d);
    std::vector<IntVect<D>> more;
    for (const auto& s : shifts)
      for (int k : {-1, 1}) more.push_back(s + IntVect<D>::unit(d) * (k * L));
    shifts.insert(shifts.end(), more.begin(), more.end());
  }
  return shifts;
}

template <int D>
CopyPlan<D>::CopyPlan(const Layout<D>& src, const Owners& src_owners, const Layout<D>& dst,
                      const Owners& dst_owners, const std::vector<BoxList<D>>& dst_regions,
                      const Geometry<D>* geom, Comm comm)
    : comm_(comm) {
  const int me = comm.rank();
  const auto shifts = periodic_shifts(geom);
  std::map<int, std::vector<Item>> send, recv;
  std::size_t order = 0;
  // Every rank walks the same items in the same order (dst box, region piece, shift, src box), so
  // sender and receiver pack and unpack a message in the same order without sending a header.
  // The source boxes each wanted region meets, found through a BoxSearch (increasing index, as a
  // walk over all of them would give them): O(boxes) instead of O(boxes²).
  const BoxSearch<D> search(src.boxes());
  std::vector<int> cand;
  for (int b = 0; b < dst.size(); ++b) {
    const bool dst_local = dst_owners[b] == me;
    for (const auto& want : dst_regions[b]) {
      for (const auto& s : shifts) {
        const Box<D> want_src = want.shift(IntVect<D>::zero() - s);  // the cells in src index space
        search.intersecting(want_src, cand);
        for (int a : cand) {
          const bool src_local = src_owners[a] == me;
          if (!dst_local && !src_local) continue;
          const Box<D> ov = src[a] & want_src;
          if (ov.empty()) continue;
          Item it{a, b, ov.shift(s), s, order++};
          if (dst_local && src_local)
            local_.push_back(it);
          else if (src_local)
            send[dst_owners[b]].push_back(it);
          else
            recv[src_owners[a]].push_back(it);
        }
      }
    }
  }
  // Flat per-peer lists: execute() walks them every call, the map only sorts peers once.
  const auto flatten = [](std::map<int, std::vector<Item>>& m, std::vector<Peer>& out) {
    for (auto& [rank, items] : m) {
      Peer p;
      p.rank = rank;
      for (const auto& it : items) p.cells += static_cast<std::size_t>(it.region.num_cells());
      p.items = std::move(items);
      out.push_back(std::move(p));
    }
  };
  flatten(send, send_);
  flatten(recv, recv_);
}

template <int D>
std::size_t CopyPlan<D>::num_items() const {
  std::size_t n = local_.size();
  for (const auto& p : send_) n += p.items.size();
  for (const auto& p : recv_) n += p.items.size();
  return n;
}

template <int D>
std::size_t CopyPlan<D>::num_remote_cells() const {
  std::size_t n = 0;
  for (const auto& p : send_) n += p.cells;
  return n;
}

template <int D>
void CopyPlan<D>::execute(const LevelData<D>& src, LevelData<D>& dst, int sc, int dc, int nc) const {
  constexpr int tag = 7001;
  const MPI_Comm c = comm_.get();
  reqs_.clear();
  for (const auto& p : recv_) {
    p.buf.resize(p.cells * nc);
    MPI_Irecv(p.buf.data(), static_cast<int>(p.buf.size()), MPI_DOUBLE, p.rank, tag, c,
              &reqs_.emplace_back());
  }
  // A message holds, item after item, each component's cells of the item packed x fastest.
  for (const auto& p : send_) {
    p.buf.resize(p.cells * nc);
    double* q = p.buf.data();
    for (const auto& it : p.items) {
      const CellData<D>& a = src.patch(src.local_index(it.src));
      const IntVect<D> n = it.region.sizes();
      const auto qs = packed_strides(n);
      const IntVect<D> lo = it.region.lo - it.shift;
      for (int k = 0; k < nc; ++k, q += it.region.num_cells())
        copy_box(q, qs, a.data() + a.offset(lo, sc + k), a.strides(), n);
    }
    MPI_Isend(p.buf.data(), static_cast<int>(p.buf.size()), MPI_DOUBLE, p.rank, tag, c,
              &reqs_.emplace_back());
  }
  for (const auto& it : local_)
    dst.patch(dst.local_index(it.dst))
        .copy_from(src.patch(src.local_index(it.src)), it.region, sc, dc, nc, it.shift);
  MPI_Waitall(static_cast<int>(reqs_.size()), reqs_.data(), MPI_STATUSES_IGNORE);
  for (const auto& p : recv_) {
    const double* q = p.buf.data();
    for (const auto& it : p.items) {
      CellData<D>& b = dst.patch(dst.local_index(it.dst));
      const IntVect<D> n = it.region.sizes();
      const auto qs = packed_strides(n);
      for (int k = 0; k < nc; ++k, q += it.region.num_cells())
        copy_box(b.data() + b.offset(it.region.lo, dc + k), b.strides(), q, qs, n);
    }
  }
}

template <int D>
void CopyPlan<D>::execute_add_reverse(LevelData<D>& data, int c0, int nc) const {
  constexpr int tag = 7002;
  const MPI_Comm c = comm_.get();
  reqs_.clear();
  // Forward senders (owners of source boxes) now receive; forward receivers send their regions.
  for (const auto& p : send_) {
    p.buf.resize(p.cells * nc);
    MPI_Irecv(p.buf.data(), static_cast<int>(p.buf.size()), MPI_DOUBLE, p.rank, tag, c,
              &reqs_.emplace_back());
  }
  for (const auto& p : recv_) {
    p.buf.resize(p.cells * nc);
    double* q = p.buf.data();
    for (const auto& it : p.items) {
      const CellData<D>& b = data.patch(data.local_index(it.dst));
      const IntVect<D> n = it.region.sizes();
      const auto qs = packed_strides(n);
      for (int k = 0; k < nc; ++k, q += it.region.num_cells())
        copy_box(q, qs, b.data() + b.offset(it.region.lo, c0 + k), b.strides(), n);
    }
    MPI_Isend(p.buf.data(), static_cast<int>(p.buf.size()), MPI_DOUBLE, p.rank, tag, c,
              &reqs_.emplace_back());
  }
  MPI_Waitall(static_cast<int>(reqs_.size()), reqs_.data(), MPI_STATUSES_IGNORE);
  // Every contribution to this rank's source boxes, local or received, in the plan's item order.
  struct Contribution {
    const Item* item;
    const double* packed;  // received values (x fastest per component), or null: read data's region
  };
  std::vector<Contribution> all;
  for (const auto& it : local_) all.push_back({&it, nullptr});
  for (const auto& p : send_) {
    const double* q = p.buf.data();
    for (const auto& it : p.items) {
      all.push_back({&it, q});
      q += static_cast<std::size_t>(it.region.num_cells()) * nc;
    }
  }
  std::sort(all.begin(), all.end(),
            [](const Contribution& a, const Contribution& b) { return a.item->order < b.item->order; });
  for (const Contribution& k : all) {
    const Item& it = *k.item;
    CellData<D>& a = data.patch(data.local_index(it.src));
    const CellData<D>* b = k.packed ? nullptr : &data.patch(data.local_index(it.dst));
    const Box<D>& r = it.region;
    const std::int64_t cells = r.num_cells();
    for (int m = 0; m < nc; ++m) {
      std::int64_t idx = 0;
      for_each_cell(r, [&](const IntVect<D>& i) {
        const double v = k.packed ? k.packed[m * cells + idx] : (*b)(i, c0 + m);
        a(i - it.shift, c0 + m) += v;
        ++idx;
      });
    }
  }
}

namespace {
// A small cache of plans: layouts are immutable and carry unique ids, so a key of ids, owner ranks
// and widths identifies a plan. Least recently used plans are dropped past a fixed count.
template <int D>
struct PlanCache {
  using Key = std::tuple<int, std::uint64_t, std::uint64_t, Owners, Owners, int, Box<D>, std::array<bool, D>>;
  static constexpr std::size_t capacity = 64;
  std::list<std::pair<Key, CopyPlan<D>>> entries;

  template <typename Make>
  const CopyPlan<D>& get(const Key& key, Make&& make) {
    for (auto it = entries.begin(); it != entries.end(); ++it)
      if (keys_equal(it->first, key)) {
        entries.splice(entries.begin(), entries, it);
        return entries.front().second;
      }
    entries.emplace_front(key, make());
    if (entries.size() > capacity) entries.pop_back();
    return entries.front().second;
  }
  static bool keys_equal(const Key& a, const Key& b) {
    return std::get<0>(a) == std::get<0>(b) && std::get<1>(a) == std::get<1>(b) &&
           std::get<2>(a) == std::get<2>(b) && std::get<3>(a) == std::get<3>(b) &&
           std::get<4>(a) == std::get<4>(b) && std::get<5>(a) == std::get<5>(b) &&
           std::get<6>(a) == std::get<6>(b) && std::get<7>(a) == std::get<7>(b);
  }
};
template <int D>
PlanCache<D>& plan_cache() {
  static PlanCache<D> cache;
  return cache;
}
}  // namespace

template <int D>
const CopyPlan<D>& CopyPlan<D>::ghost_plan(const Layout<D>& layout, const Owners& owners, int ghost,
                                           const Geometry<D>& geom, Comm comm) {
  typename PlanCache<D>::Key key{0, layout.id(), 0, owners, {}, ghost, geom.domain, geom.periodic};
  return plan_cache<D>().get(key, [&] {
    std::vector<BoxList<D>> regions(layout.size());
    for (int b = 0; b < layout.size(); ++b) regions[b] = subtract(layout[b].grow(ghost), layout[b]);
    return CopyPlan(layout, owners, layout, owners, regions, &geom, comm);
  });
}

template <int D>
const CopyPlan<D>& CopyPlan<D>::copy_plan(const Layout<D>& src, const Owners& src_owners,
                                          const Layout<D>& dst, const Owners& dst_owners, int dst_grow,
                                          const Geometry<D>* geom, Comm comm) {
  typename PlanCache<D>::Key key{1 + (geom != nullptr),
                                 src.id(),
                                 dst.id(),
                                 src_owners,
                                 dst_owners,
                                 dst_grow,
                                 geom ? geom->domain : Box<D>(),
                                 geom ? geom->periodic : std::array<bool, D>{}};
  return plan_cache<D>().get(key, [&] {
    std::vector<BoxList<D>> regions(dst.size());
    for (int b = 0; b < dst.size(); ++b) regions[b] = {dst[b].grow(dst_grow)};
    return CopyPlan(src, src_owners, dst, dst_owners, regions, geom, comm);
  });
}

template class CopyPlan<2>;
template class CopyPlan<3>;

}  // namespace valveflow::amr
