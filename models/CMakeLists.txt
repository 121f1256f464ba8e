# models/: reduced models of the circulation (boundary models), structure builders and their
# registries. Every .cpp here is part of the library.
file(GLOB VALVEFLOW_MODELS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(valveflow_models ${VALVEFLOW_MODELS_SOURCES})
target_include_directories(valveflow_models PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(valveflow_models PUBLIC valveflow_fluid valveflow_ib PRIVATE fmt::fmt Eigen3::Eigen valveflow_warnings)
