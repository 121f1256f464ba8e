// The lid-driven cavity against Ghia, Ghia & Shin (1982), J. Comput. Phys. 48, 387–411 (their Tables
// I and II in regression_data/ghia1982_*.csv): the centre-line profiles of a square cavity whose lid
// y = hi moves at +x, for the lid_cavity scene kind and the fluid kind's "ghia" diagnostic.
#pragma once

#include "drivers/Run.h"
#include "fluid/INSHierarchyIntegrator.h"

namespace valveflow::driver {

// The Reynolds numbers Ghia et al. tabulate.
inline constexpr double kGhiaReynolds[3] = {100, 400, 1000};
// The column of Re in their tables (within 1e-9), −1 when they do not have it.
int ghia_column(double Re);

// Samples u on x = ½ and v on y = ½ of the square domain (the mean of the two cell columns or rows
// beside the line, on the finest level there, at the cell centres of the finest spacing, with the wall
// values at the ends), writes DIR/probe_u_vertical.csv and DIR/probe_v_horizontal.csv, and, when Re
// is tabulated, sets the instruments ghia_max_dev_u, ghia_max_dev_v, ghia_rms_dev_u, ghia_rms_dev_v:
// the largest and RMS deviation over the stations inside the cavity. Collective.
void ghia_comparison(RunContext& ctx, const fluid::INSHierarchyIntegrator<2>& ins, double Re);

}  // namespace valveflow::driver
