# Benchmarks print tables; they are not tests. Each bench/bench_*.cpp is one executable.
file(GLOB benches CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp)
foreach(src IN LISTS benches)
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE valveflow_amr benchmark::benchmark valveflow_warnings)
  if(TARGET valveflow_fluid)
    target_link_libraries(${name} PRIVATE valveflow_fluid)
  endif()
  if(TARGET valveflow_ib)
    target_link_libraries(${name} PRIVATE valveflow_ib)
  endif()
endforeach()
# bench_memory runs the valveflow executable of this build on the scenes of this source tree.
if(TARGET bench_memory AND TARGET valveflow)
  target_compile_definitions(bench_memory PRIVATE VALVEFLOW_BINARY_DIR="${PROJECT_BINARY_DIR}"
                                                  VALVEFLOW_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_dependencies(bench_memory valveflow)
endif()
