# ib/: the immersed boundary layer. Every .cpp here is part of the library; it links the layers below.
file(GLOB VALVEFLOW_IB_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(valveflow_ib ${VALVEFLOW_IB_SOURCES})
target_include_directories(valveflow_ib PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(valveflow_ib PUBLIC valveflow_fluid PRIVATE fmt::fmt valveflow_warnings)
