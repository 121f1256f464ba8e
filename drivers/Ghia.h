// The diagnostics of the lid-driven cavity, for the fluid kind's flow.diagnostics: the centre-line
// profiles of a walled box ("centre_lines"), their comparison with Ghia, Ghia & Shin (1982), J. Comput.
// Phys. 48, 387–411 (their Tables I and II in regression_data/ghia1982_*.csv) for a square cavity whose
// lid y = hi moves at +x ("ghia"), and the mirror symmetry of the cube's flow about z = ½ ("z_mirror").
#pragma once

#include "drivers/Run.h"
#include "fluid/INSHierarchyIntegrator.h"

namespace valveflow::driver {

// The Reynolds numbers Ghia et al. tabulate.
inline constexpr double kGhiaReynolds[3] = {100, 400, 1000};
// The column of Re in their tables (within 1e-9), −1 when they do not have it.
int ghia_column(double Re);

// The centre lines of the box at time t: u along y through its middle (x = ½, and z = ½ in 3D, in units
// of the sides) and v along x (y = ½, z = ½). Sampled on the finest level there (PointSampler: the mean
// of the cell columns or rows beside the line) at the cell centres of the finest spacing, with the
// boundary velocity at the two ends; stations in units of the side (0 to 1). Written to
// DIR/probe_u_vertical.csv (y,u) and DIR/probe_v_horizontal.csv (x,v). Collective.
struct CentreLines {
  std::vector<double> yu, uc, xv, vc;
};
template <int D>
CentreLines centre_lines(RunContext& ctx, const fluid::INSHierarchyIntegrator<D>& ins, double t);

// centre_lines, and, when Re is tabulated, the instruments ghia_max_dev_u, ghia_max_dev_v,
// ghia_rms_dev_u, ghia_rms_dev_v: the largest and RMS deviation over the stations inside the cavity.
// For a square domain. Collective.
void ghia_comparison(RunContext& ctx, const fluid::INSHierarchyIntegrator<2>& ins, double Re, double t);

// max |q(x, y, z) − M q(x, y, 1 − z)| over the level-0 cells, relative to max |u|, with M the mirror about
// the mid-plane z = ½ (u, v even, w odd): 0 for a flow mirror-symmetric about it, as the lid-driven
// cube's is. On a hierarchy the covered cells hold the fine averages, so it sees the fine solution
// where the levels are themselves mirror-symmetric. Collective.
double z_mirror_asymmetry(const fluid::INSHierarchyIntegrator<3>& ins);

}  // namespace valveflow::driver
