#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>

namespace cellbench::daemon {

/// One RSI cycle as stored: the robot-reported pose (RIst, base frame) and joints (AIPos).
struct RobotSample {
  std::int64_t run_id = 0;
  std::int64_t t_host_us = 0;  ///< host monotonic receive time
  std::uint32_t ipoc = 0;
  std::array<double, 6> pose_robot{};  ///< X Y Z mm, A B C deg (R = Rz(A) Ry(B) Rx(C))
  std::array<double, 6> joints_deg{};  ///< A1..A6
};

/// One tracker frame for one tool, in the tracker frame.
struct TrackerSample {
  std::int64_t run_id = 0;
  std::int64_t t_host_us = 0;
  std::int64_t t_device_us = 0;  ///< from the device frame counter
  std::uint32_t frame = 0;
  int port_handle = 0;
  bool visible = false;
  std::array<double, 3> p_tracker_mm{};
  std::array<double, 4> q_tracker_tool{1.0, 0.0, 0.0, 0.0};  ///< w x y z
  double rms_error_mm = 0.0;
  std::uint32_t status = 0;
};

/// A stationary measurement of an ISO 9283 program: commanded and attained pose (robot base frame).
struct AttainedPose {
  std::int64_t run_id = 0;
  std::string test;
  int pose_index = 0;
  int cycle = 0;
  std::int64_t t_host_us = 0;
  std::array<double, 6> commanded{};  ///< X Y Z mm, A B C deg
  std::array<double, 6> attained{};
  std::string label;      ///< pose name of the program ("P1"); empty: exported as "P<pose_index>"
  std::string direction;  ///< approach direction id ("+X") for vAP; empty if not multidirectional
};

struct RunRecord {
  std::int64_t id = 0;
  std::string kind;                ///< e.g. "test.pose", "calibrate.base"
  std::string state;               ///< a RunState name, or "interrupted"
  std::string params_json;         ///< the request parameters
  std::int64_t created_at_us = 0;  ///< wall clock (Unix epoch)
  std::int64_t updated_at_us = 0;
  std::optional<std::int64_t> ended_at_us;
  std::optional<std::int64_t> config_id;
  std::optional<std::int64_t> calibration_id;
  std::string note;
};

struct RunTransitionRecord {
  std::int64_t t_us = 0;
  std::string from;
  std::string to;
  std::string event;
  std::string note;
};

struct CalibrationRecord {
  std::int64_t id = 0;
  std::optional<std::int64_t> run_id;
  std::string kind;
  std::int64_t created_at_us = 0;
  std::string result_json;
};

struct ResultRecord {
  std::string name;
  std::string value_json;
};

struct ConfigSnapshotRecord {
  std::int64_t id = 0;
  std::int64_t created_at_us = 0;
  std::string source;
  std::string config_json;
};

/// Counters of the writer; overflow = samples refused because the queue was full.
struct StorageStats {
  std::size_t queued = 0;  ///< waiting, including `held`
  std::uint64_t overflow = 0;
  std::uint64_t committed_batches = 0;
  std::uint64_t committed_samples = 0;
  std::uint64_t write_errors = 0;  ///< failed sample batch commits (each retry counts)
  std::string last_error;
  std::string state = "ok";        ///< "ok"; "full" (no space, or the cap) or "error" while failing
  std::size_t held = 0;            ///< samples of a failed batch, waiting to be tried again
  std::uint64_t lost = 0;          ///< samples dropped because they could not be stored at close
  std::uint64_t max_db_bytes = 0;  ///< the cap (0: none)
};

/// Passed to StorageOptions::on_commit after each sample batch is durable.
struct CommitInfo {
  std::uint64_t batch = 0;              ///< 1-based batch counter
  std::size_t samples = 0;              ///< samples in this batch
  std::uint64_t committed_samples = 0;  ///< total so far
};

}  // namespace cellbench::daemon
