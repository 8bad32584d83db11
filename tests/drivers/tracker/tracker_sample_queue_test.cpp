#include <gtest/gtest.h>

#include <thread>

#include "cellbench/tracker/sample_queue.hpp"

namespace {

using cellbench::tracker::SampleQueue;
using cellbench::tracker::TrackerSample;

TEST(TrackerSampleQueue, BoundedWithCountedOverflow) {
  SampleQueue q(2);
  TrackerSample s;
  for (std::uint64_t i = 0; i < 5; ++i) {
    s.frame = i;
    q.push(s);
  }
  EXPECT_EQ(q.size(), 2U);
  EXPECT_EQ(q.overflows(), 3U);
  EXPECT_EQ(q.pop(std::chrono::milliseconds(0))->frame, 0U);  // oldest kept, newest dropped
  EXPECT_EQ(q.pop(std::chrono::milliseconds(0))->frame, 1U);
  EXPECT_FALSE(q.pop(std::chrono::milliseconds(0)));
}

TEST(TrackerSampleQueue, PopWaitsForAProducerAndCloseWakesIt) {
  SampleQueue q(8);
  std::thread producer([&] {
    TrackerSample s;
    s.frame = 42;
    q.push(s);
  });
  const auto got = q.pop(std::chrono::seconds(10));
  producer.join();
  ASSERT_TRUE(got);
  EXPECT_EQ(got->frame, 42U);
  std::thread closer([&] { q.close(); });
  EXPECT_FALSE(q.pop(std::chrono::seconds(10)));
  closer.join();
  EXPECT_FALSE(q.push(TrackerSample{}));
}

}  // namespace
