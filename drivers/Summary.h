// Summary: DIR/summary.json, what a run did in the fields docs/cli.md lists — dim, levels, cells, steps,
// t_end, wall_s, errors (scenes with an exact solution), max_div_u (optional), instruments (the last
// value of each instrument of the time series) and state_digest — plus any extra numbers a scene
// reports. Written atomically (temporary file, then rename), so a reader never sees half a file.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace valveflow::driver {

struct ErrorNorms {
  double L1 = 0, L2 = 0, max = 0;
};

class Summary {
 public:
  void set_dim(int d) { dim_ = d; }
  void set_levels(int l) { levels_ = l; }
  void set_cells(std::int64_t c) { cells_ = c; }
  void set_steps(std::int64_t s) { steps_ = s; }
  void set_t_end(double t) { t_end_ = t; }
  void set_wall_s(double w) { wall_s_ = w; }
  // Error of `field` ("u", "p", ...) against the exact solution.
  void set_error(const std::string& field, ErrorNorms e);
  void set_max_div_u(double v) { max_div_u_ = v; }
  void set_instrument(const std::string& name, double v);
  void set_state_digest(std::string hex) { state_digest_ = std::move(hex); }
  // Further fields: a number or a string under a name of the scene's choosing.
  void set_number(const std::string& key, double v);
  void set_string(const std::string& key, std::string v);

  bool has_instruments() const { return !instruments_.empty(); }
  bool has_instrument(const std::string& name) const {
    for (const auto& [n, v] : instruments_)
      if (n == name) return true;
    return false;
  }
  // The JSON text; throws valveflow::Error when a required field was never set, unless !complete
  // (the summary of a run that failed or was refused midway: what was set, nothing else).
  std::string json(bool complete = true) const;
  // Writes json() to `file` through `file`.tmp and a rename.
  void write(const std::filesystem::path& file) const;

 private:
  std::optional<int> dim_, levels_;
  std::optional<std::int64_t> cells_, steps_;
  std::optional<double> t_end_, wall_s_, max_div_u_;
  std::optional<std::string> state_digest_;
  std::vector<std::pair<std::string, ErrorNorms>> errors_;
  std::vector<std::pair<std::string, double>> instruments_;
  std::vector<std::pair<std::string, std::string>> extras_;  // already JSON-encoded values
};

// Writes `text` to `file` atomically: to `file`.tmp, flushed, then renamed over `file`.
void write_file_atomically(const std::filesystem::path& file, const std::string& text);

}  // namespace valveflow::driver
