#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace cellbench::daemon {

/// One tracker frame for one tool, in the tracker frame. Host CLOCK_MONOTONIC µs.
struct TrackerObservation {
  /// When the frame was measured, on the host clock: device frame time + the driver's online
  /// host/device offset estimate (tracker::TrackerSample::t_host_estimate_s()).
  std::int64_t t_host_us = 0;
  std::int64_t t_recv_us = 0;  ///< when the reply was complete
  std::uint64_t frame = 0;     ///< unwrapped device frame number
  bool visible = false;        ///< false: MISSING/out of volume; the pose fields are not valid
  std::array<double, 3> p_tracker_mm{};
  std::array<double, 4> q_tracker_tool{1.0, 0.0, 0.0, 0.0};  ///< w x y z
  double rms_mm = 0.0;
};

/// The tracker as the run orchestrator uses it. Implemented by the daemon's device layer over
/// tracker::NdiLink, and by fakes in tests. Tools are named as in the config (`tracker.tools`).
/// All methods are thread-safe.
class TrackerPort {
 public:
  virtual ~TrackerPort() = default;

  /// Tracking, and a frame received within the last few frame periods.
  [[nodiscard]] virtual bool connected() const = 0;
  /// Why the tracker is not usable ("" when connected()).
  [[nodiscard]] virtual std::string problem() const = 0;
  [[nodiscard]] virtual std::optional<TrackerObservation> latest(const std::string& tool) const = 0;
  /// Frames of `tool` with from_us <= t_host_us <= to_us, oldest first (the last 60 s at least).
  [[nodiscard]] virtual std::vector<TrackerObservation> history(const std::string& tool,
                                                                std::int64_t from_us,
                                                                std::int64_t to_us) const = 0;
  /// Frames per host second (the device rate times the simulation time scale).
  [[nodiscard]] virtual double frame_rate_hz() const = 0;
};

}  // namespace cellbench::daemon
