# One executable per test file; doctest-style minimal harness in test_main.hpp (no external framework needed).
file(GLOB FPID_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
foreach(src IN LISTS FPID_TEST_SOURCES)
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE fpid)
  add_test(NAME ${name} COMMAND ${name})
endforeach()
