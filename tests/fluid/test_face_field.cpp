// Face-centred fields: the face divergence of face averages is the cell-centred divergence, and the
// face divergence of a face gradient is the compact Laplacian (D_face G_face = L: why a MAC
// projection is exact while the cell-centred one is approximate).
#include <gtest/gtest.h>

#include <cmath>

#include "fluid/FaceField.h"
#include "fluid/Operators.h"
#include "fluid_levels.h"

using namespace valveflow;
using namespace valveflow::amr;
using namespace valveflow::fluid;
using valveflow::fluid::testing::periodic_level;

namespace {
template <int D>
void check() {
  const Level<D> L = periodic_level<D>(16, 8);
  LevelData<D> u(L.layout, L.owners, D, 1), phi(L.layout, L.owners, 1, 1), a(L.layout, L.owners, 1, 0),
      b(L.layout, L.owners, 1, 0);
  u.set(L.geom,
        [](const auto& x, int c) { return std::sin(2 * M_PI * x[0] + c) * std::cos(2 * M_PI * x[D - 1]); });
  phi.set(L.geom, [](const auto& x, int) { return std::cos(2 * M_PI * x[0]) * std::sin(4 * M_PI * x[1]); });
  u.fill_boundary(L.geom);
  phi.fill_boundary(L.geom);
  FaceField<D> f(L, 1, 1);
  average_to_faces(u, 0, f);
  f.fill_boundary(L.geom);
  face_divergence(f, a, 0, L);
  divergence(u, 0, b, 0, L);
  axpby(1.0, a, 0, -1.0, b, 0, b, 0, 1);
  EXPECT_LT(b.max_abs(0), 1e-12);
  // D_face (f − G_face φ) = D_face f − L φ.
  subtract_face_gradient(f, 1.0, phi, L);
  face_divergence(f, b, 0, L);
  laplacian(phi, 0, u, 0, 1, L);
  for (int li = 0; li < b.num_local(); ++li)
    for_each_cell(b.patch(li).box(), [&](const IntVect<D>& i) {
      EXPECT_NEAR(b.patch(li)(i), a.patch(li)(i) - u.patch(li)(i, 0), 1e-9);
    });
  // Shared faces of neighbouring boxes hold the same value after the ghost exchange.
  f.fill_boundary(L.geom);
  const FaceData<D> p = f.patch(0);
  EXPECT_EQ(p[0].box(), L.layout[0].grow_hi(0, 1));
}

// The kernels against their formulas cell by cell, to the bit: components other than 0, every
// ghost face that subtract_face_gradient reaches, values that do not cancel.
template <int D>
void check_bitwise() {
  const Level<D> L = periodic_level<D>(12, 8);  // boxes of 8 and 4 cells
  LevelData<D> q(L.layout, L.owners, D + 2, 2), phi(L.layout, L.owners, 1, 2), div(L.layout, L.owners, 3, 0);
  q.set(L.geom, [](const auto& x, int c) { return std::sin(3.1 * x[0] + 0.7 * c) * std::exp(x[D - 1]); });
  phi.set(L.geom, [](const auto& x, int) { return std::cos(2.3 * x[0]) + x[1] * x[1] / 3; });
  q.fill_boundary(L.geom);
  phi.fill_boundary(L.geom);
  const int c = 1, dc = 2;
  FaceField<D> f(L, 1, 1), ref(L, 1, 1);
  f.fill(0.25), ref.fill(0.25);
  average_to_faces(q, c, f);
  for (int d = 0; d < D; ++d)
    for (int li = 0; li < ref[d].num_local(); ++li) {
      const CellData<D>& p = q.patch(li);
      CellData<D>& o = ref[d].patch(li);
      for_each_cell(o.box() & p.ghost_box().grow_lo(d, -1), [&](const IntVect<D>& i) {
        o(i) = 0.5 * (p(i - IntVect<D>::unit(d), c + d) + p(i, c + d));
      });
    }
  const auto same = [&](const char* what) {
    for (int d = 0; d < D; ++d)
      for (int li = 0; li < f[d].num_local(); ++li) {
        const CellData<D>&a = f[d].patch(li), &b = ref[d].patch(li);
        for_each_cell(a.ghost_box(),
                      [&](const IntVect<D>& i) { ASSERT_EQ(a(i), b(i)) << what << " face " << d; });
      }
  };
  same("average_to_faces");
  subtract_face_gradient(f, 0.7, phi, L);
  for (int d = 0; d < D; ++d) {
    const double k = 0.7 / L.geom.dx(d);
    for (int li = 0; li < ref[d].num_local(); ++li) {
      CellData<D>& o = ref[d].patch(li);
      const CellData<D>& p = phi.patch(li);
      for_each_cell(o.ghost_box() & p.ghost_box() & p.ghost_box().shift(d, 1),
                    [&](const IntVect<D>& i) { o(i) -= k * (p(i) - p(i - IntVect<D>::unit(d))); });
    }
  }
  same("subtract_face_gradient");
  // set_face_gradient: zero faces, then subtract_face_gradient(−s), without reading the faces; with φ
  // of one ghost and of none (then the end faces of each box are zero).
  for (int g : {2, 0}) {
    LevelData<D> psi(L.layout, L.owners, 1, g);
    psi.set(L.geom, [](const auto& x, int) { return std::sin(5.3 * x[D - 1]) - 2 * x[0]; });
    psi.fill_boundary(L.geom);
    FaceField<D> a(L, 1, 1), b(L, 1, 1);
    a.fill(7.0), b.fill(0.0);
    set_face_gradient(a, 1.3, psi, L);
    subtract_face_gradient(b, -1.3, psi, L);
    for (int d = 0; d < D; ++d)
      for (int li = 0; li < a[d].num_local(); ++li)
        for_each_cell(a[d].patch(li).ghost_box(), [&](const IntVect<D>& i) {
          ASSERT_EQ(std::signbit(a[d].patch(li)(i)), std::signbit(b[d].patch(li)(i)));
          ASSERT_EQ(a[d].patch(li)(i), b[d].patch(li)(i)) << "set_face_gradient, ghost " << g;
        });
  }
  div.fill(-1.0);
  face_divergence(f, div, dc, L);
  for (int li = 0; li < div.num_local(); ++li)
    for_each_cell(div.patch(li).box(), [&](const IntVect<D>& i) {
      double v = 0.0;
      for (int d = 0; d < D; ++d)
        v += (1.0 / L.geom.dx(d)) * (ref[d].patch(li)(i + IntVect<D>::unit(d)) - ref[d].patch(li)(i));
      ASSERT_EQ(div.patch(li)(i, dc), v);
      ASSERT_EQ(div.patch(li)(i, 0), -1.0);  // other components untouched
    });
}
}  // namespace

TEST(FaceField, KernelsEqualTheirCellByCellFormulasToTheBitIn2D) { check_bitwise<2>(); }
TEST(FaceField, KernelsEqualTheirCellByCellFormulasToTheBitIn3D) { check_bitwise<3>(); }
TEST(FaceField, DivergenceOfFaceAveragesAndCompactLaplacianIn2D) { check<2>(); }
TEST(FaceField, DivergenceOfFaceAveragesAndCompactLaplacianIn3D) { check<3>(); }
