// The fuzzylite C++ peer of bench/compare_tuning.py: the closed loop of fpid's FuzzyPID with the six FLC
// evaluations per step done by fuzzylite 6 (Debian libfuzzylite-dev), compiled and run by the script
// (g++ -O2 ... -lfuzzylite -lbenchmark -lpthread); each rollout is one Google Benchmark run of one iteration.
//
//   fuzzylite_rollout ENGINE.fll REFERENCE.txt GAINS.txt ROLLOUTS
//
// ENGINE.fll: the paper FLC in FLL (written from fpid_core.paper_flc()). REFERENCE.txt: one "t x y theta v omega"
// row per sample (fpid_core.trajectories.infinity().as_array()); the start pose is the first line of GAINS.txt
// ("x y theta"), the 24 gains (block-major Ke, Kd, alpha, beta) the second.
//
// The loop mirrors cpp/src/rollout/rollout.cpp and cpp/src/control/controllers.cpp with the options off (no
// noise, delay, saturation, disturbance, feed-forward): robot-frame errors; per block E = sat(Ke e), CE = sat(Kd (e - e_prev) / dt) with
// CE = 0 at the first step, uf = FLC(E, CE), integral += uf dt, u = alpha integral + beta uf; vL = sum of the
// (j, L) blocks, vR = sum of the (j, R) blocks; Eq. 19-21 with the paper's wheel sign. The cost is
// MSE_x + MSE_y + MSE_theta over samples k = 1..N (the paper window), as fpid_core.PopulationCost.
// Output, one JSON object: {"version", "cost", "mse": [x, y, theta], "steps", "inferences", "rollout_s": [wall
// time per rollout], "rollout_cpu_s": [CPU time per rollout]}.
#include <fl/Headers.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "peer_timing.hpp"

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kHalfTrack = 0.1;  // L [m]

std::vector<std::vector<double>> read_rows(const char* path) {
    std::ifstream in(path);
    if (!in) throw std::runtime_error(std::string("cannot open ") + path);
    std::vector<std::vector<double>> rows;
    std::string line;
    while (std::getline(in, line)) {
        std::istringstream ss(line);
        std::vector<double> row;
        double v;
        while (ss >> v) row.push_back(v);
        if (!row.empty()) rows.push_back(row);
    }
    return rows;
}

// (-pi, pi], as fpid::wrap_angle.
double wrap(double a) {
    double w = std::remainder(a, 2 * kPi);
    if (w <= -kPi) w += 2 * kPi;
    return w;
}

double sat(double v) { return v < -1.0 ? -1.0 : (v > 1.0 ? 1.0 : v); }

struct Block {
    double Ke, Kd, alpha, beta;
    double e_prev = 0.0, integral = 0.0;
    bool first = true;
};

struct Loop {
    fl::Engine* engine;
    fl::InputVariable* in_e;
    fl::InputVariable* in_ce;
    fl::OutputVariable* out;
    double infer(double e, double ce) {  // one inference as a user of fuzzylite writes it
        in_e->setValue(e);
        in_ce->setValue(ce);
        engine->process();
        return out->getValue();
    }
};

struct Rollout {
    double mse[3] = {0, 0, 0};
    long inferences = 0;
};

Rollout run(Loop& flc, const std::vector<std::vector<double>>& ref, const std::array<double, 3>& start,
            const std::array<double, 24>& gains) {
    const double dt = ref[1][0] - ref[0][0];
    std::array<Block, 6> blocks;
    for (int b = 0; b < 6; ++b) blocks[b] = {gains[4 * b], gains[4 * b + 1], gains[4 * b + 2], gains[4 * b + 3]};
    double x = start[0], y = start[1], th = start[2];
    Rollout r;
    const std::size_t n = ref.size();
    for (std::size_t k = 0; k < n; ++k) {
        const double dx = ref[k][1] - x, dy = ref[k][2] - y, dth = wrap(ref[k][3] - th);
        if (k >= 1) {
            r.mse[0] += dx * dx;
            r.mse[1] += dy * dy;
            r.mse[2] += dth * dth;
        }
        if (k + 1 == n) break;  // the last command is never integrated
        const double e[3] = {std::cos(th) * dx + std::sin(th) * dy, -std::sin(th) * dx + std::cos(th) * dy, dth};
        double wheel[2] = {0.0, 0.0};
        for (int b = 0; b < 6; ++b) {
            Block& B = blocks[b];
            const double ej = e[b / 2];
            const double de = B.first ? 0.0 : (ej - B.e_prev) / dt;
            B.first = false;
            B.e_prev = ej;
            const double uf = flc.infer(sat(B.Ke * ej), sat(B.Kd * de));
            ++r.inferences;
            B.integral += uf * dt;
            wheel[b % 2] += B.alpha * B.integral + B.beta * uf;
        }
        const double vL = wheel[0], vR = wheel[1];
        const double v = 0.5 * (vL + vR);
        x += v * std::cos(th) * dt;
        y += v * std::sin(th) * dt;
        th += (vL - vR) * dt / (2 * kHalfTrack);  // the paper's wheel sign (Eq. 21)
    }
    for (double& m : r.mse) m /= static_cast<double>(n - 1);
    return r;
}

}  // namespace

int main(int argc, char** argv) {
    if (argc != 5) {
        std::fprintf(stderr, "usage: %s ENGINE.fll REFERENCE.txt GAINS.txt ROLLOUTS\n", argv[0]);
        return 2;
    }
    try {
        std::unique_ptr<fl::Engine> engine(fl::FllImporter().fromFile(argv[1]));
        std::string status;
        if (!engine->isReady(&status)) throw std::runtime_error("engine not ready: " + status);
        if (engine->numberOfInputVariables() != 2 || engine->numberOfOutputVariables() != 1)
            throw std::runtime_error("the FLC must have 2 inputs and 1 output");
        Loop flc{engine.get(), engine->getInputVariable(0), engine->getInputVariable(1), engine->getOutputVariable(0)};
        const auto ref = read_rows(argv[2]);
        const auto g = read_rows(argv[3]);
        if (ref.size() < 2 || ref[0].size() != 6) throw std::runtime_error("reference rows must be t x y theta v omega");
        if (g.size() != 2 || g[0].size() != 3 || g[1].size() != 24)
            throw std::runtime_error("GAINS.txt: line 1 the start pose (3 values), line 2 the 24 gains");
        const std::array<double, 3> start = {g[0][0], g[0][1], g[0][2]};
        std::array<double, 24> gains;
        for (int i = 0; i < 24; ++i) gains[i] = g[1][i];
        const int rollouts = std::max(1, std::atoi(argv[4]));

        Rollout last;
        // Wall and process CPU time per rollout [s]: one repetition of exactly one iteration each.
        const fpid_peer::RunTimes t = fpid_peer::time_runs(
            "fuzzylite_rollout", [&] { last = run(flc, ref, start, gains); }, rollouts, 0.0, 1);
        const std::vector<double>& times = t.real_s;
        const std::vector<double>& cpu_times = t.cpu_s;
        std::ostringstream out;
        out.precision(17);
        out << "{\"version\": \"" << fl::fuzzylite::version() << "\", \"cost\": "
            << last.mse[0] + last.mse[1] + last.mse[2] << ", \"mse\": [" << last.mse[0] << ", " << last.mse[1]
            << ", " << last.mse[2] << "], \"steps\": " << ref.size() << ", \"inferences\": " << last.inferences
            << ", \"rollout_s\": [";
        for (std::size_t i = 0; i < times.size(); ++i) out << (i ? ", " : "") << times[i];
        out << "], \"rollout_cpu_s\": [";
        for (std::size_t i = 0; i < cpu_times.size(); ++i) out << (i ? ", " : "") << cpu_times[i];
        out << "]}";
        std::cout << out.str() << std::endl;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "fuzzylite_rollout: %s\n", e.what());
        return 1;
    }
    return 0;
}
