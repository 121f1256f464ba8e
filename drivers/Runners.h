// The scene kinds this build knows, one function per kind returning its RunnerInfo (name, keys,
// validation, factory). To add a kind: write drivers/<Kind>.cpp defining <kind>_runner(), declare
// it here and list it in the table of Runners.cpp; `valveflow keys > docs/scenes.md` then documents it.
#pragma once

#include "drivers/Run.h"

namespace valveflow::driver {

RunnerInfo demo_blob_runner();
RunnerInfo taylor_green_runner();
RunnerInfo advected_vortex_runner();
RunnerInfo taylor_green_dirichlet_runner();
RunnerInfo lid_cavity_runner();
RunnerInfo poiseuille_channel_runner();
RunnerInfo ethier_steinman_runner();
RunnerInfo poiseuille_pipe_runner();
RunnerInfo fluid_runner();
// The 3D branch of the lid_cavity kind (Scenes3D.cpp).
void run_lid_cavity_3d(const Scene& scene, RunContext& ctx);
// A trivial kind used only by the tests of the run framework.
RunnerInfo selftest_runner();

}  // namespace valveflow::driver
