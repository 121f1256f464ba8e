// selftest: a scene kind for the tests of the run framework only. It takes time.end / selftest.steps
// sized steps (or time.dt), records a time series of closed-form "instruments", and fills the summary,
// without any grid. selftest.fail makes it fail on purpose, to test exit codes.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "amr/Error.h"
#include "drivers/Runners.h"
#include "drivers/Scene.h"
#include "drivers/StateDigest.h"

namespace valveflow::driver {

namespace {

class SelfTestRunner : public SceneRunner {
 public:
  void run(const Scene& scene, RunContext& ctx) override {
    const std::string& fail = scene.get_string("selftest.fail");
    if (fail == "input")
      throw InputError(fmt::format("{}: selftest.fail = \"input\"", scene.where("selftest.fail")));
    if (scene.get_double("time.start") != 0)
      throw InputError(scene.where("time.start") + ": key 'time.start' applies only to scene = \"fluid\"");
    const double t_end = scene.get_double("time.end");
    std::int64_t steps = scene.get_int("selftest.steps");
    if (const auto m = scene.get_int("time.max_steps"); m > 0) steps = std::min(steps, m);
    const double dt = scene.get_double("time.dt") > 0
                          ? scene.get_double("time.dt")
                          : t_end / static_cast<double>(scene.get_int("selftest.steps"));
    const std::int64_t every = scene.get_int("output.timeseries_interval");
    TimeSeries& ts = ctx.open_timeseries({"step", "t", "dt"}, {"area", "decay"});
    StateDigest digest;
    double t = 0;
    std::int64_t n = 0;
    for (; n < steps && t < t_end; ++n) {
      if (fail == "internal" && n == steps / 2) throw Error("selftest.fail = \"internal\": failing mid-run");
      t = std::min(t + dt, t_end);
      const double area = M_PI * (0.25 + 0.1 * t) * (0.25 + 0.1 * t), decay = std::exp(-t);
      digest.add(area);
      digest.add(decay);
      if ((n + 1) % every == 0) ts.row({static_cast<double>(n + 1), t, dt, area, decay});
      ctx.progress().update(t, n + 1, dt);
    }
    ctx.progress().finish(t, n, dt);
    const std::vector<int> cells = scene.base_cells();
    std::int64_t ncell = 1;
    for (int c : cells) ncell *= c;
    Summary& s = ctx.summary();
    s.set_dim(scene.dim());
    s.set_levels(static_cast<int>(scene.get_int("amr.levels")));
    s.set_cells(ncell);
    s.set_steps(n);
    s.set_t_end(t);
    s.set_max_div_u(0.0);
    s.set_error("u", {1e-3 * t, 2e-3 * t, 4e-3 * t});
    s.set_state_digest(digest.hex());
    ctx.log()("selftest: {} steps to t = {}", n, t);
  }
};

}  // namespace

RunnerInfo selftest_runner() {
  RunnerInfo r;
  r.name = "selftest";
  r.doc =
      "For the tests of the run framework only: takes `selftest.steps` steps without a grid, writes a "
      "time series of closed-form values and a summary.";
  r.keys = {
      int_key("selftest.steps", 5, "-", "number of steps to take").in(Range::closed(1, 100000)),
      string_key("selftest.fail", "none", "fail on purpose: bad input (exit 2) or a failed run (exit 1)")
          .one_of({"none", "input", "internal"}),
  };
  r.make = [] { return std::unique_ptr<SceneRunner>(new SelfTestRunner); };
  return r;
}

}  // namespace valveflow::driver
