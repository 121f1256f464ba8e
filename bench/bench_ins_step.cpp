// Time per cell per step of the Navier–Stokes step on one level (INSHierarchyIntegrator on a
// hierarchy of one level), on the periodic Taylor–Green vortex of
// the taylor_green scenes (side 2π, unit amplitude, ν = 0.01, Δt = 0.5 h): the whole step and its
// stages, and the solver iterations of each solve. Prints Markdown tables.
//
//   bench_ins_step                  every case: 2D 128², 256²; 3D 32³, 64³; xsPPM7, PPM, centred, none
//   bench_ins_step D n [scheme] [steps]   one size (scheme: xsppm7, ppm, centered, none; default
//                                   all)
//
// The first step finds the initial pressure and sets up the solvers; it is not timed. Each of the
// following `steps` steps (default 5) is timed alone and the table shows the median step (by wall
// time, the slowest rank's) with its stage times. Boxes of 64² in 2D and 32³ in 3D (the scenes'
// amr.max_box_size), dealt to ranks in contiguous blocks.
#include <time.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "amr/BoxList.h"
#include "amr/Comm.h"
#include "fluid/Hypre.h"
#include "fluid/INSHierarchyIntegrator.h"

using namespace valveflow;
using namespace valveflow::amr;
using namespace valveflow::fluid;

namespace {

struct Scheme {
  const char* name;
  AdvectionScheme scheme;
};
const Scheme kSchemes[] = {{"xsppm7", AdvectionScheme::godunov_xsppm7},
                           {"ppm", AdvectionScheme::godunov_ppm},
                           {"centered", AdvectionScheme::centered},
                           {"none", AdvectionScheme::none}};  // Stokes flow: no advection work

struct Row {
  double wall = 0;
  double cpu = 0;  // CPU time of the process: on a shared machine, less disturbed by other jobs
  StepStats st;
};

double cpu_seconds() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

template <int D>
Level<D> tg_level(int n, const Comm& comm) {
  Level<D> L;
  std::array<double, D> lo{}, hi;
  hi.fill(2 * M_PI);
  std::array<bool, D> per;
  per.fill(true);
  L.geom = Geometry<D>(Box<D>(IntVect<D>::zero(), IntVect<D>::constant(n - 1)), lo, hi, per);
  L.layout = Layout<D>(tile(L.geom.domain, D == 2 ? 64 : 32));
  L.comm = comm;
  const int nb = L.layout.size();
  L.owners.resize(nb);
  for (int b = 0; b < nb; ++b) L.owners[b] = static_cast<int>(static_cast<long>(b) * comm.size() / nb);
  return L;
}

template <int D>
double tg_velocity(const std::array<double, D>& x, int c) {
  if constexpr (D == 2) {
    return c == 0 ? -std::cos(x[0]) * std::sin(x[1]) : std::sin(x[0]) * std::cos(x[1]);
  } else {
    if (c == 0) return std::sin(x[0]) * std::cos(x[1]) * std::cos(x[2]);
    if (c == 1) return -std::cos(x[0]) * std::sin(x[1]) * std::cos(x[2]);
    return 0.0;
  }
}

StepStats level_stats(const HierarchyStepStats& s) {
  StepStats r;
  r.mac_iterations = s.mac_iterations;
  r.helmholtz_iterations = s.helmholtz_iterations;
  r.projection_iterations = s.projection_iterations;
  r.pressure_iterations = s.pressure_iterations;
  r.advection_s = s.advection_s;
  r.mac_s = s.mac_s;
  r.helmholtz_s = s.helmholtz_s;
  r.projection_s = s.projection_s;
  r.pressure_s = s.pressure_s;
  r.ghost_s = s.ghost_s;
  return r;
}

template <class Ins>
Row time_steps(Ins& ins, double dt, int steps, const Comm& comm) {
  ins.step(0, dt);  // initial pressure and solver set-up
  std::vector<Row> rows;
  for (int s = 1; s <= steps; ++s) {
    comm.barrier();
    const auto t0 = std::chrono::steady_clock::now();
    const double c0 = cpu_seconds();
    ins.step(s * dt, dt);
    const double c = cpu_seconds() - c0;
    const double w = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    rows.push_back({comm.max(w), comm.max(c), level_stats(ins.stats())});
  }
  std::sort(rows.begin(), rows.end(), [](const Row& a, const Row& b) { return a.wall < b.wall; });
  return rows[rows.size() / 2];
}

template <int D>
Row run(int n, AdvectionScheme scheme, int steps, const Comm& comm) {
  const Level<D> level = tg_level<D>(n, comm);
  INSOptions o;
  o.scheme = scheme;
  const double dt = 0.5 * level.geom.dx(0);
  HierarchyParams<D> p;
  Hierarchy<D> h(level.geom, p, comm);
  h.set_level(0, level.layout.boxes());
  INSHierarchyIntegrator<D> ins(h, FluidProperties{1.0, 0.01}, o);
  ins.initialize(tg_velocity<D>);
  return time_steps(ins, dt, steps, comm);
}

void header() {
  std::printf(
      "| case | cells | scheme | total µs/cell | CPU µs/cell | advection | MAC proj. | "
      "Helmholtz | "
      "projection | pressure | "
      "other | ghost fill (in stages) | its MAC / Helmholtz / proj. / pres. |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
}

template <int D>
void print(int n, const char* scheme, const Row& r, const Comm& comm) {
  const double cells = std::pow(static_cast<double>(n), D);
  const double k = 1e6 / cells;
  const StepStats& s = r.st;
  const double staged = s.advection_s + s.mac_s + s.helmholtz_s + s.projection_s + s.pressure_s;
  if (comm.rank() != 0) return;
  std::printf(
      "| %dD %d^%d | %.0f | %s | %.2f | %.2f | %.2f | %.2f | %.2f | %.2f | %.2f | %.2f | %.2f | %d / %d "
      "/ %d "
      "/ %d |\n",
      D, n, D, cells, scheme, r.wall * k, r.cpu * k, s.advection_s * k, s.mac_s * k, s.helmholtz_s * k,
      s.projection_s * k, s.pressure_s * k, (r.wall - staged) * k, s.ghost_s * k, s.mac_iterations,
      s.helmholtz_iterations, s.projection_iterations, s.pressure_iterations);
  std::fflush(stdout);
}

template <int D>
void run_and_print(int n, const char* only, int steps, const Comm& comm) {
  for (const Scheme& sc : kSchemes) {
    if (only && std::strcmp(only, sc.name) != 0) continue;
    print<D>(n, sc.name, run<D>(n, sc.scheme, steps, comm), comm);
  }
}

}  // namespace

int main(int argc, char** argv) {
  MpiSession mpi(&argc, &argv);
  HypreSession hypre;
  const Comm comm;
  if (comm.rank() == 0)
    std::printf("%d rank(s); median of the timed steps, µs per cell per step\n\n", comm.size());
  if (comm.rank() == 0) header();
  if (argc >= 3) {
    const int dim = std::atoi(argv[1]), n = std::atoi(argv[2]);
    const char* only = argc >= 4 && std::strcmp(argv[3], "all") != 0 ? argv[3] : nullptr;
    const int steps = argc >= 5 ? std::atoi(argv[4]) : 5;
    if (dim == 2)
      run_and_print<2>(n, only, steps, comm);
    else
      run_and_print<3>(n, only, steps, comm);
    return 0;
  }
  for (int n : {128, 256}) run_and_print<2>(n, nullptr, 5, comm);
  for (int n : {32, 64}) run_and_print<3>(n, nullptr, 5, comm);
  return 0;
}
