// Study: `valveflow study SCENE.toml --vary key=v1,v2,...` (docs/cli.md) — a refinement study run as
// one `valveflow run` process per value (the cartesian product for several --vary), each in its own
// DIR/<key>=<value>/, a bounded number at a time and each under `mpiexec -n R` when asked; then the
// table of DIR/study.csv and DIR/study.md (drivers/StudyTable.h) and the work–precision plot
// DIR/work_precision.png (scripts/plot_study.py, when python3 has matplotlib).
//
// Everything is validated before anything is written: the scene with its --set overrides, each --vary
// key and each value (parsed with the key's declared type by the scene machinery), and every
// combination of them as a whole scene.
#pragma once

#include <cstdio>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace valveflow::driver {

class Scene;

struct StudyOptions {
  std::filesystem::path scene_file;
  std::vector<std::string> vary;  // "key=v1,v2,..." each
  std::vector<std::string> sets;  // "key=value" each, applied to every run before the varied values
  std::filesystem::path out_dir;  // empty: out/<scene file name>_study
  int jobs = 0;                   // runs at once; 0: cores / ranks (at least 1)
  int ranks = 1;                  // MPI ranks per run; > 1 starts each run under mpiexec -n ranks
};

struct StudyAxis {
  std::string key;
  std::vector<std::string> values;  // as given, trimmed
  // Keys varied together with this one (`--vary "k1=a,b;k2=x,y"`): value i of each goes with value i
  // of `key`, so the axis is a series of scenes, not a product.
  std::vector<StudyAxis> with;
};

struct StudyPoint {
  std::vector<std::string> values;     // one per key: each axis's key, then the keys tied to it
  std::vector<std::string> overrides;  // the --set list of the run: the study's, then key=value per axis
  std::string name;                    // directory under DIR: key=value[,key=value...]
  double h = 0;                        // finest grid spacing of the resolved scene
};

struct StudyPlan {
  std::filesystem::path scene_file, out_dir;
  std::vector<StudyAxis> axes;
  std::vector<StudyPoint> points;  // the cartesian product, last axis fastest
  int jobs = 1, ranks = 1;
};

// Splits "v1,v2,..." at the commas outside brackets and quotes, so that `domain.hi=[1,1],[2,1]` is
// two arrays; throws InputError for an empty value.
std::vector<std::string> split_values(std::string_view list, std::string_view where);
// Parses one --vary argument, checking that each key is declared (and not output.dir): "key=v1,v2,..."
// or several such lists joined by ';' outside brackets and quotes, of as many values each, varied
// together.
StudyAxis parse_vary(std::string_view arg);
// Validates the options and every run of the study; throws InputError and writes nothing.
StudyPlan plan_study(const StudyOptions& options);
// Runs the plan; returns 0 when every run succeeded, 1 otherwise. Progress and the plot notice go to
// `log`, the Markdown table to `out`.
int run_study(const StudyPlan& plan, std::FILE* log = stderr, std::FILE* out = stdout);

}  // namespace valveflow::driver
