// Time per cell per step of each stage of INSHierarchyIntegrator on a periodic Taylor–Green case (the
// unit square/cube, level 0 n^D in boxes of 32, finer levels each over the middle half per axis of
// the one below, Δt = 0.25 h_fine), and solver iterations per solve. The first step (solver set-up,
// initial pressure) is not timed; the table has the mean over the next 10 steps, times of the slowest
// rank.
//
//   bench_ins_hierarchy        2D n = 64, 128 and 3D n = 16, 32, 2 levels of ratio 2, centred advection
//   bench_ins_hierarchy DIM N [SCHEME [MU [amg|fac [tg|vortex [LEVELS [RATIO [BOX]]]]]]]
//       one case: SCHEME centered | ppm | xsppm7, viscosity MU (default 0.01), `amg`: BoomerAMG instead
//       of the composite multigrid, `vortex`: a Gaussian vortex added to the flow, LEVELS levels
//       (default 2) of ratio RATIO (default 2), boxes of at most BOX cells per side (default 32);
//       alternating with the same problem on the uniform grid of the finest spacing, twice, after a
//       pair that is not printed.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>

#include "amr/Cluster.h"
#include "amr/Hierarchy.h"
#include "fluid/Hypre.h"
#include "fluid/INSHierarchyIntegrator.h"

using namespace valveflow;
using namespace valveflow::amr;
using namespace valveflow::fluid;

namespace {

template <class... A>
std::string fmt_case(const char* f, A... a) {
  char buf[96];
  std::snprintf(buf, sizeof buf, f, a...);
  return buf;
}

// The case: level 0 of n^D cells; `levels` levels of ratio `ratio`, each finer one over the middle
// half per axis of the one below (an eighth of the volume in 3D, a quarter of the area in 2D per
// level); or (uniform) the same problem on one level of the finest spacing, boxes of 32 either way.
struct Case {
  int n = 64, levels = 2, ratio = 2, box = 32;
  bool uniform = false, vortex = false;
};

template <int D>
void run(const Case& cs, AdvectionScheme scheme, const char* scheme_name, const Comm& comm, double mu = 0.01,
         bool multigrid = true, bool print = true) {
  const int n = cs.n;
  const bool uniform = cs.uniform, vortex = cs.vortex;
  int fine = n;  // cells per axis at the finest spacing
  for (int l = 1; l < cs.levels; ++l) fine *= cs.ratio;
  HierarchyParams<D> p;
  p.max_levels = uniform ? 1 : cs.levels;
  p.ratios.assign(std::max(1, cs.levels - 1), cs.ratio);
  std::array<double, D> lo{}, hi;
  hi.fill(1.0);
  std::array<bool, D> per;
  per.fill(true);
  const Box<D> dom(IntVect<D>::zero(), IntVect<D>::constant((uniform ? fine : n) - 1));
  Hierarchy<D> h(Geometry<D>(dom, lo, hi, per), p, comm);
  // Each level in boxes of at most cs.box, halved further until every rank has one (as the hierarchy's
  // own levels are, HierarchyParams::split_for_ranks).
  h.set_level(0, split_to_count(tile(dom, cs.box), comm.size(), p.blocking_factor));
  if (!uniform) {
    Box<D> b = dom;
    for (int l = 1; l < cs.levels; ++l) {
      // the middle half per axis of level l−1's box, refined
      IntVect<D> lo4, hi4;
      for (int d = 0; d < D; ++d) {
        const int len = b.hi[d] - b.lo[d] + 1;
        lo4[d] = b.lo[d] + len / 4;
        hi4[d] = b.lo[d] + 3 * len / 4 - 1;
      }
      b = Box<D>(lo4, hi4).refine(cs.ratio);
      h.set_level(l, split_to_count(tile(b, cs.box), comm.size(), p.blocking_factor));
    }
  }
  INSOptions o;
  o.scheme = scheme;
  o.composite_multigrid = multigrid;
  INSHierarchyIntegrator<D> ins(h, FluidProperties{1.0, mu}, o);
  // Taylor–Green: 2D (−cos x sin y, sin x cos y); 3D (sin x cos y cos z, −cos x sin y cos z, 0), 2π x.
  // It is one eigenvector of the periodic Laplacian, so on a uniform grid the Helmholtz residual of a
  // step is nearly that eigenvector too and CG takes it out in one iteration: the uniform grid's solves
  // look cheaper than they are for any other flow. `vortex` adds a Gaussian vortex (stream function
  // 0.03 Σ_images exp(−|x − c|²/2σ²), σ = 0.06, c = (0.35, 0.6), in 3D a column along z), which has
  // every wavenumber.
  ins.initialize([vortex](const std::array<double, D>& x, int c) {
    const double k = 2 * M_PI;
    double u = 0;
    if (D == 2)
      u = c == 0 ? -std::cos(k * x[0]) * std::sin(k * x[1]) : std::sin(k * x[0]) * std::cos(k * x[1]);
    else {
      const double z = std::cos(k * x[D - 1]);
      u = c == 0   ? std::sin(k * x[0]) * std::cos(k * x[1]) * z
          : c == 1 ? -std::cos(k * x[0]) * std::sin(k * x[1]) * z
                   : 0.0;
    }
    if (!vortex || c >= 2) return u;
    const double s2 = 0.06 * 0.06;
    for (int ix = -1; ix <= 1; ++ix)
      for (int iy = -1; iy <= 1; ++iy) {
        const double dx = x[0] - 0.35 - ix, dy = x[1] - 0.6 - iy;
        const double psi = 0.03 * std::exp(-(dx * dx + dy * dy) / (2 * s2));
        u += c == 0 ? -dy / s2 * psi : dx / s2 * psi;  // (∂ψ/∂y, −∂ψ/∂x)
      }
    return u;
  });
  const double dt = 0.25 / fine;
  ins.step(0, dt);  // set-up and initial pressure iterations, not timed
  const int steps = 10;
  HierarchyStepStats sum;
  for (int s = 1; s <= steps; ++s) {
    ins.step(s * dt, dt);
    const auto& st = ins.stats();
    sum.advection_s += st.advection_s;
    sum.mac_s += st.mac_s;
    sum.helmholtz_s += st.helmholtz_s;
    sum.projection_s += st.projection_s;
    sum.pressure_s += st.pressure_s;
    sum.ghost_s += st.ghost_s;
    sum.mac_iterations += st.mac_iterations;
    sum.helmholtz_iterations += st.helmholtz_iterations;
    sum.projection_iterations += st.projection_iterations;
    sum.pressure_iterations += st.pressure_iterations;
  }
  double cells = 0;
  for (int l = 0; l < h.num_levels(); ++l) cells += static_cast<double>(h.level(l).num_cells());
  const double k = 1e6 / (cells * steps);
  auto us = [&](double s) { return comm.max(s) * k; };
  const double total = us(sum.advection_s + sum.mac_s + sum.helmholtz_s + sum.projection_s + sum.pressure_s);
  const double adv = us(sum.advection_s), mac = us(sum.mac_s), helm = us(sum.helmholtz_s),
               proj = us(sum.projection_s), pres = us(sum.pressure_s), ghost = us(sum.ghost_s);
  if (comm.rank() == 0 && print)
    std::printf(
        "| %s, μ %g%s | %.0f | %s | %d | %.2f | %.2f | %.2f | %.2f | %.2f | %.2f | %.2f | "
        "%.1f "
        "/ "
        "%.1f / %.1f / %.1f |\n",
        uniform ? fmt_case("%dD %d^%d uniform", D, fine, D).c_str()
                : fmt_case("%dD %d^%d, %d levels of ratio %d", D, n, D, cs.levels, cs.ratio).c_str(),
        mu, (std::string(multigrid || uniform ? "" : ", BoomerAMG") + (vortex ? ", + vortex" : "")).c_str(),
        cells, scheme_name, comm.size(), total, adv, mac, helm, proj, pres, ghost,
        double(sum.mac_iterations) / steps, double(sum.helmholtz_iterations) / (2.0 * D * steps),
        double(sum.projection_iterations) / steps, double(sum.pressure_iterations) / steps);
  std::fflush(stdout);
}

AdvectionScheme scheme_of(const std::string& s) {
  if (s == "centered") return AdvectionScheme::centered;
  if (s == "ppm") return AdvectionScheme::godunov_ppm;
  if (s == "xsppm7") return AdvectionScheme::godunov_xsppm7;
  std::fprintf(stderr, "bench_ins_hierarchy: scheme must be centered, ppm or xsppm7, got %s\n", s.c_str());
  std::exit(2);
}

}  // namespace

int main(int argc, char** argv) {
  MpiSession mpi(&argc, &argv);
  HypreSession hypre;
  const Comm comm;
  if (comm.rank() == 0)
    std::printf(
        "| case | cells | scheme | ranks | total µs/cell | advection | MAC proj. | Helmholtz | projection | "
        "pressure | ghost fill (in stages) | its per solve MAC / Helmholtz / proj. / pres. |\n"
        "|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  if (argc >= 3) {
    const int dim = std::atoi(argv[1]), n = std::atoi(argv[2]);
    const std::string s = argc >= 4 ? argv[3] : "centered";
    const double mu = argc >= 5 ? std::atof(argv[4]) : 0.01;
    const bool multigrid = !(argc >= 6 && std::string(argv[5]) == "amg");
    Case k;
    k.n = n;
    k.vortex = argc >= 7 && std::string(argv[6]) == "vortex";
    k.levels = argc >= 8 ? std::atoi(argv[7]) : 2;
    k.ratio = argc >= 9 ? std::atoi(argv[8]) : 2;
    k.box = argc >= 10 ? std::atoi(argv[9]) : 32;
    // Alternating runs of the hierarchy and of the uniform grid of its finest spacing (the same
    // problem, boxes and Δt), twice: the ratio of their µs per cell is the hierarchy's overhead. A
    // first pair, not printed, warms the process: the first run of a process took 1.2–1.4× its
    // repetition (2D, 3 levels: 1.21 then 0.86 µs per cell), its memory fresh from the kernel.
    for (int rep = -1; rep < 2; ++rep)
      for (bool uniform : {false, true}) {
        k.uniform = uniform;
        if (dim == 2)
          run<2>(k, scheme_of(s), s.c_str(), comm, mu, multigrid, rep >= 0);
        else
          run<3>(k, scheme_of(s), s.c_str(), comm, mu, multigrid, rep >= 0);
      }
    return 0;
  }
  for (int n : {64, 128}) run<2>(Case{n}, AdvectionScheme::centered, "centered", comm);
  for (int n : {16, 32}) run<3>(Case{n}, AdvectionScheme::centered, "centered", comm);
  return 0;
}
