// LatencyHistogram: cyclictest's latency histogram, streaming and preallocated.
//
// Values are recorded in ns and binned in whole microseconds, truncated (bin = ns / 1000), like
// cyclictest (-h N): bins 0..N-1 count values of [b, b+1) us, anything >= N us goes to the
// overflow count. A negative value (only possible with a fake clock) lands in bin 0. Exact
// min / max / sum are kept in ns. A fixed-capacity outlier list stores the cycle numbers of
// overflows and of values at or above an optional threshold (cyclictest's "Histogram Overflow
// at cycle number"); once full, further outliers are only counted.
//
// Percentiles use the nearest-rank definition over ALL samples (overflows included): the
// p-quantile is the smallest bin b whose cumulative count reaches ceil(p * count); if that rank
// falls in the overflow, the exact maximum is returned. Results are in us (the bin's lower edge,
// i.e. the value truncated to whole us, the same resolution as cyclictest).
//
// record() is noexcept, allocation-free and O(1); all storage is allocated by the constructor.
#pragma once

#include <cstddef>
#include <cstdint>
#include <limits>
#include <span>
#include <vector>

namespace rt {

class LatencyHistogram {
 public:
  static constexpr std::int64_t kNoThreshold = std::numeric_limits<std::int64_t>::max();

  explicit LatencyHistogram(std::size_t bins = 10000, std::size_t outlier_capacity = 1000,
                            std::int64_t outlier_threshold_ns = kNoThreshold);

  void record(std::int64_t value_ns, std::uint64_t cycle) noexcept;
  void reset() noexcept;

  std::size_t bin_count() const noexcept { return bins_.size(); }
  std::span<const std::uint64_t> bins() const noexcept { return bins_; }
  std::uint64_t count() const noexcept { return count_; }                   // all samples
  std::uint64_t in_range() const noexcept { return count_ - overflows_; }  // cyclictest "Total"
  std::uint64_t overflows() const noexcept { return overflows_; }
  std::int64_t min_ns() const noexcept { return count_ ? min_ns_ : 0; }
  std::int64_t max_ns() const noexcept { return count_ ? max_ns_ : 0; }
  double avg_ns() const noexcept { return count_ ? static_cast<double>(sum_ns_) / static_cast<double>(count_) : 0.0; }

  // Cycle numbers of the stored outliers, in recording order, and how many did not fit.
  std::span<const std::uint64_t> outliers() const noexcept { return {outliers_.data(), n_outliers_}; }
  std::uint64_t outliers_dropped() const noexcept { return outliers_dropped_; }
  std::int64_t outlier_threshold_ns() const noexcept { return threshold_ns_; }

  // Nearest-rank percentile in us, q in [0, 1]; 0 when empty. q = 1 returns the exact max.
  double percentile_us(double q) const noexcept;

 private:
  std::vector<std::uint64_t> bins_;
  std::vector<std::uint64_t> outliers_;
  std::size_t n_outliers_ = 0;
  std::uint64_t outliers_dropped_ = 0;
  std::int64_t threshold_ns_;
  std::uint64_t count_ = 0;
  std::uint64_t overflows_ = 0;
  std::int64_t min_ns_ = 0;
  std::int64_t max_ns_ = 0;
  std::int64_t sum_ns_ = 0;
};

// Nearest-rank percentile rank (1-based) of q among n samples: ceil(q * n), at least 1.
std::uint64_t percentile_rank(double q, std::uint64_t n) noexcept;

// Nearest-rank percentile in us over histogram bins (in us) plus overflow count and a max used
// when the rank falls in the overflow; shared by LatencyHistogram and the cyclictest parser.
double histogram_percentile_us(std::span<const std::uint64_t> bins, std::uint64_t overflows, double max_us,
                               double q) noexcept;

}  // namespace rt
