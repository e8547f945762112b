// Entry point of fpid_bench. Without flags it runs every benchmark 10 times and shows only the aggregates
// (median, min, max, ...); any --benchmark_* flag given on the command line overrides these defaults.
#include <cstring>
#include <string>
#include <vector>

#include "bench.hpp"

int main(int argc, char** argv) {
    std::vector<char*> args(argv, argv + argc);
    auto given = [&](const char* flag) {
        for (int i = 1; i < argc; ++i)
            if (std::strncmp(argv[i], flag, std::strlen(flag)) == 0) return true;
        return false;
    };
    // A single run hides the spread that a shared machine produces; ten runs are cheap at the default min_time.
    static char reps[] = "--benchmark_repetitions=10";
    static char aggregates[] = "--benchmark_display_aggregates_only=true";
    if (!given("--benchmark_repetitions")) args.insert(args.begin() + 1, reps);
    if (!given("--benchmark_display_aggregates_only") && !given("--benchmark_report_aggregates_only"))
        args.insert(args.begin() + 1, aggregates);
    int n = static_cast<int>(args.size());
    args.push_back(nullptr);
    benchmark::Initialize(&n, args.data());
    // Google Benchmark's JSON context does not name its own version; compare_peers.py reports this key.
    benchmark::AddCustomContext("fpid_bench_backend", "Google Benchmark " FPID_GBENCH_VERSION);
    // The README states the compiler of the measured build; the JSON context has no field for it.
#if defined(__clang__)
    benchmark::AddCustomContext("compiler", "Clang " __clang_version__);
#elif defined(__GNUC__)
    benchmark::AddCustomContext("compiler", "GCC " __VERSION__);
#elif defined(_MSC_VER)
    benchmark::AddCustomContext("compiler", "MSVC " + std::to_string(_MSC_FULL_VER));
#endif
    if (benchmark::ReportUnrecognizedArguments(n, args.data())) return 1;
    benchmark::RunSpecifiedBenchmarks();
    benchmark::Shutdown();
    return 0;
}
