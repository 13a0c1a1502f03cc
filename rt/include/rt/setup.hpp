// Real-time set-up of the calling thread and process as ONE explicit, checked step, done before
// the loop starts: mlockall, no malloc trimming / mmap (freed heap stays locked), stack and heap
// prefault, CPU affinity, SCHED_FIFO priority, /dev/cpu_dma_latency = 0.
//
// Every step is recorded in an RtSetupReport {name, requested, achieved, skipped, detail}:
//   Enforce  stop at the first failed step; report.ok = false and report.error names the step.
//            The configuration is validated first: an invalid setting (priority 100, cpu 999)
//            fails at the step it belongs to before any step has changed the process.
//   Warn     attempt every step (a step with an invalid setting fails without being tried), record failures and continue (the caller prints
//            failure_lines(report), one line per failed step, and runs anyway).
//   Off      change nothing; every step is recorded as skipped.
// Scheduling and affinity apply to the CALLING thread: call this from the thread that runs the
// loop. Threads it creates afterwards inherit both (LogWriter resets its own thread).
// Allocates (strings) and may take milliseconds (prefault): never call it from the loop.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

namespace rt {

enum class RtMode { Enforce, Warn, Off };

struct RtConfig {
  RtMode mode = RtMode::Warn;
  int priority = 80;                             // SCHED_FIFO priority, 1..99
  int cpu = -1;                                  // pin to this CPU; -1 = leave affinity alone
  bool lock_memory = true;                       // mlockall + no malloc trim/mmap
  std::size_t prefault_stack_bytes = 256 * 1024; // 0 = skip
  std::size_t prefault_heap_bytes = 8 << 20;     // 0 = skip
  bool dma_latency = true;                       // hold /dev/cpu_dma_latency = 0 for the process
};

// Step names, in execution order (also the names used in the report and in error strings).
inline constexpr std::string_view kStepMlockall = "mlockall";
inline constexpr std::string_view kStepMallocNoTrim = "malloc_no_trim";
inline constexpr std::string_view kStepPrefaultStack = "prefault_stack";
inline constexpr std::string_view kStepPrefaultHeap = "prefault_heap";
inline constexpr std::string_view kStepAffinity = "cpu_affinity";
inline constexpr std::string_view kStepSchedFifo = "sched_fifo";
inline constexpr std::string_view kStepDmaLatency = "dma_latency";

struct RtStep {
  std::string name;       // one of the kStep* names
  std::string requested;  // what was asked, e.g. "SCHED_FIFO 80", "cpu 1", "262144 bytes"
  bool achieved = false;  // the effect is in place
  bool skipped = false;   // not attempted: mode Off, not requested, or Enforce stopped earlier
  std::string detail;     // value read back, strerror, or why it was skipped
  bool failed() const noexcept { return !achieved && !skipped; }
};

struct RtSetupReport {
  RtMode mode = RtMode::Off;
  bool ok = true;      // no step failed (in Warn mode the caller may run with ok == false)
  std::string error;   // the first failure, "<step>: <detail>"; empty when ok
  std::vector<RtStep> steps;
  // Enforce and something failed: the caller must not start the loop.
  bool must_abort() const noexcept { return mode == RtMode::Enforce && !ok; }
};

// One problem with the configuration, attributed to the step it would break.
struct ConfigIssue {
  std::string step;
  std::string message;
};

// Checks ranges without changing anything: priority 1..99, -1 <= cpu < number of CPUs,
// sizes within limits (stack prefault < the thread's stack). Empty = valid.
std::vector<ConfigIssue> validate(const RtConfig& config);

// Applies the configuration to the calling thread / process according to config.mode.
RtSetupReport setup_realtime(const RtConfig& config);

// "enforce" | "warn" | "off" (case-sensitive); false on anything else.
bool parse_mode(std::string_view text, RtMode& mode) noexcept;
const char* mode_name(RtMode mode) noexcept;

// One human-readable line per step: "sched_fifo: ok (requested SCHED_FIFO 80; SCHED_FIFO 80)".
std::vector<std::string> report_lines(const RtSetupReport& report);
// One line per FAILED step, "rt: warning: <step> failed: <detail>" (what Warn mode prints).
std::vector<std::string> failure_lines(const RtSetupReport& report);

// setup_realtime() as a program's start-up runs it: the Warn-mode lines, or the Enforce failure
// ("<program>: real-time set-up failed (mode enforce): <error>"), go to stderr prefixed with the
// program's name. The caller stops when the returned report must_abort().
RtSetupReport setup_realtime_reporting(const RtConfig& config, const char* program);

// Number of CPUs configured on the machine (the bound for RtConfig::cpu).
int cpu_count() noexcept;

}  // namespace rt
