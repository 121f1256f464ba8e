#include "drivers/VizSeries.h"

#include <fmt/format.h>

#include <cstdio>
#include <fstream>
#include <sstream>

#include "amr/Error.h"
#include "amr/VizOutput.h"

namespace valveflow::driver {

namespace fs = std::filesystem;

VizSeries::VizSeries(RunContext& ctx, std::string name)
    : root_(ctx.is_root()), dir_(ctx.out_dir() / "viz"), name_(std::move(name)) {
  ctx.open_outputs();
  if (root_) {
    fs::create_directories(dir_);
    std::ifstream in(dir_ / "index.csv");
    std::string line;
    std::getline(in, line);  // header
    while (std::getline(in, line)) {
      std::istringstream s(line);
      Entry e{};
      char c1 = 0, c2 = 0;
      if (s >> e.step >> c1 >> e.t >> c2 && std::getline(s, e.file)) entries_.push_back(e);
    }
    if (entries_.empty()) {
      std::ofstream out(dir_ / "index.csv");
      out << "step,t,file\n";
    }
  }
  // Every rank knows the last step listed (whether the final step is still to be written).
  std::int64_t last = entries_.empty() ? -1 : entries_.back().step;
  last_step_ = static_cast<std::int64_t>(ctx.comm().max(static_cast<double>(last)));
}

fs::path VizSeries::file(std::int64_t step) const { return dir_ / fmt::format("{}_{:08d}.hdf", name_, step); }

void VizSeries::add(std::int64_t step, double t) {
  last_step_ = step;
  if (!root_) return;
  const Entry e{step, t, file(step).filename().string()};
  entries_.push_back(e);
  std::FILE* f = std::fopen((dir_ / "index.csv").c_str(), "a");
  if (!f) throw Error(fmt::format("cannot append to {}", (dir_ / "index.csv").string()));
  fmt::print(f, "{},{},{}\n", e.step, e.t, e.file);  // shortest round-trip form of t
  std::fclose(f);
  write_series();
}

void VizSeries::write_series() const {
  std::vector<amr::XdmfStep> steps;
  for (const Entry& e : entries_) steps.push_back({e.t, (dir_ / e.file).string()});
  amr::write_file_series((dir_ / (name_ + ".hdf.series")).string(), steps);
}

PolylineSeries::PolylineSeries(fs::path viz_dir, std::string name)
    : dir_(std::move(viz_dir)), name_(std::move(name)) {}

fs::path PolylineSeries::file(std::int64_t step) const {
  return dir_ / fmt::format("{}_{:08d}.xmf", name_, step);
}

void PolylineSeries::add(std::int64_t step, double t) {
  if (steps_.empty()) {
    std::ifstream in(dir_ / "index.csv");
    std::string line;
    std::getline(in, line);
    while (std::getline(in, line)) {
      std::istringstream row(line);
      long long k = 0;
      double tk = 0;
      char c1 = 0, c2 = 0;
      if (!(row >> k >> c1 >> tk >> c2) || k >= step) continue;
      if (fs::exists(file(k))) steps_.push_back({tk, file(k).string()});
    }
  }
  steps_.push_back({t, file(step).string()});
  std::vector<amr::XdmfStep> series;
  for (const auto& [tk, f] : steps_) series.push_back({tk, f});
  amr::write_xdmf_series((dir_ / (name_ + ".xmf")).string(), series);
}

}  // namespace valveflow::driver
