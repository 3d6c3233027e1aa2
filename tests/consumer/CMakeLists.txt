# A user's own project that uses ctrl. .ci/run builds it three ways:
#   -DCTRL_CONSUMER_MODE=package      find_package(ctrl) from an install prefix (CMAKE_PREFIX_PATH)
#   -DCTRL_CONSUMER_MODE=subdirectory add_subdirectory of the source tree at CTRL_SOURCE_DIR
#   -DCTRL_CONSUMER_MODE=fetch        FetchContent of the git repository at CTRL_SOURCE_DIR
cmake_minimum_required(VERSION 3.16)
project(ctrl_consumer LANGUAGES CXX)

set(CTRL_CONSUMER_MODE "package" CACHE STRING "How to bring in ctrl: package, subdirectory, fetch")

if(CTRL_CONSUMER_MODE STREQUAL "package")
  find_package(ctrl 0.1 CONFIG REQUIRED)
elseif(CTRL_CONSUMER_MODE STREQUAL "subdirectory")
  add_subdirectory("${CTRL_SOURCE_DIR}" ctrl)
elseif(CTRL_CONSUMER_MODE STREQUAL "fetch")
  include(FetchContent)
  FetchContent_Declare(ctrl GIT_REPOSITORY "${CTRL_SOURCE_DIR}" GIT_TAG HEAD)
  FetchContent_MakeAvailable(ctrl)
else()
  message(FATAL_ERROR "unknown CTRL_CONSUMER_MODE ${CTRL_CONSUMER_MODE}")
endif()

foreach(target IN ITEMS ctrl_test ctrl_demo ctrl_test_support demo)
  if(TARGET ${target})
    message(FATAL_ERROR "ctrl leaked its own target ${target} into a consuming project")
  endif()
endforeach()

add_executable(app main.cpp)
target_link_libraries(app PRIVATE ctrl::ctrl)
