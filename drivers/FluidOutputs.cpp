#include "drivers/FluidOutputs.h"

#include <algorithm>

#include "amr/VizOutput.h"
#include "fluid/VorticityTags.h"

namespace valveflow::driver {

using namespace amr;
using fluid::INSHierarchyIntegrator;

const std::vector<std::string>& fluid_probe_fields() {
  static const std::vector<std::string> f = {"u", "v", "w", "p", "vorticity"};
  return f;
}

template <int D>
FluidOutputs<D>::FluidOutputs(const Scene& scene, RunContext& ctx,
                              std::function<void(std::int64_t, double)> on_viz)
    : ctx_(ctx),
      on_viz_(std::move(on_viz)),
      viz_every_(scene.get_int("output.viz_interval")),
      probes_(scene, ctx) {
  if (viz_every_ > 0) series_.emplace(ctx, "fluid");
}

template <int D>
std::vector<LevelData<D>> FluidOutputs<D>::vorticity(const INSHierarchyIntegrator<D>& ins) const {
  std::vector<LevelData<D>> w;
  const Hierarchy<D>& h = ins.hierarchy();
  for (int l = 0; l < h.num_levels(); ++l) {
    const LevelData<D>& u = ins.fields()(ins.velocity_field(), l);
    w.emplace_back(u.layout(), u.owners(), fluid::vorticity_components<D>(), 0, u.comm());
    fluid::vorticity(u, h.level(l).geom, w.back());
  }
  return w;
}

template <int D>
void FluidOutputs<D>::viz(const INSHierarchyIntegrator<D>& ins, std::int64_t step, double t) {
  if (!series_ || series_->last_step() == step) return;
  const Hierarchy<D>& h = ins.hierarchy();
  const std::vector<LevelData<D>> w = vorticity(ins);
  std::vector<LevelData<D>> level_no;
  std::vector<Level<D>> levels;
  std::vector<const LevelData<D>*> u, p, wp, ln;
  for (int l = 0; l < h.num_levels(); ++l) {
    levels.push_back(h.level(l));
    const LevelData<D>& ul = ins.fields()(ins.velocity_field(), l);
    level_no.emplace_back(ul.layout(), ul.owners(), 1, 0, ul.comm());
    level_no.back().fill(static_cast<double>(l));
  }
  for (int l = 0; l < h.num_levels(); ++l) {
    u.push_back(&ins.fields()(ins.velocity_field(), l));
    p.push_back(&ins.fields()(ins.pressure_field(), l));
    wp.push_back(&w[l]);
    ln.push_back(&level_no[l]);
  }
  std::vector<std::string> un = {"u", "v", "w"}, wn = {"vorticity"};
  un.resize(D);
  if (D == 3) wn = {"vorticity_x", "vorticity_y", "vorticity_z", "vorticity"};
  write_vtkhdf_amr<D>(series_->file(step).string(), levels,
                      {VizField<D>("velocity", u, un), VizField<D>("p", p), VizField<D>("vorticity", wp, wn),
                       VizField<D>("level", ln)},
                      t);
  series_->add(step, t);
  on_viz_(step, t);
}

template <int D>
void FluidOutputs<D>::probe(const INSHierarchyIntegrator<D>& ins, double t) {
  const Hierarchy<D>& h = ins.hierarchy();
  std::vector<const Level<D>*> levels;
  for (int l = 0; l < h.num_levels(); ++l) levels.push_back(&h.level(l));
  // The vorticity is computed only when a probe samples it.
  const auto& cols = probes_.columns();
  const bool want_w = std::find(cols.begin(), cols.end(), "vorticity") != cols.end();
  const std::vector<LevelData<D>> w = want_w ? vorticity(ins) : std::vector<LevelData<D>>{};
  std::vector<ProbeField<D>> fields;
  const char* names[3] = {"u", "v", "w"};
  for (int c = 0; c < D; ++c)
    fields.push_back(fieldset_field<D>(names[c], ins.fields(), ins.velocity_field(), c));
  fields.push_back(fieldset_field<D>("p", ins.fields(), ins.pressure_field(), 0));
  if (want_w) {
    ProbeField<D> wf{"vorticity", {}, fluid::vorticity_components<D>() - 1};
    for (const auto& wl : w) wf.data.push_back(&wl);
    fields.push_back(wf);
  }
  probes_.record(t, levels, fields);
}

template <int D>
void FluidOutputs<D>::initial(const INSHierarchyIntegrator<D>& ins, std::int64_t step, double t) {
  viz(ins, step, t);
  if (probes_.due_initial(step, t)) probe(ins, t);
}

template <int D>
void FluidOutputs<D>::after_step(const INSHierarchyIntegrator<D>& ins, std::int64_t step, double t_prev,
                                 double t) {
  if (viz_every_ > 0 && step % viz_every_ == 0) viz(ins, step, t);
  if (probes_.due(step, t_prev, t)) probe(ins, t);
}

template <int D>
void FluidOutputs<D>::final(const INSHierarchyIntegrator<D>& ins, std::int64_t step, double t) {
  viz(ins, step, t);
}

template class FluidOutputs<2>;
template class FluidOutputs<3>;

}  // namespace valveflow::driver
