// The interlock logic without I/O: fail-safe start, transitions, link loss.
#include "cellbench/modbus/interlock_state.hpp"

#include <gtest/gtest.h>

namespace {

using cellbench::modbus::InterlockEvent;
using cellbench::modbus::InterlockState;

InterlockState three() { return InterlockState({"door_closed", "estop_healthy", "robot_ready"}); }

TEST(InterlockState, OpenUntilTheFirstGoodPoll) {
  auto s = three();
  EXPECT_FALSE(s.all_closed());
  EXPECT_FALSE(s.link_up());
  EXPECT_EQ(s.open_reason(), "PLC not polled yet");
  for (const auto& v : s.inputs()) EXPECT_FALSE(v.has_value());
  const auto e = s.update({true, true, true});
  ASSERT_TRUE(e.has_value());
  EXPECT_EQ(e->kind, InterlockEvent::Kind::kClosed);
  EXPECT_EQ(e->poll, 1U);
  EXPECT_TRUE(s.all_closed());
  EXPECT_EQ(s.open_reason(), "");
}

TEST(InterlockState, FirstPollOpenReportsOpenedWithTheInputs) {
  auto s = three();
  const auto e = s.update({true, false, true});
  ASSERT_TRUE(e.has_value());
  EXPECT_EQ(e->kind, InterlockEvent::Kind::kOpened);
  EXPECT_EQ(e->reason, "estop_healthy open");
  EXPECT_EQ(e->open_inputs, std::vector<std::string>{"estop_healthy"});
  EXPECT_FALSE(e->link_down);
}

TEST(InterlockState, EachInputOpensAndClosesTheChain) {
  const std::vector<std::string> names{"door_closed", "estop_healthy", "robot_ready"};
  for (std::size_t i = 0; i < names.size(); ++i) {
    auto s = three();
    ASSERT_TRUE(s.update({true, true, true}));
    EXPECT_FALSE(s.update({true, true, true}).has_value()) << "no change, no event";
    std::vector<bool> v{true, true, true};
    v[i] = false;
    const auto opened = s.update(v);
    ASSERT_TRUE(opened.has_value());
    EXPECT_EQ(opened->kind, InterlockEvent::Kind::kOpened);
    EXPECT_EQ(opened->reason, names[i] + " open");
    EXPECT_FALSE(s.all_closed());
    EXPECT_EQ(s.inputs()[i], std::optional<bool>(false));
    // A second input opening while open is no new transition; the reason lists both.
    std::vector<bool> w = v;
    w[(i + 1) % 3] = false;
    EXPECT_FALSE(s.update(w).has_value());
    EXPECT_NE(s.open_reason().find(names[(i + 1) % 3]), std::string::npos);
    const auto closed = s.update({true, true, true});
    ASSERT_TRUE(closed.has_value());
    EXPECT_EQ(closed->kind, InterlockEvent::Kind::kClosed);
    EXPECT_TRUE(s.all_closed());
  }
}

TEST(InterlockState, LinkDownIsOpenAndReportedOnce) {
  auto s = three();
  ASSERT_TRUE(s.update({true, true, true}));
  const auto e = s.link_down("timeout");
  ASSERT_TRUE(e.has_value());
  EXPECT_EQ(e->kind, InterlockEvent::Kind::kOpened);
  EXPECT_TRUE(e->link_down);
  EXPECT_EQ(e->reason, "PLC link down: timeout");
  EXPECT_EQ(e->open_inputs.size(), 3U);
  EXPECT_FALSE(s.all_closed());
  EXPECT_FALSE(s.link_up());
  for (const auto& v : s.inputs()) EXPECT_FALSE(v.has_value());
  EXPECT_FALSE(s.link_down("refused").has_value()) << "a failure streak is one event";
  EXPECT_EQ(s.open_reason(), "PLC link down: refused");
  const auto back = s.update({true, true, true});
  ASSERT_TRUE(back.has_value());
  EXPECT_EQ(back->kind, InterlockEvent::Kind::kClosed);
  EXPECT_EQ(s.polls(), 4U);
}

TEST(InterlockState, LinkDownFirstIsReported) {
  auto s = three();
  const auto e = s.link_down("connection refused");
  ASSERT_TRUE(e.has_value());
  EXPECT_TRUE(e->link_down);
}

TEST(InterlockState, WrongNumberOfValuesIsRejected) {
  auto s = three();
  EXPECT_THROW(s.update({true}), std::invalid_argument);
}

}  // namespace
