// CycleStats and the summaries (see cycle_stats.hpp).
#include "rt/cycle_stats.hpp"

#include <algorithm>

namespace rt {
namespace {

constexpr double kQ[4] = {0.50, 0.99, 0.999, 0.9999};

std::int64_t field(const CycleSample& s, Metric m) noexcept {
  switch (m) {
    case Metric::Wakeup: return s.wakeup_ns;
    case Metric::Compute: return s.compute_ns;
    case Metric::ComputeCpu: return s.compute_cpu_ns;
    case Metric::Io: return s.io_ns;
    case Metric::Slack: return s.slack_ns;
  }
  return 0;
}

double us(std::int64_t ns) { return static_cast<double>(ns) / kNsPerUs; }

}  // namespace

CycleStats::CycleStats(const CycleStatsConfig& c)
    : samples_(c.sample_capacity),
      wakeup_(c.histogram_bins, c.outlier_capacity, c.outlier_threshold_ns),
      compute_(c.histogram_bins, 0),
      compute_cpu_(c.histogram_bins, 0),
      io_(c.histogram_bins, 0) {}

void CycleStats::record(CycleSample s) noexcept {
  s.cycle = cycles_;
  if (!samples_.empty()) {
    samples_[next_] = s;
    next_ = next_ + 1 == samples_.size() ? 0 : next_ + 1;
  }
  wakeup_.record(s.wakeup_ns, s.cycle);
  compute_.record(s.compute_ns, s.cycle);
  compute_cpu_.record(s.compute_cpu_ns, s.cycle);
  io_.record(s.io_ns, s.cycle);
  if (cycles_ == 0) {
    slack_min_ = slack_max_ = s.slack_ns;
  } else {
    slack_min_ = std::min(slack_min_, s.slack_ns);
    slack_max_ = std::max(slack_max_, s.slack_ns);
  }
  slack_sum_ += s.slack_ns;
  if (s.slack_ns < 0) ++overruns_;
  missed_ += s.missed;
  ++cycles_;
}

void CycleStats::reset() noexcept {
  next_ = 0;
  cycles_ = missed_ = overruns_ = 0;
  wakeup_.reset();
  compute_.reset();
  compute_cpu_.reset();
  io_.reset();
  slack_min_ = slack_max_ = slack_sum_ = 0;
}

const LatencyHistogram& CycleStats::histogram(Metric m) const noexcept {
  switch (m) {
    case Metric::Compute: return compute_;
    case Metric::ComputeCpu: return compute_cpu_;
    case Metric::Io: return io_;
    default: return wakeup_;
  }
}

std::vector<CycleSample> CycleStats::samples() const {
  std::vector<CycleSample> out;
  if (samples_.empty()) return out;
  if (all_samples_stored()) return {samples_.begin(), samples_.begin() + static_cast<std::ptrdiff_t>(cycles_)};
  out.reserve(samples_.size());
  out.insert(out.end(), samples_.begin() + static_cast<std::ptrdiff_t>(next_), samples_.end());
  out.insert(out.end(), samples_.begin(), samples_.begin() + static_cast<std::ptrdiff_t>(next_));
  return out;
}

LatencySummary CycleStats::summary(Metric m) const {
  const bool complete = !samples_.empty() && all_samples_stored();
  if (complete || (m == Metric::Slack && !samples_.empty())) {
    std::vector<std::int64_t> v;
    for (const CycleSample& s : samples()) v.push_back(field(s, m));
    LatencySummary r = summarize_exact(std::move(v));
    if (m == Metric::Slack && !complete) {
      // Percentiles over the last N; min/avg/max over every cycle.
      r.count = cycles_;
      r.min_us = us(slack_min_);
      r.max_us = us(slack_max_);
      r.avg_us = cycles_ ? us(slack_sum_) / static_cast<double>(cycles_) : 0.0;
      r.exact = false;
    }
    return r;
  }
  if (m == Metric::Slack) {
    LatencySummary r;
    r.count = cycles_;
    r.min_us = us(slack_min_);
    r.max_us = us(slack_max_);
    r.avg_us = cycles_ ? us(slack_sum_) / static_cast<double>(cycles_) : 0.0;
    return r;  // no percentiles without samples
  }
  return summarize_histogram(histogram(m));
}

LatencySummary summarize_exact(std::vector<std::int64_t> v) {
  LatencySummary r;
  r.exact = true;
  r.count = v.size();
  if (v.empty()) return r;
  std::sort(v.begin(), v.end());
  std::int64_t sum = 0;
  for (std::int64_t x : v) sum += x;
  r.min_us = us(v.front());
  r.max_us = us(v.back());
  r.avg_us = us(sum) / static_cast<double>(v.size());
  double* out[4] = {&r.p50_us, &r.p99_us, &r.p999_us, &r.p9999_us};
  for (int i = 0; i < 4; ++i) *out[i] = us(v[percentile_rank(kQ[i], v.size()) - 1]);
  return r;
}

LatencySummary summarize_histogram(const LatencyHistogram& h) {
  LatencySummary r;
  r.count = h.count();
  r.min_us = us(h.min_ns());
  r.max_us = us(h.max_ns());
  r.avg_us = h.avg_ns() / kNsPerUs;
  double* out[4] = {&r.p50_us, &r.p99_us, &r.p999_us, &r.p9999_us};
  for (int i = 0; i < 4; ++i) *out[i] = h.percentile_us(kQ[i]);
  return r;
}

}  // namespace rt
