#include "drivers/Info.h"

#include <fmt/format.h>
#include <hdf5.h>
#include <mpi.h>
#include <muParserDef.h>
#include <CLI/Version.hpp>
#include <Eigen/Core>

#include <toml++/toml.h>

namespace valveflow::driver {

namespace {
std::string mpi_library() {
  char buf[MPI_MAX_LIBRARY_VERSION_STRING];
  int len = 0;
  MPI_Get_library_version(buf, &len);
  std::string s(buf, static_cast<std::size_t>(len));
  // Open MPI's string runs over several fields; its first line names the library and version.
  if (const auto nl = s.find_first_of(",\n"); nl != std::string::npos) s.resize(nl);
  return s;
}
}  // namespace

std::string build_info() {
  unsigned h5maj = 0, h5min = 0, h5rel = 0;
  H5get_libversion(&h5maj, &h5min, &h5rel);
  std::string s;
  s += fmt::format("valveflow {} ({} build), dimensions 2 and 3\n", VALVEFLOW_VERSION, VALVEFLOW_BUILD_TYPE);
  s += fmt::format("compiler  {}, C++ {}\n", VALVEFLOW_CXX_COMPILER, __cplusplus);
  s += fmt::format("MPI       {}\n", mpi_library());
  s += fmt::format("HDF5      {}.{}.{}\n", h5maj, h5min, h5rel);
  s += fmt::format("hypre     {}\n", VALVEFLOW_HYPRE_VERSION);
  s += fmt::format("Eigen     {}.{}.{}\n", EIGEN_WORLD_VERSION, EIGEN_MAJOR_VERSION, EIGEN_MINOR_VERSION);
  s += fmt::format("toml++    {}.{}.{}\n", TOML_LIB_MAJOR, TOML_LIB_MINOR, TOML_LIB_PATCH);
  s += fmt::format("fmt       {}.{}.{}\n", FMT_VERSION / 10000, FMT_VERSION / 100 % 100, FMT_VERSION % 100);
  s += fmt::format("CLI11     {}\n", CLI11_VERSION);
  s += fmt::format("muParser  {}\n", mu::ParserVersion);
  return s;
}

}  // namespace valveflow::driver
