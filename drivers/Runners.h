// The scene kinds this build knows, one function per kind returning its RunnerInfo (name, keys,
// validation, factory). To add a kind: write drivers/<Kind>.cpp defining <kind>_runner(), declare
// it here and list it in the table of Runners.cpp; `valveflow keys > docs/scenes.md` then documents it.
#pragma once

#include "drivers/Run.h"

namespace valveflow::driver {

RunnerInfo demo_blob_runner();
RunnerInfo fluid_runner();
// A trivial kind used only by the tests of the run framework.
RunnerInfo selftest_runner();

}  // namespace valveflow::driver
