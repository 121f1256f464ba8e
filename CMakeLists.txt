cmake_minimum_required(VERSION 3.25)
project(valveflow VERSION 0.1.0 LANGUAGES C CXX)

# C++20, Release by default, warnings clean.
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_FLAGS_RELEASE "-O3 -DNDEBUG")
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)

option(VALVEFLOW_WERROR "Treat compiler warnings as errors (CI)" OFF)
option(VALVEFLOW_SANITIZE "Build with address and undefined-behaviour sanitizers" OFF)
option(VALVEFLOW_BENCHMARKS "Build the benchmarks in bench/" ON)
# Every CellData access checks its cell and component (an Error naming them when out of range); on
# in the sanitizer build. A definition for every target, so that all code sees the same CellData.
option(VALVEFLOW_BOUNDS_CHECKS "Check the index of every CellData access" ${VALVEFLOW_SANITIZE})
if(VALVEFLOW_BOUNDS_CHECKS)
  add_compile_definitions(VALVEFLOW_BOUNDS_CHECK=1)
endif()

add_library(valveflow_warnings INTERFACE)
target_compile_options(valveflow_warnings INTERFACE -Wall -Wextra -Wshadow
                       $<$<BOOL:${VALVEFLOW_WERROR}>:-Werror>)
if(VALVEFLOW_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
  # GCC 12's instrumentation makes -Wmaybe-uninitialized fire inside libstdc++ (std::function in
  # std::regex); GCC's manual warns that sanitizers raise its false-positive rate. The warning stays
  # an error in the normal build, which is where it is meaningful.
  target_compile_options(valveflow_warnings INTERFACE -Wno-maybe-uninitialized)
endif()

# Dependencies: all Debian 12 packages (scripts/setup.sh installs them).
find_package(MPI REQUIRED COMPONENTS C CXX)
# The deprecated MPI C++ bindings are never used: only the C API (MPI::MPI_C).
add_compile_definitions(OMPI_SKIP_MPICXX=1 MPICH_SKIP_MPICXX=1)
set(HDF5_PREFER_PARALLEL TRUE)
find_package(HDF5 REQUIRED COMPONENTS C)
if(NOT HDF5_IS_PARALLEL)
  message(FATAL_ERROR "valveflow needs HDF5 built for MPI (Debian: libhdf5-openmpi-dev); found serial HDF5 ${HDF5_VERSION}")
endif()
find_package(HYPRE REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(tomlplusplus REQUIRED)
find_package(fmt REQUIRED)
find_package(CLI11 REQUIRED)
# muParser (formulas in scene files, drivers/Expression.h) ships a pkg-config file and no CMake config.
find_package(PkgConfig REQUIRED)
pkg_check_modules(MUPARSER REQUIRED IMPORTED_TARGET muparser)
find_package(GTest REQUIRED)
if(VALVEFLOW_BENCHMARKS)
  find_package(benchmark REQUIRED)
endif()

add_library(valveflow_hdf5 INTERFACE)
target_include_directories(valveflow_hdf5 INTERFACE ${HDF5_C_INCLUDE_DIRS} ${HDF5_INCLUDE_DIRS})
target_link_libraries(valveflow_hdf5 INTERFACE ${HDF5_C_LIBRARIES})
target_compile_definitions(valveflow_hdf5 INTERFACE ${HDF5_C_DEFINITIONS} ${HDF5_DEFINITIONS})

# Layers, each a library that links only the layers below it (drivers -> models -> ib -> fluid -> amr).
add_subdirectory(amr)
add_subdirectory(fluid)
add_subdirectory(ib)
add_subdirectory(models)
add_subdirectory(drivers)

enable_testing()
add_subdirectory(tests)
if(VALVEFLOW_BENCHMARKS)
  add_subdirectory(bench)
endif()
