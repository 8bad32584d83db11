#pragma once

// Shared by the integration tests: cellbenchd (the built binary) on a config made from
// config/sim.json, in a temporary directory, driven only through its control socket.

#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cstdint>
#include <functional>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <thread>

#include "cellbench/test/daemon_process.hpp"
#include "cellbench/test/rpc_connection.hpp"
#include "cellbench/test/run_waits.hpp"
#include "cellbench/test/temp_dir.hpp"

namespace cellbench::integration {

using nlohmann::json;
using namespace std::chrono_literals;

/// `s` in lower case (ASCII), for case-insensitive checks of reasons and messages.
inline std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

/// Host steady_clock in microseconds: the clock cellbenchd stamps samples with (t_host_us).
inline std::int64_t now_us() {
  return std::chrono::duration_cast<std::chrono::microseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

/// Polls `f` every 50 ms until it is true or `timeout` passes (a condition, not a sleep).
inline bool eventually(const std::function<bool()>& f, std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < deadline) {
    if (f()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return f();
}

inline const std::string kDaemonBinary = CELLBENCHD;
inline const std::string kSimJson = std::string(CELLBENCH_CONFIG_DIR) + "/sim.json";

/// JSON-RPC "method not found": the method belongs to a piece that has not been merged yet.
inline constexpr int kMethodNotFound = -32601;

inline bool method_missing(const json& response) {
  return response.contains("error") && response["error"].value("code", 0) == kMethodNotFound;
}

/// config/sim.json with `patch` merged (RFC 7386), the state dir set to something valid (the
/// harness overrides it on the command line anyway).
inline json sim_config(const json& patch = json::object()) {
  json doc = test::DaemonProcess::sim_config(kSimJson, patch);
  doc["daemon"]["state_dir"] = "state";
  return doc;
}

/// The simulated cell of config/sim.json, `time_scale` times faster than real time, with the
/// simulated arm's kinematic imperfections on or off (sim.krc.imperfections.enabled); the tracker
/// noise stays as sim.json has it (sim.tracker.noise_mm, reported by sim.truth as
/// "tracker_noise_mm").
inline json cell_patch(double time_scale, bool imperfections) {
  return json{
      {"sim",
       {{"time_scale", time_scale}, {"krc", {{"imperfections", {{"enabled", imperfections}}}}}}}};
}

inline bool is_terminal(const std::string& state) { return test::is_terminal_run_state(state); }

/// Waits for the `state` notification that ends run `run_id` (the connection must be subscribed
/// to "state" before the run was started) and returns its params; null on timeout.
inline json wait_run_end(test::RpcConnection& rpc, std::int64_t run_id,
                         std::chrono::milliseconds timeout) {
  const auto n = rpc.wait_notification(
      [&](const json& m) {
        const json p = m.value("params", json::object());
        return m.value("method", "") == "state" && p.value("run_id", std::int64_t{-1}) == run_id &&
               is_terminal(p.value("to", ""));
      },
      timeout);
  return n ? n->message["params"] : json();
}

using test::wait_run_end_unpaused;  // a paused run nothing resumes ends the wait at once

/// Waits for a `state` notification of run `run_id` that satisfies `pred(params)`.
inline std::optional<test::ReceivedNotification> wait_state(
    test::RpcConnection& rpc, std::int64_t run_id, const std::function<bool(const json&)>& pred,
    std::chrono::milliseconds timeout) {
  return rpc.wait_notification(
      [&](const json& m) {
        const json p = m.value("params", json::object());
        return m.value("method", "") == "state" && p.value("run_id", std::int64_t{-1}) == run_id &&
               pred(p);
      },
      timeout);
}

/// calibration.set with the simulator's true base transform and marker offset (from sim.truth).
inline json set_true_calibration(test::RpcConnection& rpc, const json& truth) {
  return rpc.call("calibration.set", {{"q_tracker_robot", truth["T_tracker_robot"]["q"]},
                                      {"t_tracker_robot_mm", truth["T_tracker_robot"]["t_mm"]},
                                      {"p_flange_tool_mm", truth["p_flange_marker_mm"]}});
}

/// A daemon in a fresh temporary directory.
struct Harness {
  explicit Harness(const json& config, const std::string& prefix = "it")
      : tmp(prefix), daemon(kDaemonBinary, tmp.path(), config) {}
  test::TempDir tmp;
  test::DaemonProcess daemon;
};

/// Prints the daemon's log when the test has failed (use in TearDown()).
inline void print_log_on_failure(const test::DaemonProcess& d) {
  if (::testing::Test::HasFailure()) {
    std::cerr << "---- cellbenchd log (" << d.log_path() << ", end) ----\n"
              << d.log(12000) << "\n---- end of log ----\n";
  }
}

}  // namespace cellbench::integration

/// Skips the test when `response` (of `method`) says the method does not exist yet (-32601): the
/// piece that provides it has not landed on this branch. Any other answer lets the test run.
#define CB_SKIP_IF_MISSING(response, method, piece)                                        \
  do {                                                                                     \
    if (::cellbench::integration::method_missing(response)) {                              \
      GTEST_SKIP() << "method '" << (method) << "' is not provided by this build (-32601 " \
                   << "method not found); it comes with " << (piece);                      \
    }                                                                                      \
  } while (false)
