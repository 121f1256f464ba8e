// The ways other layers join the Navier–Stokes step of INSHierarchyIntegrator without editing it
// (docs/extending.md): small interfaces, several of each, each kind called in the
// order it was registered.
//
// One step of INSHierarchyIntegrator::step(t, Δt), in order:
//   1. the Courant check (state untouched when it fails);
//   2. StepObserver::before_step of every observer (the IB predictor X^{n+1} of (2.49) goes here);
//      a halt stops the step before any field changes;
//   3. f^{n+½}: the force field is zeroed and every ForceSource::add_force adds to it, then covered
//      cells take the fine average; it enters the predictor of the advective velocity and (2.52),
//      and through (2.52) also (2.54) — once per step, also during the initial-pressure iterations;
//   4. the fluid step (2.52)–(2.56), its pressure boundary data from the boundary models (the values
//      of their state after the previous step: the coupling is lagged by one step, docs/numerics.md §5.1);
//   5. every BoundaryModel advances with the flow rate through its region at t + Δt;
//   6. StepObserver::after_step of every observer (the IB corrector (2.57), records); a halt throws
//      StepHalted, after the fluid state has advanced.
// Around regrids: RegridParticipant::tag_cells adds tags (with the integrator's own tagger),
// extra_work weighs boxes for load balance, levels_changed follows every making of the levels
// (init_from_scratch, every regrid — also one that keeps the cells or only balances them anew —,
// restore). Grid fields of a participant kept in the integrator's
// FieldSet (fields().add) are carried across regrids like u and p; anything else is its own to remake
// in levels_changed. Checkpoints: every CheckpointParticipant saves after the fluid state under its
// name, with its version, and restores from it; its digest joins state_digest().
#pragma once

#include <string>
#include <vector>

#include "amr/Checkpoint.h"
#include "amr/Digest.h"
#include "amr/Error.h"
#include "amr/Hierarchy.h"
#include "fluid/CompositeOperators.h"

namespace valveflow::fluid {

template <int D>
class INSHierarchyIntegrator;

// A body force f^{n+½} (force per volume, D components) of the step from t to t + Δt.
template <int D>
class ForceSource {
 public:
  virtual ~ForceSource() = default;
  // Adds the force to f (valid cells of each level it acts on; f holds the other sources' forces).
  // Cells of a level under a finer one may be left alone: they take the fine average after.
  virtual void add_force(const amr::Hierarchy<D>& h, const LevelFields<D>& f, double t, double dt) = 0;
};

// What an observer says of a step: go on, or stop the run with a message saying why.
struct StepVerdict {
  bool stop = false;
  std::string why;
  static StepVerdict go() { return {}; }
  static StepVerdict halt(std::string why) { return {true, std::move(why)}; }
};

// Thrown by INSHierarchyIntegrator::step when an observer halts the run; what() is its message.
class StepHalted : public Error {
 public:
  using Error::Error;
};

template <int D>
class StepObserver {
 public:
  virtual ~StepObserver() = default;
  // Before the step from t to t + Δt: the state is at t.
  virtual StepVerdict before_step(INSHierarchyIntegrator<D>& /*ins*/, double /*t*/, double /*dt*/) {
    return StepVerdict::go();
  }
  // After it: u is at t + Δt, p at t + Δt/2.
  virtual StepVerdict after_step(INSHierarchyIntegrator<D>& /*ins*/, double /*t*/, double /*dt*/) {
    return StepVerdict::go();
  }
};

template <int D>
class RegridParticipant {
 public:
  virtual ~RegridParticipant() = default;
  // Appends this rank's cells of level l that level l+1 must cover.
  virtual void tag_cells(const amr::Hierarchy<D>& /*h*/, int /*l*/, std::vector<amr::IntVect<D>>& /*tags*/,
                         double /*time*/) {}
  // Work of box b of a new level l beyond its cell count (cells count 1 each), for load balance; h
  // has the geometry of every level (the new level's boxes are not yet in it).
  virtual double extra_work(const amr::Hierarchy<D>& /*h*/, int /*l*/, const amr::Box<D>& /*b*/) const {
    return 0.0;
  }
  // After the levels were made (from scratch, by a regrid — also one that kept them —, by a restore);
  // the fluid fields are current.
  virtual void levels_changed(const amr::Hierarchy<D>& /*h*/, double /*time*/) {}
};

// State of a module that a restart needs, saved in the checkpoint beside the fluid state.
template <int D>
class CheckpointParticipant {
 public:
  virtual ~CheckpointParticipant() = default;
  // Unique among the participants; prefixes its entries ("name.…" in meta, fields "name.…").
  virtual std::string name() const = 0;
  // Of what save() writes; restore() is given the version the checkpoint was written with.
  virtual int version() const = 0;
  // Collective: every rank calls add_field in the same order (the levels are already added).
  virtual void save(amr::CheckpointWriter<D>& out, amr::CheckpointMeta& meta) const = 0;
  // The levels are the checkpoint's when this is called. InputError for a version it cannot read.
  virtual void restore(const amr::CheckpointReader<D>& in, int version) = 0;
  // Adds the state to d, the same on every rank and on any number of ranks.
  virtual void digest(amr::Digest& d) const = 0;
};

}  // namespace valveflow::fluid
