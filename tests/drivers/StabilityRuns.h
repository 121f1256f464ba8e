// Stability runs shared by test_stability.cpp (short) and test_stability_long.cpp (10⁴ steps): a scene
// stepped a fixed number of steps at a given CFL number, its time series read back, and the properties
// checked — kinetic energy never above that of the first step and below the initial one (Taylor–Green)
// or bounded (lid cavity),
// max|D·u| not growing, every value finite.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "RunOutputs.h"
#include "TempDir.h"

namespace valveflow::driver::testing {

// The columns of a timeseries.csv by name; a value that does not parse (nan, inf) is NaN.
inline std::map<std::string, std::vector<double>> read_timeseries(const std::filesystem::path& file) {
  std::ifstream in(file);
  std::string line;
  std::vector<std::string> names;
  std::map<std::string, std::vector<double>> cols;
  while (std::getline(in, line)) {
    std::stringstream ss(line);
    std::string f;
    std::size_t k = 0;
    const bool header = names.empty();
    while (std::getline(ss, f, ',')) {
      if (header) {
        names.push_back(f);
      } else if (k < names.size()) {
        double v = NAN;
        try {
          v = std::stod(f);
        } catch (...) {
        }
        cols[names[k]].push_back(v);
      }
      ++k;
    }
  }
  return cols;
}

struct StabilityResult {
  int status = -1;
  std::size_t rows = 0;
  double ke0 = NAN, ke_max = NAN, ke_min = NAN;  // kinetic energy: first row, largest, smallest
  double div_early = NAN, div_max = NAN;         // max|D·u|: largest over the first 10 % of rows, over all
  bool finite = false;                           // every value of every row
  double wall_s = NAN;
};

// Runs `scene` (a file in drivers/scenes) for `steps` steps with the extra --set options.
inline StabilityResult run_stability(const std::string& scene, std::int64_t steps, const std::string& sets) {
  TempDir dir;
  const auto out = dir.path() / "out";
  StabilityResult r;
  r.status = run_quiet(valveflow_exe + " run " VALVEFLOW_SOURCE_DIR "/drivers/scenes/" + scene + ".toml" +
                       " --set time.max_steps=" + std::to_string(steps) +
                       " --set output.progress_interval=0 " + sets + " --out " + out.string());
  auto ts = read_timeseries(out / "timeseries.csv");
  const auto& ke = ts["kinetic_energy"];
  const auto& div = ts["max_div_u"];
  r.rows = ke.size();
  if (ke.empty() || div.size() != ke.size()) return r;
  r.finite = true;
  for (const auto& [name, v] : ts)
    for (double x : v) r.finite = r.finite && std::isfinite(x);
  r.ke0 = ke.front();
  r.ke_max = *std::max_element(ke.begin(), ke.end());
  r.ke_min = *std::min_element(ke.begin(), ke.end());
  r.div_max = *std::max_element(div.begin(), div.end());
  r.div_early = *std::max_element(div.begin(), div.begin() + std::max<std::size_t>(1, div.size() / 10));
  r.wall_s = json_number(slurp(out / "summary.json"), "wall_s");
  return r;
}

// The 2D Taylor–Green vortex (xsPPM7, ν = 0.001) on n² cells at Courant number `cfl`.
inline StabilityResult taylor_green_at_cfl(int n, double cfl, std::int64_t steps) {
  return run_stability("taylor_green_2d", steps,
                       "--set grid.n=" + std::to_string(n) + " --set time.cfl=" + std::to_string(cfl) +
                           " --set time.end=1e6 --set fluid.advection=xsppm7 --set fluid.mu=0.001");
}

// The lid cavity at Re 1000 on n² cells at Courant number `cfl` (lid speed 1), never stopped as steady.
inline StabilityResult cavity_at_cfl(int n, double cfl, std::int64_t steps) {
  return run_stability("lid_cavity_2d", steps,
                       "--set grid.n=" + std::to_string(n) + " --set time.cfl=" + std::to_string(cfl) +
                           " --set time.end=1e6 --set fluid.mu=0.001 --set flow.steady_tol=1e-300");
}

inline void expect_taylor_green_stable(const StabilityResult& r, std::int64_t steps) {
  ASSERT_EQ(r.status, 0);
  EXPECT_EQ(r.rows, static_cast<std::size_t>(steps));  // one row per step
  EXPECT_TRUE(r.finite);
  // The vortex only decays: its energy never exceeds that after the first step (to round-off), nor the
  // initial one, ¼ρ|Ω| = 0.25 (the discrete energy of the sampled vortex, by discrete orthogonality).
  EXPECT_LE(r.ke_max, r.ke0 * (1 + 1e-12));
  EXPECT_LT(r.ke0, 0.25);
  EXPECT_GT(r.ke_min, 0.0);
  // max|D·u| of the approximate projection (of cell-centred u, not the MAC-projected face velocity) is
  // O(h²), 0.034 on 32² at ν = 0.001, and must not grow.
  EXPECT_LE(r.div_max, r.div_early * 1.0001);
  EXPECT_LT(r.div_max, 0.05);
}

inline void expect_cavity_stable(const StabilityResult& r, std::int64_t steps) {
  ASSERT_EQ(r.status, 0);
  EXPECT_EQ(r.rows, static_cast<std::size_t>(steps));  // one row per step
  EXPECT_TRUE(r.finite);
  // Bounded by the energy of the whole cavity moving at the lid speed, ½ρU²L²; the steady flow has
  // about 0.04 (docs/verification.md).
  EXPECT_LT(r.ke_max, 0.06);
  // max|D·u| is largest at the two lid corners, where the velocity jumps (O(1/h)); it must not grow
  // past its start-up value.
  EXPECT_LE(r.div_max, 1.5 * r.div_early);
}

}  // namespace valveflow::driver::testing
