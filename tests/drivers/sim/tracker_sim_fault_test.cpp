// Fault injection: every simulator fault, what the driver reports, and that no wrong sample
// (bad pose, repeated or out-of-order frame) reaches the queue.
#include <gtest/gtest.h>

#include "tracker_sim_fixture.hpp"

namespace {

using namespace cellbench::test;  // NOLINT(google-build-using-namespace)

class TrackerSimFault : public ::testing::TestWithParam<Case> {
 protected:
  void SetUp() override {
    server_ = std::make_unique<sim::TrackerSimServer>(default_sim_config(), hold_truth(),
                                                      GetParam().link);
    server_->start();
    start_link(fast_link_config());
  }
  void start_link(trk::NdiLinkConfig lc) {
    if (link_) link_->stop();
    checker_ = SampleChecker{};
    lc.session.use_bx = GetParam().bx;
    const auto factory = GetParam().link == sim::TrackerSimServer::Link::kTcp
                             ? tcp_factory(server_->tcp_port())
                             : serial_factory(server_->pty_path());
    link_ = std::make_unique<trk::NdiLink>(factory, lc);
    link_->start();
    ASSERT_TRUE(collect(20)) << link_->last_error();
  }
  void TearDown() override {
    link_->stop();
    server_->stop();
  }
  bool collect(std::size_t n) {
    return wait_for([&] {
      checker_.drain(link_->samples());
      return checker_.count >= n;
    });
  }

  std::unique_ptr<sim::TrackerSimServer> server_;
  std::unique_ptr<trk::NdiLink> link_;
  SampleChecker checker_;
};

TEST_P(TrackerSimFault, FlippedCrcIsCountedAndDropped) {
  const auto before = link_->stats();
  server_->inject({sim::SimFault::Kind::kFlipCrc, 3});
  ASSERT_TRUE(wait_for([&] { return server_->counters().crc_flipped == 3; }));
  ASSERT_TRUE(collect(checker_.count + 20));
  const auto st = link_->stats();
  EXPECT_EQ(st.crc_errors - before.crc_errors, 3U);
  EXPECT_EQ(st.reconnects, 0U) << "3 bad replies in a row stay below the dead-link limit";
  EXPECT_EQ(checker_.first_failure, "");
  // Every reply that passed was turned into a sample or recognised as a repeat frame.
  EXPECT_EQ(st.replies, st.samples + st.duplicates + st.stale + st.queue_overflows);
}

TEST_P(TrackerSimFault, TruncatedReplyTimesOutAndItsBytesAreDiscarded) {
  const auto before = link_->stats();
  server_->inject({sim::SimFault::Kind::kTruncate, 2});
  ASSERT_TRUE(wait_for([&] { return server_->counters().truncated == 2; }));
  ASSERT_TRUE(collect(checker_.count + 20));
  const auto st = link_->stats();
  EXPECT_GE(st.timeouts - before.timeouts, 2U);
  EXPECT_GT(st.garbage_bytes, before.garbage_bytes);
  EXPECT_EQ(st.crc_errors, before.crc_errors) << "the partial reply never reached the parser";
  EXPECT_EQ(checker_.first_failure, "");
}

TEST_P(TrackerSimFault, StalledLinkReconnectsAndReinitialises) {
  auto lc = fast_link_config();
  lc.session.reply_timeout = std::chrono::milliseconds(100);  // 4 of them fit in the stall
  start_link(lc);
  const auto breaks_before = server_->counters().breaks;
  server_->inject({sim::SimFault::Kind::kStall, 1, 0.8});
  ASSERT_TRUE(wait_for([&] { return link_->stats().reconnects >= 1 && link_->sessions() >= 2; }))
      << link_->last_error();
  ASSERT_TRUE(wait_for([&] {
    checker_.drain(link_->samples());
    return checker_.sessions_seen >= 2 && checker_.count > 40;
  })) << link_->last_error();
  const auto st = link_->stats();
  EXPECT_GE(st.timeouts, 4U);
  EXPECT_FALSE(link_->last_error().empty());
  EXPECT_EQ(checker_.first_failure, "");
  if (GetParam().link == sim::TrackerSimServer::Link::kPty) {
    EXPECT_GT(server_->counters().breaks, breaks_before) << "re-initialised with a new break";
  } else {
    EXPECT_GE(server_->counters().connections, 2U) << "reconnected over TCP";
  }
}

TEST_P(TrackerSimFault, FrameCounterJumpToTheWrapIsResyncedThenUnwrapped) {
  // The injected jump to 2^32 - 25 is more than 2^31 ahead, which looks like a restarted counter:
  // the driver drops the older-looking frames, starts a new time base, then unwraps the wrap.
  server_->inject({sim::SimFault::Kind::kFrameWrap, 1, 0.0, 25});
  ASSERT_TRUE(wait_for([&] {
    checker_.drain(link_->samples());
    return link_->stats().frame_wraps >= 1 && checker_.raw_wrapped;
  }));
  ASSERT_TRUE(collect(checker_.count + 20));
  const auto st = link_->stats();
  EXPECT_EQ(st.frame_wraps, 1U);
  EXPECT_EQ(st.frame_resyncs, 1U);
  EXPECT_EQ(st.stale, 3U);
  EXPECT_EQ(checker_.sessions_seen, 2U);
  EXPECT_GT(checker_.last_frame, 0xFFFFFFFFULL) << "unwrapped past 2^32";
  EXPECT_EQ(checker_.first_failure, "");
  EXPECT_EQ(link_->stats().reconnects, 0U);
}

TEST_P(TrackerSimFault, DeadTrackerIsRetriedWithBackoffAndStopDoesNotHang) {
  server_->stop();
  ASSERT_TRUE(wait_for([&] { return link_->state() == trk::NdiLink::State::kBackoff; }));
  EXPECT_FALSE(link_->last_error().empty());
  const auto t0 = std::chrono::steady_clock::now();
  link_->stop();
  EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(3));
  EXPECT_EQ(link_->state(), trk::NdiLink::State::kStopped);
}

INSTANTIATE_TEST_SUITE_P(Links, TrackerSimFault, all_link_cases(), link_case_name);

}  // namespace
