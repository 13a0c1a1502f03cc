// cyclictest -h format: byte-exact writer output, writer -> parser round trip, parsing a real
// rt-tests 2.4 capture (fixtures/cyclictest_2.4_h100.txt, from
// `cyclictest -m -p 80 -i 1000 -l 2000 -h 100 -q` on the development VM), several thread
// columns, "others" in the outlier line, and malformed input.
#include <gtest/gtest.h>

#include <cmath>
#include <numeric>
#include <random>
#include <string>
#include <vector>

#include "rt/cyclictest_format.hpp"

namespace {

TEST(CyclictestFormat, WriterMatchesCyclictestByteForByte) {
  rt::LatencyHistogram h(3, 1);
  h.record(1500, 0);
  h.record(2200, 1);
  h.record(2900, 2);
  h.record(7000, 3);   // overflow, listed
  h.record(12000, 4);  // overflow, not listed (capacity 1)
  const std::string expected =
      "# Histogram\n"
      "000000 000000\n"
      "000001 000001\n"
      "000002 000002\n"
      "# Total: 000000003\n"
      "# Min Latencies: 00001\n"
      "# Avg Latencies: 00005\n"
      "# Max Latencies: 00012\n"
      "# Histogram Overflows: 00002\n"
      "# Histogram Overflow at cycle number:\n"
      "# Thread 0: 00003 # 00001 others\n"
      "\n";
  EXPECT_EQ(rt::format_cyclictest(rt::to_cyclictest(h)), expected);
}

TEST(CyclictestFormat, WriterParserRoundTrip) {
  std::mt19937_64 gen(7);
  std::exponential_distribution<double> dist(1.0 / 40.0);
  rt::LatencyHistogram h(200, 1000);
  for (std::uint64_t i = 0; i < 20000; ++i) h.record(static_cast<std::int64_t>(dist(gen) * 1000.0), i);
  ASSERT_GT(h.overflows(), 0u);
  const rt::CyclictestHistogram a = rt::to_cyclictest(h);
  std::vector<rt::CyclictestHistogram> parsed;
  std::string err;
  ASSERT_TRUE(rt::parse_cyclictest(rt::format_cyclictest(a), parsed, err)) << err;
  ASSERT_EQ(parsed.size(), 1u);
  const rt::CyclictestHistogram& b = parsed[0];
  EXPECT_EQ(b.bins, a.bins);
  EXPECT_EQ(b.total, a.total);
  EXPECT_EQ(b.min_us, a.min_us);
  EXPECT_EQ(b.avg_us, a.avg_us);
  EXPECT_EQ(b.max_us, a.max_us);
  EXPECT_EQ(b.overflows, a.overflows);
  EXPECT_EQ(b.overflow_cycles, a.overflow_cycles);
  EXPECT_EQ(b.overflow_others, a.overflow_others);
  // Same percentiles; cyclictest's max is whole us, ours exact (used when a rank overflows).
  for (double q : {0.5, 0.99, 0.999, 0.9999, 1.0})
    EXPECT_DOUBLE_EQ(b.percentile_us(q), std::floor(h.percentile_us(q))) << q;
}

TEST(CyclictestFormat, ParsesARealCyclictestCapture) {
  std::vector<rt::CyclictestHistogram> t;
  std::string err;
  ASSERT_TRUE(rt::read_cyclictest_file(RT_FIXTURE_DIR "/cyclictest_2.4_h100.txt", t, err)) << err;
  ASSERT_EQ(t.size(), 1u);
  const rt::CyclictestHistogram& h = t[0];
  EXPECT_EQ(h.bins.size(), 100u);
  EXPECT_EQ(h.total, 1992u);
  EXPECT_EQ(std::accumulate(h.bins.begin(), h.bins.end(), std::uint64_t{0}), h.total);
  EXPECT_EQ(h.min_us, 10u);
  EXPECT_EQ(h.avg_us, 47u);
  EXPECT_EQ(h.max_us, 410u);
  EXPECT_EQ(h.overflows, 8u);
  EXPECT_EQ(h.count(), 2000u);  // -l 2000
  ASSERT_EQ(h.overflow_cycles.size(), 8u);
  EXPECT_EQ(h.overflow_cycles.front(), 1043u);
  EXPECT_EQ(h.overflow_cycles.back(), 1709u);
  EXPECT_EQ(h.overflow_others, 0u);
  EXPECT_GE(h.percentile_us(0.5), h.min_us);
  EXPECT_DOUBLE_EQ(h.percentile_us(0.999), 410.0);  // rank 1998 > 1992 in range: the max
}

TEST(CyclictestFormat, ParsesSeveralThreadColumnsAndOthers) {
  const std::string text =
      "# /dev/cpu_dma_latency set to 0us\n"
      "# Histogram\n"
      "000000 000001\t000000\n"
      "000001 000002\t000003\n"
      "# Total: 000000003 000000003\n"
      "# Min Latencies: 00000 00001\n"
      "# Avg Latencies: 00001 00001\n"
      "# Max Latencies: 00001 00009\n"
      "# Histogram Overflows: 00000 00002\n"
      "# Histogram Overflow at cycle number:\n"
      "# Thread 0:\n"
      "# Thread 1: 00004 # 00001 others\n"
      "\n";
  std::vector<rt::CyclictestHistogram> t;
  std::string err;
  ASSERT_TRUE(rt::parse_cyclictest(text, t, err)) << err;
  ASSERT_EQ(t.size(), 2u);
  EXPECT_EQ(t[0].bins, (std::vector<std::uint64_t>{1, 2}));
  EXPECT_EQ(t[1].bins, (std::vector<std::uint64_t>{0, 3}));
  EXPECT_EQ(t[1].max_us, 9u);
  EXPECT_EQ(t[1].overflows, 2u);
  EXPECT_EQ(t[1].overflow_cycles, (std::vector<std::uint64_t>{4}));
  EXPECT_EQ(t[1].overflow_others, 1u);
  EXPECT_TRUE(t[0].overflow_cycles.empty());
}

TEST(CyclictestFormat, RejectsMalformedInput) {
  std::vector<rt::CyclictestHistogram> t;
  std::string err;
  EXPECT_FALSE(rt::parse_cyclictest("T: 0 ( 123) P:80 I:1000 C: 10 Min: 1 Act: 2 Avg: 3 Max: 4\n", t, err));
  EXPECT_NE(err.find("Histogram"), std::string::npos);
  EXPECT_FALSE(rt::parse_cyclictest("# Histogram\n000000 000001\n000002 000001\n", t, err));
  EXPECT_NE(err.find("consecutive"), std::string::npos);
  EXPECT_FALSE(rt::parse_cyclictest("# Histogram\n000000 00x001\n", t, err));
  EXPECT_FALSE(rt::parse_cyclictest("# Histogram\n000000 000001\n# Total: abc\n", t, err));
  EXPECT_FALSE(rt::parse_cyclictest("# Histogram\n", t, err));
  EXPECT_FALSE(rt::read_cyclictest_file("/nonexistent/h.txt", t, err));
}

}  // namespace
