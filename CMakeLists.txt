cmake_minimum_required(VERSION 3.18)
# pyproject.toml holds the version; the C++ package reads it from there.
file(STRINGS pyproject.toml _fpid_version REGEX "^version = " LIMIT_COUNT 1)
string(REGEX REPLACE "^version = \"([0-9.]+)\".*" "\\1" _fpid_version "${_fpid_version}")
project(fpid VERSION ${_fpid_version} LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release)
endif()

option(FPID_BUILD_TESTS "Build the C++ unit tests (ctest)" OFF)
option(FPID_BUILD_BENCH "Build the C++ microbenchmarks" OFF)
option(FPID_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)

# cmeel-eigen installs its config under <site-packages>/cmeel.prefix, which find_package does not search.
set(_eigen_hints)
foreach(_p IN LISTS CMAKE_PREFIX_PATH)
  list(APPEND _eigen_hints "${_p}/cmeel.prefix")
endforeach()
find_package(Eigen3 3.3 REQUIRED NO_MODULE HINTS ${_eigen_hints})
find_package(Threads REQUIRED)

if(FPID_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()

if(DEFINED SKBUILD)
  include(cmake/fpidStableIncludes.cmake)
  fpid_use_stable_includes(Eigen3::Eigen eigen3)
endif()

# The library (cpp/src) and the Python module (cpp/bindings) are defined in their folders: see
# cmake/fpidStableIncludes.cmake for why that keeps a second `pip install .` from rebuilding them.
add_subdirectory(cpp/src)
if(DEFINED SKBUILD)
  add_subdirectory(cpp/bindings)
else()
  # The wheel carries the _core module alone: the library, its headers and CMake package install only outside it.
  include(cmake/fpidInstall.cmake)
endif()

if(FPID_BUILD_TESTS)
  enable_testing()
  add_subdirectory(cpp/tests)
endif()
if(FPID_BUILD_BENCH)
  add_subdirectory(bench)
endif()
