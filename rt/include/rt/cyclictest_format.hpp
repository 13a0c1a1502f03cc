// The histogram text format of `cyclictest -h N` (rt-tests 2.4), written and parsed, so the
// jitter comparison reads cyclictest's output and ours with the same code:
//
//   # Histogram
//   000000 000000          one line per 1 us bin: "%06d" bin, then "%06lu" count per thread (tab-separated)
//   ...
//   # Total: 000001992     samples inside the bins ("%09llu"; overflows are NOT included)
//   # Min Latencies: 00010
//   # Avg Latencies: 00047
//   # Max Latencies: 00410
//   # Histogram Overflows: 00008
//   # Histogram Overflow at cycle number:
//   # Thread 0: 01043 01050 01270   ["# 00012 others" when the outlier list was full]
//   (blank line)
//
// Other lines (cyclictest's "# /dev/cpu_dma_latency set to 0us", status lines) are ignored by
// the parser. Not for the loop: these functions allocate.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "rt/latency_histogram.hpp"

namespace rt {

// One thread's column of a cyclictest histogram, in whole microseconds.
struct CyclictestHistogram {
  std::vector<std::uint64_t> bins;
  std::uint64_t total = 0;  // "# Total:" = samples inside the bins
  std::uint64_t min_us = 0;
  std::uint64_t avg_us = 0;
  std::uint64_t max_us = 0;
  std::uint64_t overflows = 0;
  std::vector<std::uint64_t> overflow_cycles;
  std::uint64_t overflow_others = 0;  // overflows not listed ("# N others")

  std::uint64_t count() const noexcept { return total + overflows; }
  // Nearest-rank percentile in us over all samples (see latency_histogram.hpp); q >= 1 -> max.
  double percentile_us(double q) const noexcept;
};

// The histogram's content in cyclictest's units (us, truncated).
CyclictestHistogram to_cyclictest(const LatencyHistogram& h);

// cyclictest's text for one thread (thread number 0), byte-compatible with rt-tests 2.4.
std::string format_cyclictest(const CyclictestHistogram& h);

// Parses cyclictest -h output (one entry per thread column). False with a message on text that
// has no histogram, a malformed bin line, non-consecutive bins or inconsistent column counts.
bool parse_cyclictest(std::string_view text, std::vector<CyclictestHistogram>& threads, std::string& error);

// Convenience: reads a file and parses it.
bool read_cyclictest_file(const std::string& path, std::vector<CyclictestHistogram>& threads, std::string& error);
bool write_cyclictest_file(const std::string& path, const CyclictestHistogram& h, std::string& error);

}  // namespace rt
