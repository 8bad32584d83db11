#pragma once

#include <array>
#include <string>
#include <vector>

#include "cellbench/daemon/config.hpp"

namespace cellbench::orchestrator {

/// What the run orchestrator needs from the configuration (docs/config.md, section `run`).
struct OrchestratorOptions {
  daemon::RunConfig run;
  daemon::CubeConfig cube;
  /// Nominal marker (measuring point) offset in the flange frame, used until a calibration exists.
  std::array<double, 3> p_flange_tool_mm{};
  std::string tracker_tool;  ///< the tracker tool on the end effector
  /// Program seconds per host second (sim.time_scale with a simulated KRC, else 1).
  double time_scale = 1.0;
  int eki_tool = 1;  ///< TOOL_DATA number the moves are commanded with (identity = flange)
  int eki_base = 0;  ///< BASE_DATA number (0 = robot base)
  double ptp_acceleration_percent = 100.0;
  double lin_acceleration_mm_s2 = 2000.0;
  std::vector<daemon::TestPlanEntry> test_plan;  ///< per-test defaults (cycles, velocity)

  static OrchestratorOptions from_config(const daemon::Config& config);
};

}  // namespace cellbench::orchestrator
