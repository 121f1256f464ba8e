#include "fluid/FaceField.h"

namespace valveflow::fluid {

using amr::Box;
using amr::CellData;
using amr::IntVect;
using amr::LevelData;

template <int D>
void FaceField<D>::define(const amr::Level<D>& level, int ncomp, int ghost) {
  for (int d = 0; d < D; ++d) {
    amr::BoxList<D> boxes;
    for (const auto& b : level.layout) boxes.push_back(b.grow_hi(d, 1));
    layouts_[d] = amr::Layout<D>(boxes);
    faces_[d].define(layouts_[d], level.owners, ncomp, ghost, level.comm);
  }
}

template <int D>
void FaceField<D>::fill_boundary(const amr::Geometry<D>& geom) {
  for (int d = 0; d < D; ++d) faces_[d].fill_boundary(geom);
}

template <int D>
void FaceField<D>::fill(double v) {
  for (int d = 0; d < D; ++d) faces_[d].fill(v);
}

template <int D>
amr::FaceData<D> FaceField<D>::patch(int li) const {
  const CellData<D>& f0 = faces_[0].patch(li);
  Box<D> cells = f0.box();
  cells.hi[0] -= 1;
  amr::FaceData<D> out(cells, f0.ncomp(), f0.ghost());
  for (int d = 0; d < D; ++d) {
    const CellData<D>& src = faces_[d].patch(li);
    out[d].copy_from(src, src.ghost_box(), 0, 0, src.ncomp());
  }
  return out;
}

// The three kernels below run row by row on raw pointers: with IntVect indexing into several patches
// the compiler recomputed every offset and reloaded across the stores (about 60 instructions per
// cell of face_divergence in 2D). The arithmetic, and so the result, is the same to the bit.
template <int D>
void average_to_faces(const LevelData<D>& q, int c, FaceField<D>& faces) {
  for (int d = 0; d < D; ++d) {
    LevelData<D>& f = faces[d];
    for (int li = 0; li < f.num_local(); ++li) {
      const CellData<D>& p = q.patch(li);
      CellData<D>& out = f.patch(li);
      const Box<D> region = out.box() & p.ghost_box().grow_lo(d, -1);
      const std::ptrdiff_t st = p.stride(d);
      amr::for_each_row(region, [&](const IntVect<D>& i, int n) {
        double* __restrict o = &out(i);
        const double* __restrict a = p.data() + p.offset(i, c + d);
        for (int k = 0; k < n; ++k) o[k] = 0.5 * (a[k - st] + a[k]);
      });
    }
  }
}

template <int D>
void face_divergence(const FaceField<D>& u, LevelData<D>& div, int dc, const amr::Level<D>& level) {
  for (int li = 0; li < div.num_local(); ++li) {
    CellData<D>& out = div.patch(li);
    amr::for_each_row(out.box(), [&](const IntVect<D>& i, int n) {
      double* __restrict o = &out(i, dc);
      for (int k = 0; k < n; ++k) o[k] = 0.0;
      for (int d = 0; d < D; ++d) {
        const CellData<D>& f = u[d].patch(li);
        const double s = 1.0 / level.geom.dx(d);
        const std::ptrdiff_t st = f.stride(d);
        const double* __restrict a = f.data() + f.offset(i);
        for (int k = 0; k < n; ++k) o[k] += s * (a[k + st] - a[k]);
      }
    });
  }
}

namespace {
// out −= k·(φ_i − φ_{i−e_d}) with k = s/h_d, or with `assign` out = 0 − k·(…), the same operations
// from a zero out.
template <int D, bool assign>
void face_gradient_kernel(FaceField<D>& u, double s, const LevelData<D>& phi, const amr::Level<D>& level) {
  for (int d = 0; d < D; ++d) {
    LevelData<D>& f = u[d];
    const double k = s / level.geom.dx(d);
    for (int li = 0; li < f.num_local(); ++li) {
      CellData<D>& out = f.patch(li);
      const CellData<D>& p = phi.patch(li);
      const Box<D> region = out.ghost_box() & p.ghost_box() & p.ghost_box().shift(d, 1);
      if (assign && !(region == out.ghost_box())) out.fill(0.0, out.ghost_box(), 0, out.ncomp());
      const std::ptrdiff_t st = p.stride(d);
      amr::for_each_row(region, [&](const IntVect<D>& i, int n) {
        double* __restrict o = &out(i);
        const double* __restrict a = p.data() + p.offset(i);
        if constexpr (assign) {
          for (int m = 0; m < n; ++m) o[m] = 0.0 - k * (a[m] - a[m - st]);
        } else {
          for (int m = 0; m < n; ++m) o[m] -= k * (a[m] - a[m - st]);
        }
      });
    }
  }
}
}  // namespace

template <int D>
void subtract_face_gradient(FaceField<D>& u, double s, const LevelData<D>& phi, const amr::Level<D>& level) {
  face_gradient_kernel<D, false>(u, s, phi, level);
}

template <int D>
void set_face_gradient(FaceField<D>& u, double s, const LevelData<D>& phi, const amr::Level<D>& level) {
  face_gradient_kernel<D, true>(u, -s, phi, level);
}

template class FaceField<2>;
template class FaceField<3>;
#define VALVEFLOW_INSTANTIATE(D)                                                                          \
  template void average_to_faces(const LevelData<D>&, int, FaceField<D>&);                                \
  template void face_divergence(const FaceField<D>&, LevelData<D>&, int, const amr::Level<D>&);           \
  template void subtract_face_gradient(FaceField<D>&, double, const LevelData<D>&, const amr::Level<D>&); \
  template void set_face_gradient(FaceField<D>&, double, const LevelData<D>&, const amr::Level<D>&);
VALVEFLOW_INSTANTIATE(2)
VALVEFLOW_INSTANTIATE(3)
#undef VALVEFLOW_INSTANTIATE

}  // namespace valveflow::fluid
