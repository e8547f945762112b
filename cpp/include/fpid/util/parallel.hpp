// Static partition of an index range over threads. Each index is handled by exactly one thread and the
// split does not depend on timing, so results written per index are identical for any thread count.
// No physical units: indices and thread counts.
#pragma once

#include <algorithm>
#include <cstddef>
#include <exception>
#include <thread>
#include <vector>

namespace fpid {

inline int resolve_threads(int threads, std::size_t work_items) {
    if (threads <= 0) threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
    return static_cast<int>(std::min<std::size_t>(static_cast<std::size_t>(threads), std::max<std::size_t>(1, work_items)));
}

// fn(begin, end) over contiguous chunks; the first exception thrown by any chunk is rethrown here.
// A worker that cannot be started (std::system_error under RLIMIT_NPROC or an address-space limit, bad_alloc)
// is not an error: its chunk runs on the calling thread instead. The chunks, and so every result written per
// index, are the same whoever runs them; what fails is reported only when fn itself throws.
template <class Fn>
void parallel_for(std::size_t n, int threads, Fn&& fn) {
    const int t = resolve_threads(threads, n);
    if (t <= 1 || n < 2) {
        fn(std::size_t{0}, n);
        return;
    }
    const std::size_t chunk = (n + static_cast<std::size_t>(t) - 1) / static_cast<std::size_t>(t);
    const std::size_t chunks = (n + chunk - 1) / chunk;
    // Allocated before any thread starts: once one runs, nothing here may throw before every worker is joined
    // (a joinable std::thread destroyed by unwinding calls std::terminate).
    std::vector<std::exception_ptr> errors(chunks);
    std::vector<std::thread> pool;
    pool.reserve(chunks);
    auto run = [&](std::size_t i) {
        const std::size_t b = i * chunk, e = std::min(n, b + chunk);
        try {
            fn(b, e);
        } catch (...) {
            errors[i] = std::current_exception();
        }
    };
    std::size_t started = 0;
    for (; started < chunks; ++started) {
        try {
            pool.emplace_back(run, started);
        } catch (...) {
            break;  // no more threads: the rest run here
        }
    }
    for (std::size_t i = started; i < chunks; ++i) run(i);
    for (auto& th : pool) th.join();
    for (auto& err : errors)
        if (err) std::rethrow_exception(err);
}

}  // namespace fpid
