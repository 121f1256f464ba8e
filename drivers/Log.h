// Log: DIR/log.txt, one line per event with the wall time since the run started; rank 0 writes,
// flushing every line so that the log of a crashed run is complete up to the crash. Lines written
// before open() are kept and written first when it comes (a run opens its outputs only once its input
// has been accepted, so that a refused run writes nothing).
#pragma once

#include <fmt/format.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace valveflow::driver {

class Log {
 public:
  Log() = default;
  Log(const Log&) = delete;
  Log& operator=(const Log&) = delete;
  ~Log() {
    if (file_) std::fclose(file_);
  }
  // Appends to `file` (when `write`), first the lines held so far. Throws valveflow::Error when the
  // file cannot be created.
  void open(const std::filesystem::path& file, bool write);
  bool is_open() const { return open_; }

  void write(std::string_view line);
  template <class... A>
  void operator()(fmt::format_string<A...> f, A&&... a) {
    write(fmt::format(f, std::forward<A>(a)...));
  }

 private:
  std::FILE* file_ = nullptr;
  bool open_ = false;
  std::vector<std::string> held_;  // lines before open()
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
};

}  // namespace valveflow::driver
