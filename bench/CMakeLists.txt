# fpid_bench: microbenchmarks of the C++ core (configure with -DFPID_BUILD_BENCH=ON).
# Google Benchmark is used when find_package finds it (Debian: libbenchmark-dev); otherwise the built-in
# chrono harness (minibench.hpp) runs the same sources. Nothing is downloaded.
set(FPID_BENCH_HARNESS "auto" CACHE STRING "Benchmark backend: auto (Google Benchmark if found), gbench, chrono")
set_property(CACHE FPID_BENCH_HARNESS PROPERTY STRINGS auto gbench chrono)

set(_fpid_gbench OFF)
if(NOT FPID_BENCH_HARNESS STREQUAL "chrono")
  find_package(benchmark CONFIG QUIET)
  if(benchmark_FOUND)
    set(_fpid_gbench ON)
  elseif(FPID_BENCH_HARNESS STREQUAL "gbench")
    message(FATAL_ERROR "FPID_BENCH_HARNESS=gbench but Google Benchmark was not found "
                        "(install libbenchmark-dev or add its prefix to CMAKE_PREFIX_PATH)")
  endif()
endif()

# Every bench_*.cpp registers its benchmarks into the one executable (bench_main.cpp holds main).
file(GLOB FPID_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp)
add_executable(fpid_bench ${FPID_BENCH_SOURCES})
target_link_libraries(fpid_bench PRIVATE fpid)
target_compile_options(fpid_bench PRIVATE -Wall -Wextra)
if(_fpid_gbench)
  target_link_libraries(fpid_bench PRIVATE benchmark::benchmark)
  target_compile_definitions(fpid_bench PRIVATE FPID_BENCH_GBENCH=1 FPID_GBENCH_VERSION="${benchmark_VERSION}")
  message(STATUS "fpid_bench: Google Benchmark ${benchmark_VERSION}")
else()
  target_compile_definitions(fpid_bench PRIVATE FPID_BENCH_GBENCH=0)
  message(STATUS "fpid_bench: built-in chrono harness (Google Benchmark not used)")
endif()

if(FPID_BUILD_TESTS)
  # Smoke run: every benchmark once, briefly, so a broken benchmark fails ctest. No timing is checked.
  add_test(NAME fpid_bench_smoke COMMAND fpid_bench --benchmark_repetitions=1 --benchmark_min_time=0.01)
endif()
