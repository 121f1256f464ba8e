#include "amr/Cluster.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <optional>
#include <sstream>
#include <utility>

#include "amr/Error.h"
#include "amr/Loop.h"

namespace valveflow::amr {

void validate(const ClusterParams& p) {
  auto fail = [](const std::string& what) { throw InputError("ClusterParams: " + what); };
  if (!(p.efficiency > 0.0 && p.efficiency <= 1.0))
    fail("efficiency = " + std::to_string(p.efficiency) + " must lie in (0, 1]");
  if (p.blocking_factor < 1)
    fail("blocking_factor = " + std::to_string(p.blocking_factor) + " must be at least 1");
  if (p.max_box_size < p.blocking_factor || p.max_box_size % p.blocking_factor != 0)
    fail("max_box_size = " + std::to_string(p.max_box_size) +
         " must be a positive multiple of blocking_factor = " + std::to_string(p.blocking_factor));
}

namespace {

template <typename T>
std::string str(const T& x) {
  std::ostringstream os;
  os << x;
  return os.str();
}

// The distinct blocks holding tags, sorted (last axis most significant): the order of `tags` and
// duplicates no longer matter after this.
template <int D>
std::vector<IntVect<D>> blocked_tags(const std::vector<IntVect<D>>& tags, int bf) {
  std::vector<IntVect<D>> b;
  b.reserve(tags.size());
  for (const auto& t : tags) b.push_back(coarsen(t, bf));
  std::sort(b.begin(), b.end());
  b.erase(std::unique(b.begin(), b.end()), b.end());
  return b;
}

template <int D>
Box<D> tag_bounds(const IntVect<D>* first, const IntVect<D>* last) {
  Box<D> b(*first, *first);
  for (const IntVect<D>* t = first + 1; t != last; ++t) {
    b.lo = min(b.lo, *t);
    b.hi = max(b.hi, *t);
  }
  return b;
}

// A cut of a box along `axis`: cells with index < `at` go to the first part.
struct Cut {
  int axis = -1;
  int at = 0;
};

// Distance of the cut before index i of an n-cell signature from the middle, as a fraction of n.
double off_centre(int i, int n) { return std::abs(2.0 * i - n) / n; }

// Berger–Rigoutsos on the blocked lattice. Signatures are counted from the tags of the box (one pass
// over them per box, never one per candidate cut), and the tags are partitioned in place at each cut,
// so the work is O(tags x depth) whatever the extent of the tagged region.
template <int D>
class BergerRigoutsos {
 public:
  BergerRigoutsos(double efficiency, int max_blocks) : efficiency_(efficiency), max_blocks_(max_blocks) {}

  BoxList<D> run(std::vector<IntVect<D>>& tags) {
    BoxList<D> out;
    if (tags.empty()) return out;
    // Depth first, first part before second, so the output order is fixed by the tags alone.
    std::vector<std::pair<IntVect<D>*, IntVect<D>*>> stack{{tags.data(), tags.data() + tags.size()}};
    while (!stack.empty()) {
      auto [first, last] = stack.back();
      stack.pop_back();
      const Box<D> box = tag_bounds<D>(first, last);
      const double eff = static_cast<double>(last - first) / static_cast<double>(box.num_cells());
      bool too_long = false;
      for (int d = 0; d < D; ++d) too_long = too_long || box.size(d) > max_blocks_;
      if (!too_long && eff >= efficiency_) {
        out.push_back(box);
        continue;
      }
      // An efficient box that is only too long is cut across its long sides; otherwise any side.
      std::array<bool, D> axes;
      for (int d = 0; d < D; ++d) axes[d] = !(eff >= efficiency_) || box.size(d) > max_blocks_;
      signatures(box, first, last);
      Cut cut = hole(box, axes);
      if (cut.axis < 0) cut = inflection(box, axes);
      if (cut.axis < 0) cut = bisection(box, axes);
      const int d = cut.axis, at = cut.at;
      IntVect<D>* mid = std::partition(first, last, [d, at](const IntVect<D>& t) { return t[d] < at; });
      stack.push_back({mid, last});
      stack.push_back({first, mid});
    }
    return out;
  }

 private:
  // sig_[d][i]: number of tags of the box in the slab of index box.lo[d] + i along axis d.
  void signatures(const Box<D>& box, const IntVect<D>* first, const IntVect<D>* last) {
    for (int d = 0; d < D; ++d) sig_[d].assign(box.size(d), 0);
    for (const IntVect<D>* t = first; t != last; ++t)
      for (int d = 0; d < D; ++d) ++sig_[d][(*t)[d] - box.lo[d]];
  }

  // A zero of a signature: the two sides hold tags (the box is their bounding box) and nothing is lost
  // between them. The hole nearest the middle of its side wins.
  Cut hole(const Box<D>& box, const std::array<bool, D>& axes) const {
    Cut best;
    double best_off = 2;
    for (int d = 0; d < D; ++d) {
      if (!axes[d]) continue;
      const int n = box.size(d);
      for (int i = 1; i + 1 < n; ++i) {
        if (sig_[d][i] != 0) continue;
        const double off = off_centre(i, n);
        if (off < best_off) best_off = off, best = {d, box.lo[d] + i};
      }
    }
    return best;
  }

  // Where the discrete Laplacian of a signature changes sign (an edge of the tagged region), the cut
  // goes between the two cells; the largest jump of the Laplacian wins, then the cut nearest the middle.
  Cut inflection(const Box<D>& box, const std::array<bool, D>& axes) const {
    Cut best;
    std::int64_t best_jump = 0;
    double best_off = 2;
    for (int d = 0; d < D; ++d) {
      if (!axes[d]) continue;
      const auto& s = sig_[d];
      const int n = box.size(d);
      auto lap = [&s](int i) { return std::int64_t{s[i - 1]} - 2 * std::int64_t{s[i]} + s[i + 1]; };
      for (int i = 1; i + 2 < n; ++i) {
        const std::int64_t a = lap(i), b = lap(i + 1);
        if (!((a < 0 && b > 0) || (a > 0 && b < 0))) continue;
        const std::int64_t jump = std::abs(b - a);
        const double off = off_centre(i + 1, n);
        if (jump > best_jump || (jump == best_jump && off < best_off))
          best_jump = jump, best_off = off, best = {d, box.lo[d] + i + 1};
      }
    }
    return best;
  }

  Cut bisection(const Box<D>& box, const std::array<bool, D>& axes) const {
    int d = -1;
    for (int e = 0; e < D; ++e)
      if (axes[e] && (d < 0 || box.size(e) > box.size(d))) d = e;
    return {d, box.lo[d] + box.size(d) / 2};
  }

  double efficiency_;
  int max_blocks_;
  std::array<std::vector<int>, D> sig_;
};

// Cut positions (first index of every piece after the first) that split [lo, hi] into pieces of at
// most max_size cells, at multiples of bf only.
std::vector<int> cuts_along(int lo, int hi, int max_size, int bf) {
  const int n = hi - lo + 1;
  if (n <= max_size) return {};
  // Greedy from the low end gives the fewest pieces (always possible since max_size >= bf).
  std::vector<int> greedy;
  for (int pos = lo; hi - pos + 1 > max_size;) {
    pos = floor_div(pos + max_size, bf) * bf;
    greedy.push_back(pos);
  }
  // As many pieces, of nearly equal length: the multiple of bf nearest each equal division.
  const int k = static_cast<int>(greedy.size()) + 1;
  std::vector<int> equal;
  int prev = lo;
  for (int j = 1; j < k; ++j) {
    const double target = lo + static_cast<double>(j) * n / k;
    const int m = static_cast<int>(std::lround(target / bf)) * bf;
    if (m <= prev || m > hi || m - prev > max_size) return greedy;
    equal.push_back(prev = m);
  }
  return hi + 1 - prev <= max_size ? equal : greedy;
}

}  // namespace

template <int D>
BoxList<D> cluster(const std::vector<IntVect<D>>& tags, const Box<D>& domain, const ClusterParams& params) {
  validate(params);
  const int bf = params.blocking_factor;
  if (domain.empty() || !domain.coarsenable(bf))
    throw InputError("cluster: domain " + str(domain) +
                     " must be non-empty and aligned to blocking_factor = " + std::to_string(bf));
  for (const auto& t : tags)
    if (!domain.contains(t))
      throw InputError("cluster: tag " + str(t) + " lies outside the domain " + str(domain) +
                       "; tag only cells of the level");
  std::vector<IntVect<D>> blocks = blocked_tags(tags, bf);
  BoxList<D> boxes = BergerRigoutsos<D>(params.efficiency, params.max_box_size / bf).run(blocks);
  for (auto& b : boxes) b = b.refine(bf) & domain;
  return boxes;
}

template <int D>
BoxList<D> chop(const BoxList<D>& boxes, int max_size, int blocking_factor) {
  if (blocking_factor < 1 || max_size < blocking_factor)
    throw InputError("chop: max_size = " + std::to_string(max_size) + " and blocking_factor = " +
                     std::to_string(blocking_factor) + " must satisfy 1 <= blocking_factor <= max_size");
  BoxList<D> out;
  for (const auto& box : boxes) {
    if (box.empty()) continue;
    BoxList<D> pieces{box};
    // Last axis first, so the pieces come out x fastest.
    for (int d = D - 1; d >= 0; --d) {
      const std::vector<int> cuts = cuts_along(box.lo[d], box.hi[d], max_size, blocking_factor);
      if (cuts.empty()) continue;
      BoxList<D> next;
      for (const auto& p : pieces) {
        int lo = box.lo[d];
        for (std::size_t c = 0; c <= cuts.size(); ++c) {
          Box<D> q = p;
          q.lo[d] = lo;
          q.hi[d] = c < cuts.size() ? cuts[c] - 1 : box.hi[d];
          next.push_back(q);
          if (c < cuts.size()) lo = cuts[c];
        }
      }
      pieces = std::move(next);
    }
    out.insert(out.end(), pieces.begin(), pieces.end());
  }
  return out;
}

template <int D>
BoxList<D> split_to_count(BoxList<D> boxes, int count, int blocking_factor) {
  if (blocking_factor < 1)
    throw InputError("split_to_count: blocking_factor = " + std::to_string(blocking_factor) +
                     " must be at least 1");
  const int bf = blocking_factor;
  // The cut of box b across axis d nearest its middle, on the lattice of bf; none when no line of that
  // lattice lies strictly inside b along d (an aligned box one block wide).
  auto cut_of = [bf](const Box<D>& b, int d) -> std::optional<int> {
    const int first = floor_div(b.lo[d] + bf, bf) * bf;  // smallest multiple of bf above lo
    const int last = floor_div(b.hi[d], bf) * bf;        // largest multiple of bf ≤ hi
    if (first > last) return std::nullopt;
    const int mid = b.lo[d] + b.size(d) / 2;
    const int c = std::clamp(static_cast<int>(std::lround(static_cast<double>(mid) / bf)) * bf, first, last);
    return c;
  };
  while (static_cast<int>(boxes.size()) < count) {
    // Boxes in order of size, largest first; split the first that can be split.
    std::vector<std::size_t> order(boxes.size());
    for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
    std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
      return boxes[a].num_cells() > boxes[b].num_cells();
    });
    bool split = false;
    for (std::size_t i : order) {
      const Box<D> b = boxes[i];
      std::array<int, D> axes;
      for (int d = 0; d < D; ++d) axes[d] = d;
      std::stable_sort(axes.begin(), axes.end(), [&](int x, int y) { return b.size(x) > b.size(y); });
      for (int d : axes) {
        const auto c = cut_of(b, d);
        if (!c) continue;
        Box<D> lo = b, hi = b;
        lo.hi[d] = *c - 1;
        hi.lo[d] = *c;
        boxes[i] = lo;
        boxes.insert(boxes.begin() + static_cast<std::ptrdiff_t>(i) + 1, hi);
        split = true;
        break;
      }
      if (split) break;
    }
    if (!split) break;
  }
  return boxes;
}

template <int D>
double efficiency(const BoxList<D>& boxes, const std::vector<IntVect<D>>& tags, int blocking_factor) {
  if (blocking_factor < 1)
    throw InputError("efficiency: blocking_factor = " + std::to_string(blocking_factor) +
                     " must be at least 1");
  const std::vector<IntVect<D>> blocks = blocked_tags(tags, blocking_factor);
  std::int64_t tagged = 0, total = 0;
  for (const auto& box : boxes) {
    const Box<D> cb = box.coarsen(blocking_factor);
    total += cb.num_cells();
    // Sorted with the last axis most significant, the tags of one x-row of the box are contiguous.
    for_each_row(cb, [&](const IntVect<D>& start, int n) {
      IntVect<D> end = start;
      end[0] += n - 1;
      tagged += std::upper_bound(blocks.begin(), blocks.end(), end) -
                std::lower_bound(blocks.begin(), blocks.end(), start);
    });
  }
  return total == 0 ? 1.0 : static_cast<double>(tagged) / static_cast<double>(total);
}

#define VALVEFLOW_INSTANTIATE(D)                                                                    \
  template BoxList<D> cluster(const std::vector<IntVect<D>>&, const Box<D>&, const ClusterParams&); \
  template BoxList<D> chop(const BoxList<D>&, int, int);                                            \
  template BoxList<D> split_to_count(BoxList<D>, int, int);                                         \
  template double efficiency(const BoxList<D>&, const std::vector<IntVect<D>>&, int);
VALVEFLOW_INSTANTIATE(2)
VALVEFLOW_INSTANTIATE(3)
#undef VALVEFLOW_INSTANTIATE

}  // namespace valveflow::amr
