// Subprocess: runs programs as child processes (fork and exec, no shell, so arguments need no
// quoting), each with stdout and stderr sent to a log file, a bounded number at a time.
#pragma once

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace valveflow::driver {

struct Command {
  std::vector<std::string> argv;  // argv[0] is looked up on PATH when it has no '/'
  std::filesystem::path log;      // stdout and stderr go here (truncated first); empty: inherited
};

// What became of a command: its exit code, 128 + the signal that ended it, or 127 when it could not
// be started (no such program, or its log could not be opened) — the codes a shell reports.
constexpr int kNotStarted = 127;

// Runs one command and waits for it.
int run_command(const Command& c);

// Runs all commands, at most `parallel` at once, in order of the list; `done(i, code)` is called as
// each finishes (in the calling thread). Returns the codes in the order of the list.
std::vector<int> run_commands(const std::vector<Command>& commands, int parallel,
                              const std::function<void(std::size_t, int)>& done = {});

// The Python that draws a run's plots: $VALVEFLOW_PYTHON when set, else the first of `python3` on PATH
// and /usr/bin/python3 (the Debian one, which scripts/setup.sh gives matplotlib, when PATH starts with
// another) that imports matplotlib, else `python3` (whose failure the caller reports).
std::string plot_python();

// The path of the running executable (from /proc/self/exe).
std::filesystem::path self_executable();

}  // namespace valveflow::driver
