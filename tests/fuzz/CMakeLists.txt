# Fuzz targets: tests/fuzz/fuzz_<name>.cpp, each a libFuzzer entry point that decodes bytes into a
# problem and checks every reported success independently (fuzz_input.cpp and fuzz_stats.cpp are
# their shared decoder and statistics, not targets).
#
# With CTRL_FUZZ=ON (the `fuzz` preset, clang++) each target links libFuzzer, AddressSanitizer
# and UndefinedBehaviorSanitizer: run build/fuzz/tests/fuzz/fuzz_<name> corpus_dir. Otherwise
# each target links replay_main.cpp and ctest replays its seed corpus, corpus/<name>/, which
# holds the regression inputs of every finding.

file(GLOB CTRL_FUZZ_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/fuzz_*.cpp")
# The input decoder and the statistics, compiled once for every target.
set(CTRL_FUZZ_SUPPORT "${CMAKE_CURRENT_SOURCE_DIR}/fuzz_input.cpp"
                      "${CMAKE_CURRENT_SOURCE_DIR}/fuzz_stats.cpp")
list(REMOVE_ITEM CTRL_FUZZ_SOURCES ${CTRL_FUZZ_SUPPORT})
add_library(ctrl_fuzz_support STATIC ${CTRL_FUZZ_SUPPORT})
target_link_libraries(ctrl_fuzz_support PUBLIC ctrl::ctrl)
target_include_directories(ctrl_fuzz_support PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}")
ctrl_set_warnings(ctrl_fuzz_support)
if(CTRL_FUZZ)
  # Instrumented for coverage and the sanitizers as the targets are; libFuzzer's main is linked
  # into the targets alone.
  target_compile_options(ctrl_fuzz_support PRIVATE -fsanitize=fuzzer-no-link,address,undefined
                                                   -fno-sanitize-recover=all)
else()
  # The replay driver, compiled once for every target.
  add_library(ctrl_fuzz_replay_main OBJECT replay_main.cpp)
  ctrl_set_warnings(ctrl_fuzz_replay_main)
endif()
foreach(source IN LISTS CTRL_FUZZ_SOURCES)
  get_filename_component(name "${source}" NAME_WE)
  string(REPLACE "fuzz_" "" corpus "${name}")
  if(CTRL_FUZZ)
    add_executable(${name} "${source}")
    target_compile_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined
                                           -fno-sanitize-recover=all)
    target_link_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
  else()
    add_executable(${name} "${source}")
    target_link_libraries(${name} PRIVATE ctrl_fuzz_replay_main)
    add_test(NAME ${name}_corpus
             COMMAND ${name} "${CMAKE_CURRENT_SOURCE_DIR}/corpus/${corpus}")
  endif()
  target_link_libraries(${name} PRIVATE ctrl_fuzz_support)
  ctrl_set_warnings(${name})
endforeach()
