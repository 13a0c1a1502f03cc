// Per-cycle measurement of the real-time loop, with all storage allocated at construction.
//
//   CycleSample  one cycle: wake-up latency, compute time (wall and thread CPU), I/O time (the
//                rest of the work: transport read/send, logging), slack (the next deadline minus
//                the end of the work; negative = the cycle overran), periods missed.
//   CycleMeter   takes those timestamps inside a cycle (BasicCycleMeter<Clock> for a fake clock):
//                    WakeResult w = timer.wait_next();
//                    meter.begin(w);                     // wake-up
//                    read_transport();                   // I/O
//                    meter.compute_begin(); compute(); meter.compute_end();
//                    send(); log();                      // I/O
//                    stats.record(meter.end());          // end of work
//   CycleStats   streaming cyclictest-style histograms (latency_histogram.hpp) of wake-up
//                latency, compute wall / CPU time and I/O time over every cycle, running
//                min/max/avg of slack, and the samples themselves: sample_capacity records, a
//                ring that keeps the last N once full (capacity = cycles keeps them all).
//                Percentiles: exact from the samples when every cycle is stored, else from the
//                histogram (1 us resolution); LatencySummary::exact says which.
// begin/compute_*/end/record are noexcept, O(1) and allocation-free; summary()/samples() are
// for after the loop (they allocate).
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "rt/clock.hpp"
#include "rt/latency_histogram.hpp"
#include "rt/periodic.hpp"

namespace rt {

struct CycleSample {
  std::uint64_t cycle = 0;  // 0-based index, set by CycleStats::record
  std::int64_t wakeup_ns = 0;
  std::int64_t compute_ns = 0;
  std::int64_t compute_cpu_ns = 0;
  std::int64_t io_ns = 0;
  std::int64_t slack_ns = 0;
  std::uint64_t missed = 0;
};

template <class Clock = MonotonicClock>
class BasicCycleMeter {
 public:
  explicit BasicCycleMeter(Clock clock = Clock{}) noexcept : clock_(clock) {}
  void begin(const WakeResult& w) noexcept {
    wake_ = w;
    compute_ns_ = compute_cpu_ns_ = 0;
  }
  void compute_begin() noexcept {
    t0_ = clock_.now_ns();
    c0_ = clock_.cpu_ns();
  }
  void compute_end() noexcept {
    compute_cpu_ns_ += clock_.cpu_ns() - c0_;
    compute_ns_ += clock_.now_ns() - t0_;
  }
  // End of the cycle's work: everything since the wake-up that was not compute counts as I/O.
  CycleSample end() noexcept {
    const std::int64_t t = clock_.now_ns();
    CycleSample s;
    s.wakeup_ns = wake_.latency_ns;
    s.compute_ns = compute_ns_;
    s.compute_cpu_ns = compute_cpu_ns_;
    s.io_ns = (t - wake_.wake_ns) - compute_ns_;
    s.slack_ns = wake_.next_deadline_ns - t;
    s.missed = wake_.missed;
    return s;
  }

 private:
  Clock clock_;
  WakeResult wake_{};
  std::int64_t t0_ = 0, c0_ = 0, compute_ns_ = 0, compute_cpu_ns_ = 0;
};
using CycleMeter = BasicCycleMeter<>;

// Samples a program keeps for exact percentiles: the last kRecentSamples cycles at most (longer runs
// report the histograms' 1 us percentiles), so memory stays bounded whatever the run length.
inline constexpr long long kRecentSamples = 20'000;
// The sample capacity for a run of max_cycles (<= 0: no set length).
constexpr std::size_t recent_sample_capacity(long long max_cycles) noexcept {
  return static_cast<std::size_t>(max_cycles > 0 && max_cycles < kRecentSamples ? max_cycles : kRecentSamples);
}

struct CycleStatsConfig {
  std::size_t sample_capacity = 0;  // samples kept (the last N once full); 0 = histograms only
  std::size_t histogram_bins = 10000;
  std::size_t outlier_capacity = 1000;  // wake-up latency outliers (cycle numbers)
  std::int64_t outlier_threshold_ns = LatencyHistogram::kNoThreshold;  // also list cycles at/above this
};

enum class Metric { Wakeup, Compute, ComputeCpu, Io, Slack };

struct LatencySummary {
  std::uint64_t count = 0;
  double min_us = 0, avg_us = 0, max_us = 0;
  double p50_us = 0, p99_us = 0, p999_us = 0, p9999_us = 0;
  bool exact = false;  // percentiles from every sample (true) or from the 1 us histogram (false)
};

class CycleStats {
 public:
  explicit CycleStats(const CycleStatsConfig& config);

  void record(CycleSample s) noexcept;
  void reset() noexcept;

  std::uint64_t cycles() const noexcept { return cycles_; }
  std::uint64_t missed_periods() const noexcept { return missed_; }
  std::uint64_t overruns() const noexcept { return overruns_; }  // cycles with slack < 0
  bool all_samples_stored() const noexcept { return cycles_ <= samples_.size(); }

  // Wakeup, Compute, ComputeCpu, Io (Slack has no histogram: it is signed).
  const LatencyHistogram& histogram(Metric m) const noexcept;
  // Stored samples in chronological order (allocates).
  std::vector<CycleSample> samples() const;
  // Summary of one metric (allocates when computing exact percentiles). Slack percentiles come
  // from the stored samples (the last N if the ring wrapped; exact = false then).
  LatencySummary summary(Metric m) const;

 private:
  std::vector<CycleSample> samples_;
  std::size_t next_ = 0;
  std::uint64_t cycles_ = 0, missed_ = 0, overruns_ = 0;
  LatencyHistogram wakeup_, compute_, compute_cpu_, io_;
  std::int64_t slack_min_ = 0, slack_max_ = 0, slack_sum_ = 0;
};

// Exact nearest-rank summary of values in ns (sorts a copy).
LatencySummary summarize_exact(std::vector<std::int64_t> values_ns);
// Summary from a histogram (percentiles at 1 us resolution; min/avg/max exact).
LatencySummary summarize_histogram(const LatencyHistogram& h);

}  // namespace rt
