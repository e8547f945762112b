# fpid_bench: microbenchmarks of the C++ core on Google Benchmark (configure with -DFPID_BUILD_BENCH=ON; Debian:
# libbenchmark-dev). Only this option needs it: `pip install .` and the tests never look for it.
find_package(benchmark CONFIG REQUIRED)

# Every bench_*.cpp registers its benchmarks into the one executable (bench_main.cpp holds main).
file(GLOB FPID_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp)
add_executable(fpid_bench ${FPID_BENCH_SOURCES})
target_link_libraries(fpid_bench PRIVATE fpid benchmark::benchmark)
target_compile_options(fpid_bench PRIVATE -Wall -Wextra)
target_compile_definitions(fpid_bench PRIVATE FPID_GBENCH_VERSION="${benchmark_VERSION}")
message(STATUS "fpid_bench: Google Benchmark ${benchmark_VERSION}")

if(FPID_BUILD_TESTS)
  # Smoke run: every benchmark once, briefly, so a broken benchmark fails ctest. No timing is checked.
  add_test(NAME fpid_bench_smoke COMMAND fpid_bench --benchmark_repetitions=1 --benchmark_min_time=0.01)
endif()
