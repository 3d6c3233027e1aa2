# The Cortex-M4F firmware of ctrl for QEMU's mps2-an386: one ELF per controller (pid, lqr, mpc,
# ilqr), each running its scenario of scenarios.hpp in float and printing the results through
# semihosting. Configure with the toolchain file:
#   cmake -S embedded -B build/embedded -DCMAKE_TOOLCHAIN_FILE=embedded/arm-none-eabi.cmake
# embedded/run.sh builds, runs and checks everything (docs/embedded.md).

cmake_minimum_required(VERSION 3.25)
project(ctrl_firmware LANGUAGES CXX)

if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE MinSizeRel)
endif()
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)

set(EIGEN3_INCLUDE_DIR /usr/include/eigen3 CACHE PATH "Eigen 3.4's headers")
set(CTRL_ROOT "${CMAKE_CURRENT_SOURCE_DIR}/..")

# Every object: the headers, warnings as errors, one section per function and object so that the
# link drops what no program reaches, the call graph with stack use for embedded/check.py.
add_library(ctrl_firmware_options INTERFACE)
target_include_directories(ctrl_firmware_options SYSTEM INTERFACE "${EIGEN3_INCLUDE_DIR}")
target_include_directories(ctrl_firmware_options INTERFACE "${CTRL_ROOT}/include"
                                                           "${CMAKE_CURRENT_SOURCE_DIR}")
# Eigen puts the temporaries of run-time-sized products (the dense QP's GEMV) on the stack with
# alloca only where it knows alloca (Linux, macOS); elsewhere they go to the heap. Bare metal
# needs the builtin named.
target_compile_definitions(ctrl_firmware_options INTERFACE EIGEN_ALLOCA=__builtin_alloca)
target_compile_options(ctrl_firmware_options INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Werror -Wdouble-promotion -Wno-psabi
  -ffunction-sections -fdata-sections -fno-threadsafe-statics -fno-math-errno
  -fstack-usage -fcallgraph-info=su)
# No heap: every reference to malloc and its kin is redirected to a __wrap_ symbol that no
# program defines, so a reachable allocation (a Dynamic-size Eigen object, std::vector, new) is
# an undefined reference at link time. The MPC and iLQR programs, whose controllers reach the
# heap in code, define them as a construction-time arena (runtime/arena.cpp).
set(CTRL_FIRMWARE_HEAP_FUNCTIONS malloc free calloc realloc memalign aligned_alloc posix_memalign
  _malloc_r _free_r _calloc_r _realloc_r _memalign_r)
set(CTRL_FIRMWARE_WRAP "")
foreach(f IN LISTS CTRL_FIRMWARE_HEAP_FUNCTIONS)
  list(APPEND CTRL_FIRMWARE_WRAP "-Wl,--wrap=${f}")
endforeach()
target_link_options(ctrl_firmware_options INTERFACE
  -T "${CMAKE_CURRENT_SOURCE_DIR}/mps2_an386.ld" -Wl,--gc-sections -Wl,--no-warn-rwx-segments
  ${CTRL_FIRMWARE_WRAP})

add_library(ctrl_firmware_runtime OBJECT runtime/startup.cpp runtime/semihosting.cpp)
target_link_libraries(ctrl_firmware_runtime PUBLIC ctrl_firmware_options)

# One firmware image per program: programs/<name>.cpp and the further sources given.
function(ctrl_firmware name)
  add_executable(${name} programs/${name}.cpp ${ARGN})
  target_link_libraries(${name} PRIVATE ctrl_firmware_runtime ctrl_firmware_options)
  set_target_properties(${name} PROPERTIES SUFFIX ".elf")
  target_link_options(${name} PRIVATE "-Wl,-Map=$<TARGET_FILE_DIR:${name}>/${name}.map")
endfunction()

ctrl_firmware(pid)
ctrl_firmware(lqr)
ctrl_firmware(mpc runtime/arena.cpp)
ctrl_firmware(ilqr runtime/arena.cpp)

# A deliberate `new` in an otherwise heap-free program: it must fail to link. Not part of `all`;
# embedded/run.sh builds it and expects the undefined reference.
ctrl_firmware(heap_probe)
set_target_properties(heap_probe PROPERTIES EXCLUDE_FROM_ALL ON)
