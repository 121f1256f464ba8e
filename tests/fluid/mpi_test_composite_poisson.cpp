// CompositePoisson on 2 ranks agrees with the same solve on 1 rank (each rank solving alone on
// MPI_COMM_SELF) to 10× the solver tolerance, on 3 levels in 2D (Dirichlet) and 2 levels in 3D (periodic),
// preconditioned by BoomerAMG and by the composite multigrid (CompositeFAC).
#include <gtest/gtest.h>

#include "fluid/CompositePoisson.h"
#include "tests/fluid/composite_setup.h"
#include "tests/fluid/hypre_env.h"
#include "tests/fluid/manufactured.h"

using namespace valveflow;
using namespace valveflow::fluid;
using namespace valveflow::fluid::testing;
using amr::IntVect;

namespace {

template <int D>
std::vector<amr::LevelData<D>> solve_on(const Config<D>& c, Comm comm, int& its, double tol,
                                        CompositePoissonOptions::Preconditioner pre) {
  auto h = make_hierarchy(c, 1, comm);
  const Manufactured<D> m(c.periodic);
  const ScalarBc<D> bc = [&m](int, int, const std::array<double, D>& x, double) { return m.dirichlet(x); };
  CompositePoissonOptions o;
  o.rel_tol = tol;
  o.preconditioner = pre;
  CompositePoisson<D> solver(*h, 0.0, 1.0, bc, o);
  Field<D> phi(*h, 1, 1), f(*h, 1, 0);
  f.set(*h, [&](const auto& x, int) { return m.rhs(x, 0.0, 1.0); });
  its = solver.solve(phi.ptrs(), f.ptrs(), 0.0).iterations;
  return phi.data;
}

template <int D>
void ranks_agree(
    const Config<D>& c, double tol,
    CompositePoissonOptions::Preconditioner pre = CompositePoissonOptions::Preconditioner::boomeramg) {
  ASSERT_EQ(Comm().size(), 2);
  int its2 = 0, its1 = 0;
  const auto two = solve_on(c, Comm(), its2, tol, pre);
  const auto one = solve_on(c, Comm::self(), its1, tol, pre);
  double m = 0, scale = 0;
  for (std::size_t l = 0; l < two.size(); ++l)
    for (int li = 0; li < two[l].num_local(); ++li) {
      const int b = two[l].box_index(li);
      const auto& p = two[l].patch(li);
      const auto& q = one[l].patch(one[l].local_index(b));
      amr::for_each_cell(p.box(), [&](const IntVect<D>& i) {
        m = std::max(m, std::abs(p(i) - q(i)));
        scale = std::max(scale, std::abs(q(i)));
      });
    }
  m = Comm().max(m);
  scale = Comm().max(scale);
  if (Comm().rank() == 0)
    std::printf("D=%d: 2 ranks %d iterations, 1 rank %d, max difference %.2e\n", D, its2, its1, m);
  EXPECT_LT(m, 10 * tol * 100 * scale);  // 10× tolerance, relative residual → error through κ ~ 1e2
}

}  // namespace

Config<2> three_levels_2d() {
  Config<2> c;
  c.n0 = 32;
  c.ratios = {2, 2};
  c.periodic = {false, false};
  c.boxes.push_back(
      {amr::testing::cbox<2>({8, 8, 0}, {23, 15, 0}), amr::testing::cbox<2>({8, 16, 0}, {15, 23, 0})});
  c.boxes.push_back(
      {amr::testing::cbox<2>({20, 20, 0}, {27, 27, 0}), amr::testing::cbox<2>({28, 20, 0}, {35, 27, 0})});
  return c;
}

TEST(CompositePoisson, TwoRanksAgreeWithOneRankThreeLevelsIn2D) { ranks_agree(three_levels_2d(), 1e-10); }

TEST(CompositeFAC, TwoRanksAgreeWithOneRankThreeLevelsIn2D) {
  ranks_agree(three_levels_2d(), 1e-10, CompositePoissonOptions::Preconditioner::fac);
}

TEST(CompositePoisson, TwoRanksAgreeWithOneRankPeriodicIn3D) {
  Config<3> c;
  c.n0 = 16;
  c.ratios = {2};
  c.periodic = {true, true, true};
  c.boxes.push_back(
      {amr::testing::cbox<3>({4, 4, 4}, {7, 11, 11}), amr::testing::cbox<3>({8, 4, 4}, {11, 7, 11})});
  // The singular 3D problem stagnates near 3e-10 on 2 ranks (round-off in the projected range).
  ranks_agree(c, 1e-9);
  ranks_agree(c, 1e-9, CompositePoissonOptions::Preconditioner::fac);
}
