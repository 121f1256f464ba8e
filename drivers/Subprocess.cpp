#include "drivers/Subprocess.h"

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <map>

#include "amr/Error.h"

namespace valveflow::driver {

namespace {

// Starts c; returns the child's pid. The child exits with kNotStarted when exec fails.
pid_t start(const Command& c) {
  std::vector<char*> argv;
  for (const auto& a : c.argv) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  const std::string log = c.log.string();
  const pid_t pid = ::fork();
  if (pid < 0) throw Error("cannot start a process: fork failed (too many processes?)");
  if (pid == 0) {
    // Only async-signal-safe calls between fork and exec.
    if (!log.empty()) {
      const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      if (fd < 0) ::_exit(kNotStarted);
      ::dup2(fd, STDOUT_FILENO);
      ::dup2(fd, STDERR_FILENO);
      ::close(fd);
    }
    ::execvp(argv[0], argv.data());
    ::_exit(kNotStarted);
  }
  return pid;
}

int code_of(int status) {
  if (WIFEXITED(status)) return WEXITSTATUS(status);
  if (WIFSIGNALED(status)) return 128 + WTERMSIG(status);
  return 1;
}

}  // namespace

int run_command(const Command& c) { return run_commands({c}, 1).front(); }

std::vector<int> run_commands(const std::vector<Command>& commands, int parallel,
                              const std::function<void(std::size_t, int)>& done) {
  if (parallel < 1) parallel = 1;
  std::vector<int> codes(commands.size(), kNotStarted);
  std::map<pid_t, std::size_t> running;
  std::size_t next = 0;
  while (next < commands.size() || !running.empty()) {
    while (next < commands.size() && running.size() < static_cast<std::size_t>(parallel)) {
      running[start(commands[next])] = next;
      ++next;
    }
    // Poll our own children only (a caller may have others); runs last seconds, so 10 ms is no cost.
    pid_t pid = 0;
    int status = 0;
    while (pid == 0) {
      for (const auto& entry : running) {
        const pid_t p = entry.first;
        const pid_t r = ::waitpid(p, &status, WNOHANG);
        if (r < 0 && errno != EINTR) throw Error("waiting for a child process failed");
        if (r == p) {
          pid = p;
          break;
        }
      }
      if (pid == 0) ::usleep(10000);
    }
    const std::size_t i = running.at(pid);
    running.erase(pid);
    codes[i] = code_of(status);
    if (done) done(i, codes[i]);
  }
  return codes;
}

std::filesystem::path self_executable() {
  std::error_code ec;
  auto p = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (ec) throw Error("cannot find the running executable (/proc/self/exe is unreadable)");
  return p;
}

std::string plot_python() {
  if (const char* p = std::getenv("VALVEFLOW_PYTHON")) return p;
  for (const char* candidate : {"python3", "/usr/bin/python3"})
    if (run_command(Command{{candidate, "-c", "import matplotlib"}, "/dev/null"}) == 0) return candidate;
  return "python3";
}

}  // namespace valveflow::driver
