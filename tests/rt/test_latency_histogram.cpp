// LatencyHistogram and the summaries on known data: 1 us truncating bins, overflow, the
// outlier list (overflows and threshold, capacity), min/avg/max, nearest-rank percentiles (an
// overflowing rank reports the max), and exact-vs-histogram agreement.
#include <gtest/gtest.h>

#include <cstdint>
#include <random>
#include <vector>

#include "rt/cycle_stats.hpp"
#include "rt/latency_histogram.hpp"

namespace {

TEST(LatencyHistogram, BinsTruncateToWholeMicrosecondsAndOverflow) {
  rt::LatencyHistogram h(10, 4);
  h.record(0, 0);
  h.record(999, 1);     // bin 0
  h.record(1000, 2);    // bin 1
  h.record(9999, 3);    // bin 9
  h.record(10000, 4);   // 10 us: overflow with 10 bins
  h.record(-500, 5);    // negative (fake clocks only): bin 0
  EXPECT_EQ(h.count(), 6u);
  EXPECT_EQ(h.in_range(), 5u);
  EXPECT_EQ(h.overflows(), 1u);
  EXPECT_EQ(h.bins()[0], 3u);
  EXPECT_EQ(h.bins()[1], 1u);
  EXPECT_EQ(h.bins()[9], 1u);
  EXPECT_EQ(h.min_ns(), -500);
  EXPECT_EQ(h.max_ns(), 10000);
  ASSERT_EQ(h.outliers().size(), 1u);
  EXPECT_EQ(h.outliers()[0], 4u);
}

TEST(LatencyHistogram, PercentilesOfOneToHundredMicroseconds) {
  rt::LatencyHistogram h(1000);
  for (int us = 1; us <= 100; ++us) h.record(us * 1000 + 500, us);
  EXPECT_DOUBLE_EQ(h.percentile_us(0.50), 50.0);
  EXPECT_DOUBLE_EQ(h.percentile_us(0.99), 99.0);
  EXPECT_DOUBLE_EQ(h.percentile_us(0.999), 100.0);
  EXPECT_DOUBLE_EQ(h.percentile_us(1.0), 100.5);  // exact max
  EXPECT_DOUBLE_EQ(h.percentile_us(0.0), 1.0);
  EXPECT_DOUBLE_EQ(h.avg_ns(), 51'000.0);
  EXPECT_EQ(h.min_ns(), 1500);
  EXPECT_EQ(h.overflows(), 0u);
}

TEST(LatencyHistogram, RankInTheOverflowReportsTheMax) {
  rt::LatencyHistogram h(50);
  for (int us = 1; us <= 100; ++us) h.record(us * 1000 + 500, us);
  EXPECT_EQ(h.overflows(), 51u);  // 50..100 us
  EXPECT_EQ(h.in_range(), 49u);
  EXPECT_DOUBLE_EQ(h.percentile_us(0.49), 49.0);
  EXPECT_DOUBLE_EQ(h.percentile_us(0.50), 100.5);  // rank 50 is past the last bin
}

TEST(LatencyHistogram, OutlierListHasFixedCapacityAndOptionalThreshold) {
  rt::LatencyHistogram h(10, 3, 5000);
  h.record(4999, 1);   // below threshold
  h.record(5000, 2);   // at threshold: listed
  for (std::uint64_t c = 10; c < 15; ++c) h.record(20000, c);  // overflows
  ASSERT_EQ(h.outliers().size(), 3u);
  EXPECT_EQ(h.outliers()[0], 2u);
  EXPECT_EQ(h.outliers()[1], 10u);
  EXPECT_EQ(h.outliers()[2], 11u);
  EXPECT_EQ(h.outliers_dropped(), 3u);
  EXPECT_EQ(h.overflows(), 5u);
  h.reset();
  EXPECT_EQ(h.count(), 0u);
  EXPECT_EQ(h.outliers().size(), 0u);
  EXPECT_EQ(h.percentile_us(0.5), 0.0);
}

TEST(LatencyHistogram, HistogramPercentilesAreExactOnesTruncatedToMicroseconds) {
  std::mt19937_64 gen(42);
  std::lognormal_distribution<double> dist(3.5, 0.6);  // ~ tens of us with a long tail
  rt::LatencyHistogram h(10000);
  std::vector<std::int64_t> v;
  for (int i = 0; i < 50000; ++i) {
    const auto ns = static_cast<std::int64_t>(dist(gen) * 1000.0);
    v.push_back(ns);
    h.record(ns, static_cast<std::uint64_t>(i));
  }
  const rt::LatencySummary e = rt::summarize_exact(v);
  const rt::LatencySummary s = rt::summarize_histogram(h);
  EXPECT_TRUE(e.exact);
  EXPECT_FALSE(s.exact);
  EXPECT_EQ(e.count, 50000u);
  EXPECT_DOUBLE_EQ(s.p50_us, std::floor(e.p50_us));
  EXPECT_DOUBLE_EQ(s.p99_us, std::floor(e.p99_us));
  EXPECT_DOUBLE_EQ(s.p999_us, std::floor(e.p999_us));
  EXPECT_DOUBLE_EQ(s.p9999_us, std::floor(e.p9999_us));
  EXPECT_DOUBLE_EQ(s.max_us, e.max_us);
  EXPECT_DOUBLE_EQ(s.min_us, e.min_us);
  EXPECT_NEAR(s.avg_us, e.avg_us, 1e-9);
}

TEST(PercentileRank, NearestRankDefinition) {
  EXPECT_EQ(rt::percentile_rank(0.5, 100), 50u);
  EXPECT_EQ(rt::percentile_rank(0.99, 100), 99u);  // not 100 despite 0.99*100 rounding
  EXPECT_EQ(rt::percentile_rank(0.999, 100), 100u);
  EXPECT_EQ(rt::percentile_rank(0.0, 100), 1u);
  EXPECT_EQ(rt::percentile_rank(1.0, 7), 7u);
  EXPECT_EQ(rt::percentile_rank(0.5, 0), 0u);
}

TEST(CycleStats, RingKeepsTheLastSamplesAndHistogramsSeeAll) {
  rt::CycleStatsConfig c;
  c.sample_capacity = 4;
  c.histogram_bins = 100;
  rt::CycleStats st(c);
  for (int i = 0; i < 10; ++i) {
    rt::CycleSample s;
    s.wakeup_ns = (i + 1) * 1000;
    s.compute_ns = 2000;
    s.slack_ns = i == 3 ? -5 : 100'000;
    s.missed = i == 3 ? 2 : 0;
    st.record(s);
  }
  EXPECT_EQ(st.cycles(), 10u);
  EXPECT_EQ(st.missed_periods(), 2u);
  EXPECT_EQ(st.overruns(), 1u);
  EXPECT_FALSE(st.all_samples_stored());
  const auto kept = st.samples();
  ASSERT_EQ(kept.size(), 4u);
  EXPECT_EQ(kept.front().cycle, 6u);
  EXPECT_EQ(kept.back().cycle, 9u);
  const rt::LatencySummary w = st.summary(rt::Metric::Wakeup);
  EXPECT_FALSE(w.exact);  // samples incomplete: from the histogram
  EXPECT_EQ(w.count, 10u);
  EXPECT_DOUBLE_EQ(w.p50_us, 5.0);
  EXPECT_DOUBLE_EQ(w.max_us, 10.0);
  const rt::LatencySummary sl = st.summary(rt::Metric::Slack);
  EXPECT_DOUBLE_EQ(sl.min_us, -0.005);  // over every cycle, not only the kept ones
}

TEST(CycleStats, ExactSummaryWhenEverySampleIsStored) {
  rt::CycleStatsConfig c;
  c.sample_capacity = 100;
  rt::CycleStats st(c);
  for (int i = 0; i < 100; ++i) {
    rt::CycleSample s;
    s.wakeup_ns = (i + 1) * 1000 + 250;
    st.record(s);
  }
  const rt::LatencySummary w = st.summary(rt::Metric::Wakeup);
  EXPECT_TRUE(w.exact);
  EXPECT_DOUBLE_EQ(w.p50_us, 50.25);
  EXPECT_DOUBLE_EQ(w.p99_us, 99.25);
  EXPECT_DOUBLE_EQ(w.max_us, 100.25);
}

}  // namespace
