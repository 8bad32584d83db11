#include "cellbench/daemon/run_manager.hpp"

#include <utility>

#include "cellbench/daemon/storage.hpp"

namespace cellbench::daemon {

RunManager::RunManager(Storage& storage, Notify notify)
    : storage_(storage), notify_(std::move(notify)) {}

bool RunManager::active() const { return run_ && !is_terminal(machine_.state()); }

std::optional<ActiveRun> RunManager::current() const {
  if (!run_) return std::nullopt;
  ActiveRun r = *run_;
  r.state = machine_.state();
  r.paused_from = machine_.paused_from();
  return r;
}

std::int64_t RunManager::begin_run(const std::string& kind, const std::string& params_json,
                                   std::optional<std::int64_t> config_id) {
  if (active()) {
    throw RunError("run " + std::to_string(run_->id) + " is active (" +
                   std::string(to_string(machine_.state())) + ")");
  }
  const std::string initial(to_string(RunState::kConnecting));
  const std::int64_t id = storage_.create_run(kind, params_json, config_id, initial);
  run_ = ActiveRun{id, kind, RunState::kConnecting, std::nullopt};
  machine_ = RunStateMachine();
  return id;
}

RunTransition RunManager::apply(RunEvent event, const std::string& note) {
  if (!active()) throw RunError("no run is active");
  // Persist first: a transition that cannot be stored is not taken, unless it stops motion (pause,
  // abort, fail): those are taken anyway, the reason says they were not stored, and a restart
  // finds the run active in the database and marks it interrupted.
  RunStateMachine next = machine_;
  RunTransition t = next.apply(event, note);
  if (!t.accepted) return t;
  try {
    storage_.record_transition(run_->id, std::string(to_string(t.from)),
                               std::string(to_string(t.to)), std::string(to_string(t.event)),
                               t.reason, is_terminal(t.to));
  } catch (const StorageError& e) {
    if (event != RunEvent::kPause && event != RunEvent::kAbort && event != RunEvent::kFail) throw;
    t.reason += std::string(t.reason.empty() ? "" : " ") + "(not stored: " + e.what() + ")";
  }
  machine_ = next;
  if (notify_) notify_(run_->id, t);
  if (driver_ != nullptr) driver_->on_transition(run_->id, t);
  return t;
}

void RunManager::interrupt(const std::string& note) {
  if (!active()) return;
  storage_.record_transition(run_->id, std::string(to_string(machine_.state())), "interrupted",
                             "shutdown", note, true);
  run_.reset();
  machine_ = RunStateMachine();
}

}  // namespace cellbench::daemon
