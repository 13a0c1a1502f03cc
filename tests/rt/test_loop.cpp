// A short real loop on the real clock (200 cycles at 1 kHz, SCHED_OTHER: no set-up) records sane
// values: no timing assertions beyond sanity, the VM is noisy. Also: wait_next, the meter,
// record and push make no heap allocation.
#include <gtest/gtest.h>

#include <cstdint>

#include "alloc_counter.hpp"
#include "rt/cycle_stats.hpp"
#include "rt/periodic.hpp"
#include "rt/rusage.hpp"
#include "rt/spsc_ring.hpp"

namespace {

constexpr std::int64_t kPeriod = 1'000'000;

void spin_ns(std::int64_t ns) {
  const std::int64_t end = rt::monotonic_ns() + ns;
  while (rt::monotonic_ns() < end) {
  }
}

// The loop's 200 cycles are counted everywhere, and every elapsed period was either served or
// counted as missed (next deadline = start + (served + missed + 1) periods).
void expect_cycles_and_missed_periods_counted(const rt::CycleStats& stats, const rt::PeriodicTimer<>& timer,
                                              const rt::SpscRing<rt::CycleSample>& ring, std::uint64_t sum_missed,
                                              std::int64_t elapsed) {
  EXPECT_EQ(stats.cycles(), 200u);
  EXPECT_EQ(timer.wakeups(), 200u);
  EXPECT_EQ(stats.missed_periods(), timer.missed_total());
  EXPECT_EQ(stats.missed_periods(), sum_missed);
  EXPECT_EQ((timer.next_deadline_ns() - timer.start_ns()) % kPeriod, 0);
  EXPECT_EQ((timer.next_deadline_ns() - timer.start_ns()) / kPeriod,
            static_cast<std::int64_t>(200 + timer.missed_total() + 1));
  EXPECT_GE(elapsed, 200 * kPeriod);
  EXPECT_EQ(ring.size(), 200u);
  EXPECT_EQ(ring.drops(), 0u);
}

// Each recorded sample of a cycle that computed for 50 us has sane values.
void expect_samples_sane(const rt::CycleStats& stats) {
  const auto samples = stats.samples();
  ASSERT_EQ(samples.size(), 200u);
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const rt::CycleSample& s = samples[i];
    EXPECT_EQ(s.cycle, i);
    EXPECT_GE(s.wakeup_ns, 0);
    EXPECT_GE(s.compute_ns, 50'000);
    EXPECT_GE(s.compute_cpu_ns, 0);
    EXPECT_LE(s.compute_cpu_ns, s.compute_ns + 1'000'000);  // CPU time cannot exceed wall by much
    EXPECT_GE(s.io_ns, 0);
    EXPECT_LE(s.slack_ns, kPeriod);
  }
}

// The wake-up summary is exact (every sample kept) and its percentiles are ordered.
void expect_wakeup_summary_ordered(const rt::CycleStats& stats) {
  const rt::LatencySummary w = stats.summary(rt::Metric::Wakeup);
  EXPECT_TRUE(w.exact);
  EXPECT_EQ(w.count, 200u);
  EXPECT_LE(w.min_us, w.p50_us);
  EXPECT_LE(w.p50_us, w.p99_us);
  EXPECT_LE(w.p99_us, w.max_us);
}

// The second half of the loop: no page fault, and each sleep a voluntary switch of this thread,
// counted in the process's total too.
void expect_warm_half_without_faults(const rt::RusageDelta& usage) {
  // The loop's memory (stack, stats, ring) was touched in the first half: no page fault after it.
  EXPECT_EQ(usage.thread().minor_faults, 0);
  EXPECT_EQ(usage.thread().major_faults, 0);
  EXPECT_GE(usage.thread().voluntary_switches, 90);
  EXPECT_GE(usage.process().voluntary_switches, usage.thread().voluntary_switches);
}

TEST(RealLoop, TwoHundredCyclesAtOneKilohertzRecordSaneValuesWithoutAllocating) {
  rt::CycleStatsConfig cfg;
  cfg.sample_capacity = 200;
  rt::CycleStats stats(cfg);
  rt::SpscRing<rt::CycleSample> ring(256);
  rt::PeriodicTimer<> timer(kPeriod);
  rt::CycleMeter meter;
  rt::RusageDelta usage;
  std::uint64_t sum_missed = 0;

  testing_support::AllocationScope allocs;
  const std::int64_t t_start = rt::monotonic_ns();
  timer.start();
  for (int i = 0; i < 200; ++i) {
    if (i == 100) usage.begin();  // the second half: a warm loop touches no new page
    const rt::WakeResult w = timer.wait_next();
    meter.begin(w);
    meter.compute_begin();
    spin_ns(50'000);
    meter.compute_end();
    const rt::CycleSample s = meter.end();
    stats.record(s);
    ring.push(s);
    sum_missed += w.missed;
  }
  const std::int64_t elapsed = rt::monotonic_ns() - t_start;
  usage.end();
  EXPECT_EQ(allocs.stop(), 0);

  expect_cycles_and_missed_periods_counted(stats, timer, ring, sum_missed, elapsed);
  expect_samples_sane(stats);
  expect_wakeup_summary_ordered(stats);
  expect_warm_half_without_faults(usage);
}

}  // namespace
