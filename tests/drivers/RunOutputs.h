// Helpers for the tests that run the valveflow executable and read what it wrote.
#pragma once

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

namespace valveflow::driver::testing {

inline const std::string valveflow_exe = VALVEFLOW_BINARY_DIR "/valveflow";

// A clean environment for a nested mpiexec: a test process is itself an MPI singleton, whose
// variables would confuse it.
inline const std::string clean_mpiexec =
    "env -i PATH=/usr/local/bin:/usr/bin:/bin HOME=/tmp OMPI_ALLOW_RUN_AS_ROOT=1 "
    "OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 "
    "mpiexec --oversubscribe -n 2 ";

// Runs `command` (output discarded) in the background, waits until the file `started` exists (a run
// writes DIR/timeseries.csv once its signal handlers are in place and it is about to step; at most
// 60 s), lets it run `seconds` more, then sends `signal` (SIGINT unless told) to it (the command is
// exec'd, so that it is the process signalled); returns the system()-style status of the run.
// Waiting for the file instead of a fixed delay keeps the test right on a loaded machine, where
// start-up alone can take longer than any fixed delay.
inline int interrupt_run(const std::string& command, const std::filesystem::path& started, double seconds,
                         const std::string& signal = "INT") {
  const std::string sh = "(exec " + command + ") > /dev/null 2>&1 & pid=$!; i=0; while [ ! -e '" +
                         started.string() +
                         "' ] && [ $i -lt 1200 ]; do sleep 0.05; i=$((i+1)); done; sleep " +
                         std::to_string(seconds) + "; kill -" + signal + " $pid; wait $pid";
  return std::system(sh.c_str());  // the status of `wait`: the run's own exit code
}

inline std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// The first number after "key": in a summary.json text; NaN when absent (so comparisons fail).
inline double json_number(const std::string& json, const std::string& key) {
  std::smatch m;
  if (!std::regex_search(json, m, std::regex("\"" + key + "\": ([-0-9.eE+]+)"))) return NAN;
  return std::stod(m[1]);
}

// The string after "key": in a summary.json text (JSON escapes left as they are); "" when absent.
inline std::string json_string(const std::string& json, const std::string& key) {
  std::smatch m;
  if (!std::regex_search(json, m, std::regex("\"" + key + "\": \"((?:[^\"\\\\]|\\\\.)*)\""))) return "";
  return m[1];
}

// errors.<field>.<norm> of a summary.json text; NaN when absent.
inline double json_error(const std::string& json, const std::string& field, const std::string& norm) {
  std::smatch m;
  const std::regex re("\"" + field + "\": \\{[^}]*\"" + norm + "\": ([-0-9.eE+]+)");
  if (!std::regex_search(json, m, re)) return NAN;
  return std::stod(m[1]);
}

// Runs a shell command with its output discarded; returns std::system's status.
inline int run_quiet(const std::string& cmd) { return std::system((cmd + " > /dev/null 2>&1").c_str()); }

// Runs drivers/scenes/SCENE.toml with `sets` into out (progress quiet), expects exit code 0, and
// returns out/summary.json.
inline std::string run_scene_summary(const std::string& scene, const std::string& sets,
                                     const std::filesystem::path& out) {
  const int rc = run_quiet(valveflow_exe + " run " VALVEFLOW_SOURCE_DIR "/drivers/scenes/" + scene +
                           ".toml --set output.progress_interval=0 " + sets + " --out " + out.string());
  EXPECT_EQ(rc, 0) << scene << " " << sets;
  return slurp(out / "summary.json");
}

// Exit status of a command, its stderr in `err` (through the file err_file).
inline int run_err(const std::string& command, const std::filesystem::path& err_file, std::string& err) {
  const int rc = std::system((command + " > /dev/null 2> " + err_file.string()).c_str());
  err = slurp(err_file);
  return WEXITSTATUS(rc);
}

// `valveflow check` and `valveflow run` of drivers/scenes/SCENE.toml with `sets` (--set arguments,
// the first --set included) both refuse it: exit code 2, a message containing every string of
// `expect`, and no run directory (work/out) written.
inline void expect_refused(const std::string& scene, const std::string& sets,
                           const std::vector<std::string>& expect, const std::filesystem::path& work) {
  const auto out = work / "out";
  for (const char* verb : {"check", "run"}) {
    std::string err;
    const int rc = run_err(valveflow_exe + " " + verb + " " VALVEFLOW_SOURCE_DIR "/drivers/scenes/" + scene +
                               ".toml " + sets + (std::string(verb) == "run" ? " --out " + out.string() : ""),
                           work / "err", err);
    EXPECT_EQ(rc, 2) << verb << " " << scene << " " << sets << ": " << err;
    for (const std::string& e : expect)
      EXPECT_NE(err.find(e), std::string::npos) << verb << " " << scene << " " << sets << ": " << err;
  }
  EXPECT_FALSE(std::filesystem::exists(out)) << scene << " " << sets;
}

// The columns of a timeseries.csv by name.
struct Table {
  std::vector<std::string> names;
  std::vector<std::vector<double>> rows;
  std::vector<double> column(const std::string& name) const {
    std::vector<double> c;
    for (std::size_t j = 0; j < names.size(); ++j)
      if (names[j] == name)
        for (const auto& r : rows) c.push_back(r[j]);
    return c;
  }
};

inline Table read_csv(const std::filesystem::path& file) {
  Table t;
  std::ifstream in(file);
  std::string line;
  std::getline(in, line);
  std::stringstream h(line);
  for (std::string cell; std::getline(h, cell, ',');) t.names.push_back(cell);
  while (std::getline(in, line)) {
    std::stringstream r(line);
    std::vector<double> row;
    for (std::string cell; std::getline(r, cell, ',');) row.push_back(std::stod(cell));
    t.rows.push_back(row);
  }
  return t;
}

// A copy of drivers/scenes/SCENE.toml at `file` without the lines that set one of `keys` (a line
// starting "key =" or "key="): to run a scene with another structure kind, whose keys would not apply.
inline std::filesystem::path scene_without(const std::string& scene, const std::vector<std::string>& keys,
                                           const std::filesystem::path& file) {
  std::ifstream in(VALVEFLOW_SOURCE_DIR "/drivers/scenes/" + scene + ".toml");
  std::ofstream out(file);
  for (std::string line; std::getline(in, line);) {
    bool drop = false;
    for (const auto& k : keys) drop |= line.rfind(k + " =", 0) == 0 || line.rfind(k + "=", 0) == 0;
    if (!drop) out << line << "\n";
  }
  return file;
}

inline std::string run_file_summary(const std::filesystem::path& scene, const std::string& sets,
                                    const std::filesystem::path& out) {
  const int rc = run_quiet(valveflow_exe + " run " + scene.string() + " --set output.progress_interval=0 " +
                           sets + " --out " + out.string());
  EXPECT_EQ(rc, 0) << scene << " " << sets;
  return slurp(out / "summary.json");
}

// The head of a 2D fluid scene on the unit square (scene, dim, [domain]); a test appends its own tables.
inline std::string unit_square_2d(bool periodic) {
  return std::string("scene = \"fluid\"\ndim = 2\n[domain]\nlo = [0.0, 0.0]\nhi = [1.0, 1.0]\nperiodic = ") +
         (periodic ? "[true, true]" : "[false, false]") + "\n";
}

// The same on the periodic unit square with n × n cells ([grid] too).
inline std::string periodic_unit_square_2d(int n) {
  return unit_square_2d(true) + "[grid]\nn = " + std::to_string(n) + "\n";
}

}  // namespace valveflow::driver::testing
