// Timing for the fuzzylite peer programs (fuzzylite_peer.cpp, fuzzylite_rollout.cpp) through Google Benchmark:
// one benchmark run `repetitions` times, each run's iteration count and its wall and process CPU time [s]
// collected by a reporter instead of printed, so the program can print its own JSON for the compare scripts.
#pragma once

#include <benchmark/benchmark.h>

#include <vector>

namespace fpid_peer {

struct RunTimes {
    std::vector<benchmark::IterationCount> iterations;  // per run
    std::vector<double> real_s, cpu_s;                   // per run, all iterations together
};

class Collector : public benchmark::BenchmarkReporter {
public:
    bool ReportContext(const Context&) override { return true; }
    void ReportRuns(const std::vector<Run>& runs) override {
        for (const Run& r : runs) {
            if (r.run_type != Run::RT_Iteration) continue;  // the aggregates are computed by the scripts
            times.iterations.push_back(r.iterations);
            times.real_s.push_back(r.real_accumulated_time);
            times.cpu_s.push_back(r.cpu_accumulated_time);
        }
    }
    RunTimes times;
};

// Runs fn() in a benchmark loop: `repetitions` runs of at least min_time_s seconds each (Google Benchmark
// calibrates the iteration count), or of exactly `iterations` iterations when that is > 0.
template <class Fn>
RunTimes time_runs(const char* name, Fn fn, int repetitions, double min_time_s,
                   benchmark::IterationCount iterations = 0) {
    static char arg0[] = "fpid_peer";
    char* argv[] = {arg0, nullptr};
    int argc = 1;
    benchmark::Initialize(&argc, argv);
    auto* b = benchmark::RegisterBenchmark(name, [fn](benchmark::State& state) mutable {
        for (auto _ : state) fn();
    });
    b->Repetitions(repetitions)->UseRealTime()->MeasureProcessCPUTime();
    if (iterations > 0) b->Iterations(iterations);
    else b->MinTime(min_time_s);
    Collector collector;
    benchmark::RunSpecifiedBenchmarks(&collector);
    benchmark::Shutdown();
    return collector.times;
}

}  // namespace fpid_peer
