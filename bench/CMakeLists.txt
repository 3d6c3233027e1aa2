# One Google Benchmark program per bench/bench_<name>.cpp, optimized and without assertions; the
# .cpp files in bench/<name>/, when there are any, are further translation units of that program
# (a heavy benchmark split so that a parallel build shares it out).
# SLICOT (Debian libslicot-dev), when found with LAPACK and BLAS, is linked as the Riccati peer
# and announced to the sources as CTRL_HAVE_SLICOT.

find_package(benchmark REQUIRED)
find_library(CTRL_SLICOT_LIBRARY slicot)
find_package(LAPACK QUIET)

file(GLOB CTRL_BENCH_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp")
foreach(source IN LISTS CTRL_BENCH_SOURCES)
  get_filename_component(name "${source}" NAME_WE)
  string(REGEX REPLACE "^bench_" "" short "${name}")
  file(GLOB parts CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/${short}/*.cpp")
  add_executable(${name} "${source}" ${parts})
  target_include_directories(${name} PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}")
  target_link_libraries(${name} PRIVATE ctrl::ctrl benchmark::benchmark)
  target_compile_definitions(${name} PRIVATE NDEBUG EIGEN_NO_DEBUG)
  target_compile_options(${name} PRIVATE -O3 -march=native)
  ctrl_set_warnings(${name})
  # GCC 12 flags its own AVX-512 intrinsic headers (the _mm512_undefined_pd idiom) as
  # uninitialized when Eigen's packet code is built with -march=native on such a CPU: a false
  # positive in the compiler's headers, not in ours.
  target_compile_options(${name} PRIVATE
    $<$<CXX_COMPILER_ID:GNU>:-Wno-uninitialized -Wno-maybe-uninitialized>)
  if(CTRL_SLICOT_LIBRARY AND LAPACK_FOUND)
    target_link_libraries(${name} PRIVATE "${CTRL_SLICOT_LIBRARY}" ${LAPACK_LIBRARIES} gfortran)
    target_compile_definitions(${name} PRIVATE CTRL_HAVE_SLICOT)
  endif()
endforeach()
