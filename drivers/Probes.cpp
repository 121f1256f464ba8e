#include "drivers/Probes.h"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>

#include "amr/PointSampler.h"
#include "drivers/Run.h"
#include "drivers/Scene.h"

namespace valveflow::driver {

std::vector<KeyDecl> probe_keys() {
  return {
      doubles_key("probes.points", {}, "cm", "probe points, flat: dim coordinates per point"),
      doubles_key("probes.lines", {}, "cm",
                  "probe line segments, flat: per line its start (dim numbers), end (dim numbers) and number "
                  "of samples (>= 2)"),
      doubles_key("probes.times", {}, "s",
                  "simulated times at which to sample (steps are shortened to meet them)"),
      int_key("probes.interval", 0, "-", "steps between samples (0: only at probes.times)")
          .in(Range::at_least(0)),
      strings_key("probes.fields", {}, "fields to sample; empty: every field the scene kind offers"),
  };
}

namespace {

std::string coords(const std::vector<double>& x) { return fmt::format("({})", fmt::join(x, ", ")); }

// Where a point must lie: the closed physical domain.
void check_inside(const Scene& scene, const std::string& key, const std::string& what,
                  const std::vector<double>& x) {
  const auto& lo = scene.get_doubles("domain.lo");
  const auto& hi = scene.get_doubles("domain.hi");
  for (std::size_t a = 0; a < x.size(); ++a)
    if (!(x[a] >= lo[a] && x[a] <= hi[a]))
      throw InputError(
          fmt::format("{}: {} {} of {} is outside the domain {} .. {}; every probe must lie in it",
                      scene.where(key), what, coords(x), key, coords(lo), coords(hi)));
}

}  // namespace

std::vector<std::vector<double>> probe_points(const Scene& scene) {
  const auto& v = scene.get_doubles("probes.points");
  const std::size_t d = static_cast<std::size_t>(scene.dim());
  std::vector<std::vector<double>> pts;
  for (std::size_t i = 0; i + d <= v.size(); i += d) pts.emplace_back(v.begin() + i, v.begin() + i + d);
  return pts;
}

std::vector<ProbeLine> probe_lines(const Scene& scene) {
  const auto& v = scene.get_doubles("probes.lines");
  const std::size_t d = static_cast<std::size_t>(scene.dim()), per = 2 * d + 1;
  std::vector<ProbeLine> lines;
  for (std::size_t i = 0; i + per <= v.size(); i += per)
    lines.push_back({{v.begin() + i, v.begin() + i + d},
                     {v.begin() + i + d, v.begin() + i + 2 * d},
                     static_cast<int>(std::lround(v[i + 2 * d]))});
  return lines;
}

namespace {
// The fields a kind offers in this dimension: the third velocity component "w" in 3D only.
std::vector<std::string> in_dimension(std::vector<std::string> fields, int dim) {
  if (dim < 3) std::erase(fields, std::string("w"));
  return fields;
}
}  // namespace

void validate_probes(const Scene& scene, const std::vector<std::string>& offered_any_dim,
                     const std::string& kind) {
  const int d = scene.dim();
  const std::vector<std::string> offered = in_dimension(offered_any_dim, d);
  const auto& pv = scene.get_doubles("probes.points");
  if (pv.size() % d != 0)
    throw InputError(fmt::format("{}: probes.points must hold dim = {} coordinates per point, got {} numbers",
                                 scene.where("probes.points"), d, pv.size()));
  const auto pts = probe_points(scene);
  for (std::size_t p = 0; p < pts.size(); ++p)
    check_inside(scene, "probes.points", fmt::format("point {}", p), pts[p]);
  const auto& lv = scene.get_doubles("probes.lines");
  const std::size_t per = 2 * static_cast<std::size_t>(d) + 1;
  if (lv.size() % per != 0)
    throw InputError(
        fmt::format("{}: probes.lines must hold 2*dim + 1 = {} numbers per line (start, end, number "
                    "of samples), got {} numbers",
                    scene.where("probes.lines"), per, lv.size()));
  for (std::size_t k = 0; k < lv.size() / per; ++k) {
    const double n = lv[k * per + per - 1];
    if (n != std::round(n) || n < 2 || n > 1e6)
      throw InputError(
          fmt::format("{}: line {} of probes.lines asks for {} samples; it must be a whole number "
                      "from 2 to 1000000",
                      scene.where("probes.lines"), k, n));
  }
  const auto lines = probe_lines(scene);
  for (std::size_t k = 0; k < lines.size(); ++k) {
    check_inside(scene, "probes.lines", fmt::format("the start of line {}", k), lines[k].start);
    check_inside(scene, "probes.lines", fmt::format("the end of line {}", k), lines[k].end);
  }
  for (double t : scene.get_doubles("probes.times"))
    if (!(t >= 0))
      throw InputError(fmt::format("{}: probes.times holds {}; probe times must be non-negative",
                                   scene.where("probes.times"), t));
  const bool any = !pts.empty() || !lines.empty();
  if (any && scene.get_doubles("probes.times").empty() && scene.get_int("probes.interval") == 0)
    throw InputError(
        fmt::format("{}: probes are given but never sampled; set probes.times or probes.interval",
                    scene.where(pts.empty() ? "probes.lines" : "probes.points")));
  if (any && offered.empty())
    throw InputError(
        fmt::format("{}: scene kind '{}' offers no fields to probe; remove the [probes] points "
                    "and lines",
                    scene.where(pts.empty() ? "probes.lines" : "probes.points"), kind));
  for (const auto& f : scene.get_strings("probes.fields"))
    if (std::find(offered.begin(), offered.end(), f) == offered.end()) {
      const std::string near = suggest(f, offered);
      throw InputError(fmt::format(
          "{}: probes.fields names '{}', which scene kind '{}' does not offer{}; it offers: "
          "{}",
          scene.where("probes.fields"), f, kind,
          near.empty() ? "" : fmt::format(" (did you mean '{}'?)", near),
          offered.empty() ? std::string("nothing") : fmt::format("{}", fmt::join(offered, ", "))));
    }
}

ProbeSchedule::ProbeSchedule(std::vector<double> times, std::int64_t interval)
    : times_(std::move(times)), interval_(interval) {
  std::sort(times_.begin(), times_.end());
}

double ProbeSchedule::eps(double t) { return 1e-10 * std::max(1.0, std::abs(t)); }

bool ProbeSchedule::due_initial(std::int64_t step, double t) const {
  if (interval_ > 0 && step % interval_ == 0) return true;
  return !times_.empty() && times_.front() <= t + eps(t);
}

bool ProbeSchedule::due(std::int64_t step, double t_prev, double t) const {
  if (interval_ > 0 && step % interval_ == 0) return true;
  for (double tk : times_)
    if (tk > t_prev + eps(tk) && tk <= t + eps(tk)) return true;
  return false;
}

double ProbeSchedule::clip_dt(double t, double dt) const {
  for (double tk : times_)
    if (tk > t + eps(tk)) return std::min(dt, tk - t);
  return dt;
}

template <int D>
ProbeField<D> fieldset_field(std::string name, const amr::FieldSet<D>& fields, int f, int c) {
  ProbeField<D> p{std::move(name), {}, c};
  for (int l = 0; l < fields.num_levels(); ++l) p.data.push_back(&fields(f, l));
  return p;
}

template <int D>
Probes<D>::Probes(const Scene& scene, RunContext& ctx)
    : root_(ctx.is_root()),
      schedule_(scene.get_doubles("probes.times"), scene.get_int("probes.interval")),
      dir_((ctx.out_dir() / "probes").string()),
      lines_(probe_lines(scene)) {
  for (const auto& x : probe_points(scene)) {
    std::array<double, D> p{};
    std::copy(x.begin(), x.end(), p.begin());
    points_.push_back(p);
  }
  active_ = !points_.empty() || !lines_.empty();
  if (!active_) return;
  ctx.open_outputs();
  columns_ = scene.get_strings("probes.fields");
  if (columns_.empty())
    if (const RunnerInfo* r = find_runner(scene.kind())) columns_ = in_dimension(r->probe_fields, D);
  if (!root_) return;
  std::filesystem::create_directories(dir_);
  if (points_.empty()) return;
  const std::filesystem::path file = std::filesystem::path(dir_) / "points.csv";
  const bool fresh =
      !ctx.restart() || !std::filesystem::exists(file) || std::filesystem::file_size(file) == 0;
  points_file_ = std::fopen(file.c_str(), fresh ? "w" : "a");
  if (!points_file_) throw Error(fmt::format("probes: cannot open {} for writing", file.string()));
  if (fresh) {
    std::vector<std::string> head = {"t", "probe"};
    for (int d = 0; d < D; ++d) head.push_back(std::string(1, "xyz"[d]));
    head.insert(head.end(), columns_.begin(), columns_.end());
    fmt::print(points_file_, "{}\n", fmt::join(head, ","));
    std::fflush(points_file_);
  }
}

template <int D>
Probes<D>::~Probes() {
  if (points_file_) std::fclose(points_file_);
}

template <int D>
void Probes<D>::record(double t, const std::vector<const amr::Level<D>*>& levels,
                       const std::vector<ProbeField<D>>& fields) {
  if (!active_) return;
  // Every point of every probe in one sampler: the points, then each line's samples.
  std::vector<std::array<double, D>> all = points_;
  std::vector<double> dist;
  for (const ProbeLine& ln : lines_) {
    double len2 = 0;
    for (int d = 0; d < D; ++d) len2 += (ln.end[d] - ln.start[d]) * (ln.end[d] - ln.start[d]);
    for (int i = 0; i < ln.samples; ++i) {
      const double a = static_cast<double>(i) / (ln.samples - 1);
      std::array<double, D> x{};
      for (int d = 0; d < D; ++d) x[d] = ln.start[d] + a * (ln.end[d] - ln.start[d]);
      all.push_back(x);
      dist.push_back(a * std::sqrt(len2));
    }
  }
  const amr::PointSampler<D> sampler(levels, all);
  last_.assign(all.size(), std::vector<double>(columns_.size()));
  for (std::size_t k = 0; k < columns_.size(); ++k) {
    const auto it =
        std::find_if(fields.begin(), fields.end(), [&](const auto& f) { return f.name == columns_[k]; });
    if (it == fields.end())
      throw Error(
          fmt::format("probes: the runner offers field '{}' but did not pass it to record()", columns_[k]));
    const std::vector<double> v = sampler.sample(it->data, it->comp, 1);
    for (std::size_t p = 0; p < all.size(); ++p) last_[p][k] = v[p];
  }
  if (!root_) return;
  for (std::size_t p = 0; p < points_.size(); ++p)
    // Shortest representation that reads back to the same double, as timeseries.csv.
    fmt::print(points_file_, "{},{},{},{}\n", t, p, fmt::join(points_[p], ","), fmt::join(last_[p], ","));
  if (points_file_) std::fflush(points_file_);
  std::size_t p = points_.size();
  for (std::size_t k = 0; k < lines_.size(); ++k) {
    const auto file = std::filesystem::path(dir_) / fmt::format("line_{}_t{:.9g}.csv", k, t);
    std::FILE* out = std::fopen(file.c_str(), "w");
    if (!out) throw Error(fmt::format("probes: cannot open {} for writing", file.string()));
    std::vector<std::string> head = {"s"};
    for (int d = 0; d < D; ++d) head.push_back(std::string(1, "xyz"[d]));
    head.insert(head.end(), columns_.begin(), columns_.end());
    fmt::print(out, "{}\n", fmt::join(head, ","));
    for (int i = 0; i < lines_[k].samples; ++i, ++p)
      fmt::print(out, "{},{},{}\n", dist[p - points_.size()], fmt::join(all[p], ","),
                 fmt::join(last_[p], ","));
    std::fclose(out);
  }
}

#define VALVEFLOW_INSTANTIATE(D)                                                            \
  template ProbeField<D> fieldset_field<D>(std::string, const amr::FieldSet<D>&, int, int); \
  template class Probes<D>;
VALVEFLOW_INSTANTIATE(2)
VALVEFLOW_INSTANTIATE(3)
#undef VALVEFLOW_INSTANTIATE

}  // namespace valveflow::driver
