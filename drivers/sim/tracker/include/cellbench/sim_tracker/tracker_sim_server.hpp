#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>

#include "cellbench/sim_tracker/ndi_device.hpp"
#include "cellbench/sim_tracker/sim_fault.hpp"
#include "cellbench/sim_tracker/sim_tracker_config.hpp"
#include "cellbench/sim_tracker/truth_source.hpp"

namespace cellbench::sim_tracker {

/// Serves a simulated NDI tracker over a real link, on its own thread:
/// - TCP: listens on 127.0.0.1:`tcp_port` (0 = ephemeral, see tcp_port()); one client at a
///   time, a new connection replaces the old one (as after a host reconnect).
/// - PTY: opens a pseudo-terminal; the host opens pty_path() as its serial port. The master runs
///   in packet mode (TIOCPKT) so the simulator can see the host's tcflush(): a pty has no
///   break_ctl, so tcsendbreak()/TIOCSBRK on it do nothing observable. The TCOFLUSH half of the
///   tcflush(TCIOFLUSH) that precedes every break (ndicapi ndiSerialBreak, SerialTransport)
///   arrives as TIOCPKT_FLUSHWRITE, which the simulator treats as the break.
class TrackerSimServer {
 public:
  enum class Link : std::uint8_t { kTcp, kPty };

  /// Simulation time in seconds; frame numbers, frame times and the truth queries use it.
  using TimeSource = std::function<double()>;

  /// `now_s`: the simulation clock (thread-safe, monotonic). Empty: seconds of the host's steady
  /// clock since construction. cellbench-sim cell passes the simulated KRC's clock so that frames
  /// run in the same (possibly time-scaled) simulated time as the robot. Reply latency and stalls
  /// are always host (real) time.
  TrackerSimServer(SimTrackerConfig config, std::shared_ptr<const TruthSource> truth, Link link,
                   std::uint16_t tcp_port = 0, TimeSource now_s = {});
  TrackerSimServer(const TrackerSimServer&) = delete;
  TrackerSimServer& operator=(const TrackerSimServer&) = delete;
  TrackerSimServer(TrackerSimServer&&) = delete;
  TrackerSimServer& operator=(TrackerSimServer&&) = delete;
  /// Stops and joins.
  ~TrackerSimServer();

  /// Opens the link (throws std::runtime_error) and starts the thread.
  void start();
  void stop();

  [[nodiscard]] std::uint16_t tcp_port() const;
  [[nodiscard]] std::string pty_path() const;
  /// Thread-safe: applies a fault from now on.
  void inject(const SimFault& fault);
  [[nodiscard]] SimTrackerCounters counters() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace cellbench::sim_tracker
