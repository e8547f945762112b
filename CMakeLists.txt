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

# Sources live in one folder per data-flow stage (cpp/src/<stage>/), mirroring cpp/include/fpid/<stage>/.
file(GLOB_RECURSE FPID_SOURCES CONFIGURE_DEPENDS cpp/src/*.cpp)
add_library(fpid STATIC ${FPID_SOURCES})
add_library(fpid::fpid ALIAS fpid)
target_include_directories(fpid PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/cpp/include>)
target_link_libraries(fpid PUBLIC Eigen3::Eigen Threads::Threads)
# Consumers compile the headers too, and they need C++17 (std::optional).
target_compile_features(fpid PUBLIC cxx_std_17)
target_compile_options(fpid PRIVATE -Wall -Wextra $<$<CXX_COMPILER_ID:GNU>:-Wno-psabi>)

if(DEFINED SKBUILD)
  find_package(Python 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
  find_package(pybind11 CONFIG REQUIRED)
  file(GLOB FPID_BINDINGS CONFIGURE_DEPENDS cpp/bindings/*.cpp)
  pybind11_add_module(_core ${FPID_BINDINGS})
  target_link_libraries(_core PRIVATE fpid)
  target_compile_definitions(_core PRIVATE FPID_VERSION="${SKBUILD_PROJECT_VERSION}")
  install(TARGETS _core LIBRARY DESTINATION fpid_core)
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
