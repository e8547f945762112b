// A small stand-in for Google Benchmark, used when find_package(benchmark) does not find it.
//
// It implements only the subset of the Google Benchmark API that the fpid benchmarks use, with the same
// spelling, so each bench_*.cpp compiles unchanged against either backend:
//   benchmark::State        range-for loop, range(i), iterations(), SetItemsProcessed(), SetLabel()
//   benchmark::DoNotOptimize(x), benchmark::ClobberMemory()
//   BENCHMARK(fn)->Arg(a)->Args({a, b})->ArgName(s)->ArgNames({...})->Unit(u)->UseRealTime()->MinTime(s)
//                ->ComputeStatistics(name, fn)
// and these flags: --benchmark_filter=REGEX, --benchmark_repetitions=N, --benchmark_min_time=S (seconds,
// "0.5" or "0.5s"), --benchmark_format=console|json, --benchmark_list_tests,
// --benchmark_display_aggregates_only=true|false (accepted; only aggregates are shown on the console).
//
// Method: each benchmark is calibrated (iterations grow until one run lasts min_time), then run
// `repetitions` times at that iteration count. The console shows median, min and spread ((max-min)/median)
// of the per-iteration time over the runs; the JSON has the same layout as Google Benchmark's (one
// "iteration" entry per run plus "aggregate" entries mean, median, stddev, cv and any custom statistic), so
// bench/compare_peers.py reads either.
#pragma once

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <functional>
#include <initializer_list>
#include <memory>
#include <regex>
#include <string>
#include <thread>
#include <vector>

namespace benchmark {

using IterationCount = std::int64_t;
enum TimeUnit { kNanosecond, kMicrosecond, kMillisecond, kSecond };
typedef double(StatisticsFunc)(const std::vector<double>&);

// Keeps `value` alive and opaque to the optimiser without emitting any instruction.
template <class T>
inline void DoNotOptimize(const T& value) {
#if defined(__GNUC__) || defined(__clang__)
    asm volatile("" : : "r,m"(value) : "memory");
#else
    static volatile const void* sink;
    sink = &value;
#endif
}
template <class T>
inline void DoNotOptimize(T& value) {
#if defined(__GNUC__) || defined(__clang__)
    asm volatile("" : "+r,m"(value) : : "memory");
#else
    static volatile void* sink;
    sink = &value;
#endif
}
inline void ClobberMemory() {
#if defined(__GNUC__) || defined(__clang__)
    asm volatile("" : : : "memory");
#endif
}

namespace mini {
// CPU time of the calling thread in [s]; Google Benchmark's cpu_time is per thread as well.
inline double thread_cpu_seconds() {
#if defined(CLOCK_THREAD_CPUTIME_ID)
    timespec ts{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
#else
    return static_cast<double>(std::clock()) / CLOCKS_PER_SEC;
#endif
}
}  // namespace mini

class State {
public:
    struct
#if defined(__GNUC__) || defined(__clang__)
        __attribute__((unused))
#endif
        Value {
    };
    // The loop condition is a single decrement-and-compare so the harness adds almost nothing per iteration.
    struct Iterator {
        State* state;
        IterationCount left;
        Value operator*() const { return {}; }
        Iterator& operator++() {
            --left;
            return *this;
        }
        bool operator!=(const Iterator&) {
            if (left != 0) return true;
            state->stop();
            return false;
        }
    };

    State(IterationCount max_iterations, std::vector<std::int64_t> args)
        : max_iterations_(max_iterations), args_(std::move(args)) {}

    Iterator begin() {
        start();
        return {this, max_iterations_};
    }
    Iterator end() { return {this, 0}; }

    std::int64_t range(std::size_t i = 0) const { return args_.at(i); }
    IterationCount iterations() const { return max_iterations_; }
    void SetItemsProcessed(std::int64_t items) { items_ = items; }
    void SetLabel(const std::string& label) { label_ = label; }

    double real_seconds() const { return real_; }
    double cpu_seconds() const { return cpu_; }
    std::int64_t items() const { return items_; }
    const std::string& label() const { return label_; }

private:
    void start() {
        cpu0_ = mini::thread_cpu_seconds();
        t0_ = std::chrono::steady_clock::now();
    }
    void stop() {
        const auto t1 = std::chrono::steady_clock::now();
        cpu_ = mini::thread_cpu_seconds() - cpu0_;
        real_ = std::chrono::duration<double>(t1 - t0_).count();
    }

    IterationCount max_iterations_;
    std::vector<std::int64_t> args_;
    std::chrono::steady_clock::time_point t0_{};
    double cpu0_ = 0.0, real_ = 0.0, cpu_ = 0.0;
    std::int64_t items_ = 0;
    std::string label_;
};

namespace internal {

class Benchmark {
public:
    Benchmark(std::string name, void (*fn)(State&)) : name_(std::move(name)), fn_(fn) {}

    Benchmark* Arg(std::int64_t a) { return Args({a}); }
    Benchmark* Args(const std::vector<std::int64_t>& a) {
        arg_sets_.push_back(a);
        return this;
    }
    Benchmark* ArgName(const std::string& n) { return ArgNames({n}); }
    Benchmark* ArgNames(const std::vector<std::string>& n) {
        arg_names_ = n;
        return this;
    }
    Benchmark* Unit(TimeUnit u) {
        unit_ = u;
        return this;
    }
    Benchmark* UseRealTime() {
        real_time_ = true;
        return this;
    }
    Benchmark* MinTime(double seconds) {
        min_time_ = seconds;
        return this;
    }
    Benchmark* ComputeStatistics(const std::string& name, StatisticsFunc* fn) {
        statistics_.push_back({name, fn});
        return this;
    }

    // One entry per registered argument set, named as Google Benchmark names them.
    struct Instance {
        std::string name;
        std::vector<std::int64_t> args;
        const Benchmark* family;
    };
    std::vector<Instance> instances() const {
        std::vector<Instance> out;
        std::vector<std::vector<std::int64_t>> sets = arg_sets_;
        if (sets.empty()) sets.push_back({});
        for (const auto& s : sets) {
            std::string n = name_;
            for (std::size_t i = 0; i < s.size(); ++i) {
                n += "/";
                if (i < arg_names_.size() && !arg_names_[i].empty()) n += arg_names_[i] + ":";
                n += std::to_string(s[i]);
            }
            if (real_time_) n += "/real_time";
            out.push_back({n, s, this});
        }
        return out;
    }

    void (*fn() const)(State&) { return fn_; }
    TimeUnit unit() const { return unit_; }
    bool real_time() const { return real_time_; }
    double min_time() const { return min_time_; }
    const std::vector<std::pair<std::string, StatisticsFunc*>>& statistics() const { return statistics_; }

private:
    std::string name_;
    void (*fn_)(State&);
    std::vector<std::vector<std::int64_t>> arg_sets_;
    std::vector<std::string> arg_names_;
    TimeUnit unit_ = kNanosecond;
    bool real_time_ = false;
    double min_time_ = -1.0;  // < 0: the --benchmark_min_time flag
    std::vector<std::pair<std::string, StatisticsFunc*>> statistics_;
};

inline std::vector<std::unique_ptr<Benchmark>>& registry() {
    static std::vector<std::unique_ptr<Benchmark>> r;
    return r;
}
inline Benchmark* RegisterBenchmarkInternal(Benchmark* b) {
    registry().emplace_back(b);
    return b;
}

struct Options {
    std::string filter = ".";
    int repetitions = 1;
    double min_time = 0.5;  // [s] per run, as Google Benchmark's default
    bool json = false;
    bool list = false;
};

inline const char* unit_name(TimeUnit u) {
    switch (u) {
        case kNanosecond: return "ns";
        case kMicrosecond: return "us";
        case kMillisecond: return "ms";
        default: return "s";
    }
}
inline double unit_scale(TimeUnit u) {  // seconds -> unit
    switch (u) {
        case kNanosecond: return 1e9;
        case kMicrosecond: return 1e6;
        case kMillisecond: return 1e3;
        default: return 1.0;
    }
}

inline double mean_of(const std::vector<double>& v) {
    double s = 0.0;
    for (double x : v) s += x;
    return v.empty() ? 0.0 : s / static_cast<double>(v.size());
}
inline double median_of(std::vector<double> v) {
    if (v.empty()) return 0.0;
    std::sort(v.begin(), v.end());
    const std::size_t n = v.size();
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}
inline double stddev_of(const std::vector<double>& v) {
    if (v.size() < 2) return 0.0;
    const double m = mean_of(v);
    double s = 0.0;
    for (double x : v) s += (x - m) * (x - m);
    return std::sqrt(s / static_cast<double>(v.size() - 1));
}

inline std::string json_escape(const std::string& s) {
    std::string o;
    for (char c : s) {
        if (c == '"' || c == '\\') o += '\\';
        o += c;
    }
    return o;
}

struct RunResult {
    double real_per_iter, cpu_per_iter;  // [s]
    IterationCount iterations;
    std::int64_t items;
    std::string label;
};

inline RunResult run_once(const Benchmark::Instance& inst, IterationCount iters) {
    State st(iters, inst.args);
    inst.family->fn()(st);
    const double n = static_cast<double>(iters);
    return {st.real_seconds() / n, st.cpu_seconds() / n, iters, st.items(), st.label()};
}

// Grow the iteration count as Google Benchmark does until one run lasts min_time.
inline IterationCount calibrate(const Benchmark::Instance& inst, double min_time) {
    IterationCount iters = 1;
    for (;;) {
        const RunResult r = run_once(inst, iters);
        const double t = (inst.family->real_time() ? r.real_per_iter : r.cpu_per_iter) * static_cast<double>(iters);
        if (t >= min_time || iters >= (IterationCount{1} << 40)) return iters;
        const double factor = t > 0.0 ? std::min(10.0, 1.4 * min_time / t) : 10.0;
        iters = std::max(iters + 1, static_cast<IterationCount>(static_cast<double>(iters) * factor));
    }
}

inline bool parse_flag(const std::string& arg, const char* name, std::string& value) {
    const std::string prefix = std::string("--") + name + "=";
    if (arg.compare(0, prefix.size(), prefix) != 0) return false;
    value = arg.substr(prefix.size());
    return true;
}

inline int run_main(int argc, char** argv) {
    Options o;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        std::string v;
        if (parse_flag(a, "benchmark_filter", v)) {
            o.filter = v;
        } else if (parse_flag(a, "benchmark_repetitions", v)) {
            o.repetitions = std::max(1, std::atoi(v.c_str()));
        } else if (parse_flag(a, "benchmark_min_time", v)) {
            if (!v.empty() && v.back() == 's') v.pop_back();
            o.min_time = std::atof(v.c_str());
        } else if (parse_flag(a, "benchmark_format", v)) {
            o.json = v == "json";
        } else if (parse_flag(a, "benchmark_display_aggregates_only", v) ||
                   parse_flag(a, "benchmark_report_aggregates_only", v)) {
        } else if (a == "--benchmark_list_tests" || a == "--benchmark_list_tests=true") {
            o.list = true;
        } else {
            std::fprintf(stderr, "error: unrecognized command-line flag: %s\n", a.c_str());
            return 1;
        }
    }
    std::regex filter;
    try {
        filter = std::regex(o.filter);
    } catch (const std::regex_error&) {
        std::fprintf(stderr, "error: invalid --benchmark_filter regex '%s'\n", o.filter.c_str());
        return 1;
    }
    std::vector<Benchmark::Instance> selected;
    for (const auto& b : registry())
        for (const auto& inst : b->instances())
            if (std::regex_search(inst.name, filter)) selected.push_back(inst);
    if (o.list) {
        for (const auto& inst : selected) std::printf("%s\n", inst.name.c_str());
        return 0;
    }

    std::string json_entries;
    auto add_json = [&](const std::string& body) {
        if (!json_entries.empty()) json_entries += ",\n";
        json_entries += "    {" + body + "}";
    };
    if (!o.json)
        std::printf("fpid chrono harness (Google Benchmark not found): %d run(s) of >= %.3g s each\n%-44s %12s %12s %8s %5s %12s %14s\n",
                    o.repetitions, o.min_time, "Benchmark", "median", "min", "spread", "runs", "iter/run",
                    "items/s");
    for (const auto& inst : selected) {
        const Benchmark& fam = *inst.family;
        const double min_time = fam.min_time() > 0.0 ? fam.min_time() : o.min_time;
        const IterationCount iters = calibrate(inst, min_time);
        std::vector<double> real, cpu, rate;
        std::string label;
        const double scale = unit_scale(fam.unit());
        for (int r = 0; r < o.repetitions; ++r) {
            const RunResult res = run_once(inst, iters);
            real.push_back(res.real_per_iter * scale);
            cpu.push_back(res.cpu_per_iter * scale);
            const double secs = (fam.real_time() ? res.real_per_iter : res.cpu_per_iter) * static_cast<double>(iters);
            rate.push_back(res.items > 0 && secs > 0 ? static_cast<double>(res.items) / secs : 0.0);
            label = res.label;
            char buf[512];
            std::snprintf(buf, sizeof buf,
                          "\"name\": \"%s\", \"run_name\": \"%s\", \"run_type\": \"iteration\", \"repetitions\": %d, "
                          "\"repetition_index\": %d, \"threads\": 1, \"iterations\": %lld, \"real_time\": %.9g, "
                          "\"cpu_time\": %.9g, \"time_unit\": \"%s\"",
                          json_escape(inst.name).c_str(), json_escape(inst.name).c_str(), o.repetitions, r,
                          static_cast<long long>(iters), real.back(), cpu.back(), unit_name(fam.unit()));
            std::string body = buf;
            if (rate.back() > 0) body += ", \"items_per_second\": " + std::to_string(rate.back());
            if (!label.empty()) body += ", \"label\": \"" + json_escape(label) + "\"";
            add_json(body);
        }
        std::vector<std::pair<std::string, StatisticsFunc*>> stats = {
            {"mean", +[](const std::vector<double>& v) { return mean_of(v); }},
            {"median", +[](const std::vector<double>& v) { return median_of(v); }},
            {"stddev", +[](const std::vector<double>& v) { return stddev_of(v); }},
            {"cv", +[](const std::vector<double>& v) { return mean_of(v) > 0 ? stddev_of(v) / mean_of(v) : 0.0; }},
        };
        for (const auto& s : fam.statistics()) stats.push_back(s);
        if (o.repetitions > 1) {
            for (const auto& s : stats) {
                char buf[512];
                const bool ratio = s.first == "cv";
                std::snprintf(buf, sizeof buf,
                              "\"name\": \"%s_%s\", \"run_name\": \"%s\", \"run_type\": \"aggregate\", "
                              "\"repetitions\": %d, \"threads\": 1, \"aggregate_name\": \"%s\", \"aggregate_unit\": "
                              "\"%s\", \"iterations\": %d, \"real_time\": %.9g, \"cpu_time\": %.9g, \"time_unit\": \"%s\"",
                              json_escape(inst.name).c_str(), s.first.c_str(), json_escape(inst.name).c_str(),
                              o.repetitions, s.first.c_str(), ratio ? "percentage" : "time", o.repetitions,
                              s.second(real), s.second(cpu), unit_name(fam.unit()));
                std::string body = buf;
                if (!ratio && rate.front() > 0) body += ", \"items_per_second\": " + std::to_string(s.second(rate));
                add_json(body);
            }
        }
        if (!o.json) {
            const std::vector<double>& t = fam.real_time() ? real : cpu;
            const double med = median_of(t);
            const double lo = *std::min_element(t.begin(), t.end()), hi = *std::max_element(t.begin(), t.end());
            char med_s[32], min_s[32], rate_s[32] = "";
            std::snprintf(med_s, sizeof med_s, "%.4g %s", med, unit_name(fam.unit()));
            std::snprintf(min_s, sizeof min_s, "%.4g %s", lo, unit_name(fam.unit()));
            if (median_of(rate) > 0) std::snprintf(rate_s, sizeof rate_s, "%.4g", median_of(rate));
            std::printf("%-44s %12s %12s %7.1f%% %5d %12lld %14s %s\n", inst.name.c_str(), med_s, min_s,
                        med > 0 ? 100.0 * (hi - lo) / med : 0.0, o.repetitions, static_cast<long long>(iters), rate_s,
                        label.c_str());
            std::fflush(stdout);
        }
    }
    if (o.json) {
        const unsigned cpus = std::thread::hardware_concurrency();
        std::printf("{\n  \"context\": {\"library\": \"fpid-chrono-harness\", \"fpid_bench_backend\": \"fpid chrono harness\", \"num_cpus\": %u, \"repetitions\": %d, "
                    "\"min_time\": %.6g},\n  \"benchmarks\": [\n%s\n  ]\n}\n",
                    cpus, o.repetitions, o.min_time, json_entries.c_str());
    }
    return 0;
}

}  // namespace internal

inline void Initialize(int*, char**) {}
inline int RunMain(int argc, char** argv) { return internal::run_main(argc, argv); }

}  // namespace benchmark

#define FPID_MINIBENCH_CAT2(a, b) a##b
#define FPID_MINIBENCH_CAT(a, b) FPID_MINIBENCH_CAT2(a, b)
#define BENCHMARK(fn)                                                                                 \
    static ::benchmark::internal::Benchmark* FPID_MINIBENCH_CAT(fpid_minibench_, __LINE__) [[maybe_unused]] = \
        ::benchmark::internal::RegisterBenchmarkInternal(new ::benchmark::internal::Benchmark(#fn, fn))
