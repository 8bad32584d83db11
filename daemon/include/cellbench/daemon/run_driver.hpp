#pragma once

#include <cstdint>

#include "cellbench/daemon/run_state_machine.hpp"

namespace cellbench::daemon {

/// The seam between the daemon core and the run orchestrator (robot, tracker, ISO 9283 programs,
/// calibration), which is wired in by the integration issue.
///
/// The orchestrator reports progress by calling RunManager::apply() with device and program events
/// (kConnected, kArrived, kSettled, kMeasured, kProgramComplete, kPause on link loss, kFail). It
/// implements this interface to be told of every accepted transition, whoever caused it: when the
/// control API pauses or aborts a run, on_transition() is where motion is held or stopped.
/// Called on the daemon's io thread; must not block.
class RunDriver {
 public:
  virtual ~RunDriver() = default;
  virtual void on_transition(std::int64_t run_id, const RunTransition& transition) = 0;
};

}  // namespace cellbench::daemon
