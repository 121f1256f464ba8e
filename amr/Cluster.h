// Clustering of tagged cells into boxes (Berger & Rigoutsos 1991, "An algorithm for point clustering
// and grid generation", IEEE Trans. Syst. Man Cybern. 21:1278), with a blocking factor and a maximum
// box size, and the box chopping and efficiency measures that go with it.
#pragma once

#include <vector>

#include "amr/BoxList.h"

namespace valveflow::amr {

struct ClusterParams {
  double efficiency = 0.7;  // minimum fraction of tagged (blocked) cells in every box, in (0, 1]
  int blocking_factor = 4;  // box corners and sizes are multiples of this, in tag-lattice cells (>= 1)
  int max_box_size = 64;  // no box side longer than this, in tag-lattice cells (multiple of blocking_factor)
};

// Throws InputError naming the parameter when efficiency is outside (0, 1], blocking_factor < 1 or
// max_box_size is not a positive multiple of blocking_factor.
void validate(const ClusterParams& params);

// Berger–Rigoutsos: boxes on the tag lattice covering every tag. Works on the lattice coarsened by
// blocking_factor (a block is tagged if any of its cells is), so all boxes are aligned to
// blocking_factor. A candidate box is first shrunk to the bounding box of its tags, then accepted when
// its efficiency (tagged blocks / blocks) >= params.efficiency and no side exceeds max_box_size;
// otherwise it is split at a hole in the signature, else at the strongest inflection of the signature's
// Laplacian, else by bisection of the longest side. Boxes lie inside `domain`, which must be aligned to
// blocking_factor and contain every tag. Deterministic: the same set of tags gives the same boxes in the
// same order whatever the order of `tags`; duplicate tags are allowed. The boxes are disjoint.
template <int D>
BoxList<D> cluster(const std::vector<IntVect<D>>& tags, const Box<D>& domain, const ClusterParams& params);

// Splits boxes so that no side exceeds max_size, cutting only at indices that are multiples of
// blocking_factor (max_size >= blocking_factor) into pieces of nearly equal length. The union is kept
// exactly; the pieces of a box follow it in the output, in x-fastest order.
template <int D>
BoxList<D> chop(const BoxList<D>& boxes, int max_size, int blocking_factor);

// Splits the box with the most cells (the first of equals) in two, across its longest side that
// spans at least two blocks, at the multiple of blocking_factor nearest its middle, until there are
// at least `count` boxes or no box can be split: so that each of `count` ranks can own a part of a
// level (AMReX's refine_grid_layout does the same). The halves of a box take its place in the list.
// The union is kept exactly; deterministic.
template <int D>
BoxList<D> split_to_count(BoxList<D> boxes, int count, int blocking_factor);

// Efficiency of disjoint `boxes` for `tags` on the lattice blocked by blocking_factor: tagged blocks
// inside the boxes / blocks of the boxes (boxes coarsened by blocking_factor). 1 for no boxes.
template <int D>
double efficiency(const BoxList<D>& boxes, const std::vector<IntVect<D>>& tags, int blocking_factor);

}  // namespace valveflow::amr
