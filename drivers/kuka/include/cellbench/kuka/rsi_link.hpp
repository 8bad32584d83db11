#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <string>

#include "cellbench/kuka/correction_limiter.hpp"
#include "cellbench/kuka/rsi_link_stats.hpp"
#include "cellbench/kuka/rsi_state.hpp"
#include "cellbench/kuka/rsi_writer.hpp"

namespace cellbench::kuka {

struct RsiLinkConfig {
  std::string bind_host = "0.0.0.0";  ///< the PC address the KRC's IP_NUMBER points at
  std::uint16_t bind_port = 49152;    ///< the KRC's PORT; 0 picks an ephemeral port (tests)
  RsiWriterConfig writer;
  CorrectionLimits limits;
  bool realtime = false;  ///< try SCHED_FIFO for the reply thread
  int realtime_priority = 70;
  bool lock_memory = false;  ///< try mlockall(MCL_CURRENT | MCL_FUTURE)
};

/// The PC side of RSI: binds a UDP socket and, on its own thread, answers every `<Rob>` datagram
/// at once to its source address with a `<Sen>` echoing the IPOC and the (clamped) correction.
///
/// The cycle (receive, parse, clamp, write, send, publish) never allocates, locks, logs or
/// throws; states go to the consumer through a lock-free SPSC ring, corrections come back through
/// a seqlock. Malformed datagrams are counted and not answered (a reply must never carry a wrong
/// IPOC). stop() or the destructor joins the thread within ~50 ms.
class RsiLink {
 public:
  static constexpr std::size_t kRingCapacity = 256;  // ~1 s at 4 ms

  explicit RsiLink(RsiLinkConfig config);
  ~RsiLink();
  RsiLink(const RsiLink&) = delete;
  RsiLink& operator=(const RsiLink&) = delete;

  /// Binds and starts the reply thread. Throws std::runtime_error if the address cannot be bound.
  void start();
  void stop();
  bool running() const;
  std::uint16_t local_port() const;

  /// Consumer side: the oldest unread state, if any.
  bool try_pop(RsiState& out);

  /// Requests an absolute correction (A1..A6 or X..C, per the writer config). The reply thread
  /// moves toward it within the configured limits.
  void set_correction(const std::array<double, 6>& requested);
  /// Sets the optional Stop element (ends RSI_MOVECORR on the controller on a rising edge).
  void set_stop(bool stop);

  RsiLinkStats stats() const;

  /// Iterations of the reply loop so far: it advances at least every 50 ms while the thread runs
  /// (each datagram, each empty poll), so a liveness check (the systemd watchdog) sees a stuck
  /// thread as a value that stops changing.
  std::uint64_t heartbeat() const;
  /// Diagnostics only (daemon.debug.allow_stall): the reply thread sleeps `seconds` at its next
  /// iteration, as a stuck thread would. Costs the cycle one relaxed atomic load.
  void debug_stall(double seconds);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace cellbench::kuka
