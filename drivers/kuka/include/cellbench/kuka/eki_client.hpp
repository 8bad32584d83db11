#pragma once

#include <cstdint>
#include <functional>
#include <future>
#include <memory>
#include <stdexcept>
#include <string>

#include "cellbench/kuka/eki_messages.hpp"

namespace cellbench::kuka {

/// Where the robot may go and how fast: checked before anything is sent.
struct MotionLimits {
  double x_min_mm = -1700, x_max_mm = 1700;
  double y_min_mm = -1700, y_max_mm = 1700;
  double z_min_mm = 0, z_max_mm = 2000;
  double max_lin_velocity_mm_s = 1000.0;
  double max_lin_acceleration_mm_s2 = 5000.0;
  double max_ptp_velocity_pct = 100.0;
  double max_ptp_acceleration_pct = 100.0;
  double max_blend_mm = 100.0;
};

struct EkiClientConfig {
  std::string host = "127.0.0.1";
  std::uint16_t port = EkiProtocol::kDefaultPort;
  double connect_timeout_s = 2.0;
  double reconnect_initial_s = 0.1;  ///< first back-off, doubled per failure
  double reconnect_max_s = 5.0;      ///< back-off cap
  MotionLimits limits;
};

/// A refused command: it never reached the controller.
class EkiCommandRejected : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

/// How a command ended.
struct MotionResult {
  enum Outcome { kReached, kError, kDisconnected, kShutdown };
  std::uint32_t id = 0;
  Outcome outcome = kError;
  std::string text;  ///< the controller's error text, or why the link failed
  EkiStateMessage last_state;
};

/// EKI client for the cellbench KRL program (robot = TCP server, PC = client). Runs its own I/O
/// thread: connects with a timeout, reconnects with capped exponential back-off, tags every
/// command with an id and resolves a future (and calls an optional callback per state) for it.
/// stop() is sent ahead of anything queued and takes effect on the controller at once (interrupt).
class EkiClient {
 public:
  using EventCallback = std::function<void(const EkiStateMessage&)>;

  explicit EkiClient(EkiClientConfig config);
  ~EkiClient();
  EkiClient(const EkiClient&) = delete;
  EkiClient& operator=(const EkiClient&) = delete;

  void start();
  void shutdown();
  bool connected() const;
  bool wait_connected(double timeout_s) const;
  std::uint64_t connects() const;  ///< successful connections so far

  /// Validates `cmd` against the limits (throws EkiCommandRejected naming the violated limit),
  /// then sends it. The future resolves when the controller reports reached or error, or the
  /// connection drops. Throws EkiCommandRejected if not connected.
  std::future<MotionResult> move(const MoveCommand& cmd, EventCallback on_event = {});
  /// Stops the robot at once; running and queued moves end with kError ("stopped ...").
  std::future<MotionResult> stop_motion();

  /// The limit check alone (throws EkiCommandRejected).
  static void validate(const MoveCommand& cmd, const MotionLimits& limits);

 private:
  struct Impl;
  std::shared_ptr<Impl> impl_;
};

}  // namespace cellbench::kuka
