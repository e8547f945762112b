// The worker pool: every block runs exactly once, whoever runs it, with no thread created per call, from
// several callers at once and from inside a block; and when worker threads cannot be created, every block still
// runs exactly once (on the calling thread), results are those of one thread, and nothing terminates the process. Built into the sanitizer run
// too (.ci/sanitize), which is why threads are made to fail with an impossible default stack size (glibc's
// pthread_setattr_default_np) rather than an address-space limit, which AddressSanitizer cannot run under.
#include <pthread.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cstddef>
#include <mutex>
#include <set>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include <doctest/doctest.h>

#include "fpid/control/controllers.hpp"
#include "fpid/rollout/population.hpp"
#include "fpid/util/parallel.hpp"

using namespace fpid;

namespace {

// While alive, every new thread asks for a stack no machine can map: std::thread throws std::system_error.
struct NoNewThreads {
    pthread_attr_t saved{};
    NoNewThreads() {
        pthread_getattr_default_np(&saved);
        pthread_attr_t huge;
        pthread_attr_init(&huge);
        pthread_attr_setstacksize(&huge, std::size_t{1} << 46);  // 64 TiB
        pthread_setattr_default_np(&huge);
        pthread_attr_destroy(&huge);
    }
    ~NoNewThreads() {
        pthread_setattr_default_np(&saved);
        pthread_attr_destroy(&saved);
    }
};

bool threads_fail() {
    try {
        std::thread t([] {});
        t.join();
        return false;
    } catch (const std::system_error&) {
        return true;
    }
}

}  // namespace

TEST_CASE("parallel_for runs every chunk once on the calling thread when no worker can start") {
    std::vector<int> hits(1000, 0);
    {
        NoNewThreads guard;
        if (!threads_fail()) {
            MESSAGE("this C library still creates threads with a 64 TiB stack: nothing to test");
            return;
        }
        parallel_for(hits.size(), 4, [&](std::size_t b, std::size_t e) {
            for (std::size_t i = b; i < e; ++i) ++hits[i];
        });
    }
    for (int h : hits) CHECK(h == 1);
    CHECK(!threads_fail());  // restored
}

TEST_CASE("a population cost without threads equals the one-thread answer bit for bit") {
    Scenario s;
    const std::size_t n = 41;
    for (std::size_t k = 0; k < n; ++k) {
        s.reference.t.push_back(0.1 * static_cast<double>(k));
        s.reference.x.push_back(0.02 * static_cast<double>(k));
        s.reference.y.push_back(0.0);
        s.reference.theta.push_back(0.0);
        s.reference.v.push_back(0.2);
        s.reference.omega.push_back(0.0);
    }
    std::vector<double> gains(6 * 24);
    for (std::size_t i = 0; i < gains.size(); ++i) gains[i] = 0.1 * static_cast<double>(i % 7) - 0.3;
    const FuzzyPID proto(paper_flc_engine(), gains.data());
    RobotParams robot;
    CostOptions one;
    one.threads = 1;
    const std::vector<double> want = evaluate_population({s}, proto, gains.data(), 6, 24, robot, one);
    CostOptions four;
    four.threads = 4;
    std::vector<double> got;
    {
        NoNewThreads guard;
        if (!threads_fail()) return;
        got = evaluate_population({s}, proto, gains.data(), 6, 24, robot, four);
    }
    REQUIRE(got.size() == want.size());
    for (std::size_t i = 0; i < want.size(); ++i) CHECK(got[i] == want[i]);
}

TEST_CASE("one thread runs the same blocks as several, every one, and rethrows the first error") {
    std::vector<std::pair<std::size_t, std::size_t>> seen;
    parallel_blocks(41, 16, 1, [&](std::size_t b, std::size_t e) { seen.emplace_back(b, e); });
    const std::vector<std::pair<std::size_t, std::size_t>> want{{0, 16}, {16, 32}, {32, 41}};
    CHECK(seen == want);
    std::size_t ran = 0;
    CHECK_THROWS_WITH(parallel_blocks(41, 16, 1, [&](std::size_t b, std::size_t) {
        ++ran;
        if (b >= 16) throw std::runtime_error("block " + std::to_string(b));
    }), "block 16");
    CHECK(ran == 3);
}

TEST_CASE("the pool runs every block once and starts no thread per call") {
    std::vector<int> hits(10007, 0);
    for (int threads : {2, 3, 4}) {
        std::fill(hits.begin(), hits.end(), 0);
        parallel_blocks(hits.size(), 64, threads, [&](std::size_t b, std::size_t e) {
            for (std::size_t i = b; i < e; ++i) ++hits[i];
        });
        for (int h : hits) REQUIRE(h == 1);
    }
    const std::size_t workers = detail::pool_workers();
    CHECK(workers >= 1);
    std::mutex m;
    std::set<std::thread::id> seen;
    for (int call = 0; call < 200; ++call)
        parallel_blocks(64, 1, 4, [&](std::size_t, std::size_t) {
            std::lock_guard<std::mutex> g(m);
            seen.insert(std::this_thread::get_id());
        });
    CHECK(detail::pool_workers() == workers);
    CHECK(seen.size() <= workers + 1);  // the pool's threads and this one, nothing new
}

TEST_CASE("parallel_for keeps its equal contiguous chunks") {
    std::mutex m;
    std::set<std::pair<std::size_t, std::size_t>> chunks;
    parallel_for(10, 3, [&](std::size_t b, std::size_t e) {
        std::lock_guard<std::mutex> g(m);
        chunks.insert({b, e});
    });
    CHECK(chunks == std::set<std::pair<std::size_t, std::size_t>>{{0, 4}, {4, 8}, {8, 10}});
    std::size_t calls = 0;
    parallel_for(0, 4, [&](std::size_t b, std::size_t e) { calls += (b == 0 && e == 0); });
    CHECK(calls == 1);
}

TEST_CASE("the pool serves several callers at once and calls from inside a block") {
    std::vector<std::vector<int>> hits(4, std::vector<int>(5000, 0));
    std::vector<std::thread> callers;
    for (std::size_t c = 0; c < hits.size(); ++c)
        callers.emplace_back([&, c] {
            for (int rep = 0; rep < 20; ++rep)
                parallel_blocks(50, 1, 3, [&](std::size_t b, std::size_t e) {
                    for (std::size_t i = b; i < e; ++i)  // each outer block fans out again
                        parallel_blocks(100, 7, 2, [&](std::size_t ib, std::size_t ie) {
                            for (std::size_t k = ib; k < ie; ++k) ++hits[c][i * 100 + k];
                        });
                });
        });
    for (auto& t : callers) t.join();
    for (const auto& h : hits)
        for (int x : h) REQUIRE(x == 20);
}

TEST_CASE("the first exception in block order is rethrown after every block ran") {
    std::vector<int> hits(40, 0);
    try {
        parallel_blocks(hits.size(), 1, 4, [&](std::size_t b, std::size_t) {
            ++hits[b];
            if (b == 7 || b == 30) throw std::runtime_error("block " + std::to_string(b));
        });
        FAIL("no exception");
    } catch (const std::runtime_error& e) {
        CHECK(std::string(e.what()) == "block 7");
    }
    for (int h : hits) CHECK(h == 1);
}

TEST_CASE("a forked child gets a pool of its own") {
#if defined(__SANITIZE_THREAD__)
    MESSAGE("ThreadSanitizer does not follow threads into a forked child: nothing to test");
    return;
#endif
    parallel_blocks(8, 1, 2, [](std::size_t, std::size_t) {});  // the parent's pool exists
    const pid_t pid = fork();
    REQUIRE(pid >= 0);
    if (pid == 0) {
        std::vector<int> hits(1000, 0);
        parallel_blocks(hits.size(), 10, 2, [&](std::size_t b, std::size_t e) {
            for (std::size_t i = b; i < e; ++i) ++hits[i];
        });
        for (int h : hits)
            if (h != 1) _exit(1);
        _exit(0);
    }
    int status = 0;
    REQUIRE(waitpid(pid, &status, 0) == pid);
    CHECK(WIFEXITED(status));
    CHECK(WEXITSTATUS(status) == 0);
}
