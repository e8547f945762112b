// Work split over threads in fixed blocks. Each index is handled by exactly one thread and the split depends on
// the index count and the block size alone, never on timing, so results written per index are identical for
// any thread count. The threads come from one pool that lives as long as the process: a call creates no thread
// (a thread start per worker per call, each with a cold workspace and allocator arena, is what it replaces).
// No physical units: indices and thread counts.
#pragma once

#include <algorithm>
#include <cstddef>
#include <exception>
#include <thread>
#include <type_traits>
#include <vector>

namespace fpid {

inline int resolve_threads(int threads, std::size_t work_items) {
    if (threads <= 0) threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
    return static_cast<int>(std::min<std::size_t>(static_cast<std::size_t>(threads), std::max<std::size_t>(1, work_items)));
}

namespace detail {
// run(ctx, b) for every block b < blocks, each exactly once, on the calling thread and at most threads - 1 pool
// workers, whichever is free first; returns when all are done. run must not throw. Workers the pool cannot
// start (std::system_error under RLIMIT_NPROC, bad_alloc) are not an error: the calling thread then runs more
// blocks. A block may itself call run_blocks (the nested call's blocks run on its caller if no worker is free).
void run_blocks(std::size_t blocks, int threads, void (*run)(void* ctx, std::size_t block), void* ctx);
// Workers the pool holds now (for tests).
std::size_t pool_workers();
}  // namespace detail

// fn(begin, end) over the blocks [k block, min(n, (k + 1) block)), handed out in order to up to `threads` threads
// (<= 0: all hardware threads), the calling thread among them. The first exception thrown by any block, in block
// order, is rethrown here once every block has run.
template <class Fn>
void parallel_blocks(std::size_t n, std::size_t block, int threads, Fn&& fn) {
    block = std::max<std::size_t>(1, block);
    const std::size_t blocks = (n + block - 1) / block;
    const int t = resolve_threads(threads, blocks);
    if (t <= 1 || blocks < 2) {
        // The same blocks on one thread: a caller's block size may be a cache budget (lockstep rows), not a
        // share of the work. Every block runs, as on several threads, and the first exception is rethrown.
        // n = 0 is one empty block, as it always was.
        std::exception_ptr first;
        std::size_t b = 0;
        do {
            try {
                fn(b, std::min(n, b + block));
            } catch (...) {
                if (!first) first = std::current_exception();
            }
            b += block;
        } while (b < n);
        if (first) std::rethrow_exception(first);
        return;
    }
    // Allocated before any worker sees the job: nothing below may throw while blocks run elsewhere.
    std::vector<std::exception_ptr> errors(blocks);
    struct Ctx {
        std::remove_reference_t<Fn>* fn;
        std::size_t n, block;
        std::exception_ptr* errors;
    } ctx{&fn, n, block, errors.data()};
    detail::run_blocks(blocks, t, [](void* p, std::size_t k) {
        Ctx& c = *static_cast<Ctx*>(p);
        const std::size_t b = k * c.block, e = std::min(c.n, b + c.block);
        try {
            (*c.fn)(b, e);
        } catch (...) {
            c.errors[k] = std::current_exception();
        }
    }, &ctx);
    for (auto& err : errors)
        if (err) std::rethrow_exception(err);
}

// fn(begin, end) over min(threads, n) contiguous chunks of equal size (the last one shorter), one per thread.
template <class Fn>
void parallel_for(std::size_t n, int threads, Fn&& fn) {
    const std::size_t t = static_cast<std::size_t>(resolve_threads(threads, n));
    parallel_blocks(n, (n + t - 1) / t, static_cast<int>(t), fn);
}

}  // namespace fpid
