#include "drivers/Runners.h"

namespace valveflow::driver {

const std::vector<RunnerInfo>& runners() {
  static const std::vector<RunnerInfo> table = {demo_blob_runner(),       taylor_green_runner(),
                                                advected_vortex_runner(), taylor_green_dirichlet_runner(),
                                                lid_cavity_runner(),      poiseuille_channel_runner(),
                                                ethier_steinman_runner(), poiseuille_pipe_runner(),
                                                fluid_runner(),           selftest_runner()};
  return table;
}

}  // namespace valveflow::driver
