#pragma once

// Waiting for a daemon run to end, over a control connection subscribed to "state" (shared by the
// integration tests and the bench/daemon harnesses).

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>

#include "cellbench/test/rpc_connection.hpp"

namespace cellbench::test {

inline bool is_terminal_run_state(const std::string& state) {
  return state == "done" || state == "aborted" || state == "failed";
}

/// Waits for the `state` notification that ends run `run_id` (the connection must be subscribed
/// to "state" before the run started) and returns its params; null on timeout. A run that stays
/// paused for longer than `max_pause` (nothing will resume it) ends the wait at once with the
/// `paused` transition's params, so the caller fails with its reason instead of timing out.
inline nlohmann::json wait_run_end_unpaused(
    RpcConnection& rpc, std::int64_t run_id, std::chrono::milliseconds timeout,
    std::chrono::milliseconds max_pause = std::chrono::seconds(60)) {
  using nlohmann::json;
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  json paused;
  for (;;) {
    const auto now = std::chrono::steady_clock::now();
    if (now >= deadline) return paused;
    const auto wait =
        paused.is_null() ? deadline - now
                         : std::min<std::chrono::steady_clock::duration>(deadline - now, max_pause);
    const auto n = rpc.wait_notification(
        [&](const json& m) {
          const json p = m.value("params", json::object());
          return m.value("method", "") == "state" && p.value("run_id", std::int64_t{-1}) == run_id;
        },
        std::chrono::duration_cast<std::chrono::milliseconds>(wait));
    if (!n) return paused;  // timeout, or paused for longer than max_pause
    const json p = n->message["params"];
    if (is_terminal_run_state(p.value("to", ""))) return p;
    paused = p.value("to", "") == "paused" ? p : json();
  }
}

}  // namespace cellbench::test
