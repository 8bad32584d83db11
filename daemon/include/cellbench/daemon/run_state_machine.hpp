#pragma once

#include <optional>
#include <string>
#include <string_view>

namespace cellbench::daemon {

/// States of one run (a calibration or an ISO 9283 test).
enum class RunState {
  kConnecting,   ///< waiting for robot (RSI + EKI) and tracker links
  kCalibrating,  ///< visiting calibration poses / solving base and tool
  kMoving,       ///< robot travelling to the next pose of the program
  kSettling,     ///< arrived; waiting for stabilisation in the tracker stream
  kMeasuring,    ///< averaging the tracker over the measurement window
  kPaused,       ///< held by the operator or by a lost link; resumable
  kDone,         ///< finished successfully (terminal)
  kAborted,      ///< stopped by the operator (terminal)
  kFailed,       ///< stopped by an error (terminal)
};

/// Inputs of the state machine: from the orchestrator (device and program progress) and from the
/// control API (pause, resume, abort).
enum class RunEvent {
  kConnected,         ///< connecting -> moving: links up, no calibration phase
  kBeginCalibration,  ///< connecting -> calibrating
  kCalibrated,        ///< calibrating -> moving: calibration solved, the test program follows
  kArrived,           ///< moving -> settling
  kSettled,           ///< settling -> measuring
  kMeasured,          ///< measuring -> moving (next pose)
  kProgramComplete,   ///< measuring or calibrating -> done
  kPause,             ///< any active state -> paused (operator request or link loss)
  kResume,            ///< paused -> the state to resume in (see resume_target())
  kAbort,             ///< any non-terminal state -> aborted
  kFail,              ///< any non-terminal state -> failed
};

std::string_view to_string(RunState state);
std::string_view to_string(RunEvent event);
std::optional<RunState> run_state_from_string(std::string_view name);
std::optional<RunEvent> run_event_from_string(std::string_view name);

/// True for done, aborted, failed.
bool is_terminal(RunState state);

/// The outcome of RunStateMachine::apply(): accepted with the new state, or rejected with a reason
/// (the state is then unchanged).
struct RunTransition {
  bool accepted = false;
  RunState from = RunState::kConnecting;
  RunState to = RunState::kConnecting;
  RunEvent event = RunEvent::kConnected;
  std::string reason;  ///< why it was rejected, or the caller's note (e.g. "tracker link lost")
};

/// The run state machine: pure (no clocks, no I/O), so every transition is unit-tested.
///
/// Pausing remembers where the run was; resuming goes back to connecting or calibrating when paused
/// there, and otherwise to moving: a pose interrupted while moving, settling or measuring is
/// approached again, because the robot or the tracker may have been disturbed while held.
class RunStateMachine {
 public:
  RunStateMachine() = default;

  /// Applies `event`; `note` is stored in the result (reasons for pause, abort, fail).
  RunTransition apply(RunEvent event, std::string note = {});

  [[nodiscard]] RunState state() const { return state_; }
  /// The state a kResume would enter (only meaningful while paused).
  [[nodiscard]] std::optional<RunState> resume_target() const;
  /// The state the run was in when it was paused.
  [[nodiscard]] std::optional<RunState> paused_from() const { return paused_from_; }

 private:
  RunState state_ = RunState::kConnecting;
  std::optional<RunState> paused_from_;
};

}  // namespace cellbench::daemon
