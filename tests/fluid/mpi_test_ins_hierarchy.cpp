// The Navier–Stokes step on a two-level hierarchy distributed over 2 ranks agrees with the same run
// on one rank (each rank repeats it alone on MPI_COMM_SELF) to the solvers' tolerance.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>

#include "amr/LoadBalance.h"
#include "hypre_env.h"
#include "ins_hierarchy_setup.h"

using namespace valveflow;
using namespace valveflow::amr;
using namespace valveflow::fluid;
using namespace valveflow::fluid::testing;

TEST(INSHierarchyMpi, TwoRanksAgreeWithOne) {
  Config<2> c;
  c.n0 = 16;
  c.ratios = {2};
  c.boxes = {{Box<2>({4, 4}, {7, 11}), Box<2>({8, 4}, {11, 11})}};  // one fine box per rank
  TGRun par = tg_setup(c, 1, AdvectionScheme::centered, 0.05, Comm());
  TGRun one = tg_setup(c, 1, AdvectionScheme::centered, 0.05, Comm::self());
  ASSERT_EQ(Comm().size(), 2);
  for (int s = 0; s < par.steps; ++s) {
    par.ins->step(s * par.dt, par.dt);
    one.ins->step(s * one.dt, one.dt);
  }
  const RankDifferences d = rank_differences(*par.ins, *one.ins);
  std::printf("%d steps: max|u_2 - u_1| %.2e, max|p_2 - p_1| %.2e\n", par.steps, d.du, d.dp);
  EXPECT_GT(d.umax, 0.5);
  EXPECT_LT(d.du, 1e-8);
  EXPECT_LT(d.dp, 1e-7);
}

namespace {
// Level 1 boxes weighed by a participant: the box at the lower left corner counts 100 times its
// cells, so that the load balance with the extra work differs from the one without it.
class HeavyBox : public RegridParticipant<2> {
 public:
  void tag_cells(const Hierarchy<2>&, int, std::vector<IntVect<2>>&, double) override {}
  double extra_work(const Hierarchy<2>&, int l, const Box<2>& b) const override {
    return l == 1 && b.lo[0] == 8 && b.lo[1] == 8 ? 100.0 * static_cast<double>(b.num_cells()) : 0.0;
  }
};
}  // namespace

TEST(INSHierarchyMpi, ARestartOnAsManyRanksKeepsTheOwnersTheExtraWorkGave) {
  // Four fixed fine boxes over the middle of a periodic 16² level; the weighed one alone on one rank.
  HierarchyParams<2> p;
  p.max_levels = 2;
  p.ratios = {2};
  p.fixed_boxes = {{},
                   {Box<2>({8, 8}, {15, 15}), Box<2>({16, 8}, {23, 15}), Box<2>({8, 16}, {15, 23}),
                    Box<2>({16, 16}, {23, 23})}};
  const Geometry<2> g(Box<2>({0, 0}, {15, 15}), {0, 0}, {1, 1}, {true, true});
  auto make = [&](std::unique_ptr<Hierarchy<2>>& h, bool fresh) {
    h = std::make_unique<Hierarchy<2>>(g, p, Comm());
    auto ins = std::make_unique<INSHierarchyIntegrator<2>>(*h, FluidProperties{1.0, tg_nu},
                                                           tg_options(AdvectionScheme::centered));
    ins->add_regrid_participant(std::make_shared<HeavyBox>());
    ins->initialize([](const auto& x, int comp) { return tg_u(x, comp, 0.0); });
    if (fresh) ins->init_from_scratch(0.0);
    return ins;
  };
  std::unique_ptr<Hierarchy<2>> ha, hb;
  auto a = make(ha, true);
  ASSERT_EQ(ha->num_levels(), 2);
  const Owners weighed = ha->level(1).owners;
  const Owners plain = balance(ha->level(1).layout.boxes(), 2);
  ASSERT_NE(weighed, plain);  // the extra work moved boxes
  const std::string path = "ins_owners_restart.h5";
  {
    CheckpointWriter<2> out(path, ha->geometry(0), ha->comm());
    CheckpointMeta meta;
    a->save(out, meta);
    out.set_meta(meta);
    out.commit();
  }
  auto b = make(hb, false);
  CheckpointReader<2> in(path, Comm());
  b->restore(in);
  EXPECT_EQ(hb->level(1).owners, weighed);
  EXPECT_EQ(hb->level(0).owners, ha->level(0).owners);
}
