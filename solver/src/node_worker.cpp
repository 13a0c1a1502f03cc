#include "solver/node_worker.hpp"

#include <time.h>

#include <chrono>
#include <condition_variable>
#include <mutex>

#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>
#endif

namespace solver {

namespace {

inline void cpu_relax() noexcept {
#if defined(__x86_64__) || defined(__i386__)
  _mm_pause();
#else
  std::atomic_signal_fence(std::memory_order_seq_cst);
#endif
}

constexpr int kSpinsPerClockRead = 256;

}  // namespace

std::int64_t NodeWorker::now_ns() noexcept {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

NodeWorker::~NodeWorker() { stop(); }

// The start-up handshake (a mutex and a condition variable, once) carries the set-up's result back. They
// live on start()'s stack: the thread notifies while it holds the mutex, so start() cannot see `ready`,
// return and destroy them while the thread is still inside notify_one().
bool NodeWorker::start(const ThreadSetup& setup, std::string& error) {
  if (running()) {
    error = "the node worker is already running";
    return false;
  }
  std::mutex m;
  std::condition_variable cv;
  bool ready = false, ok = false;
  std::string setup_error;
  quit_.store(false, std::memory_order_relaxed);
  thread_ = std::thread([&, this] {
    bool good = true;
    std::string e;
    if (setup) good = setup(e);
    const std::uint64_t seen = go_.load(std::memory_order_acquire);  // before start() returns: no job missed
    {
      std::lock_guard<std::mutex> lock(m);
      ready = true;
      ok = good;
      setup_error = e;
      cv.notify_one();
    }
    if (good) spin(seen);
  });
  std::unique_lock<std::mutex> lock(m);
  cv.wait(lock, [&] { return ready; });
  lock.unlock();
  if (!ok) {
    thread_.join();
    error = setup_error.empty() ? "the node worker's thread set-up failed" : setup_error;
    return false;
  }
  return true;
}

void NodeWorker::stop() noexcept {
  if (!thread_.joinable()) return;
  quit_.store(true, std::memory_order_release);
  thread_.join();
}

void NodeWorker::spin(std::uint64_t seen) noexcept {
  std::int64_t last_release_ns = 0;
  while (true) {
    std::uint64_t g = go_.load(std::memory_order_acquire);
    while (g == seen) {
      if (quit_.load(std::memory_order_relaxed)) return;
      cpu_relax();
      g = go_.load(std::memory_order_acquire);
    }
    wake_ns_.store(now_ns() - release_ns_, std::memory_order_relaxed);
    if (const StallHook hook = stall_hook_.load(std::memory_order_acquire))
      hook(stall_user_.load(std::memory_order_relaxed));
    job_(context_);
    seen = g;
    // Idle sleep: only when jobs come once per period (this one a period after the last), until the
    // margin before the next is due.
    const std::int64_t sleep_ns = idle_sleep_ns_.load(std::memory_order_relaxed);
    const std::int64_t released = release_ns_;
    const bool periodic = sleep_ns > 0 && released - last_release_ns >= sleep_ns;
    last_release_ns = released;
    done_.store(g, std::memory_order_release);
    if (periodic && now_ns() < released + sleep_ns) {
      const std::int64_t t = released + sleep_ns;
      const timespec ts{static_cast<time_t>(t / 1'000'000'000), static_cast<long>(t % 1'000'000'000)};
      ::clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr);  // steady_clock is CLOCK_MONOTONIC
    }
  }
}

void NodeWorker::set_idle_sleep(std::int64_t period_ns, std::int64_t margin_ns) noexcept {
  idle_sleep_ns_.store(period_ns > 0 && margin_ns >= 0 && margin_ns < period_ns ? period_ns - margin_ns : 0,
                       std::memory_order_relaxed);
}

void NodeWorker::release(Job job, void* context, std::int64_t release_ns) noexcept {
  job_ = job;
  context_ = context;
  release_ns_ = release_ns;
  ++jobs_;
  go_.store(jobs_, std::memory_order_release);
}

bool NodeWorker::wait_until(std::int64_t until_ns) noexcept {
  for (int spins = 0;; ++spins) {
    if (done_.load(std::memory_order_acquire) == jobs_) return true;
    if (spins == kSpinsPerClockRead) {
      spins = 0;
      if (now_ns() >= until_ns) {
        ++misses_;
        return false;
      }
    }
    cpu_relax();
  }
}

bool NodeWorker::idle() const noexcept { return done_.load(std::memory_order_acquire) == jobs_; }

void NodeWorker::set_stall_hook(StallHook hook, void* user) noexcept {
  stall_user_.store(user, std::memory_order_relaxed);
  stall_hook_.store(hook, std::memory_order_release);
}

}  // namespace solver
