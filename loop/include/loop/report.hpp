// What every program that runs a real-time loop reports (iiwa-mpc, iiwa-robot-sim, the drive sim):
// the run's status, the real-time set-up, the loop's resource use after warm-up, and (with
// rt::add_cycle_stats) the cycle statistics. LoopMonitor collects the resource part on the loop
// thread; LoopReport is the struct with the one to_json. Program-specific sections (the transport's,
// the guard's, the task metrics) are added to the same JSON object by their owners.
#pragma once

#include <nlohmann/json_fwd.hpp>
#include <cstdint>
#include <rt/rusage.hpp>
#include <rt/setup.hpp>
#include <string>
#include <vector>

namespace loop {

// Why the loop ended.
enum class StopReason : std::uint8_t {
  Completed,       // ran its cycles or duration
  Interrupted,     // SIGINT / SIGTERM
  ConnectionLost,  // the link was lost longer than the lost timeout
};
const char* to_string(StopReason s) noexcept;

// The honest verdict on a run:
//   ok        the loop ran as specified: no session interruption, deadline misses at most the
//             allowed fraction, no guard trip, no controller fallback;
//   degraded  it ran to its end (or was interrupted) but with any of those, each counted;
//   failed    it could not do its job: the link was lost (the run ended early), the robot never
//             accepted a torque command, or the robot made a safety stop (a limit was violated).
enum class RunStatus : std::uint8_t { Ok, Degraded, Failed };
const char* to_string(RunStatus s) noexcept;

struct HealthCounts {
  StopReason stop = StopReason::Completed;
  std::uint64_t cycles = 0;
  std::uint64_t deadline_misses = 0;         // periods skipped
  std::uint64_t commanding_interrupted = 0;  // the robot left commanding (or the link was lost) mid-run
  std::uint64_t guard_trips = 0;
  std::uint64_t fallback_ticks = 0;
  bool never_commanded = false;              // a transport that must be commanded never was
  std::uint64_t robot_safety_stops = 0;      // the robot stopped the arm (a limit violated): failed
};
struct HealthLimits {
  double max_deadline_miss_ratio = 1e-3;     // missed periods / all periods tolerated in an ok run
};
struct Verdict {
  RunStatus status = RunStatus::Ok;
  std::vector<std::string> reasons;          // e.g. "2 commanding interruptions"; empty when ok
};
Verdict judge(const HealthCounts& h, const HealthLimits& limits);

// Counts in-loop resources from the end of warm-up (or the whole loop if it is never reached).
// Call begin() before the first cycle, at_cycle(n) at the start of every cycle, end() after the loop;
// at_cycle costs one comparison except at the warm-up boundary (two getrusage calls, one mallinfo2, one
// read of /proc/self/statm).
class LoopMonitor {
 public:
  using Counter = std::uint64_t (*)() noexcept;  // e.g. the program's heap-allocation count
  LoopMonitor(long long warmup_cycles, Counter allocations) noexcept
      : warmup_(warmup_cycles), allocations_(allocations) {}
  void begin() noexcept;
  void at_cycle(long long cycle) noexcept {
    if (!steady_ && cycle == warmup_) mark_steady();
  }
  void end() noexcept;

  bool steady() const noexcept { return steady_; }
  long long warmup_cycles() const noexcept { return warmup_; }
  const rt::RusageCounters& usage() const noexcept { return steady_ ? steady_usage_.thread() : whole_.thread(); }
  const rt::RusageCounters& whole_usage() const noexcept { return whole_.thread(); }
  std::uint64_t allocations() const noexcept { return steady_ ? alloc_end_ - alloc_steady_ : alloc_end_ - alloc_begin_; }
  std::uint64_t allocations_whole_loop() const noexcept { return alloc_end_ - alloc_begin_; }
  long long heap_delta_bytes() const noexcept { return heap_end_ - (steady_ ? heap_steady_ : heap_begin_); }
  // Resident set size (kB) at the start of the steady part (or the loop) and at its end.
  long long rss_start_kb() const noexcept { return steady_ ? rss_steady_kb_ : rss_begin_kb_; }
  long long rss_end_kb() const noexcept { return rss_end_kb_; }

 private:
  void mark_steady() noexcept;
  std::uint64_t count() const noexcept { return allocations_ ? allocations_() : 0; }

  long long warmup_;
  Counter allocations_;
  bool steady_ = false;
  rt::RusageDelta whole_, steady_usage_;
  std::uint64_t alloc_begin_ = 0, alloc_steady_ = 0, alloc_end_ = 0;
  long long heap_begin_ = 0, heap_steady_ = 0, heap_end_ = 0;
  long long rss_begin_kb_ = 0, rss_steady_kb_ = 0, rss_end_kb_ = 0;
};

struct LoopReport {
  std::string tool;
  double rate_hz = 0.0;
  StopReason stop = StopReason::Completed;
  Verdict verdict;
  rt::RtSetupReport rt;
  const LoopMonitor* monitor = nullptr;  // the loop's resource counts (required)
  std::string allocations_definition = "heap allocations (malloc, calloc, realloc, aligned allocations, operator new) "
                                        "made by the program's code on the loop, counted by wrapping the allocator";
};

// {tool, rate_hz, status, status_reasons, stop_reason, rt, warmup_cycles, page_faults, context_switches,
//  allocations, allocations_whole_loop, allocations_definition, heap_in_use_delta_bytes,
//  resident_memory_kb {start, end, growth_percent}}
void to_json(nlohmann::json& j, const LoopReport& r);

}  // namespace loop
