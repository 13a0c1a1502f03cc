// LatencyHistogram (see the header for the binning and percentile conventions).
#include "rt/latency_histogram.hpp"

#include <algorithm>
#include <cmath>

#include "rt/clock.hpp"

namespace rt {

LatencyHistogram::LatencyHistogram(std::size_t bins, std::size_t outlier_capacity, std::int64_t outlier_threshold_ns)
    : bins_(bins, 0), outliers_(outlier_capacity, 0), threshold_ns_(outlier_threshold_ns) {}

void LatencyHistogram::record(std::int64_t value_ns, std::uint64_t cycle) noexcept {
  if (count_ == 0) {
    min_ns_ = max_ns_ = value_ns;
  } else {
    min_ns_ = std::min(min_ns_, value_ns);
    max_ns_ = std::max(max_ns_, value_ns);
  }
  ++count_;
  sum_ns_ += value_ns;
  const std::int64_t us = value_ns > 0 ? value_ns / kNsPerUs : 0;
  const bool overflow = static_cast<std::uint64_t>(us) >= bins_.size();
  if (overflow) {
    ++overflows_;
  } else {
    ++bins_[static_cast<std::size_t>(us)];
  }
  if (overflow || value_ns >= threshold_ns_) {
    if (n_outliers_ < outliers_.size()) {
      outliers_[n_outliers_++] = cycle;
    } else {
      ++outliers_dropped_;
    }
  }
}

void LatencyHistogram::reset() noexcept {
  std::fill(bins_.begin(), bins_.end(), 0);
  n_outliers_ = 0;
  outliers_dropped_ = 0;
  count_ = overflows_ = 0;
  min_ns_ = max_ns_ = sum_ns_ = 0;
}

double LatencyHistogram::percentile_us(double q) const noexcept {
  if (count_ == 0) return 0.0;
  if (q >= 1.0) return static_cast<double>(max_ns_) / kNsPerUs;
  return histogram_percentile_us(bins_, overflows_, static_cast<double>(max_ns_) / kNsPerUs, q);
}

std::uint64_t percentile_rank(double q, std::uint64_t n) noexcept {
  if (n == 0) return 0;
  const double r = std::ceil(std::clamp(q, 0.0, 1.0) * static_cast<double>(n) - 1e-9);
  return std::clamp<std::uint64_t>(static_cast<std::uint64_t>(std::max(r, 1.0)), 1, n);
}

double histogram_percentile_us(std::span<const std::uint64_t> bins, std::uint64_t overflows, double max_us,
                               double q) noexcept {
  std::uint64_t n = overflows;
  for (std::uint64_t c : bins) n += c;
  if (n == 0) return 0.0;
  const std::uint64_t rank = percentile_rank(q, n);
  std::uint64_t cum = 0;
  for (std::size_t b = 0; b < bins.size(); ++b) {
    cum += bins[b];
    if (cum >= rank) return static_cast<double>(b);
  }
  return max_us;
}

}  // namespace rt
