// Memory per cell of a step (docs/performance.md, "A step's memory per cell"): `valveflow run` of a
// scene for two steps at two grid sizes, the maximum resident set of each run (wait4's rusage), and
// their difference over the difference of the cell counts: what each further cell costs, without
// what a run holds whatever its size (libraries, MPI, the structures).
//
//   bench_memory                             the cases of docs/performance.md (Taylor–Green 2D and 3D,
//                                            centred and xsPPM7)
//   bench_memory SCENE DIM N1 N2 [KEY=VALUE ...]
//       one case: drivers/scenes/SCENE.toml at grid.n = N1 and N2 (N^DIM cells), each KEY=VALUE
//       passed as --set (a string value in double quotes: fluid.advection="ppm")
#include <fcntl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;

struct Case {
  std::string scene;
  int dim = 2, n1 = 0, n2 = 0;
  std::vector<std::string> sets;
};

// The maximum resident set (kB) of one run of `args` (args[0] the executable), its output silenced.
long run_max_rss_kb(const std::vector<std::string>& args) {
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error("fork failed");
  if (pid == 0) {
    const int null = open("/dev/null", O_WRONLY);
    if (null >= 0) {
      dup2(null, 1);
      dup2(null, 2);
    }
    std::vector<char*> argv;
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    execv(argv[0], argv.data());
    _exit(127);
  }
  int status = 0;
  rusage ru{};
  if (wait4(pid, &status, 0, &ru) != pid) throw std::runtime_error("wait4 failed");
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    std::string cmd;
    for (const std::string& a : args) cmd += a + " ";
    throw std::runtime_error("the run failed (exit " + std::to_string(WEXITSTATUS(status)) + "): " + cmd);
  }
  return ru.ru_maxrss;  // kB on Linux
}

long run_case(const Case& c, int n, const fs::path& out) {
  std::vector<std::string> args = {VALVEFLOW_BINARY_DIR "/valveflow",
                                   "run",
                                   VALVEFLOW_SOURCE_DIR "/drivers/scenes/" + c.scene + ".toml",
                                   "--set",
                                   "grid.n=" + std::to_string(n),
                                   "--set",
                                   "time.max_steps=2",
                                   "--set",
                                   "output.progress_interval=0",
                                   "--out",
                                   out.string()};
  for (const std::string& s : c.sets) {
    args.push_back("--set");
    args.push_back(s);
  }
  return run_max_rss_kb(args);
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<Case> cases;
  if (argc >= 5) {
    Case c{argv[1], std::atoi(argv[2]), std::atoi(argv[3]), std::atoi(argv[4]), {}};
    for (int i = 5; i < argc; ++i) c.sets.emplace_back(argv[i]);
    if ((c.dim != 2 && c.dim != 3) || c.n1 < 1 || c.n2 <= c.n1) {
      std::fprintf(stderr, "usage: bench_memory [SCENE DIM N1 N2 [KEY=VALUE ...]] with N2 > N1 >= 1\n");
      return 2;
    }
    cases.push_back(c);
  } else if (argc != 1) {
    std::fprintf(stderr, "usage: bench_memory [SCENE DIM N1 N2 [KEY=VALUE ...]]\n");
    return 2;
  } else {
    cases = {{"taylor_green_3d", 3, 32, 64, {"fluid.advection=\"xsppm7\""}},
             {"taylor_green_3d", 3, 32, 64, {}},
             {"taylor_green_2d", 2, 256, 512, {"fluid.advection=\"xsppm7\""}},
             {"taylor_green_2d", 2, 256, 512, {}}};
  }
  const fs::path tmp = fs::temp_directory_path() / ("bench_memory_" + std::to_string(getpid()));
  fs::create_directories(tmp);
  std::printf("| scene | settings | grids | max RSS (MB) | kB per cell (difference) |\n");
  std::printf("|---|---|---|---|---|\n");
  int k = 0;
  try {
    for (const Case& c : cases) {
      const long a = run_case(c, c.n1, tmp / ("run" + std::to_string(k++)));
      const long b = run_case(c, c.n2, tmp / ("run" + std::to_string(k++)));
      const double cells1 = std::pow(c.n1, c.dim), cells2 = std::pow(c.n2, c.dim);
      std::string sets;
      for (const std::string& s : c.sets) sets += (sets.empty() ? "" : " ") + s;
      std::printf("| %s | %s | %d^%d, %d^%d | %.1f, %.1f | %.3f |\n", c.scene.c_str(),
                  sets.empty() ? "(the scene's)" : sets.c_str(), c.n1, c.dim, c.n2, c.dim, a / 1024.0,
                  b / 1024.0, static_cast<double>(b - a) / (cells2 - cells1));
      std::fflush(stdout);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_memory: %s\n", e.what());
    fs::remove_all(tmp);
    return 1;
  }
  fs::remove_all(tmp);
  return 0;
}
