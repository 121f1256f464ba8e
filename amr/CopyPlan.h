// CopyPlan<D>: which cells move from which source box to which destination box (and across which
// periodic image) when data is copied between two (Layout, Owners) pairs. Computed once per pair of
// layouts and reused; execution aggregates all items between two ranks into one message.
#pragma once

#include <vector>

#include "amr/Comm.h"
#include "amr/Geometry.h"
#include "amr/Layout.h"

namespace valveflow::amr {

template <int D>
class LevelData;

template <int D>
class CopyPlan {
 public:
  // Destination cells `region` (indices of dst box `dst`) are read from src box `src` at index - shift.
  struct Item {
    int src;
    int dst;
    Box<D> region;
    IntVect<D> shift;
    std::size_t order = 0;  // position in the walk every rank makes (the same on any rank count)
  };

  CopyPlan() = default;
  // dst_regions[b]: the cells of dst box b to fill. Sources are the valid boxes of `src` and, for
  // every periodic axis of geom (when given), their periodic images.
  CopyPlan(const Layout<D>& src, const Owners& src_owners, const Layout<D>& dst, const Owners& dst_owners,
           const std::vector<BoxList<D>>& dst_regions, const Geometry<D>* geom, Comm comm);

  // Plan of a same-level ghost fill (ghost cells covered by other boxes or periodic images), cached
  // by layout, owners, ghost width and domain.
  static const CopyPlan& ghost_plan(const Layout<D>& layout, const Owners& owners, int ghost,
                                    const Geometry<D>& geom, Comm comm);
  // Plan of a copy of valid cells of src into dst's valid cells (grown by dst_grow), cached.
  static const CopyPlan& copy_plan(const Layout<D>& src, const Owners& src_owners, const Layout<D>& dst,
                                   const Owners& dst_owners, int dst_grow, const Geometry<D>* geom,
                                   Comm comm);

  // Message buffers live in the plan and are reused from call to call, so execute() allocates
  // nothing after its first call with a given component count; it is therefore not reentrant.
  void execute(const LevelData<D>& src, LevelData<D>& dst, int sc, int dc, int nc) const;
  // The reverse of execute on one field (a plan whose source and destination layouts are the same,
  // such as ghost_plan): adds the values of every destination region into the source cells it was
  // filled from, components [c0, c0+nc). Each source cell receives its contributions in the plan's
  // item order, whatever the distribution, so the sums do not depend on the number of ranks. The
  // destination regions keep their values.
  void execute_add_reverse(LevelData<D>& data, int c0, int nc) const;

  std::size_t num_items() const;
  std::size_t num_remote_cells() const;  // cells this rank sends
  int num_peers() const { return static_cast<int>(send_.size()); }

  // Periodic image shifts of geom (including zero), in a fixed order.
  static std::vector<IntVect<D>> periodic_shifts(const Geometry<D>* geom);

 private:
  // The items exchanged with one peer rank, in the order both ranks walk them, and one message buffer.
  struct Peer {
    int rank = 0;
    std::vector<Item> items;
    std::size_t cells = 0;
    mutable std::vector<double> buf;
  };
  Comm comm_;
  std::vector<Item> local_;
  std::vector<Peer> send_;  // by increasing rank: items this rank sends (src local)
  std::vector<Peer> recv_;  // by increasing rank: items this rank receives (dst local)
  mutable std::vector<MPI_Request> reqs_;
};

}  // namespace valveflow::amr
