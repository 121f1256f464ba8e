#include "fluid/VorticityTags.h"

#include <cmath>

#include "amr/Loop.h"

namespace valveflow::fluid {

using amr::Box;
using amr::CellData;
using amr::IntVect;

namespace {
// ∂u_c/∂x_d at cell i of patch p: centred inside the patch, one-sided in its edge cells.
template <int D>
double diff(const CellData<D>& p, const amr::Geometry<D>& g, const IntVect<D>& i, int c, int d) {
  const Box<D>& B = p.box();
  const IntVect<D> e = IntVect<D>::unit(d);
  const IntVect<D> lo = i[d] > B.lo[d] ? i - e : i, hi = i[d] < B.hi[d] ? i + e : i;
  if (hi[d] == lo[d]) return 0.0;  // a patch one cell wide in d
  return (p(hi, c) - p(lo, c)) / (g.dx(d) * (hi[d] - lo[d]));
}
}  // namespace

template <int D>
void tag_vorticity(const amr::LevelData<D>& u, const amr::Geometry<D>& g, double threshold,
                   std::vector<IntVect<D>>& tags) {
  for (int li = 0; li < u.num_local(); ++li) {
    const CellData<D>& p = u.patch(li);
    amr::for_each_cell(p.box(), [&](const IntVect<D>& i) {
      double w2 = 0;
      for (int a = 0; a < D; ++a)
        for (int b = a + 1; b < D; ++b) {
          const double w = diff(p, g, i, b, a) - diff(p, g, i, a, b);
          w2 += w * w;
        }
      if (std::sqrt(w2) > threshold) tags.push_back(i);
    });
  }
}

template <int D>
void vorticity(const amr::LevelData<D>& u, const amr::Geometry<D>& g, amr::LevelData<D>& w) {
  for (int li = 0; li < u.num_local(); ++li) {
    const CellData<D>& p = u.patch(li);
    CellData<D>& o = w.patch(li);
    amr::for_each_cell(p.box(), [&](const IntVect<D>& i) {
      if constexpr (D == 2) {
        o(i, 0) = diff(p, g, i, 1, 0) - diff(p, g, i, 0, 1);
      } else {
        double w2 = 0;
        for (int k = 0; k < 3; ++k) {
          const int a = (k + 1) % 3, b = (k + 2) % 3;  // ω_k = ∂u_b/∂x_a − ∂u_a/∂x_b
          o(i, k) = diff(p, g, i, b, a) - diff(p, g, i, a, b);
          w2 += o(i, k) * o(i, k);
        }
        o(i, 3) = std::sqrt(w2);
      }
    });
  }
}

template void vorticity<2>(const amr::LevelData<2>&, const amr::Geometry<2>&, amr::LevelData<2>&);
template void vorticity<3>(const amr::LevelData<3>&, const amr::Geometry<3>&, amr::LevelData<3>&);
template void tag_vorticity<2>(const amr::LevelData<2>&, const amr::Geometry<2>&, double,
                               std::vector<IntVect<2>>&);
template void tag_vorticity<3>(const amr::LevelData<3>&, const amr::Geometry<3>&, double,
                               std::vector<IntVect<3>>&);

}  // namespace valveflow::fluid
