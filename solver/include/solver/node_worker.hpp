// A second thread for the solver's node pass: one worker, created at start-up, that spins on a barrier
// and runs the job it is released with (FddpSolver's derivative phase gives it the upper part of the
// running nodes, solver/src/node_pass.cpp).
//
// The barrier is two counters: release() publishes the job and bumps `go` (release order); the worker,
// spinning on `go` with a pause instruction, runs the job and stores its number in `done`; wait_until()
// spins on `done` (acquire) until it arrives or a time bound passes. Per job: no allocation, no lock, no
// system call (the clock is read through the vDSO). Between jobs the worker spins, keeping its CPU busy
// (give it a CPU of its own, e.g. isolcpus) - unless set_idle_sleep(period, margin) is set: then after a
// job released at least period - margin after the one before (jobs once per period: one derivative phase
// per tick) it sleeps (one clock_nanosleep on the worker's side, none on the caller's) until `margin`
// before the next is due (its release + period) and spins from there; jobs in quicker succession (back
// to back ticks, several iterations per tick) find it spinning. A SCHED_FIFO thread
// that spins all the time exceeds the kernel's real-time budget (sched_rt_runtime_us, 950 ms per s by
// default) and is throttled for the rest of each second: every job then misses its barrier.
//
// A worker that misses the bound (stalled: preempted, throttled, a test hook) is not waited for: the
// caller cuts its work and must not touch what the job writes until idle() says the job ended (the
// solver refuses every call that would, with Timeout: fddp.hpp).
//
// start() runs the caller's thread set-up ON the worker thread before it spins (the programs pin it and
// give it SCHED_FIFO there with rt::setup_realtime); stop() (or the destructor) ends and joins it.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <string>
#include <thread>

namespace solver {

class NodeWorker {
 public:
  // The work the worker runs once per release: job(context). Plain function pointer: no allocation.
  using Job = void (*)(void* context) noexcept;
  // Run on the worker thread before it starts spinning; false (with a message in error) ends the thread
  // and makes start() fail.
  using ThreadSetup = std::function<bool(std::string& error)>;
  // Test hook (fault injection: a stalled worker): called on the worker thread before each job.
  using StallHook = void (*)(void* user) noexcept;

  NodeWorker() = default;
  ~NodeWorker();
  NodeWorker(const NodeWorker&) = delete;
  NodeWorker& operator=(const NodeWorker&) = delete;

  // Creates the thread (the only allocation) and waits for its set-up; false (error set) if it failed.
  bool start(const ThreadSetup& setup, std::string& error);
  void stop() noexcept;
  bool running() const noexcept { return thread_.joinable(); }

  // --- Per job (the controller's thread; never while !idle()).
  // Publishes the job and releases the worker; release_ns is the caller's clock reading (monotonic ns),
  // the start of the worker's wake-up latency.
  void release(Job job, void* context, std::int64_t release_ns) noexcept;
  // Spins until the released job is done (true) or the steady-clock time `until_ns` has passed (false:
  // counted as a miss). The clock is read every few hundred spins.
  bool wait_until(std::int64_t until_ns) noexcept;
  // The last released job is done (acquire: its writes are visible to the caller).
  bool idle() const noexcept;

  // --- Figures (read on the controller's thread after wait_until() returned true).
  std::uint64_t jobs() const noexcept { return jobs_; }
  std::uint64_t misses() const noexcept { return misses_; }
  // Release to the worker's start of the last job (ns): the worker's own wake-up latency.
  std::int64_t last_wake_ns() const noexcept { return wake_ns_.load(std::memory_order_relaxed); }
  // The worker thread's id (tests: which thread ran a node).
  std::thread::id thread_id() const noexcept { return thread_.get_id(); }

  void set_stall_hook(StallHook hook, void* user) noexcept;
  // Sleep between jobs released every period_ns, waking margin_ns before the next is due (0: spin).
  void set_idle_sleep(std::int64_t period_ns, std::int64_t margin_ns) noexcept;

  // How long a caller without a deadline waits for a job after releasing it (node_pass.hpp), ns > 0.
  static constexpr std::int64_t kDefaultStallLimitNs = 1'000'000;
  void set_stall_limit_ns(std::int64_t ns) noexcept { stall_limit_ns_ = ns > 0 ? ns : kDefaultStallLimitNs; }
  std::int64_t stall_limit_ns() const noexcept { return stall_limit_ns_; }

  static std::int64_t now_ns() noexcept;  // steady_clock, ns

 private:
  void spin(std::uint64_t seen) noexcept;

  std::thread thread_;
  // Barrier state, each on its own cache line (the two threads write different ones).
  alignas(64) std::atomic<std::uint64_t> go_{0};
  alignas(64) std::atomic<std::uint64_t> done_{0};
  alignas(64) std::atomic<bool> quit_{false};
  std::atomic<std::int64_t> wake_ns_{0};
  std::atomic<std::int64_t> idle_sleep_ns_{0};  // period - margin; 0: spin
  // The job, written by release() before go_ (release) and read by the worker after it (acquire).
  Job job_ = nullptr;
  void* context_ = nullptr;
  std::int64_t release_ns_ = 0;
  std::atomic<StallHook> stall_hook_{nullptr};
  std::atomic<void*> stall_user_{nullptr};
  // Controller-side counters.
  std::uint64_t jobs_ = 0;
  std::uint64_t misses_ = 0;
  std::int64_t stall_limit_ns_ = kDefaultStallLimitNs;
};

}  // namespace solver
