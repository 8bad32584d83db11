#include "cellbench/orchestrator/orchestrator_options.hpp"

#include <algorithm>

namespace cellbench::orchestrator {

OrchestratorOptions OrchestratorOptions::from_config(const daemon::Config& config) {
  OrchestratorOptions o;
  o.run = config.run;
  o.cube = config.cube;
  o.p_flange_tool_mm = config.tool.p_flange_tool_mm;
  o.tracker_tool = config.tool.tracker_tool;
  o.time_scale = config.sim.krc.enabled ? config.sim.time_scale : 1.0;
  o.test_plan = config.test_plan;
  o.eki_tool = config.robot.eki.tool;
  o.eki_base = config.robot.eki.base;
  const auto& lim = config.robot.limits;
  o.ptp_acceleration_percent = std::min(o.ptp_acceleration_percent, lim.max_ptp_acceleration_pct);
  o.lin_acceleration_mm_s2 = std::min(o.lin_acceleration_mm_s2, lim.max_lin_acceleration_mm_s2);
  return o;
}

}  // namespace cellbench::orchestrator
