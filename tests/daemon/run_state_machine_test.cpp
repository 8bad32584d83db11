#include "cellbench/daemon/run_state_machine.hpp"

#include <gtest/gtest.h>

#include <vector>

namespace {

using cellbench::daemon::RunEvent;
using cellbench::daemon::RunState;
using cellbench::daemon::RunStateMachine;

RunStateMachine machine_in(const std::vector<RunEvent>& events) {
  RunStateMachine m;
  for (const auto e : events) {
    const auto t = m.apply(e);
    EXPECT_TRUE(t.accepted) << t.reason;
  }
  return m;
}

TEST(RunStateMachine, StartsConnecting) {
  RunStateMachine m;
  EXPECT_EQ(m.state(), RunState::kConnecting);
  EXPECT_FALSE(m.resume_target());
}

TEST(RunStateMachine, TestProgramCycle) {
  RunStateMachine m;
  EXPECT_EQ(m.apply(RunEvent::kConnected).to, RunState::kMoving);
  for (int pose = 0; pose < 3; ++pose) {
    EXPECT_EQ(m.apply(RunEvent::kArrived).to, RunState::kSettling);
    EXPECT_EQ(m.apply(RunEvent::kSettled).to, RunState::kMeasuring);
    if (pose < 2) {
      EXPECT_EQ(m.apply(RunEvent::kMeasured).to, RunState::kMoving);
    }
  }
  const auto t = m.apply(RunEvent::kProgramComplete, "all poses");
  EXPECT_TRUE(t.accepted);
  EXPECT_EQ(t.from, RunState::kMeasuring);
  EXPECT_EQ(t.to, RunState::kDone);
  EXPECT_EQ(t.reason, "all poses");
  EXPECT_TRUE(cellbench::daemon::is_terminal(m.state()));
}

TEST(RunStateMachine, CalibrationThenTestAndCalibrationOnly) {
  auto m = machine_in({RunEvent::kBeginCalibration});
  EXPECT_EQ(m.state(), RunState::kCalibrating);
  EXPECT_EQ(m.apply(RunEvent::kCalibrated).to, RunState::kMoving);
  auto c = machine_in({RunEvent::kBeginCalibration});
  EXPECT_EQ(c.apply(RunEvent::kProgramComplete).to, RunState::kDone);
}

TEST(RunStateMachine, InvalidTransitionsRejectedWithReason) {
  RunStateMachine m;
  auto t = m.apply(RunEvent::kArrived);
  EXPECT_FALSE(t.accepted);
  EXPECT_EQ(m.state(), RunState::kConnecting);
  EXPECT_EQ(t.to, RunState::kConnecting);
  EXPECT_NE(t.reason.find("'arrived' is not valid while connecting"), std::string::npos)
      << t.reason;
  EXPECT_FALSE(m.apply(RunEvent::kResume).accepted);
  EXPECT_NE(m.apply(RunEvent::kResume).reason.find("not paused"), std::string::npos);
  EXPECT_FALSE(m.apply(RunEvent::kMeasured).accepted);
  EXPECT_FALSE(m.apply(RunEvent::kProgramComplete).accepted);
  EXPECT_FALSE(m.apply(RunEvent::kCalibrated).accepted);
}

// Every (state, event) pair: the table decides, terminal states accept nothing.
TEST(RunStateMachine, ExhaustiveTable) {
  const std::vector<std::pair<RunState, std::vector<RunEvent>>> reach{
      {RunState::kConnecting, {}},
      {RunState::kCalibrating, {RunEvent::kBeginCalibration}},
      {RunState::kMoving, {RunEvent::kConnected}},
      {RunState::kSettling, {RunEvent::kConnected, RunEvent::kArrived}},
      {RunState::kMeasuring, {RunEvent::kConnected, RunEvent::kArrived, RunEvent::kSettled}},
      {RunState::kPaused, {RunEvent::kPause}},
      {RunState::kDone, {RunEvent::kBeginCalibration, RunEvent::kProgramComplete}},
      {RunState::kAborted, {RunEvent::kAbort}},
      {RunState::kFailed, {RunEvent::kFail}},
  };
  const std::vector<RunEvent> all{RunEvent::kConnected,
                                  RunEvent::kBeginCalibration,
                                  RunEvent::kCalibrated,
                                  RunEvent::kArrived,
                                  RunEvent::kSettled,
                                  RunEvent::kMeasured,
                                  RunEvent::kProgramComplete,
                                  RunEvent::kPause,
                                  RunEvent::kResume,
                                  RunEvent::kAbort,
                                  RunEvent::kFail};
  int accepted = 0;
  for (const auto& [state, path] : reach) {
    for (const auto e : all) {
      auto m = machine_in(path);
      ASSERT_EQ(m.state(), state);
      const auto t = m.apply(e);
      if (cellbench::daemon::is_terminal(state)) {
        EXPECT_FALSE(t.accepted) << to_string(state) << " + " << to_string(e);
        EXPECT_NE(t.reason.find("has ended"), std::string::npos);
      }
      if (t.accepted) {
        ++accepted;
        EXPECT_EQ(m.state(), t.to);
      } else {
        EXPECT_EQ(m.state(), state);
        EXPECT_FALSE(t.reason.empty());
      }
    }
  }
  // 8 table edges + pause from 5 active states + resume + abort/fail from 6 non-terminal states.
  EXPECT_EQ(accepted, 8 + 5 + 1 + 12);
}

TEST(RunStateMachine, PauseAndResumeTargets) {
  struct Case {
    std::vector<RunEvent> path;
    RunState resumed;
  };
  const std::vector<Case> cases{
      {{}, RunState::kConnecting},
      {{RunEvent::kBeginCalibration}, RunState::kCalibrating},
      {{RunEvent::kConnected}, RunState::kMoving},
      {{RunEvent::kConnected, RunEvent::kArrived}, RunState::kMoving},
      {{RunEvent::kConnected, RunEvent::kArrived, RunEvent::kSettled}, RunState::kMoving},
  };
  for (const auto& c : cases) {
    auto m = machine_in(c.path);
    const RunState before = m.state();
    const auto p = m.apply(RunEvent::kPause, "tracker link lost");
    ASSERT_TRUE(p.accepted);
    EXPECT_EQ(p.reason, "tracker link lost");
    EXPECT_EQ(m.paused_from(), before);
    EXPECT_EQ(m.resume_target(), c.resumed);
    const auto again = m.apply(RunEvent::kPause);
    EXPECT_FALSE(again.accepted);
    EXPECT_NE(again.reason.find("already paused"), std::string::npos);
    EXPECT_FALSE(m.apply(RunEvent::kArrived).accepted);
    EXPECT_EQ(m.apply(RunEvent::kResume).to, c.resumed);
    EXPECT_FALSE(m.paused_from());
  }
}

TEST(RunStateMachine, AbortAndFailFromPaused) {
  auto m = machine_in({RunEvent::kConnected, RunEvent::kPause});
  EXPECT_EQ(m.apply(RunEvent::kAbort, "operator").to, RunState::kAborted);
  EXPECT_FALSE(m.apply(RunEvent::kResume).accepted);
  auto f = machine_in({RunEvent::kConnected, RunEvent::kPause});
  EXPECT_EQ(f.apply(RunEvent::kFail).to, RunState::kFailed);
}

TEST(RunStateMachine, NamesRoundTrip) {
  for (const char* n : {"connecting", "calibrating", "moving", "settling", "measuring", "paused",
                        "done", "aborted", "failed"}) {
    const auto s = cellbench::daemon::run_state_from_string(n);
    ASSERT_TRUE(s) << n;
    EXPECT_EQ(to_string(*s), n);
  }
  EXPECT_FALSE(cellbench::daemon::run_state_from_string("interrupted"));
  const auto e = cellbench::daemon::run_event_from_string("program_complete");
  ASSERT_TRUE(e);
  EXPECT_EQ(*e, RunEvent::kProgramComplete);
  EXPECT_FALSE(cellbench::daemon::run_event_from_string("jump"));
}

}  // namespace
