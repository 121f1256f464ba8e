#include "fluid/VorticityTags.h"

#include <cmath>

#include "amr/Loop.h"

namespace valveflow::fluid {

using amr::Box;
using amr::CellData;
using amr::IntVect;

template <int D>
void tag_vorticity(const amr::LevelData<D>& u, const amr::Geometry<D>& g, double threshold,
                   std::vector<IntVect<D>>& tags) {
  for (int li = 0; li < u.num_local(); ++li) {
    const CellData<D>& p = u.patch(li);
    const Box<D>& B = p.box();
    auto diff = [&](const IntVect<D>& i, int c, int d) {
      const IntVect<D> e = IntVect<D>::unit(d);
      const IntVect<D> lo = i[d] > B.lo[d] ? i - e : i, hi = i[d] < B.hi[d] ? i + e : i;
      if (hi[d] == lo[d]) return 0.0;  // a patch one cell wide in d
      return (p(hi, c) - p(lo, c)) / (g.dx(d) * (hi[d] - lo[d]));
    };
    amr::for_each_cell(B, [&](const IntVect<D>& i) {
      double w2 = 0;
      for (int a = 0; a < D; ++a)
        for (int b = a + 1; b < D; ++b) {
          const double w = diff(i, b, a) - diff(i, a, b);
          w2 += w * w;
        }
      if (std::sqrt(w2) > threshold) tags.push_back(i);
    });
  }
}

template void tag_vorticity<2>(const amr::LevelData<2>&, const amr::Geometry<2>&, double,
                               std::vector<IntVect<2>>&);
template void tag_vorticity<3>(const amr::LevelData<3>&, const amr::Geometry<3>&, double,
                               std::vector<IntVect<3>>&);

}  // namespace valveflow::fluid
