// The extension points of INSHierarchyIntegrator (fluid/StepExtensions.h, fluid/BoundaryModel.h), each
// with a toy implementation: a manufactured body force converging at second order on 1 and 3 levels;
// a resistance outlet whose pressure is R·Q; a velocity inlet whose flow rate a model sets; a regrid
// participant that adds levels around a point; a checkpoint participant whose state survives a restart bit
// for bit; observers called in order and a halt that stops the step with its message.
#include <gtest/gtest.h>

#include <unistd.h>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>

#include "amr/Composite.h"
#include "fluid/Operators.h"
#include "hypre_env.h"
#include "ins_hierarchy_setup.h"

using namespace valveflow;
using namespace valveflow::amr;
using namespace valveflow::fluid;
using namespace valveflow::fluid::testing;

namespace {

// A forced, modulated Taylor–Green vortex: u = g(t) u_s, p = g(t)² p_s + ψ with u_s, p_s the vortex of
// taylor_green_exact.h at t = 0, g(t) = 1 + ½ sin 4πt and ψ = 0.2 g(t) sin 2πx sin 2πy, so that
// f = ρ (g′ + 8π²ν g) u_s + ∇ψ: a force with a divergence-free part that drives the velocity in time
// and a gradient part that only the pressure balances (ρ = 1).
double g(double t) { return 1.0 + 0.5 * std::sin(4 * M_PI * t); }
double dg(double t) { return 2 * M_PI * std::cos(4 * M_PI * t); }
double psi_amp(double t) { return 0.2 * g(t); }
double forced_u(const std::array<double, 2>& x, int c, double t) { return g(t) * tg_u(x, c, 0.0); }
double forced_p(const std::array<double, 2>& x, double t) {
  return g(t) * g(t) * tg_p(x, 0.0) + psi_amp(t) * std::sin(2 * M_PI * x[0]) * std::sin(2 * M_PI * x[1]);
}
double forced_f(const std::array<double, 2>& x, int c, double t) {
  const double a = dg(t) + 8 * M_PI * M_PI * tg_nu * g(t);
  const double s0 = std::sin(2 * M_PI * x[0]), s1 = std::sin(2 * M_PI * x[1]);
  const double c0 = std::cos(2 * M_PI * x[0]), c1 = std::cos(2 * M_PI * x[1]);
  const double grad_psi = 2 * M_PI * psi_amp(t) * (c == 0 ? c0 * s1 : s0 * c1);
  return a * tg_u(x, c, 0.0) + grad_psi;
}

// Adds f at t^{n+½} on every level; counts its calls.
class ManufacturedForce : public ForceSource<2> {
 public:
  void add_force(const Hierarchy<2>& h, const LevelFields<2>& f, double t, double dt) override {
    ++calls;
    const double th = t + 0.5 * dt;
    for (int l = 0; l < h.num_levels(); ++l) {
      LevelData<2>& F = *f[l];
      const Geometry<2>& geom = h.geometry(l);
      for (int li = 0; li < F.num_local(); ++li)
        for (int c = 0; c < 2; ++c)
          for_each_cell(F.patch(li).box(),
                        [&](const IntVect<2>& i) { F.patch(li)(i, c) += forced_f(geom.center(i), c, th); });
    }
  }
  int calls = 0;
};

struct ForcedErrors {
  Norms u, p;
  int calls = 0, steps = 0;
};

ForcedErrors forced_run(const Config<2>& c, int scale, bool with_force) {
  const double T = 0.25;
  auto h = make_hierarchy(periodic(c), scale);
  INSHierarchyIntegrator<2> ins(*h, FluidProperties{1.0, tg_nu}, tg_options(AdvectionScheme::godunov_xsppm7));
  auto force = std::make_shared<ManufacturedForce>();
  if (with_force) ins.add_force_source(force);
  ins.initialize([](const auto& x, int comp) { return forced_u(x, comp, 0.0); });
  const int steps = static_cast<int>(std::ceil(T / (0.5 * finest_h(c, scale)) - 1e-9));
  const double dt = T / steps;
  for (int s = 0; s < steps; ++s) ins.step(s * dt, dt);
  const FlowErrors e = flow_errors<2>(
      *h, ins.fields(), ins.velocity_field(), ins.pressure_field(),
      [&](const std::array<double, 2>& x, int comp) { return forced_u(x, comp, T); },
      [&](const std::array<double, 2>& x) { return forced_p(x, T - 0.5 * dt); });
  return {e.u, e.p, force->calls, steps};
}

double order(double coarse, double fine) { return std::log2(coarse / fine); }

void expect_forced_second_order(const Config<2>& c, int s0) {
  const ForcedErrors a = forced_run(c, s0, true), b = forced_run(c, 2 * s0, true),
                     d = forced_run(c, 4 * s0, true);
  std::printf("u L1 %.3e %.3e %.3e  L2 %.3e %.3e %.3e | p L1 %.3e %.3e %.3e  L2 %.3e %.3e %.3e\n", a.u.L1,
              b.u.L1, d.u.L1, a.u.L2, b.u.L2, d.u.L2, a.p.L1, b.p.L1, d.p.L1, a.p.L2, b.p.L2, d.p.L2);
  std::printf("fitted orders: u L1 %.2f L2 %.2f max %.2f | p L1 %.2f L2 %.2f max %.2f\n",
              0.5 * order(a.u.L1, d.u.L1), 0.5 * order(a.u.L2, d.u.L2), 0.5 * order(a.u.max, d.u.max),
              0.5 * order(a.p.L1, d.p.L1), 0.5 * order(a.p.L2, d.p.L2), 0.5 * order(a.p.max, d.p.max));
  // One call per step: the initial-pressure iterations reuse the step's force.
  EXPECT_EQ(a.calls, a.steps);
  // Measured, one level over 32/64/128 cells: u L2 1.66e-3, 1.62e-4, 3.88e-5 (local orders 3.35 then
  // 2.06: an early cancellation of the space and time errors), p L2 2.34, 2.25; three levels over
  // 16/32/64 coarsest (finest 4×): u L2 2.10, 2.02, p L2 1.95, 2.07.
  EXPECT_GE(order(b.u.L2, d.u.L2), 1.9);
  EXPECT_GE(order(b.p.L2, d.p.L2), 1.8);
  EXPECT_GE(0.5 * order(a.u.L1, d.u.L1), 1.9);
  EXPECT_GE(0.5 * order(a.u.L2, d.u.L2), 1.9);
  EXPECT_GE(0.5 * order(a.u.max, d.u.max), 1.8);
  EXPECT_GE(0.5 * order(a.p.L1, d.p.L1), 1.8);
  EXPECT_GE(0.5 * order(a.p.L2, d.p.L2), 1.8);
  // Without the force the same run is nowhere near the forced solution.
  const ForcedErrors free = forced_run(c, s0, false);
  EXPECT_GT(free.u.L2, 10 * a.u.L2);
}

Config<2> one_level() {
  Config<2> c;
  c.n0 = 16;
  return c;
}

}  // namespace

TEST(StepExtensions, ManufacturedBodyForceConvergesAtSecondOrderOnOneLevel) {
  expect_forced_second_order(one_level(), 2);
}

TEST(StepExtensions, ManufacturedBodyForceConvergesAtSecondOrderOnThreeLevels) {
  expect_forced_second_order(three_levels(), 2);
}

namespace {

// Whether a level-l box holds the cell of x.
bool covers(const Hierarchy<2>& h, int l, const std::array<double, 2>& x) {
  const Geometry<2>& g = h.geometry(l);
  IntVect<2> i;
  for (int d = 0; d < 2; ++d) i[d] = static_cast<int>(std::floor((x[d] - g.prob_lo[d]) / g.dx(d)));
  for (const Box<2>& b : h.level(l).layout)
    if (b.contains(i)) return true;
  return false;
}

// Tags the cells of every level within r of a point, and counts the changes of the levels.
class PointTagger : public RegridParticipant<2> {
 public:
  void tag_cells(const Hierarchy<2>& h, int l, std::vector<IntVect<2>>& tags, double) override {
    const Level<2>& level = h.level(l);
    for (int b = 0; b < level.layout.size(); ++b) {
      if (!level.owns(b)) continue;
      for_each_cell(level.layout[b], [&](const IntVect<2>& i) {
        const auto c = level.geom.center(i);
        if (std::hypot(c[0] - x[0], c[1] - x[1]) < r) tags.push_back(i);
      });
    }
  }
  double extra_work(const Hierarchy<2>&, int l, const Box<2>& b) const override {  // twice the cells on level 2
    ++weighed;
    return l == 2 ? static_cast<double>(b.num_cells()) : 0.0;
  }
  mutable int weighed = 0;
  void levels_changed(const Hierarchy<2>& h, double) override { levels_seen.push_back(h.num_levels()); }
  std::array<double, 2> x{0.3, 0.4};
  double r = 0.05;
  std::vector<int> levels_seen;
};

}  // namespace

TEST(StepExtensions, ARegridParticipantAddsLevelsAroundAPointAndFollowsIt) {
  amr::HierarchyParams<2> p;
  p.max_levels = 3;
  p.ratios = {2, 2};
  Hierarchy<2> h(Geometry<2>(Box<2>({0, 0}, {31, 31}), {0, 0}, {1, 1}, {true, true}), p);
  INSHierarchyIntegrator<2> ins(h, FluidProperties{1.0, tg_nu}, tg_options(AdvectionScheme::centered));
  auto tagger = std::make_shared<PointTagger>();
  ins.add_regrid_participant(tagger);
  ins.initialize([](const auto& x, int comp) { return tg_u(x, comp, 0.0); });
  ins.init_from_scratch(0.0);
  ASSERT_EQ(h.num_levels(), 3);
  for (int l = 1; l < 3; ++l) {
    EXPECT_TRUE(covers(h, l, tagger->x)) << "level " << l;
    EXPECT_FALSE(covers(h, l, {0.8, 0.9})) << "level " << l;
  }
  // The refined region is small: level 2 within a few coarse cells of the disc.
  EXPECT_LT(h.level(2).layout.num_cells(), 64 * 64 / 4);
  ASSERT_EQ(tagger->levels_seen, std::vector<int>({3}));
  EXPECT_GE(tagger->weighed, 3);  // every new box of every level is weighed for load balance
  // Moved within level 1: the next regrid follows the point and tells the participant.
  tagger->x = {0.42, 0.52};
  ins.step(0.0, 0.002);
  EXPECT_TRUE(ins.regrid(0, 0.002));
  ASSERT_EQ(h.num_levels(), 3);
  EXPECT_TRUE(covers(h, 2, tagger->x));
  EXPECT_EQ(tagger->levels_seen, std::vector<int>({3, 3}));
  // Moved beyond level 1: level 1 has no tags there, so one regrid makes level 1 around the point
  // and drops level 2; the next one makes level 2 again (a structure must be regridded before it
  // leaves its finest level's buffer).
  tagger->x = {0.8, 0.8};
  EXPECT_TRUE(ins.regrid(0, 0.002));
  EXPECT_EQ(h.num_levels(), 2);
  EXPECT_TRUE(covers(h, 1, tagger->x));
  EXPECT_TRUE(ins.regrid(0, 0.002));
  ASSERT_EQ(h.num_levels(), 3);
  EXPECT_TRUE(covers(h, 2, tagger->x));
  EXPECT_FALSE(covers(h, 1, {0.3, 0.4}));
  // Without tags, only level 0 remains.
  tagger->r = 0;
  EXPECT_TRUE(ins.regrid(0, 0.002));
  EXPECT_EQ(h.num_levels(), 1);
}

namespace {

// An observer and checkpoint participant: the time integral of max|u_x| and a field of its own in
// the integrator's FieldSet (u_x summed over the steps), both carried through checkpoints.
class Accumulator : public StepObserver<2>, public CheckpointParticipant<2> {
 public:
  explicit Accumulator(INSHierarchyIntegrator<2>& ins, int version = 2) : version_(version) {
    field_ = ins.fields().add({"acc.sum", 1, 0, RefineLimiter::none, {}});
    for (int l = 0; l < ins.hierarchy().num_levels(); ++l) ins.fields()(field_, l).fill(0.0);
  }
  StepVerdict after_step(INSHierarchyIntegrator<2>& ins, double, double dt) override {
    const auto& h = ins.hierarchy();
    double umax = 0;
    for (int l = 0; l < h.num_levels(); ++l) {
      umax = std::max(umax, ins.fields()(ins.velocity_field(), l).max_abs(0));
      axpby(1.0, ins.fields()(field_, l), 0, 1.0, ins.fields()(ins.velocity_field(), l), 0,
            ins.fields()(field_, l), 0, 1);
    }
    integral_ += umax * dt;
    ++steps_;
    fields_ = &ins.fields();
    h_ = &h;
    return StepVerdict::go();
  }
  std::string name() const override { return "acc"; }
  int version() const override { return version_; }
  void save(CheckpointWriter<2>& out, CheckpointMeta& meta) const override {
    meta.scalars["acc.integral"] = integral_;
    meta.scalars["acc.steps"] = steps_;
    for (int l = 0; l < h_->num_levels(); ++l) out.add_field("acc.sum", l, (*fields_)(field_, l));
  }
  void restore(const CheckpointReader<2>& in, int version) override {
    if (version != 2) throw InputError("acc: cannot read version " + std::to_string(version));
    integral_ = in.meta().scalars.at("acc.integral");
    steps_ = static_cast<int>(in.meta().scalars.at("acc.steps"));
    restored_ = true;
    pending_ = &in;
  }
  void digest(Digest& d) const override {
    d.add(integral_);
    d.add(static_cast<double>(steps_));
    d.add(amr::digest(*h_, *fields_, {field_}));
  }
  // The field is read once the integrator has made the checkpoint's levels (after restore()).
  void read_field(INSHierarchyIntegrator<2>& ins) {
    fields_ = &ins.fields();
    h_ = &ins.hierarchy();
    for (int l = 0; l < h_->num_levels(); ++l) pending_->read_field("acc.sum", l, ins.fields()(field_, l));
  }
  bool restored_ = false;

 private:
  int version_, field_, steps_ = 0;
  double integral_ = 0;
  const FieldSet<2>* fields_ = nullptr;
  const Hierarchy<2>* h_ = nullptr;
  const CheckpointReader<2>* pending_ = nullptr;
};

std::string temp_path(const std::string& name) {
  return (std::filesystem::temp_directory_path() /
          ("valveflow_step_extensions_" + name + "_" + std::to_string(::getpid()) + ".h5"))
      .string();
}

}  // namespace

TEST(StepExtensions, ACheckpointParticipantSurvivesARestartBitForBit) {
  const Config<2> c = three_levels();
  const double dt = 0.01;
  auto make = [&](std::unique_ptr<Hierarchy<2>>& h, int version = 2) {
    h = make_hierarchy(periodic(c), 2);
    auto ins = std::make_unique<INSHierarchyIntegrator<2>>(*h, FluidProperties{1.0, tg_nu},
                                                           tg_options(AdvectionScheme::godunov_xsppm7));
    ins->initialize([](const auto& x, int comp) { return tg_u(x, comp, 0.0); });
    auto acc = std::make_shared<Accumulator>(*ins, version);
    ins->add_step_observer(acc);
    ins->add_checkpoint_participant(acc);
    return std::make_pair(std::move(ins), acc);
  };
  std::unique_ptr<Hierarchy<2>> ha, hb, hc;
  auto [a, acc_a] = make(ha);
  for (int s = 0; s < 6; ++s) a->step(s * dt, dt);

  auto [b, acc_b] = make(hb);
  for (int s = 0; s < 3; ++s) b->step(s * dt, dt);
  const std::string path = temp_path("participant");
  {
    CheckpointWriter<2> out(path, hb->geometry(0), hb->comm());
    CheckpointMeta meta;
    meta.time = 3 * dt;
    meta.step = 3;
    b->save(out, meta);
    out.set_meta(meta);
    out.commit();
  }
  auto [r, acc_r] = make(hc);
  {
    CheckpointReader<2> in(path, Comm());
    r->restore(in);
    EXPECT_TRUE(acc_r->restored_);
    acc_r->read_field(*r);
  }
  for (int s = 3; s < 6; ++s) r->step(s * dt, dt);
  EXPECT_EQ(r->state_digest(), a->state_digest());
  // The participant's state is part of the digest: the fluid alone agrees, the whole differs once the
  // participant's integral changes.
  EXPECT_NE(a->state_digest(), amr::digest(*ha, a->fields(), {a->velocity_field(), a->pressure_field()}));

  // A checkpoint of a newer version than the participant reads, and one without the participant.
  std::unique_ptr<Hierarchy<2>> hv, hn;
  auto [old_build, acc_old] = make(hv, 1);
  old_build->step(0.0, dt);
  const std::uint64_t before = old_build->state_digest();
  CheckpointReader<2> in(path, Comm());
  try {
    old_build->restore(in);
    ADD_FAILURE() << "a version-2 state restored into a version-1 participant";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("version 2 of 'acc'"), std::string::npos) << e.what();
  }
  // The refusal came before anything was changed: the integrator is as it was, and steps on.
  EXPECT_EQ(old_build->state_digest(), before);
  EXPECT_EQ(hv->num_levels(), 3);
  old_build->step(dt, dt);
  hn = make_hierarchy(periodic(c), 2);
  INSHierarchyIntegrator<2> plain(*hn, FluidProperties{1.0, tg_nu},
                                  tg_options(AdvectionScheme::godunov_xsppm7));
  plain.add_checkpoint_participant(std::make_shared<Accumulator>(plain));
  {
    // Written by a run without the participant.
    std::unique_ptr<Hierarchy<2>> hp = make_hierarchy(periodic(c), 2);
    INSHierarchyIntegrator<2> writer(*hp, FluidProperties{1.0, tg_nu}, tg_options(AdvectionScheme::centered));
    writer.initialize([](const auto& x, int comp) { return tg_u(x, comp, 0.0); });
    CheckpointWriter<2> out(path, hp->geometry(0), hp->comm());
    CheckpointMeta meta;
    writer.save(out, meta);
    out.set_meta(meta);
    out.commit();
  }
  try {
    plain.restore(CheckpointReader<2>(path, Comm()));
    ADD_FAILURE() << "restored a participant from a checkpoint without its state";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("no state of 'acc'"), std::string::npos) << e.what();
  }
  std::filesystem::remove(path);
}

namespace {
class Recorder : public StepObserver<2> {
 public:
  Recorder(std::string name, std::vector<std::string>& log, int halt_after = -1)
      : name_(std::move(name)), log_(log), halt_after_(halt_after) {}
  StepVerdict before_step(INSHierarchyIntegrator<2>& ins, double t, double) override {
    log_.push_back(name_ + ".before");
    EXPECT_EQ(ins.time(), t);
    return StepVerdict::go();
  }
  StepVerdict after_step(INSHierarchyIntegrator<2>& ins, double t, double dt) override {
    log_.push_back(name_ + ".after");
    EXPECT_EQ(ins.time(), t + dt);
    if (++steps_ == halt_after_) return StepVerdict::halt(name_ + " saw enough");
    return StepVerdict::go();
  }

 private:
  std::string name_;
  std::vector<std::string>& log_;
  int halt_after_, steps_ = 0;
};
}  // namespace

TEST(StepExtensions, ObserversRunInOrderAroundEachStepAndAHaltStopsTheRunWithItsMessage) {
  auto h = make_hierarchy(periodic(one_level()), 1);
  INSHierarchyIntegrator<2> ins(*h, FluidProperties{1.0, tg_nu}, tg_options(AdvectionScheme::centered));
  ins.initialize([](const auto& x, int comp) { return tg_u(x, comp, 0.0); });
  std::vector<std::string> log;
  ins.add_step_observer(std::make_shared<Recorder>("a", log));
  ins.add_step_observer(std::make_shared<Recorder>("b", log, 2));
  const double dt = 0.01;
  ins.step(0.0, dt);
  EXPECT_EQ(log, std::vector<std::string>({"a.before", "b.before", "a.after", "b.after"}));
  try {
    ins.step(dt, dt);
    ADD_FAILURE() << "the halt did not stop the step";
  } catch (const StepHalted& e) {
    EXPECT_NE(std::string(e.what()).find("b saw enough"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("after the step from t = 0.01"), std::string::npos) << e.what();
  }
  EXPECT_EQ(log.size(), 8u);
}

namespace {

// The square [0,1]² as a channel: walls at y = 0, 1, a traction inlet p_in at x = 0 and at x = 1 a
// traction outlet whose pressure is R·Q (ResistanceModel), Stokes flow from rest. In the steady
// state the channel (resistance 12μL/H³ per unit depth) and the outlet share p_in:
// Q = p_in / (R + 12μL/H³).
constexpr double kPin = 1.0, kMu = 1.0, kR = 12.0;

// The toy model of this test: p = R·Q, lagged by one step (models/ has the production one).
class ResistanceModel : public BoundaryModel {
 public:
  explicit ResistanceModel(double R) : R_(R) {}
  double value(double) const override { return p_; }
  void advance(double, double, double Q) override { p_ = R_ * (Q_ = Q); }
  std::vector<double> state() const override { return {p_, Q_}; }
  void set_state(const std::vector<double>& s) override { p_ = s.at(0), Q_ = s.at(1); }
  double flux() const { return Q_; }

 private:
  double R_, p_ = 0.0, Q_ = 0.0;
};

struct ResistanceRun {
  std::unique_ptr<Hierarchy<2>> h;
  std::unique_ptr<INSHierarchyIntegrator<2>> ins;
  std::shared_ptr<ResistanceModel> model;
};

ResistanceRun resistance_run(const Config<2>& c, int scale) {
  ResistanceRun r;
  r.h = make_hierarchy(c, scale);
  VelocityBoundary<2> bc(r.h->geometry(0));
  BoundaryRegion<2> in;
  in.kind = BoundaryKind::traction;
  in.pressure = kPin;
  in.key = "inlet";
  bc.add(0, 0, in);
  r.model = std::make_shared<ResistanceModel>(kR);
  BoundaryRegion<2> out;
  out.kind = BoundaryKind::traction;
  out.model = r.model;
  out.key = "outlet";
  bc.add(0, 1, out);
  INSOptions o;
  o.scheme = AdvectionScheme::none;
  o.solver.rel_tol = 1e-10;
  r.ins = std::make_unique<INSHierarchyIntegrator<2>>(*r.h, FluidProperties{1.0, kMu}, o, bc);
  r.ins->initialize([](const auto&, int) { return 0.0; });
  return r;
}

// The pressure on the outlet face, extrapolated from the last two cells of the row nearest y = ½.
double outlet_pressure(INSHierarchyIntegrator<2>& ins) {
  const auto& h = ins.hierarchy();
  const int l = 0;
  const Geometry<2>& g = h.geometry(l);
  const LevelData<2>& p = ins.fields()(ins.pressure_field(), l);
  const int n = g.domain.hi[0], j = g.domain.hi[1] / 2;
  double a = 0, b = 0;
  for (int li = 0; li < p.num_local(); ++li) {
    if (p.patch(li).box().contains(IntVect<2>{n, j})) a = p.patch(li)(IntVect<2>{n, j});
    if (p.patch(li).box().contains(IntVect<2>{n - 1, j})) b = p.patch(li)(IntVect<2>{n - 1, j});
  }
  return 1.5 * a - 0.5 * b;
}

}  // namespace

TEST(StepExtensions, AResistanceOutletHasPressureRTimesItsFlowRateAndRestartsBitForBit) {
  Config<2> c;
  c.n0 = 16;
  const double Q_exact = kPin / (kR + 12 * kMu);
  double err_prev = 0;
  for (int scale : {1, 2}) {
    ResistanceRun r = resistance_run(c, scale);
    const double dt = 0.32 / (c.n0 * scale), t_end = 2.0;
    const int steps = static_cast<int>(std::lround(t_end / dt));
    for (int s = 0; s < steps; ++s) r.ins->step(s * dt, dt);
    const double Q = r.ins->boundary_flux(0, 1);
    const double p_out = r.model->value(t_end);
    std::printf("n %d: Q %.8e (exact %.8e, rel err %.2e), p_out %.8e, R Q %.8e, face p %.8e\n", c.n0 * scale,
                Q, Q_exact, std::abs(Q - Q_exact) / Q_exact, p_out, kR * Q, outlet_pressure(*r.ins));
    // The model's pressure is R times the flux through its region, to the steady-state residual; the
    // fluid's pressure at the face is the model's.
    EXPECT_NEAR(p_out, kR * Q, 1e-9 * kR * Q);
    // Measured: 4.6e-6 (16 cells) and 2e-9 (32) relative.
    EXPECT_NEAR(outlet_pressure(*r.ins), p_out, 1e-5 * p_out);
    EXPECT_NEAR(r.model->flux(), Q, 1e-9 * Q);
    const double err = std::abs(Q - Q_exact) / Q_exact;
    EXPECT_LT(err, 2e-2);
    if (scale == 2) {
      EXPECT_GE(std::log2(err_prev / err), 1.9);
    }
    err_prev = err;
  }
  // The model's state is in the checkpoint: 20 steps equal 10, a restart, and 10.
  const double dt = 0.02;
  ResistanceRun a = resistance_run(c, 1), b = resistance_run(c, 1), r = resistance_run(c, 1);
  for (int s = 0; s < 20; ++s) a.ins->step(s * dt, dt);
  for (int s = 0; s < 10; ++s) b.ins->step(s * dt, dt);
  const std::string path = temp_path("resistance");
  {
    CheckpointWriter<2> out(path, b.h->geometry(0), b.h->comm());
    CheckpointMeta meta;
    b.ins->save(out, meta);
    out.set_meta(meta);
    out.commit();
  }
  r.ins->restore(CheckpointReader<2>(path, Comm()));
  EXPECT_EQ(r.model->value(0), b.model->value(0));
  for (int s = 10; s < 20; ++s) r.ins->step(s * dt, dt);
  EXPECT_EQ(r.ins->state_digest(), a.ins->state_digest());
  EXPECT_EQ(r.model->value(0), a.model->value(0));
  std::filesystem::remove(path);
}

namespace {

// A toy model of a prescribed-velocity region: it answers the factor a_k of the inflow profile during
// step k, records the flux it is fed after the step and then sets a_{k+1} = a_k + 0.25 (a flow-rate
// schedule driven by the model's own state).
class InflowSchedule : public BoundaryModel {
 public:
  double value(double) const override { return a_; }
  void advance(double, double, double Q) override {
    used.push_back(a_);
    fed.push_back(Q);
    a_ += 0.25;
  }
  std::vector<double> state() const override { return {a_}; }
  void set_state(const std::vector<double>& s) override { a_ = s.at(0); }
  std::vector<double> used, fed;

 private:
  double a_ = 1.0;
};

}  // namespace

TEST(StepExtensions, AModelOnAVelocityInletSetsItsFlowRateAndIsFedTheFluxThroughIt) {
  // The channel of the resistance test, on 1 and 2 levels: a uniform inflow of speed 1 × the model's
  // factor through x = 0, a traction outlet at x = 1. The flux through the inlet during step k is
  // −a_k·H (into the domain), and the model is fed exactly that: the region's face velocities are the
  // prescribed ones.
  for (int levels : {1, 2}) {
    Config<2> c;
    c.n0 = 16;
    if (levels == 2) {  // a finer level along the inlet
      c.ratios = {2};
      c.boxes = {amr::BoxList<2>{cbox<2>({0, 4, 0}, {7, 11, 0})}};
    }
    auto h = make_hierarchy(c, 1);
    VelocityBoundary<2> bc(h->geometry(0));
    auto model = std::make_shared<InflowSchedule>();
    BoundaryRegion<2> in;
    in.kind = BoundaryKind::velocity;
    in.speed = 1.0;
    in.model = model;
    in.key = "inlet";
    bc.add(0, 0, in);
    BoundaryRegion<2> out;
    out.kind = BoundaryKind::traction;
    out.key = "outlet";
    bc.add(0, 1, out);
    INSOptions o;
    o.scheme = AdvectionScheme::none;
    INSHierarchyIntegrator<2> ins(*h, FluidProperties{1.0, kMu}, o, bc);
    ins.initialize([](const auto&, int) { return 0.0; });
    const double dt = 0.01;
    for (int s = 0; s < 6; ++s) {
      ins.step(s * dt, dt);
      // After the step the face carries the model's new answer a_{k+1} (along +x: inflow).
      EXPECT_NEAR(ins.boundary_flux(0, 0), model->value(ins.time()), 1e-12)
          << levels << " levels, step " << s;
      EXPECT_DOUBLE_EQ(model->value(ins.time()), model->used.back() + 0.25);
    }
    ASSERT_EQ(model->fed.size(), 6u);
    for (int s = 0; s < 6; ++s) {
      EXPECT_DOUBLE_EQ(model->used[s], 1.0 + 0.25 * s);
      // Fed the flux out of the domain: the inflow with a minus sign.
      EXPECT_NEAR(model->fed[s], -model->used[s], 1e-12) << levels << " levels, step " << s;
    }
    // The outlet carries the flux of the last step out: the cell-centred (approximate) projection
    // leaves a divergence, measured 3.8e-6 of it on 1 and 2 levels.
    EXPECT_NEAR(ins.boundary_flux(0, 1), model->used.back(), 2e-5 * model->used.back());
  }
}
