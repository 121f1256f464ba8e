// Time per cell per step of each stage of INSHierarchyIntegrator on a 2-level periodic Taylor–Green
// case (the unit square/cube, level 0 n^D in boxes of 32, ratio 2 over the middle half per axis, Δt =
// 0.25 h_fine), and solver iterations per solve. The first step (solver set-up, initial pressure) is
// not timed; the table has the mean over the next 10 steps, times of the slowest rank.
//
//   bench_ins_hierarchy                     2D n = 64, 128 and 3D n = 16, 32, centred advection
//   bench_ins_hierarchy DIM N [SCHEME [MU [amg]]]  one case; SCHEME centered | ppm | xsppm7, viscosity
//                                           MU (default 0.01); `amg`: BoomerAMG instead of the composite
//                                           multigrid
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>

#include "amr/Hierarchy.h"
#include "fluid/Hypre.h"
#include "fluid/INSHierarchyIntegrator.h"

using namespace valveflow;
using namespace valveflow::amr;
using namespace valveflow::fluid;

namespace {

template <int D>
void run(int n, AdvectionScheme scheme, const char* scheme_name, const Comm& comm, double mu = 0.01,
         bool multigrid = true) {
  HierarchyParams<D> p;
  p.max_levels = 2;
  p.ratios = {2};
  std::array<double, D> lo{}, hi;
  hi.fill(1.0);
  std::array<bool, D> per;
  per.fill(true);
  const Box<D> dom(IntVect<D>::zero(), IntVect<D>::constant(n - 1));
  Hierarchy<D> h(Geometry<D>(dom, lo, hi, per), p, comm);
  h.set_level(0, tile(dom, 32));
  h.set_level(1, tile(Box<D>(IntVect<D>::constant(n / 2), IntVect<D>::constant(3 * n / 2 - 1)), 32));
  INSOptions o;
  o.scheme = scheme;
  o.composite_multigrid = multigrid;
  INSHierarchyIntegrator<D> ins(h, FluidProperties{1.0, mu}, o);
  // Taylor–Green: 2D (−cos x sin y, sin x cos y); 3D (sin x cos y cos z, −cos x sin y cos z, 0), 2π x.
  ins.initialize([](const std::array<double, D>& x, int c) {
    const double k = 2 * M_PI;
    if (D == 2)
      return c == 0 ? -std::cos(k * x[0]) * std::sin(k * x[1]) : std::sin(k * x[0]) * std::cos(k * x[1]);
    const double z = std::cos(k * x[D - 1]);
    return c == 0   ? std::sin(k * x[0]) * std::cos(k * x[1]) * z
           : c == 1 ? -std::cos(k * x[0]) * std::sin(k * x[1]) * z
                    : 0.0;
  });
  const double dt = 0.25 / (2 * n);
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
  const double cells = static_cast<double>(h.level(0).num_cells() + h.level(1).num_cells());
  const double k = 1e6 / (cells * steps);
  auto us = [&](double s) { return comm.max(s) * k; };
  const double total = us(sum.advection_s + sum.mac_s + sum.helmholtz_s + sum.projection_s + sum.pressure_s);
  const double adv = us(sum.advection_s), mac = us(sum.mac_s), helm = us(sum.helmholtz_s),
               proj = us(sum.projection_s), pres = us(sum.pressure_s), ghost = us(sum.ghost_s);
  if (comm.rank() == 0)
    std::printf(
        "| %dD %d^%d + %d^%d, μ %g%s | %.0f | %s | %d | %.2f | %.2f | %.2f | %.2f | %.2f | %.2f | %.2f | "
        "%.1f "
        "/ "
        "%.1f / %.1f / %.1f |\n",
        D, n, D, n, D, mu, multigrid ? "" : ", BoomerAMG", cells, scheme_name, comm.size(), total, adv, mac,
        helm, proj, pres, ghost, double(sum.mac_iterations) / steps,
        double(sum.helmholtz_iterations) / (2.0 * D * steps), double(sum.projection_iterations) / steps,
        double(sum.pressure_iterations) / steps);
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
    if (dim == 2)
      run<2>(n, scheme_of(s), s.c_str(), comm, mu, multigrid);
    else
      run<3>(n, scheme_of(s), s.c_str(), comm, mu, multigrid);
    return 0;
  }
  for (int n : {64, 128}) run<2>(n, AdvectionScheme::centered, "centered", comm);
  for (int n : {16, 32}) run<3>(n, AdvectionScheme::centered, "centered", comm);
  return 0;
}
