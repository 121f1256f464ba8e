// Proper nesting: a fine level must lie at least `buffer` coarse cells inside the next coarser level,
// so that coarse-fine interpolation stencils and the IB kernel support near the fine boundary find
// coarse data (docs/amr.md, "Tagging, clustering, nesting, load balance"; docs/ib.md, "Levels that
// follow the structure, and restarts"). Distances are in the max norm: a diagonal neighbour counts.
#pragma once

#include <array>
#include <type_traits>

#include "amr/BoxList.h"

namespace valveflow::amr {

// Periodicity per axis, as in Geometry<D>::periodic. Written through type_identity so that D is deduced
// from the boxes (std::array's size is a size_t, which would not deduce the int D).
template <int D>
using Periodic = std::type_identity_t<std::array<bool, D>>;

// The cells of the union of disjoint `boxes` (inside `domain`) whose max-norm distance to every cell
// of `domain` outside the union exceeds `buffer`: the union shrunk by `buffer` cells. Cells beyond
// a non-periodic side of the domain do not count as outside (a side on the physical boundary is no
// inside boundary); along a periodic axis the union wraps. Returned as disjoint boxes.
template <int D>
BoxList<D> nesting_domain(const BoxList<D>& boxes, const Box<D>& domain, const Periodic<D>& periodic,
                          int buffer);

// True when every fine box, coarsened by ratio, lies inside nesting_domain(coarse, coarse_domain,
// periodic, buffer).
template <int D>
bool properly_nested(const BoxList<D>& fine, int ratio, const BoxList<D>& coarse, const Box<D>& coarse_domain,
                     const Periodic<D>& periodic, int buffer);

}  // namespace valveflow::amr
