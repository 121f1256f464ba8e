// The viz/ folder of a run: one file per output step, DIR/viz/NAME_<step, 8 digits>.hdf, and
// DIR/viz/NAME.hdf.series, the index of those files with their times that ParaView opens as one time
// series. The index is rebuilt from DIR/viz/index.csv (step, t, file), which a restart continues
// (RunContext::open_outputs has removed the rows and files after the restart's step).
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "drivers/Run.h"

namespace valveflow::driver {

class VizSeries {
 public:
  // Opens the run's outputs and creates DIR/viz (rank 0), reading index.csv when restarting.
  VizSeries(RunContext& ctx, std::string name);

  // The file of `step` (to be written by the caller, collectively).
  std::filesystem::path file(std::int64_t step) const;
  // Lists the file of `step` at time t: appends to index.csv and rewrites the series (rank 0).
  void add(std::int64_t step, double t);
  // The step of the last file listed (−1 before the first).
  std::int64_t last_step() const { return last_step_; }

 private:
  struct Entry {
    std::int64_t step;
    double t;
    std::string file;
  };
  void write_series() const;

  bool root_;
  std::filesystem::path dir_;
  std::string name_;
  std::vector<Entry> entries_;
  std::int64_t last_step_ = -1;
};

// DIR/viz/NAME_<step, 8 digits>.xmf, the pictures of an immersed structure or of markers (points and
// segments, amr::write_xdmf_polylines, written by rank 0: they are replicated), and DIR/viz/NAME.xmf,
// their time series. A restart into the run's directory lists the earlier pictures again: those of
// the steps in viz/index.csv (the fluid's, at the same steps) before the first step added.
class PolylineSeries {
 public:
  PolylineSeries(std::filesystem::path viz_dir, std::string name);
  std::filesystem::path file(std::int64_t step) const;
  // Lists the file of `step`, written, at time t and rewrites NAME.xmf.
  void add(std::int64_t step, double t);

 private:
  std::filesystem::path dir_;
  std::string name_;
  std::vector<std::pair<double, std::string>> steps_;  // time, file
};

}  // namespace valveflow::driver
