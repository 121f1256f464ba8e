# fluid/: incompressible Navier–Stokes on the hierarchy. Every .cpp here is part of the library.
file(GLOB VALVEFLOW_FLUID_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
if(VALVEFLOW_FLUID_SOURCES)
  add_library(valveflow_fluid ${VALVEFLOW_FLUID_SOURCES})
  target_link_libraries(valveflow_fluid PUBLIC valveflow_amr HYPRE::HYPRE PRIVATE valveflow_warnings)
endif()
# The advection kernels select between face states (upwind) with comparisons that GCC will not
# evaluate speculatively while floating-point traps are assumed possible, which keeps their loops
# from vectorizing; no code here enables traps, and the option changes no result.
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/Advection.cpp PROPERTIES COMPILE_OPTIONS -fno-trapping-math)
