// Levels built by hand for the fluid tests.
#pragma once

#include <array>

#include "amr/Level.h"

namespace valveflow::fluid::testing {

// The periodic unit square/cube with n cells per axis, tiled by boxes of side `box`, all on rank 0.
template <int D>
amr::Level<D> periodic_level(int n, int box) {
  amr::Level<D> L;
  std::array<double, D> lo{}, hi;
  hi.fill(1.0);
  std::array<bool, D> per;
  per.fill(true);
  L.geom =
      amr::Geometry<D>(amr::Box<D>(amr::IntVect<D>::zero(), amr::IntVect<D>::constant(n - 1)), lo, hi, per);
  L.layout = amr::Layout<D>(amr::tile(L.geom.domain, box));
  L.owners.assign(L.layout.size(), 0);
  return L;
}

}  // namespace valveflow::fluid::testing
