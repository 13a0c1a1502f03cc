#include "loop/report.hpp"

#include <fcntl.h>
#include <malloc.h>
#include <unistd.h>

#include <cstdio>

#include <nlohmann/json.hpp>
#include <rt/report_json.hpp>
#include <rt/setup_json.hpp>

namespace loop {

namespace {
long long heap_in_use() noexcept { return static_cast<long long>(mallinfo2().uordblks); }

// Resident pages of the process (second field of /proc/self/statm), in kB; 0 if unreadable.
long long rss_kb() noexcept {
  const int fd = ::open("/proc/self/statm", O_RDONLY | O_CLOEXEC);
  if (fd < 0) return 0;
  char buf[128];
  const ssize_t n = ::read(fd, buf, sizeof buf - 1);
  ::close(fd);
  if (n <= 0) return 0;
  buf[n] = '\0';
  long long size = 0, resident = 0;
  if (std::sscanf(buf, "%lld %lld", &size, &resident) != 2) return 0;
  return resident * (::sysconf(_SC_PAGESIZE) / 1024);
}
}  // namespace

const char* to_string(StopReason s) noexcept {
  static constexpr const char* kNames[] = {"completed", "interrupted", "connection_lost"};
  const auto i = static_cast<std::size_t>(s);
  return i < std::size(kNames) ? kNames[i] : "unknown";
}

const char* to_string(RunStatus s) noexcept {
  static constexpr const char* kNames[] = {"ok", "degraded", "failed"};
  const auto i = static_cast<std::size_t>(s);
  return i < std::size(kNames) ? kNames[i] : "unknown";
}

Verdict judge(const HealthCounts& h, const HealthLimits& limits) {
  Verdict v;
  auto add = [&](RunStatus s, std::uint64_t n, const char* what) {
    if (n == 0) return;
    v.reasons.push_back(std::to_string(n) + " " + what);
    if (s > v.status) v.status = s;
  };
  if (h.stop == StopReason::ConnectionLost) add(RunStatus::Failed, 1, "connection lost (the run ended early)");
  if (h.never_commanded) add(RunStatus::Failed, 1, "run without a single accepted torque command");
  add(RunStatus::Failed, h.robot_safety_stops, "robot safety stops (the robot stopped the arm: a limit was violated)");
  add(RunStatus::Degraded, h.commanding_interrupted, "commanding interruptions");
  add(RunStatus::Degraded, h.guard_trips, "guard trips");
  add(RunStatus::Degraded, h.fallback_ticks, "controller fallback ticks");
  // Missed periods as a fraction of all periods that elapsed (served + missed).
  const double periods = static_cast<double>(h.cycles + h.deadline_misses);
  if (static_cast<double>(h.deadline_misses) > limits.max_deadline_miss_ratio * periods)
    add(RunStatus::Degraded, h.deadline_misses, "deadline misses (more than the allowed fraction)");
  return v;
}

void LoopMonitor::begin() noexcept {
  alloc_begin_ = count();
  heap_begin_ = heap_in_use();
  rss_begin_kb_ = rss_kb();
  whole_.begin();
}

void LoopMonitor::mark_steady() noexcept {
  steady_ = true;
  steady_usage_.begin();
  alloc_steady_ = count();
  heap_steady_ = heap_in_use();
  rss_steady_kb_ = rss_kb();
}

void LoopMonitor::end() noexcept {
  whole_.end();
  if (steady_) steady_usage_.end();
  alloc_end_ = count();
  heap_end_ = heap_in_use();
  rss_end_kb_ = rss_kb();
}

void to_json(nlohmann::json& j, const LoopReport& r) {
  const LoopMonitor& m = *r.monitor;
  const rt::RusageCounters& us = m.usage();
  j["tool"] = r.tool;
  j["rate_hz"] = r.rate_hz;
  j["status"] = to_string(r.verdict.status);
  j["status_reasons"] = r.verdict.reasons;
  j["stop_reason"] = to_string(r.stop);
  j["rt"] = r.rt;
  j["isa"] = rt::isa_info();
  j["code_pages"] = rt::code_pages_at_start();
  j["warmup_cycles"] = m.warmup_cycles();
  j["page_faults"] = {{"minor", us.minor_faults},
                      {"major", us.major_faults},
                      {"scope", m.steady() ? "loop thread, after warm-up" : "loop thread, whole loop (no warm-up reached)"},
                      {"whole_loop_minor", m.whole_usage().minor_faults},
                      {"whole_loop_major", m.whole_usage().major_faults}};
  j["context_switches"] = {{"voluntary", us.voluntary_switches}, {"involuntary", us.involuntary_switches}};
  j["allocations"] = m.allocations();
  j["allocations_whole_loop"] = m.allocations_whole_loop();
  j["allocations_definition"] = r.allocations_definition;
  j["heap_in_use_delta_bytes"] = m.heap_delta_bytes();
  const double start = static_cast<double>(m.rss_start_kb());
  j["resident_memory_kb"] = {{"start", m.rss_start_kb()},
                             {"end", m.rss_end_kb()},
                             {"growth_percent", start > 0 ? 100.0 * (static_cast<double>(m.rss_end_kb()) - start) / start : 0.0},
                             {"scope", m.steady() ? "after warm-up" : "whole loop"}};
}

}  // namespace loop
