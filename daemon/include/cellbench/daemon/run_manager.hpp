#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <stdexcept>
#include <string>

#include "cellbench/daemon/run_driver.hpp"
#include "cellbench/daemon/run_state_machine.hpp"

namespace cellbench::daemon {

class Storage;

/// The active run (at most one at a time).
struct ActiveRun {
  std::int64_t id = 0;
  std::string kind;
  RunState state = RunState::kConnecting;
  std::optional<RunState> paused_from;
};

/// Thrown by begin_run() while another run is active, and by apply() without a run.
class RunError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Owns the active run's state machine: persists every accepted transition (Storage), announces it
/// (`state` notification through `notify`), and tells the RunDriver. Io thread only.
class RunManager {
 public:
  /// `notify(run_id, transition)` publishes the change; may be empty.
  using Notify = std::function<void(std::int64_t, const RunTransition&)>;

  RunManager(Storage& storage, Notify notify);

  /// Starts a run in `connecting`; throws RunError if a run is active, StorageError on write
  /// errors.
  std::int64_t begin_run(const std::string& kind, const std::string& params_json,
                         std::optional<std::int64_t> config_id);

  /// Applies `event` to the active run. Rejected transitions change nothing and are returned with
  /// their reason. Throws RunError if there is no active run, StorageError if the transition
  /// cannot be stored (then it is not taken) — except a pause, abort or fail, which is taken
  /// anyway with "(not stored: ...)" appended to its reason.
  RunTransition apply(RunEvent event, const std::string& note = {});

  /// The active run, or the last one until a new run begins (then in a terminal state).
  [[nodiscard]] std::optional<ActiveRun> current() const;
  [[nodiscard]] bool active() const;

  /// Marks an active run `interrupted` (clean shutdown with a run in progress).
  void interrupt(const std::string& note);

  /// Installs the orchestrator (nullptr to remove). Not owned.
  void set_driver(RunDriver* driver) { driver_ = driver; }

 private:
  Storage& storage_;
  Notify notify_;
  RunDriver* driver_ = nullptr;
  std::optional<ActiveRun> run_;
  RunStateMachine machine_;
};

}  // namespace cellbench::daemon
