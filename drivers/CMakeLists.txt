# drivers/: the valveflow executable. Everything but main.cpp is the library valveflow_driver_lib,
# which the tests in tests/drivers/ link.
file(GLOB VALVEFLOW_DRIVER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(REMOVE_ITEM VALVEFLOW_DRIVER_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp)
add_library(valveflow_driver_lib ${VALVEFLOW_DRIVER_SOURCES})
target_include_directories(valveflow_driver_lib PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(valveflow_driver_lib PUBLIC valveflow_amr valveflow_fluid valveflow_ib valveflow_models fmt::fmt
                      PRIVATE tomlplusplus::tomlplusplus CLI11::CLI11 Eigen3::Eigen PkgConfig::MUPARSER
                              valveflow_warnings)
target_compile_definitions(valveflow_driver_lib PRIVATE VALVEFLOW_VERSION="${PROJECT_VERSION}"
                           VALVEFLOW_BUILD_TYPE="${CMAKE_BUILD_TYPE}"
                           VALVEFLOW_SOURCE_DIR="${PROJECT_SOURCE_DIR}" VALVEFLOW_HYPRE_VERSION="${HYPRE_VERSION}"
                           VALVEFLOW_CXX_COMPILER="${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER_VERSION}")

add_executable(valveflow main.cpp)
target_link_libraries(valveflow PRIVATE valveflow_driver_lib CLI11::CLI11 valveflow_warnings)
set_target_properties(valveflow PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
