#pragma once

#include <array>
#include <cstdint>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "cellbench/report/measurement_uncertainty.hpp"
#include "cellbench/report/sample_analysis.hpp"

namespace cellbench::report {

/// One attained pose of a pose-type test (attained_poses.csv, robot base frame, mm).
struct AttainedPose {
  std::string pose;
  std::string direction;  ///< empty unless the test has approach directions (vAP)
  int cycle = 0;
  std::array<double, 3> cmd_mm{};
  std::array<double, 3> attained_mm{};
};

/// The speed of one measured cycle over time (from the robot's or the tracker's samples).
struct VelocityTrace {
  int cycle = 0;
  std::vector<double> t_s;  ///< program seconds from the start of the cycle's pass
  std::vector<double> v_mm_s;
};

/// Everything the report shows, gathered by the caller (the CLI: runs.export files, status).
/// JSON members hold what the daemon returned, unchanged; null where not available.
struct ReportData {
  nlohmann::json run;              ///< run.json: id, kind, state, params, times, transitions
  nlohmann::json results;          ///< results.json: {name: value}
  nlohmann::json calibration;      ///< calibration.json: {id, run_id, kind, created_at_us, result}
  nlohmann::json calibration_run;  ///< runs.get of the calibration's own run (null if none)
  nlohmann::json config;           ///< the effective configuration of the run (config.json)
  nlohmann::json daemon_status;    ///< `status` at report time (version, devices)

  std::vector<AttainedPose> attained;

  bool has_path_line = false;  ///< a linear path test with its command line known
  std::array<double, 3> path_from_mm{};
  std::array<double, 3> path_to_mm{};
  double command_velocity_mm_s = std::numeric_limits<double>::quiet_NaN();
  std::vector<PathPass> path_passes;  ///< measured passes with their deviation along the path
  std::vector<VelocityTrace> velocity;
  std::string velocity_source;  ///< e.g. "robot (RIst flange position)"

  UncertaintyInputs uncertainty;
  /// How derived values were obtained (shown under "Notes").
  std::vector<std::string> notes;
  /// Exported data files beside the report (relative paths) with their row counts.
  std::vector<std::pair<std::string, std::int64_t>> data_files;
  std::string generated_utc;  ///< when the report was made, e.g. "2026-12-17 03:00:00 UTC"
  std::string generator;      ///< e.g. "cellbench 0.1.0 (cellbenchd 0.1.0)"
};

}  // namespace cellbench::report
