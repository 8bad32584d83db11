#pragma once

#include <array>
#include <optional>
#include <string>
#include <vector>

namespace cellbench::daemon {

/// Typed configuration of cellbenchd, filled by load_config_file()/parse_config() after every key
/// has been validated (docs/config.md is the schema). Every field has its documented default.

/// Optional control listener on loopback TCP; every connection must authenticate with the token.
struct TcpControlConfig {
  std::string bind = "127.0.0.1";  ///< must be a loopback address
  int port = 0;                    ///< 0 = ephemeral (reported by `status`)
  std::string token;               ///< shared secret, at least 16 characters
};

struct LogConfig {
  std::string level = "info";  ///< trace, debug, info, warn, error, critical, off
};

/// Test-only controls (docs/config.md, `daemon.debug`); all off by default.
struct DebugConfig {
  bool allow_stall = false;  ///< registers `debug.stall {seconds}`, which blocks the io thread
};

struct DaemonConfig {
  std::string state_dir;                ///< absolute after loading
  std::string socket_path;              ///< absolute after loading (relative ones: to state_dir)
  bool socket_relative = false;         ///< the file gave the socket relative to state_dir
  std::optional<TcpControlConfig> tcp;  ///< absent: no TCP listener
  LogConfig log;
  DebugConfig debug;
  int max_clients = 64;                  ///< connections beyond this are refused
  int subscriber_queue_messages = 1024;  ///< per-client outgoing queue bound
  int sample_batch_interval_ms = 200;    ///< storage commit period (at most 200)
  int sample_queue_capacity = 65536;     ///< storage queue bound (samples)
  int max_db_mb = 0;                     ///< cap on the database file (0: none)
};

/// RSI correction element the daemon sends in `<Sen>` (e.g. `<RKorr X=".." .../>`).
struct RsiCorrectionConfig {
  std::string tag = "RKorr";       ///< element name, must match the RECEIVE TAGs of the KRC config
  std::string type = "cartesian";  ///< cartesian (X Y Z A B C) or joint (A1..A6)
};

struct RsiConfig {
  std::string bind = "0.0.0.0";    ///< address the daemon binds (the KRC is the UDP client)
  int port = 49152;                ///< 0 = ephemeral, only with a simulated KRC
  std::string sentype = "ImFree";  ///< `<Sen Type="...">`, must equal the KRC's SENTYPE
  RsiCorrectionConfig correction;
  int cycle_ms = 4;  ///< 4 (#IPO_FAST) or 12 (#IPO)
};

struct EkiConfig {
  std::string host = "127.0.0.1";
  int port = 54600;  ///< 0 = the simulated KRC's ephemeral port
  int timeout_ms = 2000;
  int tool = 1;  ///< TOOL_DATA[n] the moves are commanded with (identity on the controller)
  int base = 0;  ///< BASE_DATA[n] (0 = $WORLD/$ROBROOT)
};

/// Where the robot may be sent and how fast (checked before a command is sent; kuka::MotionLimits).
struct MotionLimitsConfig {
  std::array<double, 2> x_mm{-1700.0, 1700.0};  ///< [min, max] of the commanded X
  std::array<double, 2> y_mm{-1700.0, 1700.0};
  std::array<double, 2> z_mm{0.0, 2000.0};
  double max_lin_velocity_mm_s = 1000.0;
  double max_lin_acceleration_mm_s2 = 5000.0;
  double max_ptp_velocity_pct = 100.0;
  double max_ptp_acceleration_pct = 100.0;
  double max_blend_mm = 100.0;
};

struct RobotConfig {
  RsiConfig rsi;
  EkiConfig eki;
  MotionLimitsConfig limits;
};

struct TrackerToolConfig {
  std::string name;         ///< unique; referenced by tool.tracker_tool
  std::string port_handle;  ///< two hex digits, e.g. "0A"
  std::string srom;         ///< optional SROM file for passive tools ("" = none)
};

struct TrackerConfig {
  std::string link = "tcp";      ///< tcp or serial
  std::string host;              ///< tcp
  int port = 8765;               ///< tcp; 0 = the simulated tracker's ephemeral port
  std::string device;            ///< serial, e.g. /dev/ttyUSB0
  int baud = 115200;             ///< serial
  std::string protocol = "ndi";  ///< ndi (Combined API) or line (one text line per frame)
  std::vector<TrackerToolConfig> tools;
  double frame_rate_hz = 60.0;
};

/// One interlock input of the PLC: a bit that reads 1 when closed (0 with active_low).
struct PlcInputConfig {
  bool enabled = true;
  std::string table = "discrete_input";  ///< discrete_input (function 2) or coil (function 1)
  int address = 0;                       ///< 0-based protocol address
  bool active_low = false;
};

/// A PLC output coil cellbench writes.
struct PlcOutputConfig {
  bool enabled = true;
  int address = 0;
};

/// The cell PLC over Modbus TCP or RTU: interlock inputs polled every poll_ms, outputs written on
/// change (docs/config.md, `plc`).
struct PlcConfig {
  std::string transport = "tcp";  ///< tcp or rtu
  std::string host;               ///< tcp
  int port = 502;                 ///< tcp; 0 = the simulated PLC's ephemeral port
  std::string device;             ///< rtu, e.g. /dev/ttyUSB1
  int baud = 19200;               ///< rtu
  std::string parity = "E";       ///< rtu: N, E or O
  int data_bits = 8;              ///< rtu
  int stop_bits = 1;              ///< rtu
  int unit_id = 1;
  int timeout_ms = 200;  ///< response timeout; a PLC silent this long counts as down (open)
  int poll_ms = 50;
  int reconnect_min_ms = 100;   ///< first retry after a link failure
  int reconnect_max_ms = 5000;  ///< back-off doubles up to this
  PlcInputConfig door_closed{true, "discrete_input", 0, false};
  PlcInputConfig estop_healthy{true, "discrete_input", 1, false};
  PlcInputConfig robot_ready{true, "discrete_input", 2, false};
  PlcOutputConfig test_running{true, 0};
  PlcOutputConfig alarm{true, 1};
};

/// ISO 9283 test cube (axis-parallel in the robot base frame).
struct CubeConfig {
  std::array<double, 3> centre_robot_mm{};
  double side_mm = 0.0;
  std::string plane = "C1-C2-C7-C8";
  double fraction = 0.10;  ///< P2..P5 sit this fraction of the diagonal in from the corners
};

struct ToolConfig {
  std::string name = "tool";
  std::array<double, 3> p_flange_tool_mm{};  ///< nominal TCP in the flange frame
  std::string tracker_tool;                  ///< name of the tracker tool on the end effector
  double mass_kg = 0.0;
};

struct TestPlanEntry {
  std::string test;  ///< pose, multidirectional, distance, stabilisation, path, corner, velocity,
                     ///< posing_time, drift
  int cycles = 30;
  double velocity_percent = 100.0;
  double load_percent = 100.0;
};

struct SimDeviceConfig {
  bool enabled = false;
  unsigned seed = 1;
};

/// The simulated arm's imperfections (sim_krc::ImperfectionConfig; seeded by sim.krc.seed).
struct SimImperfectionsConfig {
  bool enabled = true;
  double joint_offset_sigma_deg = 0.03;
  double link_length_sigma_mm = 0.3;
  double repeatability_sigma_deg = 0.002;
  double backlash_deg = 0.004;
  double servo_natural_hz = 10.0;
  double servo_damping = 0.55;
  double path_lag_s = 0.002;
  double velocity_ripple = 0.01;
  double ripple_hz = 6.0;
};

struct SimKrcDeviceConfig : SimDeviceConfig {
  SimImperfectionsConfig imperfections;
  int rsi_timeout_cycles = 10;  ///< ETHERNET Timeout of the simulated KRC (late cycles)
};

/// The simulated tracker's measurement model and volume (tracker frame, mm).
struct SimTrackerDeviceConfig : SimDeviceConfig {
  double noise_mm = 0.01;   ///< σ of the Gaussian position noise per axis
  double rms_mm = 0.08;     ///< reported RMS fit error
  double latency_ms = 0.0;  ///< reply delay of TX/BX (host ms)
  std::array<double, 3> volume_min_mm{-1000.0, -1000.0, -3000.0};
  std::array<double, 3> volume_max_mm{1000.0, 1000.0, -500.0};
};

/// The simulated cell's hidden geometry (what calibration must recover).
struct SimTruthConfig {
  std::array<double, 4> q_tracker_robot{1.0, 0.0, 0.0, 0.0};  ///< w x y z, unit after loading
  std::array<double, 3> t_tracker_robot_mm{0.0, 0.0, -1800.0};
  /// True marker position in the flange frame = tool.p_flange_tool_mm + this error.
  std::array<double, 3> marker_offset_error_mm{};
};

/// Simulated devices the daemon starts itself (the sim issue provides them).
struct SimConfig {
  SimKrcDeviceConfig krc;
  SimTrackerDeviceConfig tracker;
  SimDeviceConfig plc;
  SimTruthConfig truth;
  double time_scale = 1.0;  ///< > 1 runs the simulated world faster than real time
};

/// Run orchestration (the `run` section). Durations are in program seconds (divided by the
/// simulation time scale on a simulated cell).
struct RunSettlingConfig {
  double tolerance_mm = 0.05;  ///< RMS distance of the marker from its window mean (3D)
  double window_s = 0.5;       ///< sliding window the spread is computed over
  double timeout_s = 20.0;     ///< no stabilisation within this time after arrival fails the run
};

struct RunCalibrationConfig {
  int poses = 24;           ///< poses of a base/tool/joint calibration run
  double tilt_deg = 20.0;   ///< max flange tilt about x/y
  double twist_deg = 45.0;  ///< max rotation about the flange z axis
  unsigned seed = 1;        ///< pose set seed (overridable per request)
};

struct RunValidationConfig {
  int poses = 8;               ///< held-out stationary poses
  double tolerance_mm = 0.03;  ///< pass if every per-axis error is within +- this
};

struct RunConfig {
  RunSettlingConfig settling;
  double measure_window_s = 1.0;    ///< both streams averaged over this window after settling
  double dwell_s = 1.0;             ///< least time at a measured ISO pose, from arrival (ISO dwell)
  double settle_dwell_s = 3.0;      ///< dwell of the stabilisation / posing-time recordings
  double connect_timeout_s = 30.0;  ///< waiting for the links in `connecting`
  double move_timeout_s = 120.0;    ///< a move not reported within this time fails the run
  bool auto_resume = true;          ///< resume a run paused by a lost link when it is back
  double path_velocity_mm_s = 250.0;  ///< LIN path velocity at velocity_percent 100
  /// Flange orientation (KUKA A, B, C deg) held during the ISO 9283 programs; calibration poses
  /// vary about it. Default: tool 45 deg forward-down (reaches the sim config's cube).
  std::array<double, 3> orientation_abc_deg{180.0, 45.0, 180.0};
  RunCalibrationConfig calibration;
  RunValidationConfig validation;
};

struct Config {
  DaemonConfig daemon;
  RobotConfig robot;
  TrackerConfig tracker;
  std::optional<PlcConfig> plc;
  CubeConfig cube;
  ToolConfig tool;
  std::vector<TestPlanEntry> test_plan;
  SimConfig sim;
  RunConfig run;
  std::string source;          ///< file name or "<embedded sim.json>"
  std::string effective_json;  ///< the validated document with overrides applied (for snapshots)
};

}  // namespace cellbench::daemon
