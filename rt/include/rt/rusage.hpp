// getrusage counters that reveal real-time trouble, and their deltas over the loop: minor and
// major page faults (memory not locked / prefaulted) and voluntary / involuntary context switches
// (blocking calls / preemption). RUSAGE_THREAD counts the loop thread only, RUSAGE_SELF the whole
// process. read_rusage() is one syscall: noexcept, no allocation, fine at loop start and end.
#pragma once

#include <cstdint>

namespace rt {

enum class RusageScope { Thread, Process };

struct RusageCounters {
  std::int64_t minor_faults = 0;
  std::int64_t major_faults = 0;
  std::int64_t voluntary_switches = 0;
  std::int64_t involuntary_switches = 0;
};

RusageCounters read_rusage(RusageScope scope) noexcept;  // zeros if getrusage fails
RusageCounters operator-(const RusageCounters& a, const RusageCounters& b) noexcept;

// Thread and process counters between begin() and end(), both called on the loop thread.
class RusageDelta {
 public:
  void begin() noexcept {
    thread0_ = read_rusage(RusageScope::Thread);
    process0_ = read_rusage(RusageScope::Process);
  }
  void end() noexcept {
    thread_ = read_rusage(RusageScope::Thread) - thread0_;
    process_ = read_rusage(RusageScope::Process) - process0_;
  }
  const RusageCounters& thread() const noexcept { return thread_; }
  const RusageCounters& process() const noexcept { return process_; }

 private:
  RusageCounters thread0_, process0_, thread_, process_;
};

}  // namespace rt
