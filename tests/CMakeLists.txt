# Every tests/<layer>/test_*.cpp is a GoogleTest executable run on one rank; every
# tests/<layer>/mpi_test_*.cpp is run on 2 ranks through mpiexec. Both use tests/support/mpi_main.cpp,
# which initializes MPI, prints on rank 0 only and fails a test that failed on any rank.
include(GoogleTest)
add_library(valveflow_test_main STATIC support/mpi_main.cpp)
target_link_libraries(valveflow_test_main PUBLIC GTest::gtest MPI::MPI_C)
target_include_directories(valveflow_test_main PRIVATE ${PROJECT_SOURCE_DIR})  # amr/SanitizerOptions.h

set(VALVEFLOW_TEST_ENV "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;OMP_NUM_THREADS=1;OPENBLAS_NUM_THREADS=1;OMPI_MCA_rmaps_base_oversubscribe=1")
if(VALVEFLOW_SANITIZE)
  list(APPEND VALVEFLOW_TEST_ENV
       "LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/support/lsan.supp:fast_unwind_on_malloc=0"
       "UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1"
       "ASAN_OPTIONS=detect_leaks=1")
endif()

function(valveflow_add_tests layer_dir libs)
  file(GLOB serial CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${layer_dir}/test_*.cpp)
  file(GLOB parallel CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${layer_dir}/mpi_test_*.cpp)
  foreach(src IN LISTS serial parallel)
    get_filename_component(name ${src} NAME_WE)
    add_executable(${name} ${src})
    target_link_libraries(${name} PRIVATE ${libs} valveflow_test_main valveflow_warnings)
    target_compile_definitions(${name} PRIVATE VALVEFLOW_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                               VALVEFLOW_BINARY_DIR="${PROJECT_BINARY_DIR}")
    # The environment travels in the launcher, not in the tests' ENVIRONMENT property: test discovery
    # (at ctest time) runs the launcher too but does not see ENVIRONMENT, and gtest_discover_tests
    # (CMake 3.25) splits a list-valued property into separate arguments, so that only its first
    # variable would reach the test.
    if(name MATCHES "^mpi_")
      set_target_properties(${name} PROPERTIES CROSSCOMPILING_EMULATOR
        "${CMAKE_COMMAND};-E;env;${VALVEFLOW_TEST_ENV};${MPIEXEC_EXECUTABLE};--oversubscribe;-n;2")
      gtest_discover_tests(${name} DISCOVERY_MODE PRE_TEST TEST_PREFIX "np2." DISCOVERY_TIMEOUT 60
                           PROPERTIES PROCESSORS 2 TIMEOUT 300)
    else()
      set_target_properties(${name} PROPERTIES CROSSCOMPILING_EMULATOR
        "${CMAKE_COMMAND};-E;env;${VALVEFLOW_TEST_ENV}")
      # test_*_long.cpp: runs of many minutes, labelled `long`; they skip unless VALVEFLOW_LONG_TESTS=1
      # (README, "Long tests").
      set(props TIMEOUT 300)
      if(name MATCHES "_long$")
        set(props TIMEOUT 5400 LABELS long)
      endif()
      gtest_discover_tests(${name} DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 60 PROPERTIES ${props})
    endif()
  endforeach()
endfunction()

valveflow_add_tests(amr valveflow_amr)
if(TARGET valveflow_fluid)
  valveflow_add_tests(fluid valveflow_fluid)
endif()
if(TARGET valveflow_ib)
  valveflow_add_tests(ib valveflow_ib)
endif()
if(TARGET valveflow_models)
  valveflow_add_tests(models valveflow_models)
endif()
if(TARGET valveflow_driver_lib)
  valveflow_add_tests(drivers valveflow_driver_lib)
endif()
