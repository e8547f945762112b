// Closed-loop microbenchmarks: one rollout of each paper path, the population cost an optimizer calls, and
// one firefly generation on that cost.
//
// The references are the paper's (Mohamed & Abbas, Eq. 34-39) sampled here exactly as
// fpid_core.trajectories.infinity() / star() sample them (dt = 0.1, chord heading of Eq. 36/39, analytic
// speeds), so these benchmarks need no Python. The fuzzy PID gains are one fixed stable vector (kTunedGains):
// a rollout that diverged would stop early and time less work, so every benchmark checks it ran to the end.
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <vector>

#include "bench.hpp"
#include "fpid/control/controllers.hpp"
#include "fpid/fuzzy/presets.hpp"
#include "fpid/optimize/firefly.hpp"
#include "fpid/rollout/population.hpp"
#include "fpid/rollout/rollout.hpp"

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDt = 0.1;  // [s], the paper's step

// One stable gain vector (see the file for where it comes from); any would do, only the work is timed.
constexpr std::array<double, 24> kTunedGains = {
#include "tuned_gains.inc"
};

// x = cx + ax sin(wx t), y = ay sin(wy t), with heading = unwrapped backward chord (sample 0 takes the chord to
// sample 1) shifted to the 2 pi branch nearest `branch`; v and omega from the analytic derivatives.
fpid::Reference lissajous(double ax, double ay, double cx, double wx, double wy, double duration, double branch) {
    fpid::Reference r;
    const std::size_t n = static_cast<std::size_t>(std::floor(duration / kDt + 1e-9)) + 1;
    for (std::size_t k = 0; k < n; ++k) {
        const double t = static_cast<double>(k) * kDt;
        const double dx = ax * wx * std::cos(wx * t), dy = ay * wy * std::cos(wy * t);
        const double ddx = -ax * wx * wx * std::sin(wx * t), ddy = -ay * wy * wy * std::sin(wy * t);
        const double v = std::hypot(dx, dy);
        r.t.push_back(t);
        r.x.push_back(cx + ax * std::sin(wx * t));
        r.y.push_back(ay * std::sin(wy * t));
        r.v.push_back(v);
        r.omega.push_back((dx * ddy - dy * ddx) / (v * v));
    }
    r.theta.resize(n);
    for (std::size_t k = 1; k < n; ++k) r.theta[k] = std::atan2(r.y[k] - r.y[k - 1], r.x[k] - r.x[k - 1]);
    r.theta[0] = r.theta[1];
    for (std::size_t k = 1; k < n; ++k) {  // unwrap
        double d = r.theta[k] - r.theta[k - 1];
        d -= 2 * kPi * std::round(d / (2 * kPi));
        r.theta[k] = r.theta[k - 1] + d;
    }
    const double shift = 2 * kPi * std::round((branch - r.theta[0]) / (2 * kPi));
    for (double& th : r.theta) th += shift;
    return r;
}

// Infinity (Eq. 34-36): 100 s, 1001 samples, start pose (0.75, 0, 0). Star (Eq. 37-39): 60 s, 601 samples,
// start pose (0, 0, -4.1243).
fpid::Scenario paper_scenario(bool star) {
    fpid::Scenario s;
    if (star) {
        s.reference = lissajous(-2.5, 2.5, 0.0, 2 * kPi / 30, 2 * kPi / 20, 60.0, -4.1243);
        s.initial_pose = {0.0, 0.0, -4.1243};
    } else {
        s.reference = lissajous(0.75, 1.0, 0.75, 2 * kPi / 100, 4 * kPi / 100, 100.0, 0.0);
        s.initial_pose = {0.75, 0.0, 0.0};
    }
    return s;
}

void require(bool ok, const char* what) {
    if (!ok) {
        std::fprintf(stderr, "fpid_bench: %s\n", what);
        std::exit(1);
    }
}

std::unique_ptr<fpid::Controller> fuzzy_pid() {
    return std::make_unique<fpid::FuzzyPID>(fpid::paper_flc_engine(), kTunedGains.data());
}

// One rollout, metrics only (as the optimizer's cost runs it). Arg: 0 = infinity, 1 = star. Arg 2: 1 = the
// six-block fuzzy PID, 0 = Kanayama (Kx, Ky, Ktheta = 10, 64, 16).
void BM_rollout(benchmark::State& state) {
    const fpid::Scenario s = paper_scenario(state.range(0) == 1);
    std::unique_ptr<fpid::Controller> c =
        state.range(1) ? fuzzy_pid() : std::unique_ptr<fpid::Controller>(new fpid::Kanayama());
    const fpid::RobotParams robot;
    fpid::SimOptions o;
    o.record = false;
    const fpid::SimResult check = fpid::simulate(s.reference, *c, robot, s.initial_pose, {}, o);
    require(!check.diverged && check.n_samples == s.reference.size(), "benchmark rollout diverged");
    for (auto _ : state) {
        fpid::SimResult r = fpid::simulate(s.reference, *c, robot, s.initial_pose, {}, o);
        benchmark::DoNotOptimize(r.metrics);
    }
    state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) *
                            static_cast<std::int64_t>(s.reference.size()));  // control steps
}
FPID_BENCHMARK(BM_rollout)
    ->ArgNames({"star", "fuzzy"})
    ->Args({0, 1})
    ->Args({1, 1})
    ->Args({0, 0})
    ->Args({1, 0})
    ->Unit(benchmark::kMicrosecond);

// 20 gain vectors (kTunedGains perturbed by up to +-10 %, fixed seed) around the tuned point.
std::vector<double> population(std::size_t n) {
    const std::vector<double> u = fpid_bench::uniform_points(n, 24, 0.9, 1.1, 7);
    std::vector<double> g(n * 24);
    for (std::size_t i = 0; i < g.size(); ++i) g[i] = kTunedGains[i % 24] * u[i];
    return g;
}

// The population cost of the closed-loop benchmarks: 20 gain vectors on the infinity path (cost = MSE x + y +
// theta, paper window), checked not to diverge.
struct PopulationCase {
    std::vector<fpid::Scenario> scenarios = {paper_scenario(false)};
    std::unique_ptr<fpid::Controller> proto = fuzzy_pid();
    std::vector<double> gains = population(20);
    fpid::RobotParams robot;
    PopulationCase() {
        for (double c : run(1)) require(std::isfinite(c), "benchmark population has a diverging member");
    }
    // lockstep = false: one candidate at a time per worker, the path before lockstep rollouts.
    std::vector<double> run(int threads, bool lockstep = true) const {
        fpid::CostOptions o;
        o.threads = threads;
        o.lockstep = lockstep;
        return fpid::evaluate_population(scenarios, *proto, gains.data(), 20, 24, robot, o);
    }
    double inferences() const { return 20.0 * static_cast<double>(scenarios[0].reference.size()) * 6.0; }
};

// evaluate_population of PopulationCase. Arg: threads. Wall time.
void BM_population(benchmark::State& state) {
    const PopulationCase pc;
    for (auto _ : state) {
        std::vector<double> f = pc.run(static_cast<int>(state.range(0)));
        benchmark::DoNotOptimize(f.data());
    }
    state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) * 20);  // rollouts
}
FPID_BENCHMARK(BM_population)->ArgName("threads")->Arg(1)->Arg(2)->UseRealTime()->Unit(benchmark::kMillisecond);

// PopulationCase with a chosen kernel set and thread count. Args: kernel (0 plain, 1 SSE2, 2 AVX2, 3 AVX-512;
// skipped where the CPU has none), threads. Wall time; counter ns_per_inference = wall time / the 20 x 1001 x 6
// FLC inferences of the population (the plant and the linear parts of the controller included).
void BM_population_kernels(benchmark::State& state) {
    const fpid_bench::KernelScope kernel(state, state.range(0));
    if (!kernel.ok) return;
    const PopulationCase pc;
    const auto start = std::chrono::steady_clock::now();
    for (auto _ : state) {
        std::vector<double> f = pc.run(static_cast<int>(state.range(1)));
        benchmark::DoNotOptimize(f.data());
    }
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    state.counters["ns_per_inference"] =
        1e9 * wall / (pc.inferences() * static_cast<double>(std::max<benchmark::IterationCount>(1, state.iterations())));
    state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) * 20);  // rollouts
}
FPID_BENCHMARK(BM_population_kernels)
    ->ArgNames({"kernel", "threads"})
    ->ArgsProduct({{0, 1, 2, 3}, {1, 2}})
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);

// Thread scaling measured in one run: each iteration times PopulationCase on 1 thread, then on T threads, so a
// change of load on a shared machine falls on both. Counters: t1_ms and tT_ms (the mean wall time of each per
// iteration) and scaling = t1 / tT (the target: >= 1.9 at T = 2 on 2 idle cores). Arg: T.
void BM_population_scaling(benchmark::State& state) {
    const PopulationCase pc;
    const int threads = static_cast<int>(state.range(0));
    fpid_bench::time_scaling(state, [&](int t) {
        std::vector<double> f = pc.run(t);
        benchmark::DoNotOptimize(f.data());
    }, threads);
}
FPID_BENCHMARK(BM_population_scaling)->ArgName("threads")->Arg(2)->UseRealTime()->Unit(benchmark::kMillisecond);

// Lockstep rollouts against one candidate at a time, in one run: each iteration times PopulationCase one by one,
// then in lockstep, on T threads, so a change of load falls on both. Counters: one_ms and lockstep_ms (mean wall
// times per iteration), speedup = one / lockstep, and ns_per_inference of each (wall time / the 20 x 1001 x 6 FLC
// inferences, the rest of the loop included). Args: kernel set (as BM_population_kernels), T.
void BM_population_lockstep(benchmark::State& state) {
    const fpid_bench::KernelScope kernel(state, state.range(0));
    if (!kernel.ok) return;
    const PopulationCase pc;
    for (bool lockstep : {false, true})
        require(pc.run(1, lockstep) == pc.run(1), "lockstep and one-by-one costs differ");
    const int threads = static_cast<int>(state.range(1));
    fpid_bench::time_pair(
        state, [&] { benchmark::DoNotOptimize(pc.run(threads, false).data()); },
        [&] { benchmark::DoNotOptimize(pc.run(threads, true).data()); }, "one_ms", "lockstep_ms", "speedup");
    state.counters["one_ns_per_inference"] = 1e6 * state.counters["one_ms"] / pc.inferences();
    state.counters["lockstep_ns_per_inference"] = 1e6 * state.counters["lockstep_ms"] / pc.inferences();
}
FPID_BENCHMARK(BM_population_lockstep)
    ->ArgNames({"kernel", "threads"})
    ->ArgsProduct({{0, 1, 2, 3}, {1, 2}})
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);

// BM_population with each candidate's own fuzzy system: the 20 rows carry the paper FLC's 12 set parameters
// after the gains (fpid::fuzzy::paper_flc_parameters, the paper's sigma and centres scaled by up to +-10 %, fixed
// seed), set in place per row. The bound: within 1.3x of BM_population. Arg: threads. Wall time.
void BM_population_flc(benchmark::State& state) {
    const std::vector<fpid::Scenario> scenarios = {paper_scenario(false)};
    const std::unique_ptr<fpid::Controller> proto = fuzzy_pid();
    const std::vector<double> gains = population(20);
    const fpid::fuzzy::ParameterMap map = fpid::fuzzy::paper_flc_parameters();
    const std::vector<double> u = fpid_bench::uniform_points(20, 12, 0.9, 1.1, 9);
    const double paper[4] = {0.1416, -1.0, -2.0 / 3.0, -1.0 / 3.0};
    const std::size_t d = 24 + 12;
    std::vector<double> rows;
    for (std::size_t i = 0; i < 20; ++i) {
        rows.insert(rows.end(), gains.begin() + static_cast<std::ptrdiff_t>(24 * i),
                    gains.begin() + static_cast<std::ptrdiff_t>(24 * (i + 1)));
        for (std::size_t k = 0; k < 12; ++k) rows.push_back(paper[k % 4] * u[12 * i + k]);
    }
    const fpid::FlcTuning tuning{fpid::paper_flc_engine(), map};
    fpid::CostOptions o;
    o.threads = static_cast<int>(state.range(0));
    const fpid::RobotParams robot;
    const std::vector<double> check = fpid::evaluate_population(scenarios, *proto, rows.data(), 20, d, robot, o, &tuning);
    for (double c : check) require(std::isfinite(c), "benchmark population has a diverging member");
    for (auto _ : state) {
        std::vector<double> f = fpid::evaluate_population(scenarios, *proto, rows.data(), 20, d, robot, o, &tuning);
        benchmark::DoNotOptimize(f.data());
    }
    state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) * 20);  // rollouts
}
FPID_BENCHMARK(BM_population_flc)->ArgName("threads")->Arg(1)->Arg(2)->UseRealTime()->Unit(benchmark::kMillisecond);

// Firefly on the infinity cost with the paper's settings (n = 20, alpha 0.5, betamin 0.2, gamma 1, default
// bounds Ke [0, 5], Kd [0, 1], alpha and beta [-5, 5]), stopped after 5 generations through max_evals; the
// time per iteration is divided by 5, so it is one generation: 20 rollouts and the moves (4 of 5 generations
// move; a move is ~0.1 % of a generation). Arg: threads of the cost. Wall time.
void BM_firefly_generation(benchmark::State& state) {
    constexpr std::size_t kGenerations = 5;
    const std::vector<fpid::Scenario> scenarios = {paper_scenario(false)};
    const std::unique_ptr<fpid::Controller> proto = fuzzy_pid();
    fpid::CostOptions co;
    co.threads = static_cast<int>(state.range(0));
    const fpid::RobotParams robot;
    const fpid::opt::BatchObjective cost = [&](const double* X, std::size_t n, std::size_t d, double* f) {
        const std::vector<double> c = fpid::evaluate_population(scenarios, *proto, X, n, d, robot, co);
        std::copy(c.begin(), c.end(), f);
    };
    std::vector<double> lo, hi;
    for (int b = 0; b < 6; ++b) {
        lo.insert(lo.end(), {0.0, 0.0, -5.0, -5.0});
        hi.insert(hi.end(), {5.0, 1.0, 5.0, 5.0});
    }
    fpid::opt::FireflyOptions fo;  // the paper's n, alpha, beta_min, gamma
    fo.max_evals = fo.n * kGenerations;
    fo.seed = 1;
    for (auto _ : state) {
        fpid::opt::Result r = fpid::opt::firefly(cost, lo, hi, fo);
        benchmark::DoNotOptimize(r.fun);
    }
    state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * kGenerations));  // generations
}
FPID_BENCHMARK(BM_firefly_generation)
    ->ArgName("threads")
    ->Arg(1)
    ->Arg(2)
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);

}  // namespace
