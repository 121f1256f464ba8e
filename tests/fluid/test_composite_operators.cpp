// The composite operators of docs/numerics.md §8.2: L^comp is the single-level L on one level, exact on
// quadratics with Neumann data across coarse-fine interfaces, and has local truncation error O(h) at
// interface cells and O(h²) elsewhere; the composite divergence is conservative to round-off; the
// composite gradient is exact on linear functions, covered cells included.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "amr/Composite.h"
#include "amr/CopyPlan.h"
#include "fluid/CompositeOperators.h"
#include "fluid/FaceField.h"
#include "fluid/Operators.h"
#include "tests/fluid/composite_setup.h"

using namespace valveflow;
using namespace valveflow::fluid;
using namespace valveflow::fluid::testing;
using amr::Box;
using amr::IntVect;

namespace {

// Two levels, an L-shaped fine region away from the sides; a third level inside it.
template <int D>
Config<D> l_shape(int R, bool periodic, int levels = 2, int R2 = 2) {
  Config<D> c;
  c.n0 = 16;
  c.ratios = {R, R2};
  c.boxes.push_back({cbox<D>({4, 4, 4}, {11, 7, 11}), cbox<D>({4, 8, 4}, {7, 11, 11})});
  if (levels > 2) c.boxes.push_back({cbox<D>({5 * R, 5 * R, 5 * R}, {7 * R - 1, 7 * R - 1, 7 * R - 1})});
  c.periodic.fill(periodic);
  return c;
}

template <int D>
ScalarBc<D> neumann_of(const std::function<double(const std::array<double, D>&, int)>& grad) {
  return [grad](int axis, int side, const std::array<double, D>& x, double) {
    return FaceBc{BcType::neumann, (side ? 1.0 : -1.0) * grad(x, axis)};
  };
}

template <int D>
void single_level_agrees() {
  Config<D> c;
  c.n0 = 16;
  c.periodic.fill(false);
  c.periodic[0] = true;
  auto h = make_hierarchy(c, 1);
  Field<D> phi(*h, 1, 1), lap(*h, 1, 0), ref(*h, 1, 0);
  std::mt19937 gen(7);
  std::uniform_real_distribution<double> u(-1, 1);
  phi.set(*h, [&](const auto&, int) { return u(gen); });
  const ScalarBc<D> bc = [](int axis, int, const std::array<double, D>& x, double) {
    return FaceBc{axis == 1 ? BcType::neumann : BcType::dirichlet, x[0] + 2 * x[D - 1]};
  };
  composite_laplacian<D>(*h, phi.ptrs(), 0, lap.ptrs(), 0, bc, 0.0);
  amr::fill_ghosts<D>(phi.data[0], h->level(0), nullptr, nullptr, 0.0, as_boundary_fill<D>(bc), 0, 1);
  laplacian(phi.data[0], 0, ref.data[0], 0, 1, h->level(0));
  double m = 0;
  for_each_uncovered(*h, lap, [&](int, int li, const IntVect<D>& i) {
    m = std::max(m, std::abs(lap.data[0].patch(li)(i) - ref.data[0].patch(li)(i)));
  });
  EXPECT_LT(m, 1e-10) << "one-level L^comp differs from the single-level L";
}

// φ quadratic, Neumann data exact: every flux is the exact face-centred derivative, the refluxed
// coarse flux the exact average, so L^comp φ = Δφ on every cell of the composite grid and covered cells.
template <int D>
void exact_on_quadratics(int R, int levels) {
  auto h = make_hierarchy(l_shape<D>(R, false, levels), 1);
  auto phi_f = [](const std::array<double, D>& x) {
    double v = 0.3 * x[0] * x[0] - 0.7 * x[1] * x[1] + 0.4 * x[0] * x[1] + x[0] - 0.5 * x[1];
    if constexpr (D == 3) v += 0.9 * x[2] * x[2] - 0.2 * x[1] * x[2] + 0.3 * x[2];
    return v;
  };
  auto grad = [](const std::array<double, D>& x, int a) {
    if (a == 0) return 0.6 * x[0] + 0.4 * x[1] + 1;
    if (a == 1) return -1.4 * x[1] + 0.4 * x[0] - 0.5 - (D == 3 ? 0.2 * x[D - 1] : 0.0);
    return 1.8 * x[D - 1] - 0.2 * x[1] + 0.3;
  };
  const double exact = 0.6 - 1.4 + (D == 3 ? 1.8 : 0.0);
  Field<D> phi(*h, 1, 1), lap(*h, 1, 0);
  phi.set(*h, [&](const auto& x, int) { return phi_f(x); });
  composite_laplacian<D>(*h, phi.ptrs(), 0, lap.ptrs(), 0, neumann_of<D>(grad), 0.0);
  double m = 0;
  for (int l = 0; l < h->num_levels(); ++l)
    for (int li = 0; li < lap.data[l].num_local(); ++li)
      amr::for_each_cell(lap.data[l].patch(li).box(), [&](const IntVect<D>& i) {
        m = std::max(m, std::abs(lap.data[l].patch(li)(i) - exact));
      });
  EXPECT_LT(m, 1e-8) << "R = " << R << ", " << levels << " levels";
}

// Max truncation error of L^comp on φ = Π sin(2π x_d + s_d) (periodic), at interface cells and elsewhere.
template <int D>
std::array<double, 2> truncation(int R, int scale) {
  auto h = make_hierarchy(l_shape<D>(R, true), scale);
  auto f = [](const std::array<double, D>& x) {
    double v = 1;
    for (int d = 0; d < D; ++d) v *= std::sin(2 * M_PI * x[d] + 0.3 * (d + 1));
    return v;
  };
  Field<D> phi(*h, 1, 1), lap(*h, 1, 0);
  phi.set(*h, [&](const auto& x, int) { return f(x); });
  composite_laplacian<D>(*h, phi.ptrs(), 0, lap.ptrs(), 0,
                         neumann_of<D>([](const auto&, int) { return 0.0; }), 0.0);
  std::array<double, 2> e{0, 0};
  for_each_uncovered(*h, lap, [&](int l, int li, const IntVect<D>& i) {
    const double err =
        std::abs(lap.data[l].patch(li)(i) + D * 4 * M_PI * M_PI * f(h->level(l).geom.center(i)));
    auto& slot = e[at_interface(*h, l, i) ? 0 : 1];
    slot = std::max(slot, err);
  });
  return e;
}

template <int D>
void truncation_orders(int R) {
  std::vector<double> hs, ecf, ein;
  for (int s : {1, 2, 4}) {
    const auto e = truncation<D>(R, s);
    hs.push_back(1.0 / s);
    ecf.push_back(e[0]);
    ein.push_back(e[1]);
  }
  const double pcf = amr::testing::fitted_order(hs, ecf), pin = amr::testing::fitted_order(hs, ein);
  std::printf(
      "L^comp truncation D=%d R=%d: interface %.3e %.3e %.3e (order %.2f), elsewhere %.3e %.3e %.3e (order "
      "%.2f)\n",
      D, R, ecf[0], ecf[1], ecf[2], pcf, ein[0], ein[1], ein[2], pin);
  EXPECT_GT(pcf, 0.85);
  EXPECT_LT(pcf, 1.6);  // O(h) at interface cells, not better
  EXPECT_GT(pin, 1.85);
}

// Σ (D·u) V over the composite grid equals the flux through the domain boundary, to round-off.
template <int D>
void divergence_conservative(int R, bool periodic, int levels) {
  auto h = make_hierarchy(l_shape<D>(R, periodic, levels), 1);
  amr::FieldSet<D> fs(*h);
  const int fu = fs.add({"u", D, 1, amr::RefineLimiter::none, {}});
  const int fd = fs.add({"div", 1, 0, amr::RefineLimiter::none, {}});
  for (int l = 0; l < h->num_levels(); ++l) fs.make_level(l, h->level(l));
  std::mt19937 gen(3);
  std::uniform_real_distribution<double> un(-1, 1);
  for (int l = 0; l < h->num_levels(); ++l)
    fs(fu, l).set(h->level(l).geom, [&](const auto&, int) { return un(gen); });
  // Dirichlet face value g(x) for every component: the face average there is g.
  auto g = [](const std::array<double, D>& x) { return 1 + x[0] - 2 * x[1] * x[1]; };
  const ScalarBc<D> bc = [g](int, int, const std::array<double, D>& x, double) {
    return FaceBc{BcType::dirichlet, g(x)};
  };
  composite_divergence<D>(*h, level_fields(fs, fu), 0, level_fields(fs, fd), 0, as_boundary_fill<D>(bc), 0.0);
  const double total = amr::composite_integral(*h, fs, fd, 0);
  double boundary = 0, scale = 0;
  for (int l = 0; l < h->num_levels(); ++l) {
    const auto& geom = h->level(l).geom;
    amr::BoxList<D> cov;
    if (l < h->finest_level()) cov = amr::coarsen(h->level(l + 1).layout.boxes(), h->ratio(l + 1));
    for (int b = 0; b < h->level(l).size(); ++b)
      for_each_boundary_face(h->level(l).layout[b], geom, [&](int d, int side, const IntVect<D>& i) {
        if (amr::contains(cov, i)) return;
        const double area = geom.cell_volume() / geom.dx(d);
        boundary += (side ? 1 : -1) * area * g(face_center(geom, i, d, side));
      });
    scale += geom.cell_volume() / geom.dx(0) * 1e3;
  }
  std::printf("composite divergence D=%d R=%d levels=%d: sum = %.3e, boundary flux = %.3e\n", D, R, levels,
              total, boundary);
  EXPECT_NEAR(total, boundary, 1e-12 * scale);
}

// Max truncation error of G on φ = Π sin(2π x_d + s_d) (periodic) at interface cells and elsewhere.
// A coarse cell next to the interface must not difference through the covered cell's average (the
// cell average is the centre value + (h²/8)Δφ, an O(H) error in the gradient): Martin–Colella's
// face-averaged gradient with refluxed CF faces keeps O(H²) there.
template <int D>
std::array<double, 2> gradient_truncation(int R, int scale) {
  auto h = make_hierarchy(l_shape<D>(R, true), scale);
  auto f = [](const std::array<double, D>& x) {
    double v = 1;
    for (int d = 0; d < D; ++d) v *= std::sin(2 * M_PI * x[d] + 0.3 * (d + 1));
    return v;
  };
  auto df = [](const std::array<double, D>& x, int a) {
    double v = 1;
    for (int d = 0; d < D; ++d)
      v *= d == a ? 2 * M_PI * std::cos(2 * M_PI * x[d] + 0.3 * (d + 1))
                  : std::sin(2 * M_PI * x[d] + 0.3 * (d + 1));
    return v;
  };
  Field<D> phi(*h, 1, 1), g(*h, D, 0);
  phi.set(*h, [&](const auto& x, int) { return f(x); });
  composite_gradient<D>(*h, phi.ptrs(), 0, g.ptrs(), 0, neumann_of<D>([](const auto&, int) { return 0.0; }),
                        0.0);
  std::array<double, 2> e{0, 0};
  for_each_uncovered(*h, g, [&](int l, int li, const IntVect<D>& i) {
    const auto x = h->level(l).geom.center(i);
    auto& slot = e[at_interface(*h, l, i) ? 0 : 1];
    for (int d = 0; d < D; ++d) slot = std::max(slot, std::abs(g.data[l].patch(li)(i, d) - df(x, d)));
  });
  return e;
}

template <int D>
void gradient_truncation_orders(int R) {
  std::vector<double> hs, ecf, ein;
  for (int s : {1, 2, 4}) {
    const auto e = gradient_truncation<D>(R, s);
    hs.push_back(1.0 / s);
    ecf.push_back(e[0]);
    ein.push_back(e[1]);
  }
  const double pcf = amr::testing::fitted_order(hs, ecf), pin = amr::testing::fitted_order(hs, ein);
  std::printf(
      "G truncation D=%d R=%d: interface %.3e %.3e %.3e (order %.2f), elsewhere %.3e %.3e %.3e (order "
      "%.2f)\n",
      D, R, ecf[0], ecf[1], ecf[2], pcf, ein[0], ein[1], ein[2], pin);
  EXPECT_GT(pcf, 1.85);
  EXPECT_GT(pin, 1.9);
}

template <int D>
void gradient_exact_on_linears(int R) {
  auto h = make_hierarchy(l_shape<D>(R, false, 3), 1);
  const std::array<double, 3> a{0.7, -1.3, 2.1};
  auto f = [&](const std::array<double, D>& x) {
    double v = 0.25;
    for (int d = 0; d < D; ++d) v += a[d] * x[d];
    return v;
  };
  Field<D> phi(*h, 1, 1), g(*h, D, 0);
  phi.set(*h, [&](const auto& x, int) { return f(x); });
  const ScalarBc<D> bc = [&](int, int, const std::array<double, D>& x, double) {
    return FaceBc{BcType::dirichlet, f(x)};
  };
  composite_gradient<D>(*h, phi.ptrs(), 0, g.ptrs(), 0, bc, 0.0);
  double m = 0;
  for (int l = 0; l < h->num_levels(); ++l)
    for (int li = 0; li < g.data[l].num_local(); ++li)
      amr::for_each_cell(g.data[l].patch(li).box(), [&](const IntVect<D>& i) {
        for (int d = 0; d < D; ++d) m = std::max(m, std::abs(g.data[l].patch(li)(i, d) - a[d]));
      });
  EXPECT_LT(m, 1e-10);
}

}  // namespace

// average_down_faces against the pass over every fine face that it replaced, to the bit: the fine
// faces of a coarse face added in storage order, periodic images included.
template <int D>
void average_down_faces_to_the_bit(int R) {
  auto h = make_hierarchy(l_shape<D>(R, true), 1);
  std::mt19937 gen(11);
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<FaceField<D>> f(2), ref(2);
  for (int l = 0; l < 2; ++l) {
    f[l].define(h->level(l), 1, 0), ref[l].define(h->level(l), 1, 0);
    for (int d = 0; d < D; ++d)
      for (int li = 0; li < f[l][d].num_local(); ++li)
        amr::for_each_cell(f[l][d].patch(li).box(), [&](const IntVect<D>& i) {
          f[l][d].patch(li)(i) = ref[l][d].patch(li)(i) = u(gen);
        });
  }
  average_down_faces(f[1], h->level(1), f[0], h->level(0));
  double inv = 1;
  for (int d = 0; d < D - 1; ++d) inv /= R;
  for (int d = 0; d < D; ++d) {
    // The coarse faces under each fine box, summed face by face, then copied through the geometry.
    amr::BoxList<D> boxes;
    for (const auto& b : ref[1][d].layout()) boxes.push_back(b.grow_hi(d, -1).coarsen(R).grow_hi(d, 1));
    const amr::Layout<D> tl(boxes);
    amr::LevelData<D> avg(tl, ref[1][d].owners(), 1, 0);
    for (int li = 0; li < ref[1][d].num_local(); ++li) {
      const auto& p = ref[1][d].patch(li);
      auto& a = avg.patch(li);
      amr::for_each_cell(p.box(), [&](const IntVect<D>& j) {
        const IntVect<D> I = amr::coarsen(j, R);
        if (j[d] == R * I[d]) a(I) += inv * p(j);
      });
    }
    amr::CopyPlan<D>::copy_plan(tl, ref[1][d].owners(), ref[0][d].layout(), ref[0][d].owners(), 0,
                                &h->level(0).geom, h->level(0).comm)
        .execute(avg, ref[0][d], 0, 0, 1);
    for (int li = 0; li < f[0][d].num_local(); ++li)
      amr::for_each_cell(f[0][d].patch(li).box(), [&](const IntVect<D>& i) {
        ASSERT_EQ(f[0][d].patch(li)(i), ref[0][d].patch(li)(i)) << "face " << d << " at " << i;
      });
  }
}

TEST(AverageDownFaces, EqualsThePassOverEveryFineFaceToTheBit) {
  average_down_faces_to_the_bit<2>(2);
  average_down_faces_to_the_bit<2>(4);
  average_down_faces_to_the_bit<3>(2);
  average_down_faces_to_the_bit<3>(4);
}

// The operators keep their face fields from call to call; a call on another hierarchy in between, or
// on a regridded one, must not change what they give.
TEST(CompositeOperators, SameResultsWhenCallsAlternateBetweenHierarchies) {
  auto a = make_hierarchy(l_shape<2>(2, true), 1);
  auto b = make_hierarchy(l_shape<2>(4, false, 3), 1);
  const ScalarBc<2> bc = [](int, int, const std::array<double, 2>& x, double) {
    return FaceBc{BcType::dirichlet, x[0] * x[1]};
  };
  const auto run = [&](const amr::Hierarchy<2>& h) {
    Field<2> phi(h, 2, 1), lap(h, 1, 0), div(h, 1, 0), g(h, 2, 0);
    phi.set(h, [](const auto& x, int c) { return std::sin(3 * x[0] + c) * std::cos(2 * x[1]); });
    composite_laplacian<2>(h, phi.ptrs(), 1, lap.ptrs(), 0, bc, 0.0);
    composite_gradient<2>(h, phi.ptrs(), 0, g.ptrs(), 0, bc, 0.0);
    composite_divergence<2>(h, phi.ptrs(), 0, div.ptrs(), 0, as_boundary_fill<2>(bc), 0.0);
    std::vector<double> out;
    for (int l = 0; l < h.num_levels(); ++l)
      for (const auto* f : {&lap.data[l], &div.data[l], &g.data[l]})
        for (int li = 0; li < f->num_local(); ++li)
          amr::for_each_cell(f->patch(li).box(), [&](const IntVect<2>& i) {
            for (int c = 0; c < f->ncomp(); ++c) out.push_back(f->patch(li)(i, c));
          });
    return out;
  };
  const auto a1 = run(*a), b1 = run(*b), a2 = run(*a), b2 = run(*b);
  ASSERT_FALSE(a1.empty());
  EXPECT_EQ(a1, a2);
  EXPECT_EQ(b1, b2);
}

TEST(CompositeLaplacian, ReducesToSingleLevelOperatorIn2D) { single_level_agrees<2>(); }
TEST(CompositeLaplacian, ReducesToSingleLevelOperatorIn3D) { single_level_agrees<3>(); }
TEST(CompositeLaplacian, ExactOnQuadraticsWithRefluxing2D) {
  exact_on_quadratics<2>(2, 2);
  exact_on_quadratics<2>(4, 2);
  exact_on_quadratics<2>(2, 3);
}
TEST(CompositeLaplacian, ExactOnQuadraticsWithRefluxing3D) {
  exact_on_quadratics<3>(2, 2);
  exact_on_quadratics<3>(4, 2);
}
TEST(CompositeLaplacian, TruncationFirstOrderAtInterfaceSecondElsewhereRatio2In2D) {
  truncation_orders<2>(2);
}
TEST(CompositeLaplacian, TruncationFirstOrderAtInterfaceSecondElsewhereRatio4In2D) {
  truncation_orders<2>(4);
}
TEST(CompositeLaplacian, TruncationFirstOrderAtInterfaceSecondElsewhereRatio2In3D) {
  truncation_orders<3>(2);
}
TEST(CompositeDivergence, ConservativeToRoundOffPeriodic) {
  divergence_conservative<2>(2, true, 3);
  divergence_conservative<2>(4, true, 2);
  divergence_conservative<3>(2, true, 2);
}
TEST(CompositeDivergence, SumEqualsBoundaryFluxWithDirichletSides) {
  divergence_conservative<2>(2, false, 3);
  divergence_conservative<3>(4, false, 2);
}
TEST(CompositeGradient, ExactOnLinearsOnThreeLevels) {
  gradient_exact_on_linears<2>(2);
  gradient_exact_on_linears<2>(4);
  gradient_exact_on_linears<3>(2);
}
TEST(CompositeGradient, TruncationSecondOrderAtInterfaceCellsRatio2In2D) { gradient_truncation_orders<2>(2); }
TEST(CompositeGradient, TruncationSecondOrderAtInterfaceCellsRatio4In2D) { gradient_truncation_orders<2>(4); }
TEST(CompositeGradient, TruncationSecondOrderAtInterfaceCellsRatio2In3D) { gradient_truncation_orders<3>(2); }
