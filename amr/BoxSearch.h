// BoxSearch<D>: which boxes of a list meet a box or hold a cell, without looking at every box. The
// boxes are registered in a uniform grid of bins over their bounding box, each bin as large as the
// largest box per axis (grown when the bins would outnumber the boxes by far), so a box meets at
// most 2^D bins and a query looks at the few boxes of the bins it meets: copy plans, point→box
// lookups and nesting checks are O(boxes) instead of O(boxes²) (bench/bench_box_search.cpp).
#pragma once

#include <algorithm>
#include <cstdint>
#include <utility>
#include <vector>

#include "amr/BoxList.h"
#include "amr/Loop.h"

namespace valveflow::amr {

template <int D>
class BoxSearch {
 public:
  BoxSearch() = default;
  explicit BoxSearch(BoxList<D> boxes) : boxes_(std::move(boxes)) {
    const BoxList<D>& list = boxes_;
    if (list.empty()) return;
    bound_ = bounding_box(list);
    IntVect<D> ext = IntVect<D>::constant(1);
    for (const auto& b : list)
      for (int d = 0; d < D; ++d) ext[d] = std::max(ext[d], b.size(d));
    // At most about 4 bins per box (and 64 at least): a few far-apart small boxes do not make a huge
    // empty grid.
    const double limit = 4.0 * static_cast<double>(list.size()) + 64.0;
    for (;;) {
      double n = 1;
      for (int d = 0; d < D; ++d) {
        nbins_[d] = (bound_.size(d) + ext[d] - 1) / ext[d];
        n *= nbins_[d];
      }
      if (n <= limit) break;
      for (int d = 0; d < D; ++d) ext[d] *= 2;
    }
    bin_ = ext;
    std::int64_t total = 1;
    for (int d = 0; d < D; ++d) total *= nbins_[d];
    bins_.assign(static_cast<std::size_t>(total), {});
    for (int k = 0; k < static_cast<int>(list.size()); ++k)
      for_each_bin(list[k], [&](std::size_t bin) { bins_[bin].push_back(k); });
  }

  // Indices of the boxes that meet b, in increasing order (appended to out, which is cleared).
  void intersecting(const Box<D>& b, std::vector<int>& out) const {
    out.clear();
    if (bins_.empty() || (b & bound_).empty()) return;
    for_each_bin(b, [&](std::size_t bin) {
      for (int k : bins_[bin])
        if (!(boxes_[k] & b).empty()) out.push_back(k);
    });
    std::sort(out.begin(), out.end());
    out.erase(std::unique(out.begin(), out.end()), out.end());
  }
  std::vector<int> intersecting(const Box<D>& b) const {
    std::vector<int> out;
    intersecting(b, out);
    return out;
  }
  // The box that holds cell p (the first in list order when boxes overlap), or -1.
  int find(const IntVect<D>& p) const {
    if (bins_.empty() || !bound_.contains(p)) return -1;
    int best = -1;
    for (int k : bins_[bin_index(p)])
      if (boxes_[k].contains(p) && (best < 0 || k < best)) best = k;
    return best;
  }

 private:
  std::size_t bin_index(const IntVect<D>& p) const {
    std::size_t k = 0;
    for (int d = D - 1; d >= 0; --d)
      k = k * nbins_[d] + static_cast<std::size_t>((p[d] - bound_.lo[d]) / bin_[d]);
    return k;
  }
  template <class F>
  void for_each_bin(const Box<D>& b, F&& f) const {
    const Box<D> c = b & bound_;
    if (c.empty()) return;
    IntVect<D> lo, hi;
    for (int d = 0; d < D; ++d) {
      lo[d] = (c.lo[d] - bound_.lo[d]) / bin_[d];
      hi[d] = (c.hi[d] - bound_.lo[d]) / bin_[d];
    }
    for_each_cell(Box<D>(lo, hi), [&](const IntVect<D>& q) {
      std::size_t k = 0;
      for (int d = D - 1; d >= 0; --d) k = k * nbins_[d] + static_cast<std::size_t>(q[d]);
      f(k);
    });
  }

  BoxList<D> boxes_;
  Box<D> bound_;
  IntVect<D> bin_, nbins_;
  std::vector<std::vector<int>> bins_;
};

}  // namespace valveflow::amr
