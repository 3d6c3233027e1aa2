# Finding (or, with CTRL_FETCH_DEPS=ON, fetching) ctrl's dependencies.
include_guard(GLOBAL)
include(FetchContent)

macro(ctrl_find_eigen)
  if(NOT TARGET Eigen3::Eigen)
    find_package(Eigen3 3.4 QUIET NO_MODULE)
    if(NOT Eigen3_FOUND)
      if(CTRL_FETCH_DEPS)
        message(STATUS "ctrl: Eigen 3.4 not found, fetching it")
        set(EIGEN_BUILD_DOC OFF CACHE BOOL "" FORCE)
        set(BUILD_TESTING OFF CACHE BOOL "" FORCE)
        set(EIGEN_BUILD_PKGCONFIG OFF CACHE BOOL "" FORCE)
        FetchContent_Declare(eigen
          GIT_REPOSITORY https://gitlab.com/libeigen/eigen.git
          GIT_TAG 3.4.0
          GIT_SHALLOW TRUE)
        FetchContent_MakeAvailable(eigen)
      else()
        message(FATAL_ERROR "ctrl needs Eigen 3.4: install it (Debian: apt-get install "
                            "libeigen3-dev) or configure with -DCTRL_FETCH_DEPS=ON")
      endif()
    endif()
  endif()
endmacro()

macro(ctrl_find_catch2)
  if(NOT TARGET Catch2::Catch2)
    find_package(Catch2 2.13 QUIET)
    if(NOT Catch2_FOUND)
      if(CTRL_FETCH_DEPS)
        message(STATUS "ctrl: Catch2 2.13 not found, fetching it")
        FetchContent_Declare(catch2
          GIT_REPOSITORY https://github.com/catchorg/Catch2.git
          GIT_TAG v2.13.10
          GIT_SHALLOW TRUE)
        FetchContent_MakeAvailable(catch2)
      else()
        message(FATAL_ERROR "ctrl's tests need Catch2 2.13: install it (Debian: apt-get install "
                            "catch2), configure with -DCTRL_FETCH_DEPS=ON, or turn tests off "
                            "with -DCTRL_BUILD_TESTS=OFF")
      endif()
    endif()
  endif()
endmacro()
