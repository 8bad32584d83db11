#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "cellbench/daemon/config.hpp"
#include "cellbench/daemon/tracker_port.hpp"
#include "cellbench/tracker/link_stats.hpp"
#include "cellbench/tracker/ndi_link.hpp"

namespace cellbench::cell {

struct NdiTrackerTool {
  std::string name;
  std::uint8_t handle = 0;
  std::string srom;  ///< "" = none
};

struct NdiTrackerPortOptions {
  std::string link = "tcp";  ///< tcp or serial
  std::string host = "127.0.0.1";
  std::uint16_t port = 8765;
  std::string device;
  unsigned baud = 115200;
  std::string protocol = "ndi";  ///< ndi (NdiLink) or line (LineStreamLink)
  std::vector<NdiTrackerTool> tools;
  double device_rate_hz = 60.0;  ///< frames per device second
  /// Device seconds per host second (sim.time_scale for the simulated tracker, else 1): the
  /// driver's frame period is 1 / (device_rate_hz * time_scale) host seconds.
  double time_scale = 1.0;
  /// No frame for max(stale, stale_frames host frame periods) = "no tracker frame".
  std::chrono::milliseconds stale{250};
  int stale_frames = 10;
  std::chrono::milliseconds min_down{500};  ///< a loss is reported at least this long
  std::chrono::milliseconds reply_timeout{500};
  double history_s = 60.0;  ///< host seconds kept per tool

  /// The `tracker` section; time_scale = sim.time_scale when sim.tracker.enabled.
  static NdiTrackerPortOptions from_config(const daemon::Config& config);
};

/// One tool record of one frame, as recorded to storage.
struct TrackerFrameRecord {
  std::string tool;
  int port_handle = 0;
  daemon::TrackerObservation observation;
  std::uint32_t frame_raw = 0;
  std::int64_t t_device_us = 0;  ///< frame_raw / device_rate_hz (device time base)
  std::uint32_t port_status = 0;
};

struct NdiTrackerPortStats {
  std::uint64_t frames = 0;   ///< samples consumed
  std::uint64_t records = 0;  ///< tool records of configured tools
  std::uint64_t visible = 0;
  std::uint64_t not_visible = 0;      ///< MISSING / disabled / out of volume
  std::uint64_t unknown_handles = 0;  ///< records of handles not in the config (ignored)
  std::uint64_t link_losses = 0;      ///< connected() went from true to false
  std::uint32_t sessions = 0;
  std::string state;       ///< stopped, connecting, tracking, backoff (ndi); streaming (line)
  std::string last_error;  ///< the driver's last session failure
  tracker::LinkStats link;
};

/// daemon::TrackerPort over tracker::NdiLink (or tracker::LineStreamLink for protocol "line").
/// A consumer thread pops the driver's samples, keeps the latest frame and a history of
/// `history_s` host seconds per configured tool, and passes every record to the sink.
///
/// Host times: TrackerObservation::t_host_us = the sample's t_host_estimate_s() (device frame
/// time + the driver's minimum-filtered host/device offset). The driver's frame period is set in
/// host seconds (1 / (rate * time_scale)), so a time-scaled simulated tracker maps to host time
/// as well as a real one.
class NdiTrackerPort final : public daemon::TrackerPort {
 public:
  using Sink = std::function<void(const TrackerFrameRecord&)>;

  explicit NdiTrackerPort(NdiTrackerPortOptions options);
  ~NdiTrackerPort() override;
  NdiTrackerPort(const NdiTrackerPort&) = delete;
  NdiTrackerPort& operator=(const NdiTrackerPort&) = delete;

  /// Called on the consumer thread for every record of a configured tool; before start().
  void set_sink(Sink sink);
  /// Starts the driver and the consumer thread; `tcp_port` (non-zero) replaces options.port.
  void start(std::uint16_t tcp_port = 0);
  /// Stops the driver and joins the thread. Idempotent.
  void shutdown();

  [[nodiscard]] NdiTrackerPortStats stats() const;
  [[nodiscard]] const NdiTrackerPortOptions& options() const { return options_; }

  // daemon::TrackerPort
  [[nodiscard]] bool connected() const override;
  [[nodiscard]] std::string problem() const override;
  [[nodiscard]] std::optional<daemon::TrackerObservation> latest(
      const std::string& tool) const override;
  [[nodiscard]] std::vector<daemon::TrackerObservation> history(const std::string& tool,
                                                                std::int64_t from_us,
                                                                std::int64_t to_us) const override;
  [[nodiscard]] double frame_rate_hz() const override;

 private:
  struct Impl;
  NdiTrackerPortOptions options_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace cellbench::cell
