#include "cellbench/daemon/run_state_machine.hpp"

#include <array>
#include <utility>

namespace cellbench::daemon {
namespace {

constexpr std::array<std::pair<RunState, std::string_view>, 9> kStateNames{{
    {RunState::kConnecting, "connecting"},
    {RunState::kCalibrating, "calibrating"},
    {RunState::kMoving, "moving"},
    {RunState::kSettling, "settling"},
    {RunState::kMeasuring, "measuring"},
    {RunState::kPaused, "paused"},
    {RunState::kDone, "done"},
    {RunState::kAborted, "aborted"},
    {RunState::kFailed, "failed"},
}};

constexpr std::array<std::pair<RunEvent, std::string_view>, 11> kEventNames{{
    {RunEvent::kConnected, "connected"},
    {RunEvent::kBeginCalibration, "begin_calibration"},
    {RunEvent::kCalibrated, "calibrated"},
    {RunEvent::kArrived, "arrived"},
    {RunEvent::kSettled, "settled"},
    {RunEvent::kMeasured, "measured"},
    {RunEvent::kProgramComplete, "program_complete"},
    {RunEvent::kPause, "pause"},
    {RunEvent::kResume, "resume"},
    {RunEvent::kAbort, "abort"},
    {RunEvent::kFail, "fail"},
}};

/// The fixed, guard-free part of the table: (from, event) -> to.
struct Edge {
  RunState from;
  RunEvent event;
  RunState to;
};
constexpr std::array<Edge, 8> kEdges{{
    {RunState::kConnecting, RunEvent::kConnected, RunState::kMoving},
    {RunState::kConnecting, RunEvent::kBeginCalibration, RunState::kCalibrating},
    {RunState::kCalibrating, RunEvent::kCalibrated, RunState::kMoving},
    {RunState::kCalibrating, RunEvent::kProgramComplete, RunState::kDone},
    {RunState::kMoving, RunEvent::kArrived, RunState::kSettling},
    {RunState::kSettling, RunEvent::kSettled, RunState::kMeasuring},
    {RunState::kMeasuring, RunEvent::kMeasured, RunState::kMoving},
    {RunState::kMeasuring, RunEvent::kProgramComplete, RunState::kDone},
}};

}  // namespace

std::string_view to_string(RunState state) {
  for (const auto& [s, name] : kStateNames) {
    if (s == state) return name;
  }
  return "unknown";
}

std::string_view to_string(RunEvent event) {
  for (const auto& [e, name] : kEventNames) {
    if (e == event) return name;
  }
  return "unknown";
}

std::optional<RunState> run_state_from_string(std::string_view name) {
  for (const auto& [s, n] : kStateNames) {
    if (n == name) return s;
  }
  return std::nullopt;
}

std::optional<RunEvent> run_event_from_string(std::string_view name) {
  for (const auto& [e, n] : kEventNames) {
    if (n == name) return e;
  }
  return std::nullopt;
}

bool is_terminal(RunState state) {
  return state == RunState::kDone || state == RunState::kAborted || state == RunState::kFailed;
}

std::optional<RunState> RunStateMachine::resume_target() const {
  if (state_ != RunState::kPaused || !paused_from_) return std::nullopt;
  switch (*paused_from_) {
    case RunState::kConnecting:
    case RunState::kCalibrating:
      return *paused_from_;
    default:
      return RunState::kMoving;
  }
}

RunTransition RunStateMachine::apply(RunEvent event, std::string note) {
  RunTransition t;
  t.from = state_;
  t.to = state_;
  t.event = event;
  const auto reject = [&](std::string why) {
    t.accepted = false;
    t.reason = std::move(why);
    return t;
  };
  const auto accept = [&](RunState to) {
    t.accepted = true;
    t.to = to;
    t.reason = std::move(note);
    state_ = to;
    return t;
  };

  if (is_terminal(state_)) {
    return reject("the run has ended (" + std::string(to_string(state_)) + "); '" +
                  std::string(to_string(event)) + "' is not possible");
  }
  switch (event) {
    case RunEvent::kAbort:
      paused_from_.reset();
      return accept(RunState::kAborted);
    case RunEvent::kFail:
      paused_from_.reset();
      return accept(RunState::kFailed);
    case RunEvent::kPause:
      if (state_ == RunState::kPaused) return reject("the run is already paused");
      paused_from_ = state_;
      return accept(RunState::kPaused);
    case RunEvent::kResume: {
      const auto target = resume_target();
      if (!target)
        return reject("the run is not paused (it is " + std::string(to_string(state_)) + ")");
      paused_from_.reset();
      return accept(*target);
    }
    default:
      break;
  }
  for (const auto& e : kEdges) {
    if (e.from == state_ && e.event == event) return accept(e.to);
  }
  return reject("'" + std::string(to_string(event)) + "' is not valid while " +
                std::string(to_string(state_)));
}

}  // namespace cellbench::daemon
