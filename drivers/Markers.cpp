#include "drivers/Markers.h"

#include <fmt/format.h>

#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>

#include "amr/Error.h"
#include "amr/PointSampler.h"
#include "amr/VizOutput.h"
#include "drivers/SceneHierarchy.h"
#include "drivers/VizSeries.h"
#include "fluid/StepExtensions.h"

namespace valveflow::driver {

namespace {

constexpr double kMaxMarkers = 1e6;

// The lattice of a region: per axis the count and the first point (points at cell-like centres,
// `spacing` apart, the same margin at both ends).
struct Lattice {
  std::vector<int> n;
  std::vector<double> first;
  double spacing = 0;
  double count() const {
    double c = 1;
    for (int k : n) c *= k;
    return c;
  }
};

Lattice lattice(const Scene& scene, double finest_dx) {
  const auto& r = scene.get_doubles("markers.region");
  const std::size_t D = static_cast<std::size_t>(scene.dim());
  Lattice L;
  L.spacing = scene.get_double("markers.spacing") > 0 ? scene.get_double("markers.spacing") : finest_dx;
  for (std::size_t d = 0; d < D; ++d) {
    const double w = r[D + d] - r[d];
    const int n = std::max(1, static_cast<int>(std::floor(w / L.spacing + 1e-9)));
    L.n.push_back(n);
    L.first.push_back(r[d] + 0.5 * (w - (n - 1) * L.spacing));
  }
  return L;
}

template <int D>
class Markers : public fluid::StepObserver<D>, public fluid::CheckpointParticipant<D> {
 public:
  using Point = std::array<double, D>;
  Markers(std::vector<Point> X, Point lo, Point hi, std::array<bool, D> periodic)
      : X_(std::move(X)), inside_(X_.size(), 1), lo_(lo), hi_(hi), periodic_(periodic) {}

  fluid::StepVerdict before_step(fluid::INSHierarchyIntegrator<D>& ins, double, double) override {
    U0_ = velocity(ins, X_);
    return fluid::StepVerdict::go();
  }
  fluid::StepVerdict after_step(fluid::INSHierarchyIntegrator<D>& ins, double, double dt) override {
    std::vector<Point> Xs = X_;
    for (std::size_t q = 0; q < X_.size(); ++q)
      if (inside_[q])
        for (int d = 0; d < D; ++d) Xs[q][d] += dt * U0_[q * D + d];
    for (auto& x : Xs) x = wrapped(x, true);
    const std::vector<double> U1 = velocity(ins, Xs);
    for (std::size_t q = 0; q < X_.size(); ++q) {
      if (!inside_[q]) continue;
      for (int d = 0; d < D; ++d) X_[q][d] += 0.5 * dt * (U0_[q * D + d] + U1[q * D + d]);
      X_[q] = wrapped(X_[q], false);
      for (int d = 0; d < D; ++d)
        if (!periodic_[d] && (X_[q][d] < lo_[d] || X_[q][d] > hi_[d])) inside_[q] = 0;
      if (!inside_[q]) X_[q] = wrapped(X_[q], true);  // it stops where it left
    }
    return fluid::StepVerdict::go();
  }

  std::string name() const override { return "markers"; }
  int version() const override { return 1; }
  void save(amr::CheckpointWriter<D>&, amr::CheckpointMeta& meta) const override {
    std::vector<double> x, in;
    for (std::size_t q = 0; q < X_.size(); ++q) {
      x.insert(x.end(), X_[q].begin(), X_[q].end());
      in.push_back(inside_[q]);
    }
    meta.arrays["markers.X"] = x;
    meta.arrays["markers.inside"] = in;
  }
  void restore(const amr::CheckpointReader<D>& in, int) override {
    const auto& a = in.meta().arrays;
    const auto x = a.find("markers.X"), i = a.find("markers.inside");
    if (x == a.end() || i == a.end() || i->second.size() != X_.size() || x->second.size() != D * X_.size())
      throw InputError(fmt::format(
          "checkpoint '{}' holds other markers than the scene's {} (markers.region or markers.spacing "
          "changed); a restart continues the run that wrote it",
          in.path(), X_.size()));
    for (std::size_t q = 0; q < X_.size(); ++q) {
      for (int d = 0; d < D; ++d) X_[q][d] = x->second[q * D + d];
      inside_[q] = i->second[q] != 0;
    }
  }
  void digest(amr::Digest& d) const override {
    std::vector<double> x;
    for (std::size_t q = 0; q < X_.size(); ++q) {
      x.insert(x.end(), X_[q].begin(), X_[q].end());
      x.push_back(inside_[q]);
    }
    d.add(x);
  }

  const std::vector<Point>& positions() const { return X_; }
  const std::vector<char>& inside() const { return inside_; }

 private:
  // Periodic coordinates back into the domain; with `clamp`, the others onto its closed box.
  Point wrapped(Point x, bool clamp) const {
    for (int d = 0; d < D; ++d) {
      const double L = hi_[d] - lo_[d];
      if (periodic_[d])
        x[d] = lo_[d] + (x[d] - lo_[d]) - L * std::floor((x[d] - lo_[d]) / L);
      else if (clamp)
        x[d] = std::clamp(x[d], lo_[d], hi_[d]);
    }
    return x;
  }
  // u at the points (values[q·D + c]; a periodic point at hi is sampled at lo).
  std::vector<double> velocity(const fluid::INSHierarchyIntegrator<D>& ins,
                               const std::vector<Point>& X) const {
    const auto& h = ins.hierarchy();
    std::vector<const amr::Level<D>*> levels;
    std::vector<const amr::LevelData<D>*> u;
    for (int l = 0; l < h.num_levels(); ++l) {
      levels.push_back(&h.level(l));
      u.push_back(&ins.fields()(ins.velocity_field(), l));
    }
    std::vector<Point> P = X;
    for (auto& x : P) x = wrapped(x, true);
    return amr::PointSampler<D>(levels, P).sample(u, 0, D);
  }

  std::vector<Point> X_;
  std::vector<char> inside_;
  std::vector<double> U0_;
  Point lo_, hi_;
  std::array<bool, D> periodic_;
};

}  // namespace

std::vector<KeyDecl> marker_keys() {
  return {
      doubles_key(
          "markers.region", {}, "cm",
          "passive markers (drivers/Markers.h): the box they are seeded in, its lower corner then its "
          "upper (2·dim numbers); carried by the flow, exerting no force; empty: none"),
      double_key("markers.spacing", 0.0, "cm",
                 "the markers' lattice spacing in markers.region; 0: one finest cell")
          .in(Range::at_least(0)),
  };
}

bool has_markers(const Scene& scene) { return !scene.get_doubles("markers.region").empty(); }

void validate_markers(const Scene& scene) {
  if (!has_markers(scene)) {
    if (scene.get_double("markers.spacing") != 0)
      throw InputError(fmt::format("{}: key 'markers.spacing' applies only with markers.region",
                                   scene.where("markers.spacing")));
    return;
  }
  const auto& r = scene.get_doubles("markers.region");
  const std::size_t D = static_cast<std::size_t>(scene.dim());
  const std::string where = scene.where("markers.region");
  if (r.size() != 2 * D)
    throw InputError(
        fmt::format("{}: key 'markers.region' needs {} numbers (the lower corner, then the "
                    "upper), found {}",
                    where, 2 * D, r.size()));
  const auto& lo = scene.get_doubles("domain.lo");
  const auto& hi = scene.get_doubles("domain.hi");
  for (std::size_t d = 0; d < D; ++d) {
    if (!(r[D + d] > r[d]))
      throw InputError(fmt::format("{}: key 'markers.region' is empty along {} ({} to {})", where, "xyz"[d],
                                   r[d], r[D + d]));
    if (r[d] < lo[d] || r[D + d] > hi[d])
      throw InputError(
          fmt::format("{}: key 'markers.region' reaches outside the domain along {} ({} to {}; "
                      "the domain is {} to {})",
                      where, "xyz"[d], r[d], r[D + d], lo[d], hi[d]));
  }
  const Lattice L = lattice(scene, finest_spacing(scene));
  if (L.count() > kMaxMarkers)
    throw InputError(
        fmt::format("{}: {:.3g} markers (spacing {:.4g} in markers.region); at most {:.0g}: "
                    "raise markers.spacing",
                    scene.is_set("markers.spacing") ? scene.where("markers.spacing") : where, L.count(),
                    L.spacing, kMaxMarkers));
}

template <int D>
FluidExtras passive_markers(const Scene& scene, RunContext& ctx, fluid::INSHierarchyIntegrator<D>& ins,
                            double) {
  FluidExtras e;
  if (!has_markers(scene)) return e;
  const Lattice L = lattice(scene, finest_spacing(scene));  // the lattice validate_markers counted
  std::vector<std::array<double, D>> X;
  std::array<int, D> i{};
  const int total = static_cast<int>(L.count());
  for (int q = 0; q < total; ++q) {
    int rest = q;
    std::array<double, D> x{};
    for (int d = 0; d < D; ++d) {
      i[d] = rest % L.n[d];
      rest /= L.n[d];
      x[d] = L.first[d] + L.spacing * i[d];
    }
    X.push_back(x);
  }
  std::array<double, D> lo{}, hi{};
  std::array<bool, D> periodic{};
  const auto& plo = scene.get_doubles("domain.lo");
  const auto& phi = scene.get_doubles("domain.hi");
  const auto per = scene.get_bools("domain.periodic");
  for (int d = 0; d < D; ++d) {
    lo[d] = plo[d];
    hi[d] = phi[d];
    periodic[d] = per[d];
  }
  auto m = std::make_shared<Markers<D>>(std::move(X), lo, hi, periodic);
  ins.add_step_observer(m);
  ins.add_checkpoint_participant(m);
  ctx.log()("markers: {} on a lattice {} apart in markers.region", total, L.spacing);
  e.columns.push_back("markers_inside");
  for (int d = 0; d < D; ++d) e.columns.push_back(fmt::format("markers_centroid_{}", "xyz"[d]));
  e.values = [m] {
    std::vector<double> v(D + 1, 0.0);
    for (std::size_t q = 0; q < m->positions().size(); ++q)
      if (m->inside()[q]) {
        v[0] += 1;
        for (int d = 0; d < D; ++d) v[1 + d] += m->positions()[q][d];
      }
    for (int d = 0; d < D; ++d) v[1 + d] = v[0] > 0 ? v[1 + d] / v[0] : NAN;
    return v;
  };
  const auto points = [m] {
    std::vector<std::array<double, 3>> pts;
    for (const auto& x : m->positions()) {
      std::array<double, 3> a{};
      for (int d = 0; d < D; ++d) a[d] = x[d];
      pts.push_back(a);
    }
    return pts;
  };
  const auto inside = [m] {
    amr::NodeField f{"inside", {}};
    for (char c : m->inside()) f.values.push_back(c);
    return f;
  };
  auto series = std::make_shared<PolylineSeries>(ctx.out_dir() / "viz", "markers");
  e.viz = [series, &ctx, points, inside](std::int64_t step, double t) {
    if (!ctx.is_root()) return;
    amr::write_xdmf_polylines(series->file(step).string(), points(), {}, {inside()}, t);
    series->add(step, t);
  };
  e.at_end = [m, &ctx] {
    if (!ctx.is_root()) return;
    std::ofstream out(ctx.out_dir() / "markers.csv");
    out << (D == 2 ? "x,y,inside\n" : "x,y,z,inside\n");
    out.precision(17);
    for (std::size_t q = 0; q < m->positions().size(); ++q) {
      for (int d = 0; d < D; ++d) out << m->positions()[q][d] << ",";
      out << static_cast<int>(m->inside()[q]) << "\n";
    }
  };
  return e;
}

template FluidExtras passive_markers<2>(const Scene&, RunContext&, fluid::INSHierarchyIntegrator<2>&, double);
template FluidExtras passive_markers<3>(const Scene&, RunContext&, fluid::INSHierarchyIntegrator<3>&, double);

}  // namespace valveflow::driver
