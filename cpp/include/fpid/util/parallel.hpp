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
template <class Fn>
void parallel_for(std::size_t n, int threads, Fn&& fn) {
    const int t = resolve_threads(threads, n);
    if (t <= 1 || n < 2) {
        fn(std::size_t{0}, n);
        return;
    }
    std::vector<std::thread> pool;
    std::vector<std::exception_ptr> errors(static_cast<std::size_t>(t));
    const std::size_t chunk = (n + static_cast<std::size_t>(t) - 1) / static_cast<std::size_t>(t);
    for (int i = 0; i < t; ++i) {
        const std::size_t b = static_cast<std::size_t>(i) * chunk, e = std::min(n, b + chunk);
        if (b >= e) break;
        pool.emplace_back([&, i, b, e] {
            try {
                fn(b, e);
            } catch (...) {
                errors[static_cast<std::size_t>(i)] = std::current_exception();
            }
        });
    }
    for (auto& th : pool) th.join();
    for (auto& err : errors)
        if (err) std::rethrow_exception(err);
}

}  // namespace fpid
