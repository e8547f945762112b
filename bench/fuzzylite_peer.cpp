// The fuzzylite C++ peer of bench/compare_peers.py, which compiles and runs this file
// (g++ -O2 ... -lfuzzylite -lbenchmark -lpthread).
//
//   fuzzylite_peer ENGINE.fll POINTS.txt RUNS TARGET_SECONDS
//
// ENGINE.fll is the controller in fuzzylite's FLL language, written by compare_peers.py from fpid's own
// description; POINTS.txt holds one "x1 x2 ..." input row per line. The program
//   1. evaluates every row once (the answers, compared with fpid by the script);
//   2. times single inferences (set the inputs, process, read the output) with Google Benchmark, cycling
//      through the rows so the input is never constant: RUNS repetitions of at least TARGET_SECONDS each, the
//      number of calls per run calibrated by Google Benchmark.
// Output, one JSON object on stdout: {"version", "outputs": [...], "per_call_s": [one value per run], "calls"}.
#include <fl/Headers.h>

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

std::vector<std::vector<double>> read_points(const char* path) {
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

// One inference as a user of fuzzylite writes it.
double infer(fl::Engine& engine, const std::vector<double>& x) {
    for (std::size_t i = 0; i < x.size(); ++i) engine.getInputVariable(i)->setValue(x[i]);
    engine.process();
    return engine.getOutputVariable(0)->getValue();
}

}  // namespace

int main(int argc, char** argv) {
    if (argc != 5) {
        std::fprintf(stderr, "usage: %s ENGINE.fll POINTS.txt RUNS TARGET_SECONDS\n", argv[0]);
        return 2;
    }
    try {
        std::unique_ptr<fl::Engine> engine(fl::FllImporter().fromFile(argv[1]));
        std::string status;
        if (!engine->isReady(&status)) throw std::runtime_error("engine not ready: " + status);
        const auto points = read_points(argv[2]);
        if (points.empty()) throw std::runtime_error("no input rows");
        for (const auto& row : points)
            if (row.size() != engine->numberOfInputVariables()) throw std::runtime_error("row width != inputs");
        const int runs = std::max(1, std::atoi(argv[3]));
        const double target = std::atof(argv[4]);

        std::ostringstream out;
        out.precision(17);
        out << "{\"version\": \"" << fl::fuzzylite::version() << "\", \"outputs\": [";
        for (std::size_t k = 0; k < points.size(); ++k) {
            const double y = infer(*engine, points[k]);
            out << (k ? ", " : "");
            if (y == y) out << y; else out << "null";  // NaN: no rule fired
        }
        out << "]";

        std::size_t next = 0;
        const fpid_peer::RunTimes t = fpid_peer::time_runs(
            "fuzzylite_single",
            [&] {
                benchmark::DoNotOptimize(infer(*engine, points[next]));
                next = next + 1 == points.size() ? 0 : next + 1;
            },
            runs, target);
        out << ", \"calls\": " << t.iterations.front() << ", \"per_call_s\": [";
        for (std::size_t r = 0; r < t.real_s.size(); ++r)
            out << (r ? ", " : "") << t.real_s[r] / static_cast<double>(t.iterations[r]);
        out << "]}";
        std::cout << out.str() << std::endl;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "fuzzylite_peer: %s\n", e.what());
        return 1;
    }
    return 0;
}
