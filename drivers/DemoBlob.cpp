// demo_blob: a smooth scalar blob carried around the domain centre by a solid-body rotation, on a
// hierarchy whose finer levels follow the blob. It exercises the AMR layer end to end — tagging,
// clustering, regrid, ghost fill with coarse–fine interpolation, averaging down, composite norms,
// checkpoint/restart and visualization output — with an exact solution (the rotated blob) to
// compare against.
//
// Scheme: φ_t + ∇·(uφ) = 0 with u = ω ẑ × (x − c), which is divergence-free cell by cell (u_x does
// not vary along x, u_y not along y). Upwind fluxes of minmod-limited linear states, SSP-RK2 in
// time, all levels advanced together with one Δt, finer levels averaged onto coarser ones after
// each step. Without refluxing, mass is not conserved exactly at coarse–fine faces; the time series
// records it so the drift is visible.
#include <fmt/format.h>

#include <cmath>
#include <filesystem>
#include <optional>

#include "amr/Checkpoint.h"
#include "amr/Composite.h"
#include "amr/FieldSet.h"
#include "amr/GhostFill.h"
#include "amr/VizOutput.h"
#include "drivers/Probes.h"
#include "drivers/RunCheckpoint.h"
#include "drivers/Runners.h"
#include "drivers/Scene.h"
#include "drivers/SceneHierarchy.h"
#include "drivers/VizSeries.h"

namespace valveflow::driver {

namespace {

using namespace amr;

template <int D>
class Blob : public HierarchyHooks<D> {
 public:
  Blob(const Scene& scene, Hierarchy<D>& h) : h_(h), fields_(h) {
    const auto& c = scene.get_doubles("blob.center");
    for (int d = 0; d < D; ++d) {
      center_[d] = c[d];
      pivot_[d] = 0.5 * (h.geometry(0).prob_lo[d] + h.geometry(0).prob_hi[d]);
    }
    radius_ = scene.get_double("blob.radius");
    omega_ = 2 * M_PI / scene.get_double("blob.period");
    threshold_ = scene.get_double("blob.tag_threshold");
    phi_ = fields_.add({"phi", 1, 2, RefineLimiter::minmod, {}});
    old_ = fields_.add({"phi_old", 1, 0, RefineLimiter::none, {}});
    rhs_ = fields_.add({"rhs", 1, 0, RefineLimiter::none, {}});
  }

  FieldSet<D>& fields() { return fields_; }
  int phi() const { return phi_; }

  // The blob profile: (1 + cos(π r / R)) / 2 inside radius R, zero outside (continuous first derivative).
  double initial(const std::array<double, D>& x) const {
    double r2 = 0;
    for (int d = 0; d < D; ++d) r2 += (x[d] - center_[d]) * (x[d] - center_[d]);
    const double r = std::sqrt(r2);
    return r < radius_ ? 0.5 * (1 + std::cos(M_PI * r / radius_)) : 0.0;
  }
  // The exact solution: the initial blob rotated by ωt about the pivot.
  double exact(const std::array<double, D>& x, double t) const {
    const double a = -omega_ * t, ca = std::cos(a), sa = std::sin(a);
    std::array<double, D> y = x;
    const double dx = x[0] - pivot_[0], dy = x[1] - pivot_[1];
    y[0] = pivot_[0] + ca * dx - sa * dy;
    y[1] = pivot_[1] + sa * dx + ca * dy;
    return initial(y);
  }
  // Largest speed anywhere in the domain (at a corner).
  double max_speed() const {
    const auto& g = h_.geometry(0);
    double r2 = 0;
    for (int d = 0; d < 2; ++d) {
      const double e = std::max(g.prob_hi[d] - pivot_[d], pivot_[d] - g.prob_lo[d]);
      r2 += e * e;
    }
    return omega_ * std::sqrt(r2);
  }

  void tag_cells(int l, std::vector<IntVect<D>>& tags, double) override {
    const LevelData<D>& f = fields_(phi_, l);
    for (int li = 0; li < f.num_local(); ++li) {
      const CellData<D>& p = f.patch(li);
      for_each_cell(p.box(), [&](const IntVect<D>& i) {
        if (p(i) > threshold_) tags.push_back(i);
      });
    }
  }
  void make_level_from_scratch(int l, const Level<D>& level, double time) override {
    fields_.make_level(l, level);
    fields_(phi_, l).set(level.geom, [&](const std::array<double, D>& x, int) { return exact(x, time); });
  }
  void make_level_from_coarse(int l, const Level<D>& level, double) override {
    fields_.make_level_from_coarse(l, level);
  }
  void remake_level(int l, const Level<D>& level, double) override { fields_.remake_level(l, level); }
  void clear_level(int l) override { fields_.clear_level(l); }

  // One SSP-RK2 step of all levels: φ¹ = φⁿ + Δt L(φⁿ), φⁿ⁺¹ = ½φⁿ + ½(φ¹ + Δt L(φ¹)).
  void advance(double t, double dt) {
    for (int l = 0; l < h_.num_levels(); ++l) fields_(old_, l).copy_from(fields_(phi_, l), 0, 0, 1);
    rhs(t);
    for (int l = 0; l < h_.num_levels(); ++l) axpy(l, 1.0, 0.0, dt);
    fields_.average_down(phi_);
    rhs(t + dt);
    for (int l = 0; l < h_.num_levels(); ++l) axpy(l, 0.5, 0.5, 0.5 * dt);
    fields_.average_down(phi_);
  }

 private:
  // φ ← a φ + b φ_old + c rhs on level l.
  void axpy(int l, double a, double b, double c) {
    LevelData<D>& f = fields_(phi_, l);
    const LevelData<D>& o = fields_(old_, l);
    const LevelData<D>& r = fields_(rhs_, l);
    for (int li = 0; li < f.num_local(); ++li) {
      CellData<D>& p = f.patch(li);
      const CellData<D>& q = o.patch(li);
      const CellData<D>& s = r.patch(li);
      for_each_cell(p.box(), [&](const IntVect<D>& i) { p(i) = a * p(i) + b * q(i) + c * s(i); });
    }
  }

  static double minmod(double a, double b) { return a * b <= 0 ? 0.0 : (std::abs(a) < std::abs(b) ? a : b); }

  // rhs = −∇·(uφ) on every level, after filling φ's ghosts coarse to fine.
  void rhs(double t) {
    for (int l = 0; l < h_.num_levels(); ++l) fields_.fill_ghosts(phi_, l, t, extrapolate_boundary<D>);
    for (int l = 0; l < h_.num_levels(); ++l) {
      const Geometry<D>& g = h_.level(l).geom;
      const LevelData<D>& f = fields_(phi_, l);
      LevelData<D>& r = fields_(rhs_, l);
      for (int li = 0; li < f.num_local(); ++li) {
        const CellData<D>& p = f.patch(li);
        CellData<D>& out = r.patch(li);
        out.fill(0.0);
        for (int d = 0; d < 2; ++d) {
          const IntVect<D> e = IntVect<D>::unit(d);
          const double h = g.dx(d);
          // Face velocity at the low face of cell i along d: u_x = −ω(y − c_y), u_y = ω(x − c_x).
          auto face_u = [&](const IntVect<D>& i) {
            const auto x = g.center(i);
            return d == 0 ? -omega_ * (x[1] - pivot_[1]) : omega_ * (x[0] - pivot_[0]);
          };
          auto flux = [&](const IntVect<D>& i) {  // through the low face of cell i
            const double u = face_u(i);
            const IntVect<D> m = i - e, mm = i - e - e, pp = i + e;
            const double left = p(m) + 0.5 * minmod(p(i) - p(m), p(m) - p(mm));
            const double right = p(i) - 0.5 * minmod(p(pp) - p(i), p(i) - p(m));
            return u * (u > 0 ? left : right);
          };
          for_each_cell(p.box(), [&](const IntVect<D>& i) { out(i) -= (flux(i + e) - flux(i)) / h; });
        }
      }
    }
  }

  Hierarchy<D>& h_;
  FieldSet<D> fields_;
  std::array<double, D> center_{}, pivot_{};
  double radius_ = 0.1, omega_ = 1, threshold_ = 0.05;
  int phi_ = 0, old_ = 0, rhs_ = 0;
};

template <int D>
std::vector<Level<D>> levels_of(const Hierarchy<D>& h) {
  std::vector<Level<D>> v;
  for (int l = 0; l < h.num_levels(); ++l) v.push_back(h.level(l));
  return v;
}

template <int D>
void write_checkpoint(RunContext& ctx, const Hierarchy<D>& h, Blob<D>& blob, double t, std::int64_t step,
                      double dt) {
  write_run_checkpoint<D>(ctx, "demo_blob", h.geometry(0), step, t, dt,
                          [&](CheckpointWriter<D>& w, CheckpointMeta&) {
                            for (int l = 0; l < h.num_levels(); ++l) {
                              w.add_level(l, h.level(l));
                              w.add_field("phi", l, blob.fields()(blob.phi(), l));
                            }
                          });
}

template <int D>
void run_blob(const Scene& scene, RunContext& ctx) {
  Hierarchy<D> h(scene_geometry<D>(scene), scene_hierarchy_params<D>(scene), ctx.comm());
  Blob<D> blob(scene, h);
  const double t_end = scene.get_double("time.end");
  const double h_fine = h.geometry(h.max_levels() - 1).dx(0);
  const double dt = scene.get_double("time.dt") > 0
                        ? scene.get_double("time.dt")
                        : scene.get_double("time.cfl") * h_fine / blob.max_speed();
  const std::int64_t max_steps = scene.get_int("time.max_steps");
  const std::int64_t regrid_every = scene.get_int("amr.regrid_interval");
  const std::int64_t viz_every = scene.get_int("output.viz_interval");
  const std::int64_t chk_every = scene.get_int("output.checkpoint_interval");
  const std::int64_t ts_every = scene.get_int("output.timeseries_interval");

  double t = 0;
  std::int64_t step = 0;
  if (ctx.restart()) {
    const auto reader = open_restart<D>(ctx, "demo_blob", h.geometry(0));
    const CheckpointReader<D>& in = *reader;
    if (in.num_levels() > h.max_levels())
      throw InputError(fmt::format("checkpoint {} has {} levels, the scene allows {}", in.path(),
                                   in.num_levels(), h.max_levels()));
    for (int l = 0; l < in.num_levels(); ++l) {
      blob.fields().make_level(l, h.set_level(l, in.level_boxes(l)));
      in.read_field("phi", l, blob.fields()(blob.phi(), l));
    }
    t = in.meta().time;
    step = in.meta().step;
    ctx.set_restart_point(step, t);
    ctx.log()("restarted from {} at step {}, t = {}", in.path(), step, t);
  } else {
    h.init_from_scratch(blob, 0.0);
  }

  TimeSeries& ts =
      ctx.open_timeseries({"step", "t", "dt"}, {"mass", "phi_max", "centroid_x", "centroid_y", "cells"});
  auto record = [&] {
    const int f = blob.phi();
    const double mass = composite_integral(h, blob.fields(), f, 0);
    const double cx =
        composite_integral<D>(h, blob.fields(), f, 0, [](double v, const auto& x) { return v * x[0]; });
    const double cy =
        composite_integral<D>(h, blob.fields(), f, 0, [](double v, const auto& x) { return v * x[1]; });
    const double mx = composite_norms(h, blob.fields(), f, 0).max;
    ts.row({static_cast<double>(step), t, dt, mass, mx, cx / mass, cy / mass,
            static_cast<double>(h.num_cells())});
  };
  // viz/blob_<step>.hdf at step 0, every viz_interval steps and at the last step, with their times
  // in viz/blob.hdf.series.
  std::optional<VizSeries> series;
  if (viz_every > 0) series.emplace(ctx, "blob");
  auto write_viz = [&] {
    if (!series || series->last_step() == step) return;
    std::vector<const LevelData<D>*> lv;
    for (int l = 0; l < h.num_levels(); ++l) lv.push_back(&blob.fields()(blob.phi(), l));
    write_vtkhdf_amr(series->file(step).string(), levels_of(h), {VizField<D>("phi", lv)}, t);
    series->add(step, t);
  };
  Probes<D> probes(scene, ctx);
  auto probe = [&] {
    std::vector<const Level<D>*> lv;
    for (int l = 0; l < h.num_levels(); ++l) lv.push_back(&h.level(l));
    probes.record(t, lv, {fieldset_field<D>("phi", blob.fields(), blob.phi())});
  };
  if (!ctx.restart()) {
    record();
    if (viz_every > 0) write_viz();
    if (probes.due_initial(step, t)) probe();
  }

  const double eps = 1e-12 * t_end;
  while (t < t_end - eps && (max_steps <= 0 || step < max_steps)) {
    if (regrid_every > 0 && step > 0 && step % regrid_every == 0) h.regrid(blob, 0, t);
    const double this_dt = probes.clip_dt(t, std::min(dt, t_end - t));
    blob.advance(t, this_dt);
    const double t_prev = t;
    t += this_dt;
    ++step;
    if (probes.due(step, t_prev, t)) probe();
    if (step % ts_every == 0) record();
    if (viz_every > 0 && step % viz_every == 0) write_viz();
    if (chk_every > 0 && step % chk_every == 0) write_checkpoint(ctx, h, blob, t, step, dt);
    ctx.progress().update(t, step, this_dt);
    if (ctx.stop_requested()) {
      ctx.log()("demo_blob: stop requested at step {}, t = {}; writing a checkpoint", step, t);
      break;
    }
  }
  ctx.progress().finish(t, step, dt);
  write_viz();
  write_checkpoint(ctx, h, blob, t, step, dt);
  if (step % ts_every != 0) record();

  const Norms err =
      composite_norms<D>(h, blob.fields(), blob.phi(), 0,
                         [&](double v, const std::array<double, D>& x) { return v - blob.exact(x, t); });
  Summary& s = ctx.summary();
  s.set_dim(D);
  s.set_levels(h.num_levels());
  s.set_cells(h.num_cells());
  s.set_steps(step);
  s.set_t_end(t);
  s.set_error("phi", {err.L1, err.L2, err.max});
  s.set_state_digest(fmt::format("{:016x}", digest(h, blob.fields(), {blob.phi()})));
  ctx.log()("demo_blob: {} steps to t = {}, {} levels, {} cells, phi error L1 {:.3e} L2 {:.3e} max {:.3e}",
            step, t, h.num_levels(), h.num_cells(), err.L1, err.L2, err.max);
}

class DemoBlobRunner : public SceneRunner {
 public:
  void run(const Scene& scene, RunContext& ctx) override {
    if (scene.dim() == 2)
      run_blob<2>(scene, ctx);
    else
      run_blob<3>(scene, ctx);
  }
};

void validate_blob(const Scene& scene) {
  if (scene.get_double("time.start") != 0)
    throw InputError(scene.where("time.start") + ": key 'time.start' applies only to scene = \"fluid\"");
  if (scene.get_doubles("blob.center").size() < static_cast<std::size_t>(scene.dim()))
    throw InputError(scene.where("blob.center") + ": blob.center needs one entry per axis");
}

}  // namespace

RunnerInfo demo_blob_runner() {
  RunnerInfo r;
  r.name = "demo_blob";
  r.doc =
      "A smooth scalar blob carried around the domain centre by a solid-body rotation (about the z axis in "
      "3D), with finer levels following it: tagging, clustering, regrid, coarse–fine ghost fill, "
      "checkpoint/restart and visualization output end to end. The exact solution is the rotated blob; "
      "summary.json reports the error of `phi` against it.";
  r.keys = {
      double_key("blob.radius", 0.12, "cm", "radius of the blob").in(Range::above(0)),
      doubles_key("blob.center", {0.5, 0.75, 0.5}, "cm", "initial centre of the blob").axis(),
      double_key("blob.period", 1.0, "s", "time of one full rotation about the domain centre")
          .in(Range::above(0)),
      double_key("blob.tag_threshold", 0.05, "-", "cells where the blob exceeds this value are refined")
          .in(Range::open_closed(0, 1)),
  };
  r.validate = validate_blob;
  r.probe_fields = {"phi"};
  r.make = [] { return std::unique_ptr<SceneRunner>(new DemoBlobRunner); };
  return r;
}

}  // namespace valveflow::driver
