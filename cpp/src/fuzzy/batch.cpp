// Batch evaluation: rows in fixed blocks over threads, one workspace per block.
#include <string>

#include "../util/errors.hpp"
#include "fpid/util/parallel.hpp"
#include "workspace.hpp"

namespace fpid::fuzzy {

void Engine::evaluate_rows(const double* X, std::size_t x_stride, std::size_t n, double* Y, std::size_t y_stride,
                           int threads) const {
    // About 50 us of the paper FLC per block: short enough that a thread slowed by other processes holds back
    // little of the batch, long enough that handing out blocks costs nothing.
    constexpr std::size_t kBlock = 256;
    if (stateful())
        fpid::detail::fail("a stateful system (lock-previous outputs, or Functions reading outputs) evaluates its "
                           "rows in order: evaluate_sequence");
    parallel_blocks(n, kBlock, threads, [&](std::size_t b, std::size_t e) {
        Workspace ws;
        for (std::size_t k = b; k < e; ++k) run(X + k * x_stride, Y + k * y_stride, ws, nullptr);
    });
}

void Engine::evaluate_batch(const double* X, std::size_t n, double* Y, int threads) const {
    evaluate_rows(X, n_inputs(), n, Y, n_outputs(), threads);
}

void Engine::evaluate_batch(const Eigen::Ref<const RowMatrix>& X, Eigen::Ref<RowMatrix> Y, int threads) const {
    const auto cols = [](Eigen::Index c) { return std::to_string(c); };
    if (static_cast<std::size_t>(X.cols()) != n_inputs())
        fpid::detail::fail("X must have " + std::to_string(n_inputs()) + " columns (one per input), got " + cols(X.cols()));
    if (Y.rows() != X.rows() || static_cast<std::size_t>(Y.cols()) != n_outputs())
        fpid::detail::fail("Y must be " + cols(X.rows()) + " x " + std::to_string(n_outputs()) + ", got " +
                           cols(Y.rows()) + " x " + cols(Y.cols()));
    evaluate_rows(X.data(), static_cast<std::size_t>(X.outerStride()), static_cast<std::size_t>(X.rows()), Y.data(),
                  static_cast<std::size_t>(Y.outerStride()), threads);
}

}  // namespace fpid::fuzzy
