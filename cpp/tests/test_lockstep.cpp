// Lockstep population rollouts (rollout/lockstep.cpp) against the one-by-one path, bit for bit: every option of
// the six-loop fuzzy PID, scenario robots, rows that diverge or lose the path early, every kernel set and thread
// count, rows that each run their own fuzzy system (FlcTuning); and the controllers that are not stepped in
// lockstep give the same costs either way.
#include <cmath>
#include <cstdint>
#include <cstring>
#include <random>
#include <vector>

#include <doctest/doctest.h>

#include "../src/fuzzy/kernels.hpp"
#include "fpid/control/controllers.hpp"
#include "fpid/fuzzy/presets.hpp"
#include "fpid/rollout/population.hpp"
#include "paths.hpp"

using namespace fpid;
using fpid::fuzzy::detail::KernelChoice;

namespace {
std::uint64_t bits(double x) {
    std::uint64_t b;
    std::memcpy(&b, &x, sizeof b);
    return b;
}

// bench/tuned_gains.inc: a stable point, perturbed per row; every fourth row is scaled far out (it loses the
// path), row 6 further (it runs away within a few samples), row 2 to overflowing commands, and row 5 is zeros.
std::vector<double> rows(std::size_t n, std::uint64_t seed) {
    static const double tuned[24] = {2.392448, 0.480639, -1.731356, -2.114245, 2.494619, 0.307783,
                                     -2.408368, -2.939868, 2.335391, 0.623507, -0.516418, -0.447639,
                                     2.073913, 0.293495, -0.149361, -0.021615, 2.612831, 0.49455,
                                     -1.699817, -1.411655, 2.037994, 0.498612, -0.045529, -1.314736};
    std::mt19937_64 g(seed);
    std::uniform_real_distribution<double> u(0.7, 1.3);
    std::vector<double> x(24 * n);
    for (std::size_t i = 0; i < n; ++i)
        for (std::size_t j = 0; j < 24; ++j) {
            const double far = i == 6 ? 1e5 : i == 2 ? 1e306 : i % 4 == 3 ? (j % 4 >= 2 ? -40.0 : 25.0) : 1.0;
            x[24 * i + j] = i == 5 ? 0.0 : tuned[j] * u(g) * far;
        }
    return x;
}

// Scenarios with every per-rollout difference: start poses, a shorter path, a disturbance, a weight-0 case, and
// robots of their own (delay, noise, limits, slip, another integration).
std::vector<Scenario> scenarios() {
    std::vector<Scenario> s;
    s.push_back({infinity_reference(0.1, 30.0), {0.75, 0.0, 0.0}, {}, 1.0, std::nullopt});
    Scenario off{infinity_reference(0.1, 12.0), {0.5, -0.3, 1.0}, {}, 0.5, std::nullopt};
    for (std::size_t k = 0; k < off.reference.size(); ++k) {
        off.disturbance.left.push_back(0.1 * std::sin(2 * off.reference.t[k]));
        off.disturbance.right.push_back(-0.05);
    }
    s.push_back(off);
    RobotParams limited;
    limited.wheel_speed_limit = 0.6;
    limited.wheel_accel_limit = 2.0;
    limited.delay_steps = 2;
    limited.noise_std_x = limited.noise_std_y = 0.01;
    limited.noise_std_theta = 0.02;
    limited.noise_seed = 11;
    limited.slip_left = 0.05;
    limited.integration = Integration::euler;
    s.push_back({infinity_reference(0.1, 20.0), {0.8, 0.1, 0.2}, {}, 2.0, limited});
    s.push_back({infinity_reference(0.1, 5.0), {0.75, 0.0, 0.0}, {}, 0.0, std::nullopt});
    return s;
}

struct Run {
    std::vector<double> cost;
    std::vector<RolloutOutcome> outcome;
};

// outcomes false: none asked for, so that a scenario of weight 0 is not rolled out at all.
Run run(const std::vector<Scenario>& sc, const Controller& proto, const std::vector<double>& x, CostOptions o,
        bool lockstep, int threads, const FlcTuning* tuning = nullptr, bool outcomes = true) {
    o.lockstep = lockstep;
    o.threads = threads;
    Run r;
    const std::size_t d = proto.n_gains() + (tuning ? tuning->map.size() : 0), n = x.size() / d;
    r.cost = evaluate_population(sc, proto, x.data(), n, d, RobotParams{}, o, tuning, outcomes ? &r.outcome : nullptr);
    return r;
}

void same(const Run& a, const Run& b) {
    REQUIRE(a.cost.size() == b.cost.size());
    bool costs = true, outcomes = a.outcome.size() == b.outcome.size();
    for (std::size_t i = 0; i < a.cost.size(); ++i) costs = costs && bits(a.cost[i]) == bits(b.cost[i]);
    for (std::size_t i = 0; outcomes && i < a.outcome.size(); ++i) {
        const RolloutOutcome &p = a.outcome[i], &q = b.outcome[i];
        outcomes = p.diverged == q.diverged && p.lost == q.lost &&
                   bits(p.max_position_error) == bits(q.max_position_error) &&
                   p.over_limit_commands == q.over_limit_commands;
    }
    CHECK(costs);
    CHECK(outcomes);
}

// The reference: one by one on one thread. Lockstep on 1, 2 and 3 threads (3 blocks of rows of unequal size).
void lockstep_matches(const std::vector<Scenario>& sc, const Controller& proto, const std::vector<double>& x,
                      const CostOptions& o) {
    const Run ref = run(sc, proto, x, o, false, 1);
    for (int threads : {1, 2, 3}) same(run(sc, proto, x, o, true, threads), ref);
}

LoopOptions loop_options(int variant) {
    LoopOptions lo;
    lo.anti_windup = variant % 3 == 0 ? AntiWindup::none : variant % 3 == 1 ? AntiWindup::clamping
                                                                             : AntiWindup::back_calculation;
    lo.tracking_time = 0.7;
    lo.lateral_gain = variant % 2 ? 1.5 : 0.0;
    if (variant >= 3) {
        lo.kanayama_base = true;
        lo.base_gains = {1.0, 16.0, 4.0};
    }
    return lo;
}
}  // namespace

TEST_CASE("lockstep rollouts give the one-by-one bits for every loop option, frame and feed-forward") {
    const std::vector<Scenario> sc = scenarios();
    const std::vector<double> x = rows(13, 1);
    for (int variant = 0; variant < 6; ++variant)
        for (const ErrorFrame frame : {ErrorFrame::robot, ErrorFrame::global})
            for (const bool ff : {false, true}) {
                const LoopOptions lo = loop_options(variant);
                if (lo.kanayama_base && !ff) continue;  // a Kanayama base needs feed-forward
                CAPTURE(variant);
                CAPTURE(ff);
                const FuzzyPID proto(paper_flc_engine(), x.data(), frame, ff, lo);
                CostOptions o;
                o.lost_cost = 3.0;
                lockstep_matches(sc, proto, x, o);
            }
}

TEST_CASE("lockstep: rows that diverge or are lost early drop out; a start beyond the bound never steps") {
    const std::vector<Scenario> sc = scenarios();
    const std::vector<double> x = rows(9, 2);
    const FuzzyPID proto(paper_flc_engine(), x.data(), ErrorFrame::robot, true);
    CostOptions o;
    const Run ref = run(sc, proto, x, o, false, 1);
    std::size_t diverged = 0, lost = 0, kept = 0;
    for (const RolloutOutcome& r : ref.outcome) {
        diverged += r.diverged;
        lost += r.lost && !r.diverged;
        kept += !r.lost;
    }
    CHECK(diverged > 0);  // the test covers what it says
    CHECK(lost > 0);
    CHECK(kept > 0);
    lockstep_matches(sc, proto, x, o);
    // The third scenario starts beyond this bound (x = 0.8); the others cross it within a few seconds.
    o.runaway_bound = 0.78;
    o.divergence_cost = 1e9;
    lockstep_matches(sc, proto, x, o);
    o.log_cells = true;
    o.smoothness = 0.01;
    o.effort = 0.001;
    o.window = Window::all_samples;
    lockstep_matches(sc, proto, x, o);
}

TEST_CASE("lockstep gives the same bits on every kernel set") {
    const std::vector<Scenario> sc = scenarios();
    const std::vector<double> x = rows(7, 3);
    const FuzzyPID proto(paper_flc_engine(), x.data(), ErrorFrame::robot, true, loop_options(1));
    const Run ref = run(sc, proto, x, CostOptions{}, false, 1);
    for (const KernelChoice k : {KernelChoice::plain, KernelChoice::sse2, KernelChoice::avx2, KernelChoice::avx512}) {
        if (!fpid::fuzzy::detail::use_kernels(k)) continue;
        CAPTURE(static_cast<int>(k));
        same(run(sc, proto, x, CostOptions{}, true, 2), ref);
        same(run(sc, proto, x, CostOptions{}, false, 2), ref);
    }
    fpid::fuzzy::detail::use_kernels(KernelChoice::best);
}

TEST_CASE("lockstep on other grid systems: prod AND and implication, midpoint sampling, another sample count") {
    const std::vector<Scenario> sc = scenarios();
    const std::vector<double> x = rows(6, 4);
    fuzzy::FisSpec spec = fuzzy::paper_flc();
    spec.and_method = fuzzy::AndMethod::prod;
    spec.imp_method = fuzzy::ImpMethod::prod;
    spec.rules[3].weight = 0.5;
    fuzzy::EngineOptions eo;
    eo.clamp_inputs = true;
    eo.samples = 37;
    eo.sampling = fuzzy::Sampling::midpoint;
    const auto flc = std::make_shared<const fuzzy::Engine>(spec, eo);
    REQUIRE(flc->batches_many());
    lockstep_matches(sc, FuzzyPID(flc, x.data(), ErrorFrame::robot, true), x, CostOptions{});
}

TEST_CASE("controllers lockstep does not apply to give the same costs with it on and off") {
    const std::vector<Scenario> sc = scenarios();
    const std::vector<double> x = rows(5, 5);
    // Blocks on different FLCs (the same system twice: not one shared object).
    const auto other = std::make_shared<const fuzzy::Engine>(*paper_flc_engine());
    const auto p = paper_flc_engine();
    lockstep_matches(sc, FuzzyPID({p, p, p, other, p, p}, x.data(), ErrorFrame::robot, true), x, CostOptions{});
    // A system off the grid path (bisector): evaluate_many does not batch it.
    fuzzy::FisSpec bis = fuzzy::paper_flc();
    bis.defuzz = fuzzy::Defuzz::bisector;
    const auto b = std::make_shared<const fuzzy::Engine>(bis);
    REQUIRE(!b->batches_many());
    lockstep_matches(sc, FuzzyPID(b, x.data(), ErrorFrame::robot, true), x, CostOptions{});
    // The linear PID and Kanayama.
    std::vector<double> k(18 * 5);
    for (std::size_t i = 0; i < k.size(); ++i) k[i] = 0.3 * std::sin(static_cast<double>(i));
    lockstep_matches(sc, LinearPID(k.data(), ErrorFrame::robot, true), k, CostOptions{});
    const std::vector<double> kan = {1, 16, 4, 2, 30, 8, 0.5, 5, 1};
    lockstep_matches(sc, Kanayama(), kan, CostOptions{});
}

// rows(n, seed)'s gains, each followed by the paper FLC's sets (paper_flc_parameters' 12 numbers, moved per row)
// and, with `rules`, its 49 consequents (some rows on the paper's table, the others off it).
std::vector<double> tuned_rows(std::size_t n, std::uint64_t seed, bool rules) {
    const std::vector<double> g = rows(n, seed);
    std::mt19937_64 r(seed);
    std::uniform_real_distribution<double> u(0.8, 1.2), term(0.5, 7.5);
    const double paper[4] = {0.1416, -1.0, -2.0 / 3.0, -1.0 / 3.0};
    const fuzzy::FisSpec spec = fuzzy::paper_flc();
    std::vector<double> x;
    for (std::size_t i = 0; i < n; ++i) {
        x.insert(x.end(), g.begin() + static_cast<std::ptrdiff_t>(24 * i), g.begin() + static_cast<std::ptrdiff_t>(24 * (i + 1)));
        for (std::size_t j = 0; j < 12; ++j) x.push_back(paper[j % 4] * u(r));
        if (rules)
            for (std::size_t q = 0; q < 49; ++q) x.push_back(i % 3 == 0 ? spec.rules[q].consequent[0] : term(r));
    }
    return x;
}

// One by one on one thread against lockstep on 1 to 4 threads, with and without outcomes.
void tuned_lockstep_matches(const std::vector<Scenario>& sc, const Controller& proto, const std::vector<double>& x,
                            const FlcTuning& tuning, const CostOptions& o) {
    for (const bool outcomes : {true, false}) {
        CAPTURE(outcomes);
        const Run ref = run(sc, proto, x, o, false, 1, &tuning, outcomes);
        for (int threads : {1, 2, 3, 4}) {
            CAPTURE(threads);
            same(run(sc, proto, x, o, true, threads, &tuning, outcomes), ref);
        }
    }
}

TEST_CASE("per-row fuzzy systems (FlcTuning) in lockstep give the one-by-one bits: sets, and sets with consequents") {
    const std::vector<Scenario> sc = scenarios();
    for (const bool rules : {false, true}) {
        CAPTURE(rules);
        const FlcTuning tuning{paper_flc_engine(), fuzzy::paper_flc_parameters(rules)};
        const std::vector<double> x = tuned_rows(13, 6, rules);
        const FuzzyPID proto(paper_flc_engine(), x.data(), ErrorFrame::robot, true, loop_options(1));
        CostOptions o;
        o.lost_cost = 3.0;
        const Run ref = run(sc, proto, x, o, false, 1, &tuning);
        std::size_t diverged = 0, lost = 0;
        for (const RolloutOutcome& r : ref.outcome) {
            diverged += r.diverged;
            lost += r.lost && !r.diverged;
        }
        CHECK(diverged > 0);  // rows that drop out early, and rows lost, among the rows that run to the end
        CHECK(lost > 0);
        tuned_lockstep_matches(sc, proto, x, tuning, o);
    }
}

TEST_CASE("per-row fuzzy systems in lockstep: every kernel set, one scenario, a prototype on other systems") {
    const FlcTuning tuning{paper_flc_engine(), fuzzy::paper_flc_parameters()};
    const std::vector<double> x = tuned_rows(9, 7, false);
    // The prototype's own FLCs (six different objects here) are replaced by each row's system.
    const auto p = paper_flc_engine();
    const auto other = std::make_shared<const fuzzy::Engine>(*p);
    const FuzzyPID proto({p, other, p, p, other, p}, x.data(), ErrorFrame::global, true, loop_options(4));
    const std::vector<Scenario> one = {scenarios()[0]};
    for (const KernelChoice k : {KernelChoice::plain, KernelChoice::sse2, KernelChoice::avx2, KernelChoice::avx512}) {
        if (!fpid::fuzzy::detail::use_kernels(k)) continue;
        CAPTURE(static_cast<int>(k));
        tuned_lockstep_matches(scenarios(), proto, x, tuning, CostOptions{});
        tuned_lockstep_matches(one, proto, x, tuning, CostOptions{});
    }
    fpid::fuzzy::detail::use_kernels(KernelChoice::best);
}

TEST_CASE("per-row fuzzy systems off the lanes (bisector) and of triangles step in lockstep with the same bits") {
    const std::vector<Scenario> sc = scenarios();
    const std::vector<double> x = tuned_rows(7, 8, false);
    fuzzy::FisSpec bis = fuzzy::paper_flc();
    bis.defuzz = fuzzy::Defuzz::bisector;
    fuzzy::EngineOptions eo;
    eo.clamp_inputs = true;
    const auto b = std::make_shared<const fuzzy::Engine>(bis, eo);
    REQUIRE(!b->batches_many());
    const FlcTuning bisector{b, fuzzy::paper_flc_parameters()};
    tuned_lockstep_matches(sc, FuzzyPID(b, x.data()), x, bisector, CostOptions{});
    // Triangles: memberships point by point from each row's own sets; rows of 24 gains and 4 corners.
    fuzzy::FisSpec tri = fuzzy::paper_flc();
    for (fuzzy::Variable& v : tri.inputs)
        for (fuzzy::MembershipFunction& mf : v.mfs) {
            const double c = mf.params[1];
            mf.type = fuzzy::MFType::trimf;
            mf.params = {c - 0.4, c, c + 0.4};
        }
    std::vector<fuzzy::ParameterLink> links;
    for (std::size_t v = 0; v < 2; ++v)
        for (std::size_t m : {std::size_t{1}, std::size_t{5}}) {
            fuzzy::ParameterLink l;
            l.slot.variable = v;
            l.slot.set = m;
            l.slot.k = 1;
            l.source = static_cast<long>(2 * v + m / 4);
            links.push_back(l);
        }
    const auto t = std::make_shared<const fuzzy::Engine>(tri, eo);
    REQUIRE(t->batches_many());
    const FlcTuning triangles{t, fuzzy::ParameterMap(links, 4, tri)};
    const std::vector<double> g = rows(7, 8);
    std::vector<double> xt;
    for (std::size_t i = 0; i < 7; ++i) {
        xt.insert(xt.end(), g.begin() + static_cast<std::ptrdiff_t>(24 * i), g.begin() + static_cast<std::ptrdiff_t>(24 * (i + 1)));
        for (std::size_t k = 0; k < 4; ++k)
            xt.push_back((k % 2 ? 2.0 : -2.0) / 3.0 + 0.05 * std::sin(static_cast<double>(4 * i + k)));
    }
    tuned_lockstep_matches(sc, FuzzyPID(t, xt.data()), xt, triangles, CostOptions{});
}

TEST_CASE("lockstep over many blocks of rows: a population larger than one block") {
    const std::vector<Scenario> sc = scenarios();
    const std::vector<double> x = rows(41, 8);  // two threads: blocks of 11 x 3 + 8 rows; one thread: all 41 in one block
    const FuzzyPID proto(paper_flc_engine(), x.data(), ErrorFrame::robot, true, loop_options(2));
    lockstep_matches(sc, proto, x, CostOptions{});
}
