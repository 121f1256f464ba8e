#include "drivers/Log.h"

#include "amr/Error.h"

namespace valveflow::driver {

void Log::open(const std::filesystem::path& file, bool write) {
  open_ = true;
  if (write) {
    file_ = std::fopen(file.c_str(), "a");
    if (!file_) throw Error(fmt::format("Log: cannot open {} for writing", file.string()));
    for (const std::string& line : held_) fmt::print(file_, "{}\n", line);
    std::fflush(file_);
  }
  held_.clear();
}

void Log::write(std::string_view line) {
  if (open_ && !file_) return;
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  const std::string text = fmt::format("[{:10.3f} s] {}", s, line);
  if (!file_) {
    held_.push_back(text);
    return;
  }
  fmt::print(file_, "{}\n", text);
  std::fflush(file_);
}

}  // namespace valveflow::driver
