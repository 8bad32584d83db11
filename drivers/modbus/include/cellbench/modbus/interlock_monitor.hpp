#pragma once

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "cellbench/modbus/interlock_event.hpp"
#include "cellbench/modbus/interlock_monitor_config.hpp"
#include "cellbench/modbus/interlock_state.hpp"
#include "cellbench/modbus/modbus_transport.hpp"

namespace cellbench::modbus {

/// A snapshot of the monitor for status reports.
struct InterlockStatus {
  std::string link;  ///< ModbusTransport::describe()
  bool connected = false;
  bool all_closed = false;
  std::string open_reason;
  std::vector<std::pair<std::string, std::optional<bool>>> inputs;  ///< name, closed/unknown
  bool test_running = false;                                        ///< requested outputs
  bool alarm = false;
  bool outputs_written = false;  ///< the requested outputs are on the PLC
  std::uint64_t polls = 0;
  std::uint64_t poll_errors = 0;
  std::uint64_t connects = 0;  ///< successful connects (the first and every reconnect)
  std::uint64_t connect_failures = 0;
  std::string last_error;
};

/// Polls the interlock inputs over a ModbusTransport on its own thread, every poll_period, and
/// writes the outputs when they change (and after every reconnect). Fail safe: the chain counts
/// as open until the first good poll and whenever a request fails; the link is then closed and
/// reconnected with back-off (reconnect_min doubling to reconnect_max).
///
/// Callbacks run on the poller thread, in order, never concurrently; they must be quick (post
/// anything slow to another thread) and may call all_closed()/set_outputs()/status().
class InterlockMonitor {
 public:
  using Callback = std::function<void(const InterlockEvent&)>;

  InterlockMonitor(std::unique_ptr<ModbusTransport> transport, InterlockMonitorConfig config);
  ~InterlockMonitor();
  InterlockMonitor(const InterlockMonitor&) = delete;
  InterlockMonitor& operator=(const InterlockMonitor&) = delete;

  /// Before start(): called when the chain opens (including a dead link) / closes.
  void on_open(Callback cb);
  void on_close(Callback cb);

  void start();
  /// Stops and joins the poller (idempotent; the destructor calls it). Outputs are left as they
  /// are on the PLC (its own logic owns their safe state when the master goes away).
  void stop();

  [[nodiscard]] bool all_closed() const;
  /// Requests the output states; written at the next poll.
  void set_outputs(bool test_running, bool alarm);
  [[nodiscard]] InterlockStatus status() const;
  /// Polls (good and failed) so far; an input change made after polls() returned n is reported
  /// by a poll numbered at most n + 2 (the poll in flight may have read before the change).
  [[nodiscard]] std::uint64_t polls() const;

 private:
  void run();
  void poll_once(std::optional<InterlockEvent>& event);
  void fail(const std::string& why, std::optional<InterlockEvent>& event);

  std::unique_ptr<ModbusTransport> transport_;
  InterlockMonitorConfig config_;
  std::vector<Callback> open_callbacks_;
  std::vector<Callback> close_callbacks_;

  mutable std::mutex mutex_;
  std::condition_variable cv_;
  bool stop_ = false;
  InterlockState state_;
  bool want_running_ = false;
  bool want_alarm_ = false;
  bool outputs_dirty_ = true;
  InterlockStatus counters_;  ///< counters and last_error (the rest is filled by status())
  std::chrono::milliseconds backoff_{0};
  std::chrono::steady_clock::time_point next_connect_{};
  std::thread thread_;
};

}  // namespace cellbench::modbus
