// valveflow: the command-line entry point (docs/cli.md).
//   valveflow info | keys | check SCENE.toml [--set k=v]... | run SCENE.toml [--set k=v]... [--out DIR]
//   valveflow structures SCENE.toml [--set k=v]... --out DIR
//                                                                [--restart CHECKPOINT] [--force]
//             | study SCENE.toml --vary k=v1,v2... [--vary ...] [--set k=v]... [--out DIR] [--jobs N]
//                                                                [--ranks R]
// Exit codes: 0 success, 2 bad input (nothing written), 1 failed run. Only rank 0 prints.
#include <CLI/CLI.hpp>

#include <cstdio>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "amr/Comm.h"
#include "amr/Error.h"
#include "amr/SanitizerOptions.h"
#include "drivers/Info.h"
#include "drivers/Run.h"
#include "drivers/Scene.h"
#include "drivers/StructureModule.h"
#include "drivers/Study.h"
#include "fluid/Hypre.h"

#if defined(__SANITIZE_ADDRESS__)
// The driver is started by tests under `env -i` and by users without LSAN_OPTIONS: Open MPI's own
// leaks at exit must not turn a successful run into a failed one.
extern "C" const char* __lsan_default_suppressions() { return valveflow::kLsanSuppressions; }
extern "C" const char* __lsan_default_options() { return valveflow::kLsanOptions; }
#endif

namespace {

void add_set_option(CLI::App* cmd, std::vector<std::string>& sets) {
  // One key=value per --set, so that a following positional argument is never taken as a value.
  cmd->add_option("--set", sets, "override a scene key, e.g. --set grid.n=128 (repeatable)")
      ->type_name("KEY=VALUE")
      ->expected(1)
      ->allow_extra_args(false)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
}

}  // namespace

int main(int argc, char** argv) {
  // `study` starts its runs as processes of their own, under mpiexec when asked, so it does not
  // initialize MPI: an MPI process (even a singleton) that starts mpiexec confuses Open MPI's launcher,
  // and its children would inherit its MPI environment.
  const bool is_study = argc > 1 && std::string_view(argv[1]) == "study";
  std::optional<valveflow::MpiSession> mpi;
  std::optional<valveflow::fluid::HypreSession> hypre;  // after MPI_Init, finalized before MPI_Finalize
  if (!is_study) {
    mpi.emplace(&argc, &argv);
    hypre.emplace();
  }
  const valveflow::Comm comm;
  const bool root = is_study || comm.rank() == 0;
  namespace vd = valveflow::driver;

  CLI::App app{"valveflow: immersed boundary simulations of heart valves on adaptively refined grids"};
  app.require_subcommand(1);
  std::string scene_file, out_dir, restart;
  std::vector<std::string> sets;
  auto* info = app.add_subcommand("info", "print the version, build and dependency versions");
  auto* keys = app.add_subcommand("keys", "print the Markdown reference of every scene key");
  auto* check = app.add_subcommand("check", "parse and validate a scene; print it with defaults filled");
  check->add_option("scene", scene_file, "scene file (TOML)")->required();
  add_set_option(check, sets);
  auto* structures = app.add_subcommand(
      "structures",
      "build a scene's structures and write them (valveflow's .h5 and IBAMR's files) into --out");
  structures->add_option("scene", scene_file, "scene file (TOML)")->required();
  add_set_option(structures, sets);
  std::string structures_dir;
  structures->add_option("--out", structures_dir, "directory for NAME.h5, NAME.vertex, …")->required();
  auto* run = app.add_subcommand("run", "run a scene");
  run->add_option("scene", scene_file, "scene file (TOML)")->required();
  add_set_option(run, sets);
  run->add_option("--out", out_dir, "output directory (sets output.dir)");
  run->add_option("--restart", restart, "checkpoint to continue from");
  bool force = false, resume = false;
  run->add_flag("--force", force, "replace the outputs of an earlier run in the output directory");
  run->add_flag("--continue", resume,
                "continue the run in the output directory from its newest good checkpoint, or start it "
                "when there is none (the same command for every job of a run longer than a job limit)");
  vd::StudyOptions study_options;
  auto* study =
      app.add_subcommand("study", "run a scene once per value of --vary keys; tabulate errors and orders");
  study->add_option("scene", scene_file, "scene file (TOML)")->required();
  study
      ->add_option("--vary", study_options.vary,
                   "vary a key over values, e.g. --vary grid.n=32,64,128 (repeatable)")
      ->type_name("KEY=V1,V2,...")
      ->required()
      ->expected(1)
      ->allow_extra_args(false)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  add_set_option(study, sets);
  study->add_option("--out", out_dir, "study directory (default out/<scene file name>_study)");
  study->add_option("--jobs", study_options.jobs, "runs at once (default: cores / ranks, at least 1)");
  study->add_option("--ranks", study_options.ranks, "MPI ranks per run (each run under mpiexec -n R)");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = root ? app.exit(e) : e.get_exit_code();
    return rc == 0 ? 0 : 2;
  }

  try {
    if (info->parsed()) {
      if (root) std::fputs(vd::build_info().c_str(), stdout);
      return 0;
    }
    if (keys->parsed()) {
      if (root) std::fputs(vd::keys_markdown().c_str(), stdout);
      return 0;
    }
    if (study->parsed()) {
      study_options.scene_file = scene_file;
      study_options.sets = sets;
      study_options.out_dir = out_dir;
      return vd::run_study(vd::plan_study(study_options));
    }
    if (!out_dir.empty()) sets.push_back("output.dir=" + out_dir);
    const vd::Scene scene = vd::Scene::load(scene_file, sets);
    if (check->parsed()) {
      if (root) std::fputs(scene.to_toml().c_str(), stdout);
      return 0;
    }
    if (structures->parsed()) {
      if (root)
        for (const auto& f : vd::write_scene_structures(scene, structures_dir))
          std::fprintf(stderr, "valveflow: wrote %s\n", f.c_str());
      return 0;
    }
    vd::RunOptions options;
    options.out_dir = vd::output_dir(scene);
    if (!restart.empty()) options.restart = restart;
    options.force = force;
    if (resume) {
      if (!restart.empty())
        throw valveflow::InputError("--continue picks the checkpoint itself; give it without --restart " +
                                    restart);
      std::vector<std::string> skipped;
      options.restart = vd::newest_good_checkpoint(options.out_dir, comm, &skipped);
      if (root)
        for (const auto& why : skipped)
          std::fprintf(stderr, "valveflow: --continue passes over %s\n", why.c_str());
      if (root && options.restart)
        std::fprintf(stderr, "valveflow: continuing %s from %s\n", options.out_dir.c_str(),
                     options.restart->c_str());
      // No checkpoint yet: a run stopped before its first one starts again from the beginning.
      if (!options.restart) options.force = true;
    }
    const bool finished = vd::execute_run(scene, options, comm);
    if (root)
      std::fprintf(stderr,
                   finished ? "valveflow: wrote %s\n"
                            : "valveflow: interrupted; the last checkpoint is in %s/checkpoints\n",
                   options.out_dir.c_str());
    return finished ? 0 : 3;
  } catch (const valveflow::InputError& e) {
    if (root) std::fprintf(stderr, "valveflow: error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    if (root) std::fprintf(stderr, "valveflow: run failed: %s\n", e.what());
    return 1;
  }
}
