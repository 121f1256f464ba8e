// Free-slip faces (boundary.F.kind = "slip": u_n = 0, ∂u_τ/∂n = 0). The Taylor–Green vortex
// u = sin kx cos ky, v = −cos kx sin ky (k = π) on the unit square satisfies them on all four sides, so
// with slip faces the scene converges to it at second order; with no-slip walls it cannot (the
// exact tangential velocity is not zero there). Keys that give a face data do not apply to a slip face.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "RunOutputs.h"
#include "TempDir.h"

namespace {
using namespace valveflow::driver::testing;
namespace fs = std::filesystem;

const std::string kVortex = unit_square_2d(false) + R"toml([constants]
k = 3.141592653589793
[time]
end = 0.25
cfl = 0.5
[fluid]
rho = 1.0
mu = 0.01
[flow]
u = ["sin(k*x)*cos(k*y)", "-cos(k*x)*sin(k*y)"]
exact_u = ["sin(k*x)*cos(k*y)*exp(-2*k^2*nu*t)", "-cos(k*x)*sin(k*y)*exp(-2*k^2*nu*t)"]
exact_p = "-0.25*rho*(cos(2*k*x) + cos(2*k*y))*exp(-4*k^2*nu*t)"
speed = 1.0
diagnostics = ["errors"]
)toml";

const std::string kSlip = R"toml([boundary.x_lo]
kind = "slip"
[boundary.x_hi]
kind = "slip"
[boundary.y_lo]
kind = "slip"
[boundary.y_hi]
kind = "slip"
)toml";

double u_l2(const fs::path& scene, const fs::path& out, int n) {
  EXPECT_EQ(run_quiet(valveflow_exe + " run " + scene.string() +
                      " --set output.progress_interval=0 --set grid.n=" + std::to_string(n) + " --out " +
                      out.string()),
            0);
  return json_number(slurp(out / "summary.json"), "L2");  // the first L2: that of u
}
}  // namespace

TEST(SlipFaces, TheTaylorGreenVortexBetweenSlipFacesConvergesAtSecondOrder) {
  TempDir dir;
  const fs::path slip = dir.write("slip.toml", kVortex + kSlip), walls = dir.write("walls.toml", kVortex);
  std::vector<double> e;
  for (int n : {16, 32, 64}) e.push_back(u_l2(slip, dir / ("slip" + std::to_string(n)), n));
  const double order = std::log2(e[1] / e[2]);
  std::printf("slip faces: u L2 %.4e %.4e %.4e, orders %.3f %.3f\n", e[0], e[1], e[2], std::log2(e[0] / e[1]),
              order);
  EXPECT_GT(order, 1.8);
  EXPECT_LT(order, 2.3);
  // No-slip walls impose u_τ = 0 against the vortex's tangential velocity: a boundary layer, no convergence.
  const double wall = u_l2(walls, dir / "walls64", 64);
  std::printf("no-slip walls: u L2 %.4e on 64^2\n", wall);
  EXPECT_GT(wall, 10 * e[2]);
}

TEST(SlipFaces, DataKeysDoNotApplyToASlipFace) {
  TempDir dir;
  for (const char* extra :
       {"waveform = \"1 + t\"", "pressure = 1.0", "speed = 1.0", "model = \"resistance\""}) {
    const fs::path scene =
        dir.write("bad.toml", kVortex + std::string("[boundary.x_lo]\nkind = \"slip\"\n") + extra + "\n");
    std::string err;
    EXPECT_EQ(run_err(valveflow_exe + " check " + scene.string(), dir / "err", err), 2) << extra;
    EXPECT_NE(err.find("does not apply to a face of kind \"slip\""), std::string::npos)
        << extra << ": " << err;
    EXPECT_NE(err.find("bad.toml:"), std::string::npos) << err;
  }
}
