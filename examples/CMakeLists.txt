# One program per examples/<name>.cpp. The demo target runs them all; each writes its CSV into
# ${CTRL_EXAMPLE_OUTPUT_DIR} (given as its first argument) and prints a summary.

set(CTRL_EXAMPLE_OUTPUT_DIR "${CMAKE_BINARY_DIR}/examples/output" CACHE PATH
    "Where the demo target's examples write their CSV")
file(MAKE_DIRECTORY "${CTRL_EXAMPLE_OUTPUT_DIR}")

file(GLOB CTRL_EXAMPLE_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.cpp")
set(run_commands)
foreach(source IN LISTS CTRL_EXAMPLE_SOURCES)
  get_filename_component(name "${source}" NAME_WE)
  add_executable(${name} "${source}")
  target_link_libraries(${name} PRIVATE ctrl::ctrl)
  ctrl_set_warnings(${name})
  list(APPEND run_commands
    COMMAND "${CMAKE_COMMAND}" -E echo "== ${name}"
    COMMAND ${name} "${CTRL_EXAMPLE_OUTPUT_DIR}")
endforeach()

add_custom_target(demo ${run_commands}
  WORKING_DIRECTORY "${CTRL_EXAMPLE_OUTPUT_DIR}"
  COMMENT "Running every example; CSV goes to ${CTRL_EXAMPLE_OUTPUT_DIR}"
  VERBATIM)
