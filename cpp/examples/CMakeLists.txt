# The examples are a separate project that uses fpid the way any other would: from an installed package.
#
#   cmake --install <fpid build dir> --prefix <prefix>
#   cmake -S cpp/examples -B build/examples -DCMAKE_PREFIX_PATH=<prefix>
#   cmake --build build/examples
cmake_minimum_required(VERSION 3.18)
project(fpid_examples LANGUAGES CXX)

find_package(fpid CONFIG REQUIRED)

foreach(name 01_paper_flc 02_rollout 03_tune)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE fpid::fpid)
  if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
    target_compile_options(${name} PRIVATE -Wall -Wextra)
  endif()
endforeach()
