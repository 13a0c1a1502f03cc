// SpscRing: capacity checks, full / empty, wrap-around, drop counting, and a producer and a
// consumer thread passing 1e6 sequenced records without loss, reordering or torn records.
#include <gtest/gtest.h>

#include <cstdint>
#include <stdexcept>
#include <thread>

#include "rt/spsc_ring.hpp"

namespace {

struct Rec {
  std::uint64_t seq;
  std::uint64_t check;  // a function of seq: detects torn copies
  double payload[4];
};

Rec make(std::uint64_t i) { return Rec{i, i * 2654435761u + 7, {double(i), 1.0, 2.0, 3.0}}; }

TEST(SpscRing, RejectsCapacityThatIsNotAPowerOfTwo) {
  EXPECT_THROW(rt::SpscRing<int>(0), std::invalid_argument);
  EXPECT_THROW(rt::SpscRing<int>(1), std::invalid_argument);
  EXPECT_THROW(rt::SpscRing<int>(6), std::invalid_argument);
  EXPECT_NO_THROW(rt::SpscRing<int>(8));
}

TEST(SpscRing, FullEmptyAndDrops) {
  rt::SpscRing<int> r(4);
  int v = -1;
  EXPECT_TRUE(r.empty());
  EXPECT_FALSE(r.pop(v));
  for (int i = 0; i < 4; ++i) EXPECT_TRUE(r.push(i));
  EXPECT_EQ(r.size(), 4u);
  EXPECT_FALSE(r.push(100));
  EXPECT_FALSE(r.push(101));
  EXPECT_EQ(r.drops(), 2u);
  for (int i = 0; i < 4; ++i) {
    ASSERT_TRUE(r.pop(v));
    EXPECT_EQ(v, i);  // the dropped records never appear
  }
  EXPECT_FALSE(r.pop(v));
  EXPECT_TRUE(r.push(5));  // room again after draining
  EXPECT_EQ(r.drops(), 2u);
}

TEST(SpscRing, WrapsAroundManyTimesInOrder) {
  rt::SpscRing<Rec> r(8);
  std::uint64_t next_in = 0, next_out = 0;
  for (int round = 0; round < 1000; ++round) {
    const int n = 1 + round % 8;  // varying fill levels cross the wrap point at every offset
    for (int k = 0; k < n; ++k) ASSERT_TRUE(r.push(make(next_in++)));
    for (int k = 0; k < n; ++k) {
      Rec out{};
      ASSERT_TRUE(r.pop(out));
      ASSERT_EQ(out.seq, next_out);
      ASSERT_EQ(out.check, make(next_out).check);
      ++next_out;
    }
  }
  EXPECT_EQ(r.drops(), 0u);
  EXPECT_TRUE(r.empty());
}

TEST(SpscRing, TwoThreadsPassAMillionRecordsWithoutLossOrReorder) {
  constexpr std::uint64_t kN = 1'000'000;
  rt::SpscRing<Rec> r(1024);
  std::uint64_t full_retries = 0;
  std::thread producer([&] {
    for (std::uint64_t i = 0; i < kN; ++i) {
      while (!r.push(make(i))) {
        ++full_retries;
        std::this_thread::yield();
      }
    }
  });
  std::uint64_t expected = 0, bad = 0;
  while (expected < kN) {
    Rec out{};
    if (!r.pop(out)) {
      std::this_thread::yield();
      continue;
    }
    if (out.seq != expected || out.check != make(expected).check || out.payload[0] != double(expected)) ++bad;
    expected = out.seq + 1;
  }
  producer.join();
  EXPECT_EQ(bad, 0u);
  EXPECT_EQ(expected, kN);
  EXPECT_TRUE(r.empty());
  EXPECT_EQ(r.drops(), full_retries);  // every failed push was counted, and retried
}

}  // namespace
