#include "drivers/Runners.h"

namespace valveflow::driver {

const std::vector<RunnerInfo>& runners() {
  static const std::vector<RunnerInfo> table = {demo_blob_runner(), fluid_runner(), selftest_runner()};
  return table;
}

}  // namespace valveflow::driver
