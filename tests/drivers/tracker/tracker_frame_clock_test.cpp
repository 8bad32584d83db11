#include <gtest/gtest.h>

#include "cellbench/tracker/frame_clock.hpp"

namespace {

using cellbench::tracker::FrameClock;
using Verdict = FrameClock::Verdict;

TEST(TrackerFrameClock, UnwrapsAcross2To32) {
  FrameClock c(0.01);
  auto [v0, s0] = c.update(0xFFFFFFFEU, 10.0);
  ASSERT_EQ(v0, Verdict::kNew);
  EXPECT_EQ(s0.frame, 0xFFFFFFFEULL);
  EXPECT_DOUBLE_EQ(s0.t_frame_s, 0.0);
  auto [v1, s1] = c.update(0x00000001U, 10.03);
  ASSERT_EQ(v1, Verdict::kNew);
  EXPECT_TRUE(s1.wrapped);
  EXPECT_EQ(s1.frame, 0x100000001ULL);
  EXPECT_EQ(s1.gap, 2U);
  EXPECT_NEAR(s1.t_frame_s, 0.03, 1e-12);
}

TEST(TrackerFrameClock, DuplicatesAndOlderFramesAreNotNew) {
  FrameClock c(0.01);
  c.update(100, 1.0);
  EXPECT_EQ(c.update(100, 1.001).first, Verdict::kDuplicate);
  EXPECT_EQ(c.update(99, 1.002).first, Verdict::kStale);
  EXPECT_EQ(c.update(100 + 0x80000000U, 1.003).first, Verdict::kStale);  // half range = behind
  EXPECT_EQ(c.update(101, 1.01).first, Verdict::kNew);
}

TEST(TrackerFrameClock, OffsetIsTheWindowMinimumOfReceiveMinusFrameTime) {
  FrameClock c(0.01, 4);
  // Device frames every 10 ms; host receives with 2 ms fixed + varying extra latency.
  const double extra[] = {0.005, 0.001, 0.003, 0.004, 0.006, 0.007, 0.002};
  double offset = 0.0;
  for (int i = 0; i < 7; ++i) {
    offset = c.update(static_cast<std::uint32_t>(i), 100.0 + 0.01 * i + 0.002 + extra[i])
                 .second.offset_s;
    if (i == 1) {
      EXPECT_NEAR(offset, 100.003, 1e-9);
    }
  }
  // Window of the last 4 (i = 3..6): minimum extra is 0.002.
  EXPECT_NEAR(offset, 100.004, 1e-9);
}

TEST(TrackerFrameClock, ResetStartsANewTimeBase) {
  FrameClock c(0.01);
  c.update(500, 1.0);
  c.reset();
  auto [v, s] = c.update(3, 2.0);
  EXPECT_EQ(v, Verdict::kNew);
  EXPECT_EQ(s.frame, 3U);
  EXPECT_DOUBLE_EQ(s.t_frame_s, 0.0);
  EXPECT_DOUBLE_EQ(s.offset_s, 2.0);
}

}  // namespace
