# One doctest executable, and one ctest entry, per test file; doctest's runner is compiled once for all.
find_package(doctest 2.4 CONFIG REQUIRED)
add_library(fpid_test_main OBJECT main.cpp)
target_link_libraries(fpid_test_main PUBLIC doctest::doctest)

file(GLOB FPID_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
foreach(src IN LISTS FPID_TEST_SOURCES)
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE fpid fpid_test_main)
  target_compile_options(${name} PRIVATE -Wall -Wextra)
  add_test(NAME ${name} COMMAND ${name})
endforeach()
