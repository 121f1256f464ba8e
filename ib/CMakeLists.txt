# ib/: the immersed boundary layer. Header-only so far (the kernels); it links the layers below it.
add_library(valveflow_ib INTERFACE)
target_include_directories(valveflow_ib INTERFACE ${PROJECT_SOURCE_DIR})
target_link_libraries(valveflow_ib INTERFACE valveflow_fluid)
