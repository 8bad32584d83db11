#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "cellbench/kuka/eki_messages.hpp"

namespace cellbench::daemon {

/// One RSI state as the orchestrator sees it. Times are host CLOCK_MONOTONIC (steady_clock) in µs.
struct RobotObservation {
  std::int64_t t_host_us = 0;  ///< receive time of the datagram
  std::uint64_t ipoc = 0;
  /// RIst: X Y Z mm, A B C deg (R = Rz(A) Ry(B) Rx(C)) in the robot base frame, for the tool the
  /// moves are commanded with (robot.eki tool number; cellbench commands flange poses, so
  /// TOOL_DATA[n] on the controller is the identity).
  std::array<double, 6> pose_robot{};
  std::array<double, 6> pose_cmd_robot{};  ///< RSol
  std::array<double, 6> joints_deg{};      ///< AIPos A1..A6
};

/// How one move ended.
struct MoveOutcome {
  enum class Kind { kReached, kError, kLinkLost, kStopped };
  Kind kind = Kind::kError;
  std::string text;  ///< the controller's error text, or why the link failed
};

/// The robot as the run orchestrator uses it (RSI state stream + EKI motion). Implemented by the
/// daemon's device layer over kuka::RsiLink and kuka::EkiClient, and by fakes in tests. All
/// methods are thread-safe.
class RobotPort {
 public:
  using MoveDone = std::function<void(const MoveOutcome&)>;

  virtual ~RobotPort() = default;

  /// EKI connected and an RSI state received within the last few cycles.
  [[nodiscard]] virtual bool connected() const = 0;
  /// Why the robot is not usable ("" when connected()), e.g. "EKI disconnected", "no RSI state".
  [[nodiscard]] virtual std::string problem() const = 0;
  [[nodiscard]] virtual std::optional<RobotObservation> latest() const = 0;
  /// States with from_us <= t_host_us <= to_us, oldest first (the last 60 s at least are kept).
  [[nodiscard]] virtual std::vector<RobotObservation> history(std::int64_t from_us,
                                                              std::int64_t to_us) const = 0;
  /// Validates `command` (throws kuka::EkiCommandRejected, nothing is sent) and sends it. `done`
  /// is called exactly once, on a driver thread, when the move is reached, fails, is stopped or
  /// the link drops.
  virtual void move(const kuka::MoveCommand& command, MoveDone done) = 0;
  /// Stops the robot at once; running and queued moves end with kStopped.
  virtual void stop() = 0;
};

}  // namespace cellbench::daemon
