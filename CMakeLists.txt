cmake_minimum_required(VERSION 3.16)
project(ctrl VERSION 0.1.0 DESCRIPTION "Header-only closed-loop control on Eigen" LANGUAGES CXX)

if(CMAKE_SOURCE_DIR STREQUAL PROJECT_SOURCE_DIR)
  set(CTRL_IS_TOP_LEVEL ON)
else()
  set(CTRL_IS_TOP_LEVEL OFF)
endif()

option(CTRL_BUILD_TESTS "Build the ctrl test suite" ${CTRL_IS_TOP_LEVEL})
option(CTRL_BUILD_EXAMPLES "Build the ctrl examples and the demo target" ${CTRL_IS_TOP_LEVEL})
option(CTRL_BUILD_BENCHMARKS "Build the ctrl benchmarks (needs Google Benchmark)" OFF)
option(CTRL_FETCH_DEPS "Fetch Eigen and Catch2 with FetchContent when they are not installed" OFF)
option(CTRL_WARNINGS_AS_ERRORS "Build ctrl's own targets with -Werror" ${CTRL_IS_TOP_LEVEL})
option(CTRL_INSTALL "Generate ctrl's install rules" ${CTRL_IS_TOP_LEVEL})
option(CTRL_FUZZ "Build the fuzz targets of tests/fuzz with libFuzzer (clang++ only)" OFF)
option(CTRL_FUZZ_REPLAY "Replay the fuzz targets' corpora as tests in the test suite" ON)
option(CTRL_TEST_PCH "Precompile Catch2 and Eigen once for all tests (the sanitizer build's)" OFF)
option(CTRL_COMPILE_REPORT
  "Log the user time and peak memory of every compile to compile_report.txt (needs /usr/bin/time)"
  OFF)

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
include(CtrlDependencies)
ctrl_find_eigen()

include(GNUInstallDirs)

add_library(ctrl INTERFACE)
add_library(ctrl::ctrl ALIAS ctrl)
target_include_directories(ctrl INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(ctrl INTERFACE cxx_std_17)
target_link_libraries(ctrl INTERFACE Eigen3::Eigen)

# Warning flags for ctrl's own tests, examples and benchmarks (never imposed on users).
function(ctrl_set_warnings target)
  if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
    target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow)
    if(CTRL_WARNINGS_AS_ERRORS)
      target_compile_options(${target} PRIVATE -Werror)
    endif()
  endif()
endfunction()

# The per-file compile log that bench/compile_cost.sh --report checks: every compile of ctrl's own
# tests, examples and benchmarks runs under /usr/bin/time.
if(CTRL_COMPILE_REPORT)
  file(REMOVE "${CMAKE_BINARY_DIR}/compile_report.txt")
  set(CMAKE_CXX_COMPILER_LAUNCHER
    "${CMAKE_CURRENT_SOURCE_DIR}/bench/compile_cost/record.sh;${CMAKE_BINARY_DIR}/compile_report.txt")
endif()

if(CTRL_BUILD_TESTS)
  enable_testing()
  ctrl_find_catch2()
  add_subdirectory(tests)
endif()

if(CTRL_FUZZ)
  add_subdirectory(tests/fuzz)
endif()

if(CTRL_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()

if(CTRL_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()

if(CTRL_INSTALL)
  include(CMakePackageConfigHelpers)
  set(CTRL_CMAKE_DIR "${CMAKE_INSTALL_DATADIR}/cmake/ctrl")
  install(TARGETS ctrl EXPORT ctrlTargets)
  install(DIRECTORY include/ DESTINATION "${CMAKE_INSTALL_INCLUDEDIR}")
  install(EXPORT ctrlTargets NAMESPACE ctrl:: DESTINATION "${CTRL_CMAKE_DIR}")
  configure_package_config_file(cmake/ctrlConfig.cmake.in
    "${CMAKE_CURRENT_BINARY_DIR}/ctrlConfig.cmake" INSTALL_DESTINATION "${CTRL_CMAKE_DIR}")
  write_basic_package_version_file("${CMAKE_CURRENT_BINARY_DIR}/ctrlConfigVersion.cmake"
    COMPATIBILITY SameMinorVersion ARCH_INDEPENDENT)
  install(FILES "${CMAKE_CURRENT_BINARY_DIR}/ctrlConfig.cmake"
                "${CMAKE_CURRENT_BINARY_DIR}/ctrlConfigVersion.cmake"
          DESTINATION "${CTRL_CMAKE_DIR}")
  install(FILES LICENSE DESTINATION "${CMAKE_INSTALL_DATADIR}/doc/ctrl")
endif()
