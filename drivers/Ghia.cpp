#include "drivers/Ghia.h"

#include <fmt/format.h>

#include <array>
#include <cmath>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "amr/Error.h"
#include "amr/PointSampler.h"

namespace valveflow::driver {

using namespace amr;
using fluid::INSHierarchyIntegrator;

namespace {
struct GhiaTable {
  std::vector<double> s;                 // station (y or x)
  std::vector<std::vector<double>> col;  // Re100, Re400, Re1000
};
GhiaTable read_ghia(const std::string& file) {
  const std::string path = std::string(VALVEFLOW_SOURCE_DIR) + "/regression_data/" + file;
  std::ifstream in(path);
  if (!in) throw Error("lid_cavity: cannot read the reference data " + path);
  GhiaTable t;
  t.col.resize(3);
  std::string line;
  bool header = true;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    if (header) {
      header = false;
      continue;
    }
    std::stringstream ss(line);
    std::string f;
    std::vector<double> vals;
    while (std::getline(ss, f, ',')) vals.push_back(std::stod(f));
    if (vals.size() < 4) continue;
    t.s.push_back(vals[0]);
    for (int k = 0; k < 3; ++k) t.col[k].push_back(vals[k + 1]);
  }
  return t;
}

// Linear interpolation of (z, f) at z0; z increasing.
double interp(const std::vector<double>& z, const std::vector<double>& f, double z0) {
  std::size_t k = 1;
  while (k + 1 < z.size() && z[k] < z0) ++k;
  const double a = (z0 - z[k - 1]) / (z[k] - z[k - 1]);
  return (1 - a) * f[k - 1] + a * f[k];
}

}  // namespace

int ghia_column(double Re) {
  for (int k = 0; k < 3; ++k)
    if (std::abs(Re - kGhiaReynolds[k]) <= 1e-9 * kGhiaReynolds[k]) return k;
  return -1;
}

void ghia_comparison(RunContext& ctx, const INSHierarchyIntegrator<2>& ins, double Re) {
  const Geometry<2>& g = ins.hierarchy().geometry(0);
  const double side = g.prob_hi[0] - g.prob_lo[0];
  // Centre lines: u on x = ½ and v on y = ½, as the mean of the two cell columns/rows beside them
  // (n even), with the wall values at the ends.
  std::vector<double> yu{0.0}, uc{0.0}, xv{0.0}, vc{0.0};
  // Sampled on the finest level there (PointSampler: linear between the two cells beside the
  // line, their mean) at the cell centres of the finest spacing.
  const Hierarchy<2>& h = ins.hierarchy();
  const int nf = h.geometry(h.max_levels() - 1).domain.size(0);
  std::vector<PointSampler<2>::Point> pts;
  for (int k = 0; k < nf; ++k) {
    const double s = (k + 0.5) / nf;
    pts.push_back({g.prob_lo[0] + 0.5 * side, g.prob_lo[1] + s * side});
    pts.push_back({g.prob_lo[0] + s * side, g.prob_lo[1] + 0.5 * side});
  }
  std::vector<const Level<2>*> levels;
  std::vector<const LevelData<2>*> data;
  for (int l = 0; l < h.num_levels(); ++l) {
    levels.push_back(&h.level(l));
    data.push_back(&ins.fields()(ins.velocity_field(), l));
  }
  const std::vector<double> val = PointSampler<2>(levels, pts).sample(data, 0, 2);
  for (int k = 0; k < nf; ++k) {
    yu.push_back((k + 0.5) / nf), uc.push_back(val[(2 * k) * 2 + 0]);
    xv.push_back((k + 0.5) / nf), vc.push_back(val[(2 * k + 1) * 2 + 1]);
  }
  yu.push_back(1.0), uc.push_back(1.0);
  xv.push_back(1.0), vc.push_back(0.0);
  if (ctx.is_root()) {
    std::ofstream pu(ctx.out_dir() / "probe_u_vertical.csv"), pv(ctx.out_dir() / "probe_v_horizontal.csv");
    pu << "y,u\n";
    for (std::size_t k = 0; k < yu.size(); ++k) pu << fmt::format("{:.6f},{:.8e}\n", yu[k], uc[k]);
    pv << "x,v\n";
    for (std::size_t k = 0; k < xv.size(); ++k) pv << fmt::format("{:.6f},{:.8e}\n", xv[k], vc[k]);
  }
  const int col = ghia_column(Re);
  if (col >= 0) {
    const GhiaTable gu = read_ghia("ghia1982_u_vertical_centerline.csv"),
                    gv = read_ghia("ghia1982_v_horizontal_centerline.csv");
    // Largest and RMS deviation over the stations inside the cavity (the wall values are imposed).
    // Re 400, x = 0.9063 of Table II is left out: it breaks the monotone profile and reads as a
    // misprint (regression_data/ghia1982_v_horizontal_centerline.csv explains).
    auto deviation = [&](const GhiaTable& ref, const std::vector<double>& z, const std::vector<double>& f,
                         bool is_v) {
      double dmax = 0, sum2 = 0;
      int n = 0;
      for (std::size_t k = 0; k < ref.s.size(); ++k) {
        if (ref.s[k] <= 0.0 || ref.s[k] >= 1.0) continue;
        if (is_v && col == 1 && std::abs(ref.s[k] - 0.9063) < 1e-6) continue;
        const double d = std::abs(interp(z, f, ref.s[k]) - ref.col[col][k]);
        dmax = std::max(dmax, d);
        sum2 += d * d;
        ++n;
      }
      return std::array<double, 2>{dmax, std::sqrt(sum2 / n)};
    };
    const auto du = deviation(gu, yu, uc, false), dv = deviation(gv, xv, vc, true);
    ctx.summary().set_instrument("ghia_max_dev_u", du[0]);
    ctx.summary().set_instrument("ghia_max_dev_v", dv[0]);
    ctx.summary().set_instrument("ghia_rms_dev_u", du[1]);
    ctx.summary().set_instrument("ghia_rms_dev_v", dv[1]);
    ctx.log()("lid_cavity Re {}: deviation from Ghia u max {:.4f} rms {:.4f}, v max {:.4f} rms {:.4f}", Re,
              du[0], du[1], dv[0], dv[1]);
  }
}

}  // namespace valveflow::driver
