// The process's worker pool behind parallel_blocks: threads started on first need and kept, each waiting for
// jobs. A job is a count of blocks; the caller and the workers that join it claim blocks one by one under
// one mutex (a block is at least one rollout or a thousand inferences, so the lock is never the bottleneck).
#include <pthread.h>

#include <condition_variable>
#include <cstddef>
#include <mutex>
#include <new>
#include <thread>
#include <vector>

#include "fpid/util/parallel.hpp"

namespace fpid::detail {

namespace {

// Beyond this a request is served by the threads already there (a typo of threads = 10^6 must not exhaust the
// process's threads).
constexpr std::size_t kMaxWorkers = 256;

struct Job {
    void (*run)(void*, std::size_t);
    void* ctx;
    std::size_t blocks;
    std::size_t next = 0;     // first unclaimed block
    std::size_t running = 0;  // claimed, not yet finished
    int helpers_left;         // workers that may still join: threads - 1
};

class Pool {
public:
    // Never destroyed: a worker may still be inside a job when static destructors run (a thread the host
    // program did not join), and the threads end with the process anyway.
    static Pool& instance() {
        static const bool registered = [] {
            // A forked child has the parent's memory but none of its threads, and maybe a mutex another thread
            // held: it leaves the parent's pool alone and starts one of its own.
            pthread_atfork(nullptr, nullptr, [] {
                current() = nullptr;
                new (&create_mutex()) std::mutex;
            });
            return true;
        }();
        (void)registered;
        std::lock_guard<std::mutex> g(create_mutex());
        if (current() == nullptr) current() = new Pool;
        return *current();
    }

    void run(std::size_t blocks, int threads, void (*fn)(void*, std::size_t), void* ctx) {
        Job job{fn, ctx, blocks, 0, 0, threads - 1};
        const std::size_t wanted = std::min<std::size_t>(static_cast<std::size_t>(threads - 1), blocks - 1);
        std::unique_lock<std::mutex> lock(mutex_);
        grow(wanted);
        jobs_.push_back(&job);
        const std::size_t wake = std::min(wanted, workers_.size());
        lock.unlock();
        for (std::size_t i = 0; i < wake; ++i) work_.notify_one();
        lock.lock();
        work_on(job, lock);
        done_.wait(lock, [&] { return job.running == 0; });
        // Removed here, not by the last worker: a job whose blocks all went to the caller was never left by one.
        for (std::size_t i = 0; i < jobs_.size(); ++i)
            if (jobs_[i] == &job) {
                jobs_.erase(jobs_.begin() + static_cast<std::ptrdiff_t>(i));
                break;
            }
    }

    std::size_t size() {
        std::lock_guard<std::mutex> g(mutex_);
        return workers_.size();
    }

private:
    static Pool*& current() {
        static Pool* p = nullptr;
        return p;
    }
    static std::mutex& create_mutex() {
        static std::mutex m;
        return m;
    }

    // Claims and runs blocks of `job` until none is left; `lock` is held on entry and on return.
    void work_on(Job& job, std::unique_lock<std::mutex>& lock) {
        while (job.next < job.blocks) {
            const std::size_t b = job.next++;
            ++job.running;
            lock.unlock();
            job.run(job.ctx, b);
            lock.lock();
            // The caller may return (and `job` go away) as soon as this reaches 0 and the lock is released:
            // only the loop condition, still under the lock, reads `job` after it.
            if (--job.running == 0 && job.next == job.blocks) done_.notify_all();
        }
    }

    Job* open_job() {
        for (Job* j : jobs_)
            if (j->next < j->blocks && j->helpers_left > 0) return j;
        return nullptr;
    }

    // Starts workers until there are `n` (at most kMaxWorkers); one that cannot start ends the attempt.
    void grow(std::size_t n) {
        n = std::min(n, kMaxWorkers);
        while (workers_.size() < n) {
            try {
                workers_.emplace_back([this] { loop(); });
            } catch (...) {
                return;
            }
        }
    }

    void loop() {
        std::unique_lock<std::mutex> lock(mutex_);
        for (;;) {
            Job* job = nullptr;
            work_.wait(lock, [&] { return (job = open_job()) != nullptr; });
            --job->helpers_left;
            work_on(*job, lock);
        }
    }

    std::mutex mutex_;
    std::condition_variable work_, done_;
    std::vector<Job*> jobs_;  // jobs with blocks left to claim, oldest first
    std::vector<std::thread> workers_;
};

}  // namespace

void run_blocks(std::size_t blocks, int threads, void (*run)(void*, std::size_t), void* ctx) {
    Pool::instance().run(blocks, threads, run, ctx);
}

std::size_t pool_workers() { return Pool::instance().size(); }

}  // namespace fpid::detail
