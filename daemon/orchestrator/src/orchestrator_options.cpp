#include "cellbench/orchestrator/orchestrator_options.hpp"

namespace cellbench::orchestrator {

OrchestratorOptions OrchestratorOptions::from_config(const daemon::Config& config) {
  OrchestratorOptions o;
  o.run = config.run;
  o.cube = config.cube;
  o.p_flange_tool_mm = config.tool.p_flange_tool_mm;
  o.tracker_tool = config.tool.tracker_tool;
  o.time_scale = config.sim.krc.enabled ? config.sim.time_scale : 1.0;
  o.test_plan = config.test_plan;
  return o;
}

}  // namespace cellbench::orchestrator
