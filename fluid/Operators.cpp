#include "fluid/Operators.h"

namespace valveflow::fluid {

using amr::CellData;
using amr::IntVect;
using amr::LevelData;

template <int D>
void gradient(const LevelData<D>& psi, int pc, LevelData<D>& g, int gc, const amr::Level<D>& level) {
  for (int li = 0; li < psi.num_local(); ++li) {
    const CellData<D>& p = psi.patch(li);
    CellData<D>& out = g.patch(li);
    for (int d = 0; d < D; ++d) {
      const double s = 0.5 / level.geom.dx(d);
      const std::ptrdiff_t o = p.stride(d);
      const double* a = p.comp_data(pc);
      amr::for_each_row(p.box(), [&](const IntVect<D>& start, int n) {
        const double* q = a + p.offset(start);
        double* r = &out(start, gc + d);
        for (int i = 0; i < n; ++i) r[i] = s * (q[i + o] - q[i - o]);
      });
    }
  }
}

template <int D>
void divergence(const LevelData<D>& u, int uc, LevelData<D>& div, int dc, const amr::Level<D>& level) {
  for (int li = 0; li < u.num_local(); ++li) {
    const CellData<D>& p = u.patch(li);
    CellData<D>& out = div.patch(li);
    out.fill(0.0, p.box(), dc, 1);
    for (int d = 0; d < D; ++d) {
      const double s = 0.5 / level.geom.dx(d);
      const std::ptrdiff_t o = p.stride(d);
      amr::for_each_row(p.box(), [&](const IntVect<D>& start, int n) {
        const double* q = p.data() + p.offset(start, uc + d);
        double* r = &out(start, dc);
        for (int i = 0; i < n; ++i) r[i] += s * (q[i + o] - q[i - o]);
      });
    }
  }
}

template <int D>
void laplacian(const LevelData<D>& psi, int pc, LevelData<D>& lap, int lc, int ncomp,
               const amr::Level<D>& level) {
  for (int li = 0; li < psi.num_local(); ++li) {
    const CellData<D>& p = psi.patch(li);
    CellData<D>& out = lap.patch(li);
    for (int c = 0; c < ncomp; ++c) {
      out.fill(0.0, p.box(), lc + c, 1);
      for (int d = 0; d < D; ++d) {
        const double s = 1.0 / (level.geom.dx(d) * level.geom.dx(d));
        const std::ptrdiff_t o = p.stride(d);
        amr::for_each_row(p.box(), [&](const IntVect<D>& start, int n) {
          const double* q = p.data() + p.offset(start, pc + c);
          double* r = &out(start, lc + c);
          for (int i = 0; i < n; ++i) r[i] += s * (q[i + o] - 2 * q[i] + q[i - o]);
        });
      }
    }
  }
}

template <int D>
void axpby(double a, const LevelData<D>& x, int xc, double b, const LevelData<D>& y, int yc,
           LevelData<D>& out, int oc, int ncomp) {
  for (int li = 0; li < out.num_local(); ++li) {
    const CellData<D>& px = x.patch(li);
    const CellData<D>& py = y.patch(li);
    CellData<D>& po = out.patch(li);
    for (int c = 0; c < ncomp; ++c)
      amr::for_each_row(po.box(), [&](const IntVect<D>& start, int n) {
        const double* p = px.data() + px.offset(start, xc + c);
        const double* q = py.data() + py.offset(start, yc + c);
        double* r = &po(start, oc + c);
        for (int i = 0; i < n; ++i) r[i] = a * p[i] + b * q[i];
      });
  }
}

template <int D>
void axpbypcz(double a, const LevelData<D>& x, int xc, double b, const LevelData<D>& y, int yc, double c,
              const LevelData<D>& z, int zc, LevelData<D>& out, int oc, int ncomp) {
  for (int li = 0; li < out.num_local(); ++li) {
    const CellData<D>& px = x.patch(li);
    const CellData<D>& py = y.patch(li);
    const CellData<D>& pz = z.patch(li);
    CellData<D>& po = out.patch(li);
    for (int k = 0; k < ncomp; ++k)
      amr::for_each_row(po.box(), [&](const IntVect<D>& start, int n) {
        const double* p = px.data() + px.offset(start, xc + k);
        const double* q = py.data() + py.offset(start, yc + k);
        const double* s = pz.data() + pz.offset(start, zc + k);
        double* r = &po(start, oc + k);
        for (int i = 0; i < n; ++i) {
          const double ab = a * p[i] + b * q[i];
          r[i] = ab + c * s[i];
        }
      });
  }
}

#define VALVEFLOW_INSTANTIATE(D)                                                                         \
  template void gradient(const LevelData<D>&, int, LevelData<D>&, int, const amr::Level<D>&);            \
  template void divergence(const LevelData<D>&, int, LevelData<D>&, int, const amr::Level<D>&);          \
  template void laplacian(const LevelData<D>&, int, LevelData<D>&, int, int, const amr::Level<D>&);      \
  template void axpby(double, const LevelData<D>&, int, double, const LevelData<D>&, int, LevelData<D>&, \
                      int, int);                                                                         \
  template void axpbypcz(double, const LevelData<D>&, int, double, const LevelData<D>&, int, double,     \
                         const LevelData<D>&, int, LevelData<D>&, int, int);
VALVEFLOW_INSTANTIATE(2)
VALVEFLOW_INSTANTIATE(3)
#undef VALVEFLOW_INSTANTIATE

}  // namespace valveflow::fluid
