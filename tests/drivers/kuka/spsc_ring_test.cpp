#include "cellbench/kuka/spsc_ring.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <thread>

#include "cellbench/kuka/latency_histogram.hpp"

namespace {

using cellbench::kuka::LatencyHistogram;
using cellbench::kuka::SpscRing;

TEST(SpscRing, FullAndEmpty) {
  SpscRing<int, 4> r;
  int v = 0;
  EXPECT_FALSE(r.try_pop(v));
  for (int i = 0; i < 4; ++i) EXPECT_TRUE(r.try_push(i));
  EXPECT_FALSE(r.try_push(9));
  for (int i = 0; i < 4; ++i) {
    ASSERT_TRUE(r.try_pop(v));
    EXPECT_EQ(v, i);
  }
  EXPECT_FALSE(r.try_pop(v));
}

TEST(SpscRing, TwoThreadsSeeEveryValueInOrder) {
  SpscRing<std::uint64_t, 64> r;
  constexpr std::uint64_t kN = 200000;
  std::thread producer([&] {
    for (std::uint64_t i = 0; i < kN; ++i) {
      while (!r.try_push(i)) std::this_thread::yield();
    }
  });
  std::uint64_t expected = 0;
  while (expected < kN) {
    std::uint64_t v = 0;
    if (r.try_pop(v)) {
      ASSERT_EQ(v, expected);
      ++expected;
    } else {
      std::this_thread::yield();
    }
  }
  producer.join();
}

TEST(LatencyHistogram, Percentiles) {
  LatencyHistogram h;
  for (int i = 1; i <= 1000; ++i) h.record(static_cast<double>(i));
  const auto p = h.percentiles();
  EXPECT_EQ(p.count, 1000u);
  EXPECT_NEAR(p.p50_us, 500.0, 1.0);
  EXPECT_NEAR(p.p99_us, 990.0, 1.0);
  EXPECT_NEAR(p.p999_us, 999.0, 1.0);
  EXPECT_DOUBLE_EQ(p.max_us, 1000.0);
  h.record(5e6);  // beyond the last bin: counted, max exact
  EXPECT_DOUBLE_EQ(h.percentiles().max_us, 5e6);
  h.reset();
  EXPECT_EQ(h.percentiles().count, 0u);
}

TEST(LatencyHistogram, MergeAddsCountsAndKeepsTheMax) {
  LatencyHistogram a, b;
  for (int i = 0; i < 101; ++i) a.record(10.0);
  for (int i = 0; i < 100; ++i) b.record(30.0);
  b.record(77.0);
  a.merge(b);
  const auto p = a.percentiles();
  EXPECT_EQ(p.count, 202u);
  EXPECT_NEAR(p.p50_us, 10.5, 1e-9);
  EXPECT_NEAR(p.p99_us, 30.5, 1e-9);
  EXPECT_DOUBLE_EQ(p.max_us, 77.0);
}

}  // namespace
