# One executable per tests/test_<folder>_<header>[_<part>].cpp, all linked with a shared Catch2
# main, the allocation counter and the reference helpers of support/ (compiled once here instead
# of in every test that includes them). Heavy suites are split into parts so that -j2 builds them
# in parallel.

add_library(ctrl_test_support STATIC
  support/allocation_counter.cpp
  support/catch_main.cpp
  support/condensation.cpp
  support/lqr_random_matrices.cpp
  support/lqr_reference.cpp
  support/qp_kkt.cpp
  support/riccati_iteration.cpp)
target_link_libraries(ctrl_test_support PUBLIC ctrl::ctrl Catch2::Catch2)
target_include_directories(ctrl_test_support PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}")
target_compile_options(ctrl_test_support PUBLIC
  -include "${CMAKE_CURRENT_SOURCE_DIR}/support/eigen_test_config.hpp")
target_compile_definitions(ctrl_test_support PUBLIC
  CTRL_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")
ctrl_set_warnings(ctrl_test_support)
# Catch2's own runner (its session and reporters, no ctrl code) is the third heaviest file of an
# optimized build: 13.5 user-s and 505 MB at -O2, 7.6 s and 447 MB at -O0; every test program
# together runs in about a second either way.
set_source_files_properties(support/catch_main.cpp PROPERTIES COMPILE_OPTIONS -O0)

# The two slowest tests of an unoptimized build (the sanitizers' -O0: 83 s and 51 s, about 1 s at
# -O2) build at -O1 there, which the sanitizers support in full: 9 s and 3 s, for 11 s and 5 s
# more of compiling. They still start first, so that ctest -j2 runs the others beside them.
set(CTRL_SLOW_UNOPTIMIZED_TESTS test_mpc_linear_mpc_sizes test_ilqr_constrained_ilqr_unconstrained)

# With CTRL_TEST_PCH, Catch2 and Eigen (after the force-included test configuration) are parsed
# once into a precompiled header that every test at the common flags reuses. Only the sanitizer
# build (clang++) uses it: under g++ it makes each file slower and heavier (test_lqr_are 10.2 ->
# 10.5 user-s and 593 -> 611 MB), and the default build measures both.
if(CTRL_TEST_PCH)
  target_precompile_headers(ctrl_test_support PRIVATE <catch2/catch.hpp> <Eigen/Dense>)
  set_source_files_properties(support/catch_main.cpp PROPERTIES SKIP_PRECOMPILE_HEADERS ON)
endif()

file(GLOB CTRL_TEST_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp")
foreach(source IN LISTS CTRL_TEST_SOURCES)
  get_filename_component(name "${source}" NAME_WE)
  add_executable(${name} "${source}")
  target_link_libraries(${name} PRIVATE ctrl_test_support)
  ctrl_set_warnings(${name})
  add_test(NAME ${name} COMMAND ${name})
  if(CTRL_TEST_PCH AND NOT name IN_LIST CTRL_SLOW_UNOPTIMIZED_TESTS)
    target_precompile_headers(${name} REUSE_FROM ctrl_test_support)
  endif()
endforeach()

foreach(slow IN LISTS CTRL_SLOW_UNOPTIMIZED_TESTS)
  target_compile_options(${slow} PRIVATE $<$<CONFIG:Debug>:-O1>)
  set_tests_properties(${slow} PROPERTIES COST 100)
endforeach()

# The fuzz targets, replaying their seed corpora (regression inputs included) as tests.
if(CTRL_FUZZ_REPLAY AND NOT CTRL_FUZZ)
  add_subdirectory(fuzz)
endif()
