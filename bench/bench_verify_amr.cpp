// Accuracy tables of the amr/ interpolation operators for docs/verification.md: quadratic
// coarse–fine (CF) ghost interpolation (docs/numerics.md §8.1), interpolate_from_coarse and average_down.
// Prints CSV tables; with a directory argument also writes them there as
//   amr_cf_exactness.csv    max CF ghost error on quadratics (round-off expected), ratios 2 and 4, 2D/3D
//   amr_cf_convergence.csv  max error against h on smooth fields, with the fitted order of each case
//   amr_identities.csv      coarsening identities (average_down after interpolation, conservation)
// The hierarchies (tests/amr/two_levels.h) and fields (tests/amr/test_fields.h) are those of
// tests/amr/test_coarse_fine_interp.cpp and test_transfer.cpp, refined by 1, 2 and 4, so that the
// tables report what the tests assert.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <sstream>
#include <string>

#include "amr/CoarseFineInterp.h"
#include "amr/Transfer.h"
#include "tests/amr/test_fields.h"
#include "tests/amr/two_levels.h"

using namespace valveflow;
using namespace valveflow::amr;
using namespace valveflow::amr::testing;

namespace {

// Numbers in the tables: errors with 4 significant digits, orders with 2 decimals.
std::string sci(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.3e", v);
  return b;
}
std::string fixed2(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.2f", v);
  return b;
}

struct CfResult {
  double max_err = 0;
  std::int64_t cells = 0, degraded = 0;
};

// Max error of the CF ghost cells of `h` for two components of f. A ghost cell is a CF cell when
// fill() wrote it: every ghost starts as NaN, and only CF cells are written.
template <int D>
CfResult cf_error(const TwoLevels<D>& h, int ghost, const TestField<D>& f) {
  const int nc = 2;
  Comm comm;
  LevelData<D> cd(h.coarse.layout, h.coarse.owners, nc, 0, comm),
      fd(h.fine.layout, h.fine.owners, nc, ghost, comm);
  cd.set(h.coarse.geom, f);
  fd.fill(std::numeric_limits<double>::quiet_NaN());
  fd.set(h.fine.geom, f);
  const CoarseFineInterp<D> interp(h.coarse, h.fine, ghost);
  interp.fill(cd, fd, 0, nc);
  CfResult r;
  r.cells = interp.num_cf_cells();
  r.degraded = interp.num_degraded();
  for (int li = 0; li < fd.num_local(); ++li) {
    const CellData<D>& p = fd.patch(li);
    for (int c = 0; c < nc; ++c)
      for_each_cell(p.ghost_box(), [&](const IntVect<D>& i) {
        if (!std::isnan(p(i, c)))
          r.max_err = std::max(r.max_err, std::abs(p(i, c) - f(h.fine.geom.center(i), c)));
      });
  }
  return r;
}

// Max error of interpolate_from_coarse on the fine valid cells (coarse data: point values).
template <int D>
double refine_error(const TwoLevels<D>& h, RefineLimiter lim, const TestField<D>& f) {
  Comm comm;
  LevelData<D> c(h.coarse.layout, h.coarse.owners, 2, 0, comm), fd(h.fine.layout, h.fine.owners, 2, 0, comm);
  c.set(h.coarse.geom, f);
  interpolate_from_coarse(c, h.coarse, fd, h.fine, 0, 2, lim);
  double err = 0;
  for (int li = 0; li < fd.num_local(); ++li)
    for (int k = 0; k < 2; ++k)
      for_each_cell(fd.patch(li).box(), [&](const IntVect<D>& i) {
        err = std::max(err, std::abs(fd.patch(li)(i, k) - f(h.fine.geom.center(i), k)));
      });
  return err;
}

const char* limiter_name(RefineLimiter lim) {
  return lim == RefineLimiter::none ? "none" : lim == RefineLimiter::minmod ? "minmod" : "mc";
}

template <int D>
std::string periodic_name(const std::array<bool, D>& p) {
  std::string s;
  for (int d = 0; d < D; ++d)
    if (p[d]) s += "xyz"[d];
  return s.empty() ? "none" : s;
}

// A table: the header line, then rows; printed and optionally saved.
struct Table {
  std::string name;
  std::ostringstream rows;
  void save(const std::string& dir) const {
    std::printf("# %s\n%s\n", name.c_str(), rows.str().c_str());
    if (dir.empty()) return;
    std::ofstream(std::filesystem::path(dir) / name) << rows.str();
  }
};

template <int D>
void cf_exactness(Table& t, const char* config, const BoxList<D>& boxes, const std::array<bool, D>& periodic,
                  int R, int ghost) {
  const CfResult r = cf_error<D>(make_two_levels<D>(16, R, boxes, periodic), ghost, quadratic<D>(periodic));
  t.rows << config << ',' << D << ',' << R << ',' << ghost << ',' << periodic_name<D>(periodic) << ','
         << r.cells << ',' << r.degraded << ',' << sci(r.max_err) << '\n';
}

// One convergence case: errors at scale 1, 2, 4 (h, h/2, h/4) and the fitted order.
template <int D>
void cf_convergence(Table& t, const char* config, int n, const BoxList<D>& boxes,
                    const std::array<bool, D>& periodic, int R, int ghost) {
  std::vector<double> hs, errs;
  for (int s : {1, 2, 4}) {
    errs.push_back(
        cf_error<D>(make_two_levels<D>(n, R, boxes, periodic, s, n / 2), ghost, smooth<D>).max_err);
    hs.push_back(1.0 / (n * s * R));
  }
  const double p = fitted_order(hs, errs);
  for (int k = 0; k < 3; ++k)
    t.rows << "cf_ghost," << config << ',' << D << ',' << R << ",-," << sci(hs[k]) << ',' << sci(errs[k])
           << ',' << fixed2(p) << '\n';
}

template <int D>
void refine_convergence(Table& t, const BoxList<D>& boxes, int R, RefineLimiter lim) {
  const std::array<bool, D> np{};
  std::vector<double> hs, errs;
  for (int s : {1, 2, 4}) {
    errs.push_back(refine_error<D>(make_two_levels<D>(16, R, boxes, np, s), lim, wavy<D>));
    hs.push_back(1.0 / (16 * s * R));
  }
  const double p = fitted_order(hs, errs);
  for (int k = 0; k < 3; ++k)
    t.rows << "interpolate_from_coarse,at_walls," << D << ',' << R << ',' << limiter_name(lim) << ','
           << sci(hs[k]) << ',' << sci(errs[k]) << ',' << fixed2(p) << '\n';
}

// Coarsening identities on the at_walls hierarchy: average_down(interpolate_from_coarse(u)) = u on
// covered cells, the integral over the covered region is kept, and a linear function averages to
// its value at the coarse centre.
template <int D>
void identities(Table& t, int R, RefineLimiter lim) {
  const std::array<bool, D> np{};
  const auto h = make_two_levels<D>(16, R, at_walls<D>(), np);
  Comm comm;
  LevelData<D> c(h.coarse.layout, h.coarse.owners, 1, 0, comm),
      back(h.coarse.layout, h.coarse.owners, 1, 0, comm);
  LevelData<D> f(h.fine.layout, h.fine.owners, 1, 0, comm);
  c.set(h.coarse.geom, wavy<D>);
  back.fill(0.0);
  interpolate_from_coarse(c, h.coarse, f, h.fine, 0, 1, lim);
  average_down(f, h.fine, back, h.coarse, 0, 1);
  const BoxList<D> covered = coarsen(h.fine.layout.boxes(), R);
  double undo = 0;
  for (int li = 0; li < c.num_local(); ++li)
    for_each_cell(c.patch(li).box(), [&](const IntVect<D>& i) {
      if (contains(covered, i)) undo = std::max(undo, std::abs(back.patch(li)(i) - c.patch(li)(i)));
    });
  // back is zero outside the covered cells, so its sum is the covered integral.
  const double fine_int = f.sum(0) * h.fine.geom.cell_volume();
  const double cons = std::abs(back.sum(0) * h.coarse.geom.cell_volume() - fine_int) / std::abs(fine_int);
  // Linear data on the fine level average to the linear function at the coarse centres.
  f.set(h.fine.geom, linear<D>);
  average_down(f, h.fine, back, h.coarse, 0, 1);
  double lin = 0;
  for (int li = 0; li < back.num_local(); ++li)
    for_each_cell(back.patch(li).box(), [&](const IntVect<D>& i) {
      if (contains(covered, i))
        lin = std::max(lin, std::abs(back.patch(li)(i) - linear<D>(h.coarse.geom.center(i), 0)));
    });
  t.rows << D << ',' << R << ',' << limiter_name(lim) << ',' << sci(undo) << ',' << sci(cons) << ','
         << sci(lin) << '\n';
}

}  // namespace

int main(int argc, char** argv) {
  MpiSession mpi(&argc, &argv);
  const std::string dir = argc > 1 ? argv[1] : "";
  if (!dir.empty()) std::filesystem::create_directories(dir);
  constexpr std::array<bool, 2> np2{false, false}, px2{true, false};
  constexpr std::array<bool, 3> np3{false, false, false}, pxz3{true, false, true};

  Table ex{"amr_cf_exactness.csv", {}};
  ex.rows << "config,dim,ratio,ghost,periodic,cf_cells,degraded,max_error\n";
  for (int R : {2, 4}) {
    cf_exactness<2>(ex, "l_shape", l_shape<2>(), np2, R, 3);
    cf_exactness<2>(ex, "at_walls", at_walls<2>(), np2, R, R == 4 ? 4 : 3);
    cf_exactness<2>(ex, "at_periodic_sides", at_periodic_sides<2>(), px2, R, 3);
    cf_exactness<3>(ex, "l_shape", l_shape<3>(), np3, R, 3);
    cf_exactness<3>(ex, "at_walls", at_walls<3>(), np3, R, 3);
    cf_exactness<3>(ex, "at_periodic_sides", at_periodic_sides<3>(), pxz3, R, 3);
  }
  ex.save(dir);

  Table cv{"amr_cf_convergence.csv", {}};
  cv.rows << "operator,config,dim,ratio,limiter,h,max_error,fitted_order\n";
  const BoxList<3> small_l{cbox<3>({3, 3, 3}, {5, 8, 6}), cbox<3>({6, 3, 3}, {8, 5, 6})};
  cf_convergence<2>(cv, "l_shape", 16, l_shape<2>(), np2, 2, 3);
  cf_convergence<2>(cv, "l_shape", 16, l_shape<2>(), np2, 4, 3);
  cf_convergence<2>(cv, "at_walls", 16, at_walls<2>(), np2, 4, 3);
  cf_convergence<2>(cv, "at_periodic_sides", 16, at_periodic_sides<2>(), px2, 2, 2);
  cf_convergence<3>(cv, "l_shape_12", 12, small_l, np3, 2, 3);
  cf_convergence<3>(cv, "l_shape_12", 12, small_l, np3, 4, 2);
  for (auto lim : {RefineLimiter::none, RefineLimiter::minmod, RefineLimiter::mc})
    for (int R : {2, 4}) refine_convergence<2>(cv, at_walls<2>(), R, lim);
  refine_convergence<3>(cv, at_walls<3>(), 2, RefineLimiter::none);
  cv.save(dir);

  Table id{"amr_identities.csv", {}};
  id.rows << "dim,ratio,limiter,avg_after_interp_max_diff,integral_rel_diff,linear_average_max_diff\n";
  for (int R : {2, 4})
    for (auto lim : {RefineLimiter::none, RefineLimiter::minmod, RefineLimiter::mc}) {
      identities<2>(id, R, lim);
      identities<3>(id, R, lim);
    }
  id.save(dir);
  return 0;
}
