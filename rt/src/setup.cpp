// The real-time set-up steps (see setup.hpp for the modes). Each step is a small function that
// returns what it achieved; run_steps() applies the mode (Enforce stops, Warn continues, Off
// skips) and builds the report.
#include "rt/setup.hpp"

#include <alloca.h>
#include <fcntl.h>
#include <malloc.h>
#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <iterator>

namespace rt {
namespace {

struct StepResult {
  bool achieved;
  std::string detail;
};

std::string errno_text(int err) { return std::string(std::strerror(err)) + " (errno " + std::to_string(err) + ")"; }

std::size_t page_size() {
  const long p = ::sysconf(_SC_PAGESIZE);
  return p > 0 ? static_cast<std::size_t>(p) : 4096;
}

// Bytes of stack below the caller's frame (the stack grows down towards stackaddr).
bool stack_room(std::size_t& room) {
  pthread_attr_t attr;
  if (::pthread_getattr_np(::pthread_self(), &attr) != 0) return false;
  void* addr = nullptr;
  std::size_t size = 0;
  const bool ok = ::pthread_attr_getstack(&attr, &addr, &size) == 0;
  ::pthread_attr_destroy(&attr);
  if (!ok) return false;
  char here = 0;
  const auto sp = reinterpret_cast<std::uintptr_t>(&here);
  const auto low = reinterpret_cast<std::uintptr_t>(addr);
  room = sp > low ? sp - low : 0;
  return true;
}

constexpr std::size_t kStackMargin = 64 * 1024;  // kept free below the prefaulted region

// ---- the steps -------------------------------------------------------------------------

// "; RLIMIT_MEMLOCK N bytes" when the limit is finite (it caps what MCL_FUTURE lets grow later).
std::string memlock_limit_text() {
  rlimit lim{};
  if (::getrlimit(RLIMIT_MEMLOCK, &lim) == 0 && lim.rlim_cur != RLIM_INFINITY)
    return "; RLIMIT_MEMLOCK " + std::to_string(lim.rlim_cur) + " bytes";
  return "";
}

StepResult do_mlockall() {
  if (::mlockall(MCL_CURRENT | MCL_FUTURE) == 0) return {true, "MCL_CURRENT|MCL_FUTURE" + memlock_limit_text()};
  return {false, errno_text(errno) + memlock_limit_text()};
}

StepResult do_malloc_no_trim() {
  const bool trim = ::mallopt(M_TRIM_THRESHOLD, -1) == 1;
  const bool mmap = ::mallopt(M_MMAP_MAX, 0) == 1;
  if (trim && mmap) return {true, "M_TRIM_THRESHOLD=-1 M_MMAP_MAX=0"};
  return {false, std::string("mallopt failed:") + (trim ? "" : " M_TRIM_THRESHOLD") + (mmap ? "" : " M_MMAP_MAX")};
}

__attribute__((noinline)) void touch_stack(std::size_t bytes, std::size_t page) {
  auto* p = static_cast<volatile unsigned char*>(alloca(bytes));
  for (std::size_t i = 0; i < bytes; i += page) p[i] = 0;
  p[bytes - 1] = 0;
}

StepResult do_prefault_stack(std::size_t bytes) {
  std::size_t room = 0;
  if (!stack_room(room)) return {false, "pthread_getattr_np failed: cannot size the stack"};
  if (bytes + kStackMargin > room)
    return {false, "only " + std::to_string(room) + " bytes of stack left below this frame"};
  touch_stack(bytes, page_size());
  return {true, "touched " + std::to_string(bytes) + " bytes (" + std::to_string(room) + " available)"};
}

StepResult do_prefault_heap(std::size_t bytes, bool no_trim) {
  auto* p = static_cast<volatile unsigned char*>(std::malloc(bytes));
  if (p == nullptr) return {false, "malloc(" + std::to_string(bytes) + ") failed" + memlock_limit_text()};
  const std::size_t page = page_size();
  for (std::size_t i = 0; i < bytes; i += page) p[i] = 0;
  std::free(const_cast<unsigned char*>(p));
  std::string d = "touched " + std::to_string(bytes) + " bytes";
  if (!no_trim) d += "; malloc_no_trim not in effect, so free() may have returned it to the system";
  return {true, d};
}

StepResult do_affinity(int cpu) {
  cpu_set_t set;
  CPU_ZERO(&set);
  CPU_SET(cpu, &set);
  const int rc = ::pthread_setaffinity_np(::pthread_self(), sizeof(set), &set);
  if (rc != 0) return {false, errno_text(rc)};
  cpu_set_t back;
  CPU_ZERO(&back);
  if (::pthread_getaffinity_np(::pthread_self(), sizeof(back), &back) != 0 || CPU_COUNT(&back) != 1 ||
      !CPU_ISSET(cpu, &back))
    return {false, "affinity read back differs"};
  return {true, "pinned to cpu " + std::to_string(cpu)};
}

StepResult do_sched_fifo(int priority) {
  sched_param sp{};
  sp.sched_priority = priority;
  const int rc = ::pthread_setschedparam(::pthread_self(), SCHED_FIFO, &sp);
  if (rc != 0) return {false, errno_text(rc)};
  int policy = 0;
  sched_param back{};
  if (::pthread_getschedparam(::pthread_self(), &policy, &back) != 0 || policy != SCHED_FIFO ||
      back.sched_priority != priority)
    return {false, "policy read back differs"};
  return {true, "SCHED_FIFO " + std::to_string(back.sched_priority)};
}

int g_dma_fd = -1;  // held open for the process lifetime: closing it drops the request

StepResult do_dma_latency() {
  if (g_dma_fd >= 0) return {true, "0 us (already held)"};
  const int fd = ::open("/dev/cpu_dma_latency", O_RDWR | O_CLOEXEC);
  if (fd < 0) return {false, "open /dev/cpu_dma_latency: " + errno_text(errno)};
  const std::int32_t zero = 0;
  if (::write(fd, &zero, sizeof zero) != static_cast<ssize_t>(sizeof zero)) {
    const int err = errno;
    ::close(fd);
    return {false, "write: " + errno_text(err)};
  }
  g_dma_fd = fd;
  std::int32_t now = -1;
  std::string d = "0 us requested, fd kept open";
  if (::pread(fd, &now, sizeof now, 0) == static_cast<ssize_t>(sizeof now)) d += "; current " + std::to_string(now) + " us";
  return {true, d};
}

// ---- the mode logic ---------------------------------------------------------------------

struct StepPlan {
  std::string_view name;
  bool requested;
  std::string request_text;
  std::function<StepResult()> run;
  const char* unavailable = nullptr;  // why this build cannot do the step (skipped, not failed)
};

// ASan and TSan reserve terabytes of shadow memory: mlockall would try to lock (and so fault in) all
// of it. A sanitizer build therefore skips the memory-locking steps, saying so in the report.
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
constexpr const char* kNoLockInThisBuild = "skipped: sanitizer build (its shadow memory cannot be locked)";
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer)
constexpr const char* kNoLockInThisBuild = "skipped: sanitizer build (its shadow memory cannot be locked)";
#else
constexpr const char* kNoLockInThisBuild = nullptr;
#endif
#else
constexpr const char* kNoLockInThisBuild = nullptr;
#endif

RtStep make_step(const StepPlan& plan) {
  RtStep s;
  s.name = std::string(plan.name);
  s.requested = plan.requested ? plan.request_text : "no";
  return s;
}

// The steps in their order; the heap prefault learns from no_trim_done whether the malloc step ran.
std::vector<StepPlan> step_plans(const RtConfig& c, bool& no_trim_done) {
  return {
      {kStepMlockall, c.lock_memory, "MCL_CURRENT|MCL_FUTURE", [] { return do_mlockall(); }, kNoLockInThisBuild},
      {kStepMallocNoTrim, c.lock_memory, "M_TRIM_THRESHOLD=-1 M_MMAP_MAX=0",
       [&no_trim_done] {
         StepResult o = do_malloc_no_trim();
         no_trim_done = o.achieved;
         return o;
       },
       kNoLockInThisBuild},
      {kStepPrefaultStack, c.prefault_stack_bytes > 0, std::to_string(c.prefault_stack_bytes) + " bytes",
       [&c] { return do_prefault_stack(c.prefault_stack_bytes); }},
      {kStepPrefaultHeap, c.prefault_heap_bytes > 0, std::to_string(c.prefault_heap_bytes) + " bytes",
       [&c, &no_trim_done] { return do_prefault_heap(c.prefault_heap_bytes, no_trim_done); }},
      {kStepAffinity, c.cpu != -1, "cpu " + std::to_string(c.cpu), [&c] { return do_affinity(c.cpu); }},
      {kStepSchedFifo, true, "SCHED_FIFO " + std::to_string(c.priority), [&c] { return do_sched_fifo(c.priority); }},
      {kStepDmaLatency, c.dma_latency, "0 us", [] { return do_dma_latency(); }},
  };
}

}  // namespace

int cpu_count() noexcept {
  const long n = ::sysconf(_SC_NPROCESSORS_CONF);
  return n > 0 ? static_cast<int>(n) : 1;
}

std::vector<ConfigIssue> validate(const RtConfig& c) {
  std::vector<ConfigIssue> issues;
  if (c.priority < 1 || c.priority > 99)
    issues.push_back({std::string(kStepSchedFifo),
                      "priority " + std::to_string(c.priority) + " out of range (SCHED_FIFO 1..99)"});
  const int n = cpu_count();
  if (c.cpu < -1 || c.cpu >= n)
    issues.push_back({std::string(kStepAffinity), "cpu " + std::to_string(c.cpu) + " out of range: this machine has " +
                                                      std::to_string(n) + " CPUs (valid: -1 = no affinity, 0.." +
                                                      std::to_string(n - 1) + ")"});
  if (c.prefault_stack_bytes > 0) {
    std::size_t room = 0;
    if (stack_room(room) && c.prefault_stack_bytes + kStackMargin > room)
      issues.push_back({std::string(kStepPrefaultStack), "prefault_stack_bytes " + std::to_string(c.prefault_stack_bytes) +
                                                             " exceeds the stack left to this thread (" +
                                                             std::to_string(room) + " bytes, minus a " +
                                                             std::to_string(kStackMargin) + "-byte margin)"});
  }
  constexpr std::size_t kMaxHeap = std::size_t{1} << 36;  // 64 GiB: a typo, not a request
  if (c.prefault_heap_bytes > kMaxHeap)
    issues.push_back({std::string(kStepPrefaultHeap), "prefault_heap_bytes " + std::to_string(c.prefault_heap_bytes) +
                                                          " is larger than 64 GiB"});
  return issues;
}

RtSetupReport setup_realtime(const RtConfig& c) {
  bool no_trim_done = false;
  const std::vector<StepPlan> plans = step_plans(c, no_trim_done);

  RtSetupReport report;
  report.mode = c.mode;
  const std::vector<ConfigIssue> issues = c.mode == RtMode::Off ? std::vector<ConfigIssue>{} : validate(c);
  auto issue_for = [&](std::string_view step) -> const ConfigIssue* {
    for (const ConfigIssue& i : issues)
      if (i.step == step) return &i;
    return nullptr;
  };
  const bool refuse_all = c.mode == RtMode::Enforce && !issues.empty();

  auto fail = [&](RtStep& s, std::string detail) {
    s.achieved = false;
    s.detail = std::move(detail);
    if (report.ok) report.error = s.name + ": " + s.detail;
    report.ok = false;
  };

  for (const StepPlan& plan : plans) {
    RtStep s = make_step(plan);
    const ConfigIssue* issue = issue_for(plan.name);
    if (c.mode == RtMode::Off) {
      s.skipped = true;
      s.detail = "skipped (mode off)";
    } else if (!plan.requested) {
      s.skipped = true;
      s.detail = "not requested";
    } else if (plan.unavailable != nullptr) {
      s.skipped = true;
      s.detail = plan.unavailable;
    } else if (issue != nullptr) {
      fail(s, issue->message);
    } else if (refuse_all) {
      s.skipped = true;
      s.detail = "not attempted: invalid configuration";
    } else if (c.mode == RtMode::Enforce && !report.ok) {
      s.skipped = true;
      s.detail = "not attempted: an earlier step failed";
    } else {
      StepResult o = plan.run();
      if (o.achieved) {
        s.achieved = true;
        s.detail = std::move(o.detail);
      } else {
        fail(s, std::move(o.detail));
      }
    }
    report.steps.push_back(std::move(s));
  }
  return report;
}

namespace {
constexpr const char* kModeNames[] = {"enforce", "warn", "off"};  // in enumerator order
}  // namespace

bool parse_mode(std::string_view text, RtMode& mode) noexcept {
  const auto* found = std::find(std::begin(kModeNames), std::end(kModeNames), text);
  if (found == std::end(kModeNames)) return false;
  mode = static_cast<RtMode>(found - std::begin(kModeNames));
  return true;
}

const char* mode_name(RtMode mode) noexcept {
  const auto i = static_cast<std::size_t>(mode);
  return i < std::size(kModeNames) ? kModeNames[i] : "?";
}

std::vector<std::string> report_lines(const RtSetupReport& r) {
  std::vector<std::string> lines;
  for (const RtStep& s : r.steps) {
    const char* state = s.achieved ? "ok" : s.skipped ? "skipped" : "FAILED";
    lines.push_back(s.name + ": " + state + " (requested " + s.requested + "; " + s.detail + ")");
  }
  return lines;
}

std::vector<std::string> failure_lines(const RtSetupReport& r) {
  std::vector<std::string> lines;
  for (const RtStep& s : r.steps)
    if (s.failed()) lines.push_back("rt: warning: " + s.name + " failed: " + s.detail);
  return lines;
}

RtSetupReport setup_realtime_reporting(const RtConfig& config, const char* program) {
  RtSetupReport report = setup_realtime(config);
  if (report.must_abort()) {
    std::fprintf(stderr, "%s: real-time set-up failed (mode enforce): %s\n", program, report.error.c_str());
  } else {
    for (const std::string& l : failure_lines(report)) std::fprintf(stderr, "%s: %s\n", program, l.c_str());
  }
  return report;
}

}  // namespace rt
