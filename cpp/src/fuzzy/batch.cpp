// Batch evaluation: rows split over threads, one workspace per chunk.
#include "fpid/util/parallel.hpp"
#include "workspace.hpp"

namespace fpid::fuzzy {

void Engine::evaluate_batch(const double* X, std::size_t n, double* Y, int threads) const {
    const std::size_t ni = n_inputs(), no = n_outputs();
    parallel_for(n, threads, [&](std::size_t b, std::size_t e) {
        Workspace ws;
        for (std::size_t k = b; k < e; ++k) run(X + k * ni, Y + k * no, ws, nullptr);
    });
}

}  // namespace fpid::fuzzy
