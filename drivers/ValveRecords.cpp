#include "drivers/ValveRecords.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <map>
#include <memory>

#include "amr/Error.h"
#include "amr/PointSampler.h"
#include "drivers/FluxPlanes.h"
#include "drivers/Subprocess.h"
#include "fluid/StepExtensions.h"

namespace valveflow::driver {

namespace {

constexpr double kMmHg = 1333.224;  // dyn/cm^2

// The running quantities of the records (and what a restart needs of them).
struct Accumulators {
  double last_t = std::numeric_limits<double>::quiet_NaN();  // the time of the previous step
  double volume = 0, forward = 0, regurgitant = 0, peak_q = -INFINITY;
  double closed_time = 0, closed_dp = 0, closed_leak = 0;
  double peak_p = -INFINITY, peak_p_time = 0;
  std::map<std::string, std::pair<double, double>> stretch;  // family → (min, max)

  std::vector<double> scalars() const {
    return {last_t,      volume,    forward,     regurgitant, peak_q,
            closed_time, closed_dp, closed_leak, peak_p,      peak_p_time};
  }
  void set_scalars(const std::vector<double>& v) {
    last_t = v[0];
    volume = v[1];
    forward = v[2];
    regurgitant = v[3];
    peak_q = v[4];
    closed_time = v[5];
    closed_dp = v[6];
    closed_leak = v[7];
    peak_p = v[8];
    peak_p_time = v[9];
  }
};

template <int D>
class ValveCheckpoint : public fluid::CheckpointParticipant<D> {
 public:
  explicit ValveCheckpoint(std::shared_ptr<Accumulators> a) : a_(std::move(a)) {}
  std::string name() const override { return "valve"; }
  int version() const override { return 1; }
  void save(amr::CheckpointWriter<D>&, amr::CheckpointMeta& meta) const override {
    meta.arrays["valve.scalars"] = a_->scalars();
    std::vector<double> st;
    for (const auto& [f, mm] : a_->stretch) {
      st.push_back(mm.first);
      st.push_back(mm.second);
    }
    meta.arrays["valve.stretch"] = st;
  }
  void restore(const amr::CheckpointReader<D>& in, int /*version*/) override {
    const auto& arrays = in.meta().arrays;
    const auto s = arrays.find("valve.scalars"), st = arrays.find("valve.stretch");
    if (s == arrays.end() || s->second.size() != a_->scalars().size() || st == arrays.end() ||
        st->second.size() != 2 * a_->stretch.size())
      throw InputError(
          "the checkpoint's valve records do not match this scene's (valve.* keys or the structures' fiber "
          "families changed)");
    a_->set_scalars(s->second);
    std::size_t k = 0;
    for (auto& [f, mm] : a_->stretch) {
      mm.first = st->second[k++];
      mm.second = st->second[k++];
    }
  }
  void digest(amr::Digest& d) const override {
    d.add(a_->scalars());
    for (const auto& [f, mm] : a_->stretch) {
      d.add(mm.first);
      d.add(mm.second);
    }
  }

 private:
  std::shared_ptr<Accumulators> a_;
};

std::vector<double> point(const Scene& scene, const std::string& key) {
  const auto& v = scene.get_doubles(key);
  const auto& lo = scene.get_doubles("domain.lo");
  const auto& hi = scene.get_doubles("domain.hi");
  const auto D = static_cast<std::size_t>(scene.dim());
  if (v.size() != D)
    throw InputError(fmt::format("{}: key '{}' must be a point of {} coordinates, got {} numbers",
                                 scene.where(key), key, D, v.size()));
  for (std::size_t d = 0; d < D; ++d)
    if (!(v[d] >= lo[d] && v[d] <= hi[d]))
      throw InputError(fmt::format("{}: key '{}': {} = {} is outside the domain [{}, {}]", scene.where(key),
                                   key, "xyz"[d], v[d], lo[d], hi[d]));
  return v;
}

}  // namespace

std::vector<KeyDecl> valve_keys() {
  return {
      doubles_key("valve.flow_plane", {}, "-",
                  "the cross-section whose flow rate is the valve's: axis, position, tangential lower "
                  "corner, tangential upper corner (2 + 2(dim − 1) numbers, as flow.flux_planes), e.g. [0, "
                  "5.5, -1.25, 1.25]; positive along +axis; empty: no valve records"),
      double_key("valve.flow_radius", 0.0, "cm",
                 "3D: the flow rate through the disc of this radius about the middle of valve.flow_plane's "
                 "rectangle (a vessel's cross-section, without the fluid around it); 0: the whole rectangle")
          .in(Range::at_least(0)),
      doubles_key("valve.upstream", {}, "cm",
                  "the point whose pressure is the valve's upstream pressure (dim numbers)"),
      doubles_key("valve.downstream", {}, "cm",
                  "the point whose pressure is the valve's downstream pressure (dim numbers)"),
      double_key("valve.pressure_radius", 0.0, "cm",
                 "> 0: the upstream and downstream pressures are the means over the disc (2D: the segment) "
                 "of this radius about each point, normal to valve.flow_plane's axis (a vessel's "
                 "cross-section); 0: the pressures at the points")
          .in(Range::at_least(0)),
      double_key("valve.closed_pressure", 10 * kMmHg, "dyn/cm^2",
                 "the valve counts as closed while p_downstream − p_upstream exceeds this (for "
                 "valve.closed_pressure_difference and valve.closed_leak_rate)")
          .in(Range::at_least(0)),
      int_key("valve.record_interval", 0, "steps",
              "also write the valve's columns (flow rate, volume, pressures) to records/valve.csv every this "
              "many steps (docs/cli.md, \"Records\"); 0: in timeseries.csv only; the volumes integrate "
              "every step whatever the interval")
          .in(Range::at_least(0)),
  };
}

bool has_valve(const Scene& scene) { return !scene.get_doubles("valve.flow_plane").empty(); }

void validate_valve(const Scene& scene) {
  if (!has_valve(scene)) {
    for (const char* k : {"valve.upstream", "valve.downstream"})
      if (!scene.get_doubles(k).empty())
        throw InputError(fmt::format("{}: key '{}' is given but valve.flow_plane names no cross-section",
                                     scene.where(k), k));
    for (const char* k : {"valve.flow_radius", "valve.pressure_radius"})
      if (scene.get_double(k) != 0)
        throw InputError(fmt::format("{}: key '{}' is given but valve.flow_plane names no cross-section",
                                     scene.where(k), k));
    return;
  }
  const auto planes = parse_flux_planes(scene, "valve.flow_plane");
  if (planes.size() != 1)
    throw InputError(fmt::format("{}: key 'valve.flow_plane' must give exactly one region",
                                 scene.where("valve.flow_plane")));
  if (const double r = scene.get_double("valve.flow_radius"); r > 0) {
    if (scene.dim() != 3)
      throw InputError(
          fmt::format("{}: key 'valve.flow_radius' applies in 3D only (in 2D the rectangle is the "
                      "vessel's cross-section)",
                      scene.where("valve.flow_radius")));
    for (std::size_t t = 0; t < planes[0].lo.size(); ++t)
      if (2 * r > planes[0].hi[t] - planes[0].lo[t] + 1e-12)
        throw InputError(
            fmt::format("{}: key 'valve.flow_radius' = {}: the disc does not fit in valve.flow_plane's "
                        "rectangle (side {})",
                        scene.where("valve.flow_radius"), r, planes[0].hi[t] - planes[0].lo[t]));
  }
  point(scene, "valve.upstream");
  point(scene, "valve.downstream");
  if (const double r = scene.get_double("valve.pressure_radius"); r > 0) {
    const auto& lo = scene.get_doubles("domain.lo");
    const auto& hi = scene.get_doubles("domain.hi");
    for (const char* k : {"valve.upstream", "valve.downstream"}) {
      const auto x = point(scene, k);
      for (int d = 0; d < scene.dim(); ++d)
        if (d != planes[0].axis && (x[d] - r < lo[d] - 1e-12 || x[d] + r > hi[d] + 1e-12))
          throw InputError(
              fmt::format("{}: key 'valve.pressure_radius' = {}: the cross-section about {} "
                          "reaches outside the domain along {}",
                          scene.where("valve.pressure_radius"), r, k, "xyz"[d]));
    }
  }
}

template <int D>
FluidExtras valve_records(const Scene& scene, RunContext& ctx, fluid::INSHierarchyIntegrator<D>& ins,
                          FluidExtras base) {
  auto planes = parse_flux_planes(scene, "valve.flow_plane");
  planes[0].radius = scene.get_double("valve.flow_radius");
  auto flux = plane_fluxes<D>(planes, ins);
  std::vector<std::array<double, D>> points(2);
  const auto up = point(scene, "valve.upstream"), down = point(scene, "valve.downstream");
  for (int d = 0; d < D; ++d) {
    points[0][d] = up[d];
    points[1][d] = down[d];
  }
  // The pressures as the means over cross-sections about the points, when valve.pressure_radius says.
  std::function<std::vector<double>()> pmean;
  if (const double r = scene.get_double("valve.pressure_radius"); r > 0) {
    std::vector<FluxPlane> sections(2);
    for (int k = 0; k < 2; ++k) {
      FluxPlane& c = sections[static_cast<std::size_t>(k)];
      c.axis = planes[0].axis;
      c.at = points[static_cast<std::size_t>(k)][c.axis];
      for (int d = 0; d < D; ++d)
        if (d != c.axis) {
          c.lo.push_back(points[static_cast<std::size_t>(k)][d] - r);
          c.hi.push_back(points[static_cast<std::size_t>(k)][d] + r);
        }
      if (D == 3) c.radius = r;
    }
    pmean = plane_pressures<D>(sections, ins);
  }
  const double closed_dp = scene.get_double("valve.closed_pressure");
  auto acc = std::make_shared<Accumulators>();
  acc->last_t = scene.get_double("time.start");  // the first step counts too (a restart restores it)
  // The stretch columns of the structures: NAME_FAMILY_stretch_min/max, by family.
  std::vector<std::string> names;
  for (int i = 0; i < scene.instances("structure"); ++i)
    names.push_back(scene.get_string(instance_key("structure", i, "name")));
  struct StretchColumn {
    std::size_t index;
    std::string family;
    bool max;
  };
  std::vector<StretchColumn> sc;
  for (std::size_t c = 0; c < base.columns.size(); ++c) {
    const std::string& col = base.columns[c];
    for (const char* end : {"_stretch_min", "_stretch_max"}) {
      const std::string e = end;
      if (col.size() <= e.size() || col.compare(col.size() - e.size(), e.size(), e) != 0) continue;
      for (const std::string& n : names)
        if (col.rfind(n + "_", 0) == 0 && col.size() > n.size() + 1 + e.size()) {
          const std::string family = col.substr(n.size() + 1, col.size() - n.size() - 1 - e.size());
          sc.push_back({c, family, e == "_stretch_max"});
          acc->stretch.emplace(family, std::make_pair(INFINITY, -INFINITY));
        }
    }
  }
  ins.add_checkpoint_participant(std::make_shared<ValveCheckpoint<D>>(acc));

  FluidExtras e = base;
  e.records.push_back({"valve", e.columns.size(), 4, scene.get_int("valve.record_interval")});
  for (const char* c : {"valve_flow_rate", "valve_volume", "valve_p_upstream", "valve_p_downstream"})
    e.columns.push_back(c);
  const fluid::INSHierarchyIntegrator<D>* in = &ins;
  Summary* summary = &ctx.summary();
  e.values = [base_values = base.values, flux, points, pmean, in, acc, sc, closed_dp, summary] {
    std::vector<double> v = base_values ? base_values() : std::vector<double>{};
    const double Q = flux()[0];
    // The pressures at the points, or their means over the cross-sections there.
    const auto at_points = [&] {
      const auto& hh = in->hierarchy();
      std::vector<const amr::Level<D>*> levels;
      std::vector<const amr::LevelData<D>*> p;
      for (int l = 0; l < hh.num_levels(); ++l) {
        levels.push_back(&hh.level(l));
        p.push_back(&in->fields()(in->pressure_field(), l));
      }
      return amr::PointSampler<D>(levels, points).sample(p, 0, 1);
    };
    const std::vector<double> pp = pmean ? pmean() : at_points();
    const double t = in->time();
    Accumulators& a = *acc;
    const double dt = std::isnan(a.last_t) ? 0.0 : t - a.last_t;
    a.last_t = t;
    a.volume += Q * dt;
    a.forward += std::max(Q, 0.0) * dt;
    a.regurgitant += std::max(-Q, 0.0) * dt;
    a.peak_q = std::max(a.peak_q, Q);
    const double dp = pp[1] - pp[0];
    if (dp > closed_dp) {
      a.closed_time += dt;
      a.closed_dp += dp * dt;
      a.closed_leak += -Q * dt;
    }
    if (pp[0] > a.peak_p) {
      a.peak_p = pp[0];
      a.peak_p_time = t;
    }
    for (const StretchColumn& c : sc) {
      const double s = v[c.index];
      if (std::isnan(s)) continue;
      auto& mm = a.stretch[c.family];
      if (c.max)
        mm.second = std::max(mm.second, s);
      else
        mm.first = std::min(mm.first, s);
    }
    Summary& S = *summary;
    S.set_number("valve.forward_volume", a.forward);
    S.set_number("valve.regurgitant_volume", a.regurgitant);
    S.set_number("valve.peak_flow_rate", a.peak_q);
    S.set_number("valve.closed_time", a.closed_time);
    S.set_number("valve.closed_pressure_difference", a.closed_time > 0 ? a.closed_dp / a.closed_time : NAN);
    S.set_number("valve.closed_leak_rate", a.closed_time > 0 ? a.closed_leak / a.closed_time : NAN);
    S.set_number("valve.peak_upstream_pressure", a.peak_p);
    S.set_number("valve.peak_upstream_pressure_time", a.peak_p_time);
    for (const auto& [f, mm] : a.stretch) {
      S.set_number("valve.stretch." + f + ".min", mm.first);
      S.set_number("valve.stretch." + f + ".max", mm.second);
    }
    v.push_back(Q);
    v.push_back(a.volume);
    v.push_back(pp[0]);
    v.push_back(pp[1]);
    return v;
  };
  // valve.png (scripts/plot_valve.py) once the run has finished; optional, as the plot of a study:
  // without python3 or matplotlib the log says how to draw it later.
  RunContext* c = &ctx;
  e.at_end = [base_end = base.at_end, c] {
    if (base_end) base_end();
    if (!c->is_root()) return;
    const std::filesystem::path script =
        std::filesystem::path(VALVEFLOW_SOURCE_DIR) / "scripts" / "plot_valve.py";
    const Command plot{{plot_python(), script.string(), c->out_dir().string()}, c->out_dir() / "plot.log"};
    const int rc = run_command(plot);
    if (rc == 0)
      c->log()("wrote {}", (c->out_dir() / "valve.png").string());
    else if (rc == kNotStarted || rc == 3)
      c->log()(
          "no valve.png: python3 with matplotlib is missing (apt-get install python3-matplotlib, then "
          "`python3 {} {}`)",
          script.string(), c->out_dir().string());
    else
      c->log()("no valve.png: the plot failed (see {})", (c->out_dir() / "plot.log").string());
  };
  return e;
}

template FluidExtras valve_records<2>(const Scene&, RunContext&, fluid::INSHierarchyIntegrator<2>&,
                                      FluidExtras);
template FluidExtras valve_records<3>(const Scene&, RunContext&, fluid::INSHierarchyIntegrator<3>&,
                                      FluidExtras);

}  // namespace valveflow::driver
