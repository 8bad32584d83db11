// The tracker driver (NdiLink) against the simulated tracker over TCP and over a pty.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "cellbench/tracker/reply_options.hpp"
#include "tracker_sim_fixture.hpp"

namespace {

using namespace cellbench::test;  // NOLINT(google-build-using-namespace)

class TrackerSimLink : public ::testing::TestWithParam<Case> {
 protected:
  void start(sim::SimTrackerConfig sc, trk::NdiLinkConfig lc) {
    server_ = std::make_unique<sim::TrackerSimServer>(std::move(sc), hold_truth(), GetParam().link);
    server_->start();
    lc.session.use_bx = GetParam().bx;
    const auto factory = GetParam().link == sim::TrackerSimServer::Link::kTcp
                             ? tcp_factory(server_->tcp_port())
                             : serial_factory(server_->pty_path());
    link_ = std::make_unique<trk::NdiLink>(factory, lc);
    link_->start();
  }
  void TearDown() override {
    if (link_) link_->stop();
    if (server_) server_->stop();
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

TEST_P(TrackerSimLink, TracksBothToolsWithCorrectPosesAndIncreasingFrames) {
  start(default_sim_config(), fast_link_config());
  ASSERT_TRUE(collect(100)) << link_->last_error();
  EXPECT_EQ(checker_.first_failure, "");
  const auto st = link_->stats();
  EXPECT_EQ(st.crc_errors, 0U);
  EXPECT_EQ(st.timeouts, 0U);
  EXPECT_EQ(st.garbage, 0U);
  EXPECT_EQ(st.reconnects, 0U);
  EXPECT_GE(st.samples, 100U);
  const auto sc = server_->counters();
  if (GetParam().link == sim::TrackerSimServer::Link::kPty) {
    EXPECT_GE(sc.breaks, 1U) << "the serial session starts with a break";
    EXPECT_EQ(sc.baud, 115200U) << "COMM:50000 switched the simulated tracker";
    EXPECT_EQ(sc.errors_sent, 0U);
  } else {
    EXPECT_EQ(sc.breaks, 0U);
    EXPECT_EQ(sc.errors_sent, 1U) << "only the TSTOP before INIT (ERROR10: not initialised)";
  }
}

TEST_P(TrackerSimLink, SampleCarriesBothTimeBases) {
  start(default_sim_config(), fast_link_config());
  ASSERT_TRUE(wait_for([&] { return link_->stats().samples >= 50; })) << link_->last_error();
  trk::TrackerSample last;
  const auto first = link_->samples().pop(std::chrono::milliseconds(0));
  ASSERT_TRUE(first);
  EXPECT_DOUBLE_EQ(first->t_frame_s, 0.0);
  const std::uint64_t first_frame = first->frame;
  while (auto s = link_->samples().pop(std::chrono::milliseconds(0))) {
    EXPECT_GE(s->t_host_recv_us, s->t_host_send_us);
    EXPECT_NEAR(s->t_frame_s, static_cast<double>(s->frame - first_frame) / 250.0, 1e-9);
    last = *s;
  }
  // The offset estimate puts the frame time at or before the receive time (within a frame).
  EXPECT_LE(last.t_host_estimate_s(), static_cast<double>(last.t_host_recv_us) * 1e-6 + 1e-9);
  EXPECT_GT(last.t_host_estimate_s(), static_cast<double>(last.t_host_recv_us) * 1e-6 - 0.5);
}

TEST_P(TrackerSimLink, NaturalFrameCounterWrapIsUnwrapped) {
  auto sc = default_sim_config();
  // The counter runs from the simulator's start, so the wrap must come after the driver's session
  // set-up (break, INIT, COMM, tool set-up, TSTART) even on a loaded machine: 4 s at 250 Hz.
  sc.frame_start = 0xFFFFFFFFU - 1000;
  start(sc, fast_link_config());
  ASSERT_TRUE(wait_for([&] {
    checker_.drain(link_->samples());
    return checker_.raw_wrapped && checker_.count >= 100;
  })) << link_->last_error();
  const auto st = link_->stats();
  EXPECT_EQ(st.frame_wraps, 1U);
  EXPECT_EQ(st.frame_resyncs, 0U);
  EXPECT_EQ(st.stale, 0U);
  EXPECT_GT(checker_.last_frame, 0xFFFFFFFFULL);
  EXPECT_EQ(checker_.sessions_seen, 1U);
  EXPECT_EQ(checker_.first_failure, "");
}

TEST_P(TrackerSimLink, OcclusionIsReportedAsMissingNeverAsAPose) {
  auto sc = default_sim_config();
  sc.tools[0].occlusion_period_s = 0.2;
  sc.tools[0].occlusion_duration_s = 0.08;
  start(sc, fast_link_config());
  ASSERT_TRUE(wait_for([&] {
    checker_.drain(link_->samples());
    return checker_.missing_records >= 10 && checker_.count >= 100;
  })) << link_->last_error();
  EXPECT_EQ(checker_.first_failure, "");
  EXPECT_GE(link_->stats().missing, 10U);
}

TEST_P(TrackerSimLink, OutOfVolumeToolIsMissingUnlessNotNormallyReported) {
  auto sc = default_sim_config();
  sc.volume.max_mm[2] = -1300.0;  // the robot target at z = -1250 is now outside
  sc.strays_mm = {{0.0, 0.0, -1500.0}, {0.0, 0.0, -100.0}, {10.0, 0.0, -1600.0}};
  auto lc = fast_link_config();
  lc.session.reply_options = 0x1001;
  start(sc, lc);
  ASSERT_TRUE(wait_for([&] { return link_->samples().size() >= 5; })) << link_->last_error();
  const auto s = link_->samples().pop(std::chrono::milliseconds(100));
  ASSERT_TRUE(s);
  ASSERT_EQ(s->tools.size(), 2U);
  EXPECT_EQ(s->tools[0].status, trk::ToolStatus::kMissing);
  EXPECT_NE(s->tools[0].port_status & trk::port_status::kOutOfVolume, 0U);
  EXPECT_EQ(s->tools[1].status, trk::ToolStatus::kValid);
  ASSERT_EQ(s->strays.size(), 3U);
  EXPECT_TRUE(s->strays[1].out_of_volume);
  if (GetParam().bx) {
    EXPECT_TRUE(s->strays[1].has_position);  // BX always sends every position
  } else {
    EXPECT_FALSE(s->strays[1].has_position);  // TX without 0x0800 leaves it out
  }
  EXPECT_NEAR(s->strays[2].p_mm[0], 10.0, 0.1);
}

TEST_P(TrackerSimLink, OutOfVolumeToolReportedWithOption0800) {
  auto sc = default_sim_config();
  sc.volume.max_mm[2] = -1300.0;
  auto lc = fast_link_config();
  lc.session.reply_options = 0x0801;
  start(sc, lc);
  ASSERT_TRUE(wait_for([&] { return link_->samples().size() >= 5; })) << link_->last_error();
  const auto s = link_->samples().pop(std::chrono::milliseconds(100));
  ASSERT_TRUE(s);
  EXPECT_EQ(s->tools[0].status, trk::ToolStatus::kValid);
  EXPECT_NE(s->tools[0].port_status & trk::port_status::kOutOfVolume, 0U);
  EXPECT_EQ(check_sample(*s), "");
}

TEST_P(TrackerSimLink, SpaceFormCommandsWithoutCrc) {
  auto lc = fast_link_config();
  lc.session.crc_commands = false;
  start(default_sim_config(), lc);
  ASSERT_TRUE(collect(20)) << link_->last_error();
  EXPECT_EQ(checker_.first_failure, "");
}

TEST_P(TrackerSimLink, ToolDefinitionIsLoadedWithPvwr) {
  auto sc = default_sim_config();
  sc.tools[1].needs_rom = true;  // the reference is a passive tool: invisible without its .rom
  const auto rom = std::filesystem::temp_directory_path() /
                   ("cellbench_tool_" + std::to_string(::getpid()) + ".rom");
  {
    std::ofstream f(rom, std::ios::binary);
    for (int i = 0; i < 150; ++i) f.put(static_cast<char>(i));  // 3 PVWR blocks
  }
  auto lc = fast_link_config();
  lc.session.tools.push_back({rom.string(), 'S'});
  start(sc, lc);
  ASSERT_TRUE(wait_for([&] { return link_->samples().size() >= 3; })) << link_->last_error();
  const auto s = link_->samples().pop(std::chrono::milliseconds(100));
  ASSERT_TRUE(s);
  ASSERT_EQ(s->tools.size(), 2U);
  EXPECT_EQ(s->tools[1].handle, 0x0B);
  EXPECT_EQ(s->tools[1].status, trk::ToolStatus::kValid);
  std::filesystem::remove(rom);
}

TEST_P(TrackerSimLink, FullQueueCountsOverflow) {
  auto lc = fast_link_config();
  lc.queue_capacity = 4;
  start(default_sim_config(), lc);
  ASSERT_TRUE(wait_for([&] { return link_->stats().queue_overflows >= 10; }))
      << link_->last_error();
  EXPECT_EQ(link_->samples().size(), 4U);
  EXPECT_EQ(link_->stats().samples, 4U);
}

INSTANTIATE_TEST_SUITE_P(Links, TrackerSimLink, all_link_cases(), link_case_name);

}  // namespace
