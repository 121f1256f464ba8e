#include "drivers/Ghia.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "amr/Error.h"
#include "amr/PointSampler.h"
#include "drivers/FluidScene.h"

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
  if (!in) throw Error("ghia: cannot read the reference data " + path);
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

template <int D>
CentreLines centre_lines(RunContext& ctx, const INSHierarchyIntegrator<D>& ins, double t) {
  const Geometry<D>& g = ins.hierarchy().geometry(0);
  std::array<double, D> mid{};
  for (int d = 0; d < D; ++d) mid[d] = g.prob_lo[d] + 0.5 * (g.prob_hi[d] - g.prob_lo[d]);
  const double side_y = g.prob_hi[1] - g.prob_lo[1], side_x = g.prob_hi[0] - g.prob_lo[0];
  const Hierarchy<D>& h = ins.hierarchy();
  const IntVect<D> nf = h.geometry(h.max_levels() - 1).domain.sizes();
  std::vector<typename PointSampler<D>::Point> pts;
  for (int k = 0; k < nf[1]; ++k) {
    std::array<double, D> p = mid;
    p[1] = g.prob_lo[1] + (k + 0.5) / nf[1] * side_y;
    pts.push_back(p);
  }
  for (int k = 0; k < nf[0]; ++k) {
    std::array<double, D> p = mid;
    p[0] = g.prob_lo[0] + (k + 0.5) / nf[0] * side_x;
    pts.push_back(p);
  }
  std::vector<const Level<D>*> levels;
  std::vector<const LevelData<D>*> data;
  for (int l = 0; l < h.num_levels(); ++l) {
    levels.push_back(&h.level(l));
    data.push_back(&ins.fields()(ins.velocity_field(), l));
  }
  const std::vector<double> val = PointSampler<D>(levels, pts).sample(data, 0, 2);
  const auto wall = [&](int axis, int side, int c) {
    std::array<double, D> x = mid;
    x[axis] = side ? g.prob_hi[axis] : g.prob_lo[axis];
    return ins.boundary().velocity(axis, side, x, c, t);
  };
  CentreLines cl;
  cl.yu.push_back(0.0), cl.uc.push_back(wall(1, 0, 0));
  for (int k = 0; k < nf[1]; ++k) cl.yu.push_back((k + 0.5) / nf[1]), cl.uc.push_back(val[2 * k]);
  cl.yu.push_back(1.0), cl.uc.push_back(wall(1, 1, 0));
  cl.xv.push_back(0.0), cl.vc.push_back(wall(0, 0, 1));
  for (int k = 0; k < nf[0]; ++k)
    cl.xv.push_back((k + 0.5) / nf[0]), cl.vc.push_back(val[2 * (nf[1] + k) + 1]);
  cl.xv.push_back(1.0), cl.vc.push_back(wall(0, 1, 1));
  if (ctx.is_root()) {
    std::ofstream pu(ctx.out_dir() / "probe_u_vertical.csv"), pv(ctx.out_dir() / "probe_v_horizontal.csv");
    pu << "y,u\n";
    for (std::size_t k = 0; k < cl.yu.size(); ++k) pu << fmt::format("{:.6f},{:.8e}\n", cl.yu[k], cl.uc[k]);
    pv << "x,v\n";
    for (std::size_t k = 0; k < cl.xv.size(); ++k) pv << fmt::format("{:.6f},{:.8e}\n", cl.xv[k], cl.vc[k]);
  }
  return cl;
}

double z_mirror_asymmetry(const INSHierarchyIntegrator<3>& ins) {
  const Level<3>& level0 = ins.hierarchy().level(0);
  const LevelData<3>& u0 = ins.fields()(ins.velocity_field(), 0);
  const std::vector<double> u = gather_cells<3>(u0, 0, level0), v = gather_cells<3>(u0, 1, level0),
                            w = gather_cells<3>(u0, 2, level0);
  const IntVect<3> n = level0.geom.domain.sizes();
  const auto idx = [&](int i, int j, int k) { return static_cast<std::size_t>((k * n[1] + j) * n[0] + i); };
  double asym = 0, umax = 0;
  for (int k = 0; k < n[2]; ++k)
    for (int j = 0; j < n[1]; ++j)
      for (int i = 0; i < n[0]; ++i) {
        const std::size_t a = idx(i, j, k), b = idx(i, j, n[2] - 1 - k);
        asym = std::max({asym, std::abs(u[a] - u[b]), std::abs(v[a] - v[b]), std::abs(w[a] + w[b])});
        umax = std::max(umax, std::abs(u[a]));
      }
  return asym / std::max(umax, 1e-300);
}

void ghia_comparison(RunContext& ctx, const INSHierarchyIntegrator<2>& ins, double Re, double t) {
  const CentreLines cl = centre_lines<2>(ctx, ins, t);
  const std::vector<double>&yu = cl.yu, &uc = cl.uc, &xv = cl.xv, &vc = cl.vc;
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
    ctx.log()("ghia, Re {}: deviation from Ghia u max {:.4f} rms {:.4f}, v max {:.4f} rms {:.4f}", Re, du[0],
              du[1], dv[0], dv[1]);
  }
}

template CentreLines centre_lines<2>(RunContext&, const INSHierarchyIntegrator<2>&, double);
template CentreLines centre_lines<3>(RunContext&, const INSHierarchyIntegrator<3>&, double);

}  // namespace valveflow::driver
