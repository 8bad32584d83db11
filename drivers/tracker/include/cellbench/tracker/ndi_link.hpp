#pragma once

#include <chrono>
#include <functional>
#include <memory>
#include <string>

#include "cellbench/tracker/link_stats.hpp"
#include "cellbench/tracker/ndi_session.hpp"
#include "cellbench/tracker/sample_queue.hpp"
#include "cellbench/tracker/transport.hpp"

namespace cellbench::tracker {

struct NdiLinkConfig {
  NdiSessionConfig session;
  double frame_period_s = 1.0 / 60.0;  ///< device frame period (60 Hz on Spectra/Vicra class)
  std::size_t offset_window = 256;     ///< samples in the host/device offset minimum filter
  std::chrono::milliseconds open_timeout{2000};
  std::chrono::milliseconds backoff_initial{100};  ///< first wait before a reconnect
  std::chrono::milliseconds backoff_max{5000};     ///< cap of the doubling back-off
  int max_consecutive_failures = 5;            ///< failed polls in a row that count as a dead link
  std::chrono::microseconds poll_interval{0};  ///< pause between polls (0: back to back)
  std::size_t queue_capacity = 4096;
};

/// The tracker driver: one thread that owns a transport and an NdiSession, polls TX/BX, turns
/// replies into TrackerSamples (unwrapped frame numbers, host times, offset estimate) and pushes
/// them into a bounded queue. A dead link (transport error or `max_consecutive_failures` failed
/// polls) is closed, and after a capped exponential back-off re-opened and re-initialised.
/// Never pushes a sample from a reply that failed any check, nor a duplicate or older frame.
class NdiLink {
 public:
  using TransportFactory = std::function<std::unique_ptr<Transport>()>;
  enum class State : std::uint8_t { kStopped, kConnecting, kTracking, kBackoff };

  NdiLink(TransportFactory factory, NdiLinkConfig config);
  NdiLink(const NdiLink&) = delete;
  NdiLink& operator=(const NdiLink&) = delete;
  NdiLink(NdiLink&&) = delete;
  NdiLink& operator=(NdiLink&&) = delete;
  /// Stops and joins the thread.
  ~NdiLink();

  void start();
  /// Asks the thread to finish (TSTOP if tracking) and joins it. Returns within about one reply
  /// or command timeout.
  void stop();

  [[nodiscard]] SampleQueue& samples();
  [[nodiscard]] LinkStats stats() const;
  [[nodiscard]] State state() const;
  /// The last failure that ended a session ("" if none).
  [[nodiscard]] std::string last_error() const;
  /// Number of sessions started successfully (1 after the first INIT .. TSTART).
  [[nodiscard]] std::uint32_t sessions() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace cellbench::tracker
