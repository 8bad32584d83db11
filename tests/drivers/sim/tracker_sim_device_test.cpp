// The simulated tracker's protocol engine on literal command lines.
#include <gtest/gtest.h>

#include "cellbench/sim_tracker/ndi_device.hpp"
#include "cellbench/sim_tracker/scripted_trajectory.hpp"
#include "cellbench/tracker/ndi_command.hpp"
#include "cellbench/tracker/tx_reply_parser.hpp"

namespace {

namespace sim = cellbench::sim_tracker;
using cellbench::tracker::format_ndi_command;
using cellbench::tracker::format_ndi_reply;

std::string line(const std::string& cmd) { return cmd.substr(0, cmd.size() - 1); }  // drop CR

class TrackerSimDevice : public ::testing::Test {
 protected:
  TrackerSimDevice() : device_(config(), sim::ScriptedTrajectory::hold(sim::Pose{})) {}
  static sim::SimTrackerConfig config() {
    sim::SimTrackerConfig c;
    c.noise_mm = 0.0;
    c.T_tracker_robot.p_mm = {0.0, 0.0, -1000.0};
    c.tools[0].T_tcp_target.p_mm = {1.0, 2.0, 3.0};
    return c;
  }
  std::string send(const std::string& name, const std::string& params = "", bool crc = true) {
    return device_.command(line(format_ndi_command(name, params, crc)), 1.0).bytes;
  }
  void to_tracking() {
    ASSERT_EQ(send("INIT"), "OKAYA896\r");
    for (const auto& h : {"0A"}) {
      ASSERT_EQ(send("PINIT", h), "OKAYA896\r");
      ASSERT_EQ(send("PENA", std::string(h) + "D"), "OKAYA896\r");
    }
    ASSERT_EQ(send("TSTART"), "OKAYA896\r");
  }
  sim::NdiDevice device_;
};

TEST_F(TrackerSimDevice, InitInBothForms) {
  EXPECT_EQ(device_.command("INIT:E3A5", 0.0).bytes, "OKAYA896\r");
  EXPECT_EQ(device_.command("INIT ", 0.0).bytes, "OKAYA896\r");
}

TEST_F(TrackerSimDevice, BadCommandCrcIsError04) {
  EXPECT_EQ(device_.command("INIT:E3A6", 0.0).bytes, format_ndi_reply("ERROR04"));
  EXPECT_EQ(device_.command("INIT:", 0.0).bytes, format_ndi_reply("ERROR04"));
}

TEST_F(TrackerSimDevice, UnknownCommandIsError01) {
  EXPECT_EQ(send("FROB", "1"), format_ndi_reply("ERROR01"));
}

TEST_F(TrackerSimDevice, WrongModeIsError0C) {
  EXPECT_EQ(send("TX", "0001"), format_ndi_reply("ERROR0C"));  // before INIT/TSTART
  to_tracking();
  EXPECT_EQ(send("PHSR", "00"), format_ndi_reply("ERROR0C"));  // not in tracking mode
  EXPECT_EQ(send("INIT"), format_ndi_reply("ERROR0C"));
}

TEST_F(TrackerSimDevice, SetUpBeforeInitIsError10) {
  EXPECT_EQ(send("PHSR", "00"), format_ndi_reply("ERROR10"));
}

TEST_F(TrackerSimDevice, BreakResetsToPowerUpAt9600) {
  send("INIT");
  send("COMM", "50000");
  EXPECT_EQ(device_.baud(), 115200U);
  EXPECT_EQ(device_.on_break(), "RESETBE6F\r");
  EXPECT_EQ(device_.baud(), 9600U);
  EXPECT_EQ(send("PHSR", "00"), format_ndi_reply("ERROR10"));
}

TEST_F(TrackerSimDevice, CommAnswersOkayBeforeSwitching) {
  send("INIT");
  const auto r = device_.command(line(format_ndi_command("COMM", "50000")), 0.0);
  EXPECT_EQ(r.bytes, "OKAYA896\r");
  EXPECT_EQ(r.new_baud, 115200U);
  EXPECT_EQ(send("COMM", "90000"), format_ndi_reply("ERROR23"));
}

TEST_F(TrackerSimDevice, PhsrListsHandlesByState) {
  send("INIT");
  EXPECT_EQ(send("PHSR", "02"), format_ndi_reply("010A001"));
  send("PINIT", "0A");
  EXPECT_EQ(send("PHSR", "02"), format_ndi_reply("00"));
  EXPECT_EQ(send("PHSR", "03"), format_ndi_reply("010A011"));
  EXPECT_EQ(send("PENA", "0AX"), format_ndi_reply("ERROR09"));
  send("PENA", "0AD");
  EXPECT_EQ(send("PHSR", "04"), format_ndi_reply("010A031"));
  EXPECT_EQ(send("PINIT", "0F"), format_ndi_reply("ERROR08"));
}

TEST_F(TrackerSimDevice, TxReplyHasExactWidthsAndParses) {
  to_tracking();
  const std::string reply = send("TX", "0001");
  // 2 + (2 + 51 + 8 + 8 + 1) + 4 + 4 + 1
  EXPECT_EQ(reply.size(), 81U) << reply;
  cellbench::tracker::TrackingReply r;
  ASSERT_TRUE(cellbench::tracker::TxReplyParser().parse(reply, r).ok()) << reply;
  EXPECT_DOUBLE_EQ(r.tools[0].p_tracker_tool_mm[0], 1.0);
  EXPECT_DOUBLE_EQ(r.tools[0].p_tracker_tool_mm[2], -997.0);
  EXPECT_EQ(r.tools[0].frame, 60U);  // t = 1 s at 60 Hz
  EXPECT_EQ(r.tools[0].port_status, 0x31U);
}

TEST_F(TrackerSimDevice, SeededNoiseIsReproducible) {
  auto c = config();
  c.noise_mm = 0.05;
  sim::NdiDevice a(c, sim::ScriptedTrajectory::hold(sim::Pose{}));
  sim::NdiDevice b(c, sim::ScriptedTrajectory::hold(sim::Pose{}));
  for (auto* d : {&a, &b}) {
    d->command("INIT ", 0);
    d->command("PINIT 0A", 0);
    d->command("PENA 0AD", 0);
    d->command("TSTART ", 0);
  }
  const std::string ra = a.command("TX 0001", 0.5).bytes;
  EXPECT_EQ(ra, b.command("TX 0001", 0.5).bytes);
  c.seed = 99;
  sim::NdiDevice other(c, sim::ScriptedTrajectory::hold(sim::Pose{}));
  other.command("INIT ", 0);
  other.command("PINIT 0A", 0);
  other.command("PENA 0AD", 0);
  other.command("TSTART ", 0);
  EXPECT_NE(ra, other.command("TX 0001", 0.5).bytes);
}

TEST(TrackerScriptedTrajectory, InterpolatesAndLoops) {
  sim::Pose a;
  sim::Pose b;
  b.p_mm = {100.0, 0.0, 0.0};
  const sim::ScriptedTrajectory t({{0.0, a}, {2.0, b}}, true);
  EXPECT_DOUBLE_EQ(t.T_robot_tcp(0.5).p_mm[0], 25.0);
  EXPECT_DOUBLE_EQ(t.T_robot_tcp(2.5).p_mm[0], 25.0);
  EXPECT_THROW(sim::ScriptedTrajectory({{1.0, a}, {1.0, b}}), std::invalid_argument);
  const auto c = sim::ScriptedTrajectory::circle({0, 0, 0}, 10.0, 4.0);
  EXPECT_NEAR(c->T_robot_tcp(1.0).p_mm[1], 10.0, 1e-9);
}

}  // namespace
