#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "cellbench/daemon/config.hpp"
#include "cellbench/daemon/robot_port.hpp"
#include "cellbench/kuka/eki_client.hpp"
#include "cellbench/kuka/rsi_link.hpp"

namespace cellbench::cell {

struct RsiRobotPortOptions {
  kuka::RsiLinkConfig rsi;
  kuka::EkiClientConfig eki;
  int tool = 1;  ///< every move is sent with TOOL_DATA[tool] / BASE_DATA[base]
  int base = 0;
  /// No RSI state for this long (host time) = "no RSI state".
  std::chrono::milliseconds rsi_stale{250};
  /// After a loss, connected() stays false at least this long, so that a poller sees even a
  /// short drop (an EKI reconnect takes ~0.1 s).
  std::chrono::milliseconds min_down{500};
  double history_s = 60.0;  ///< host seconds of states kept for history()

  /// robot.rsi / robot.eki / robot.limits of the config. A simulated KRC (sim.krc.enabled) binds
  /// RSI on loopback; eki.port is then set by the device layer once the KRC listens.
  static RsiRobotPortOptions from_config(const daemon::Config& config);
};

/// Counters of the robot port since it was created.
struct RsiRobotPortStats {
  std::uint64_t states = 0;      ///< RSI states consumed
  std::uint64_t moves_sent = 0;  ///< commands handed to EKI
  std::uint64_t moves_reached = 0;
  std::uint64_t moves_failed = 0;  ///< controller errors
  std::uint64_t moves_stopped = 0;
  std::uint64_t moves_link_lost = 0;  ///< ended by an EKI drop or shutdown (or sent while down)
  std::uint64_t stops = 0;            ///< stop() calls
  std::uint64_t link_losses = 0;      ///< connected() went from true to false
  std::uint64_t eki_connects = 0;     ///< successful EKI connections
  std::uint64_t rsi_restarts = 0;     ///< RSI links re-opened after pause_rsi()
  kuka::RsiLinkStats rsi;             ///< the current RSI link's counters
};

/// daemon::RobotPort over kuka::RsiLink (state stream) and kuka::EkiClient (motion).
///
/// A consumer thread pops every RSI state into the latest state and a history of the last
/// `history_s` host seconds, passes it to the sink (CellDevices records it), and resolves the
/// EKI futures of running moves into the `done` callbacks (on that thread). Moves are sent with
/// the configured tool and base numbers (the command's own tool/base are replaced), after the
/// configured limits were checked.
class RsiRobotPort final : public daemon::RobotPort {
 public:
  using Sink = std::function<void(const daemon::RobotObservation&)>;

  explicit RsiRobotPort(RsiRobotPortOptions options);
  ~RsiRobotPort() override;
  RsiRobotPort(const RsiRobotPort&) = delete;
  RsiRobotPort& operator=(const RsiRobotPort&) = delete;

  /// Called on the consumer thread for every state; set before start_rsi().
  void set_sink(Sink sink);
  /// Binds the RSI socket (throws std::runtime_error) and starts the consumer thread.
  void start_rsi();
  /// The bound RSI port (after start_rsi()).
  [[nodiscard]] std::uint16_t rsi_port() const;
  /// Starts the EKI client; `port` (non-zero) replaces options.eki.port (simulated KRC).
  void start_eki(std::uint16_t port = 0);
  /// Shuts EKI down (running moves end kLinkLost), stops RSI and joins the thread. Idempotent.
  void shutdown();

  /// Fault injection (sim.fault rsi stop): the daemon stops answering RSI for `duration_s`
  /// host seconds (the link is closed, so the KRC times out), then re-opens it on the same port.
  void pause_rsi(double duration_s);

  [[nodiscard]] RsiRobotPortStats stats() const;
  /// The RSI reply thread's heartbeat (kuka::RsiLink::heartbeat()), nullopt while RSI is not
  /// running (before start_rsi(), during pause_rsi()). For the systemd watchdog's RSI check.
  [[nodiscard]] std::optional<std::uint64_t> rsi_heartbeat() const;
  /// Diagnostics (debug.stall loop "rsi"): the reply thread sleeps `seconds`; false without RSI.
  bool debug_stall_rsi(double seconds);
  [[nodiscard]] bool eki_connected() const;
  [[nodiscard]] const RsiRobotPortOptions& options() const { return options_; }

  // daemon::RobotPort
  [[nodiscard]] bool connected() const override;
  [[nodiscard]] std::string problem() const override;
  [[nodiscard]] std::optional<daemon::RobotObservation> latest() const override;
  [[nodiscard]] std::vector<daemon::RobotObservation> history(std::int64_t from_us,
                                                              std::int64_t to_us) const override;
  void move(const kuka::MoveCommand& command, MoveDone done) override;
  void stop() override;

 private:
  struct Impl;
  RsiRobotPortOptions options_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace cellbench::cell
