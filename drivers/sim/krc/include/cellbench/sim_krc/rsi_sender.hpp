#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>

#include "cellbench/kuka/kuka_pose.hpp"
#include "cellbench/kuka/latency_histogram.hpp"
#include "cellbench/sim_krc/rsi_ethernet_config.hpp"
#include "cellbench/sim_krc/sim_clock.hpp"

namespace cellbench::sim_krc {

/// What the interpolator reports to RSI in one cycle.
struct RsiRobotSample {
  kuka::JointsDeg ai_pos_deg{};  ///< axis actual (before RSI correction)
  kuka::JointsDeg as_pos_deg{};  ///< axis setpoint (programmed; never shows the correction)
  kuka::KukaPose r_ist;          ///< Cartesian actual (before RSI correction)
  kuka::KukaPose r_sol;          ///< Cartesian setpoint
};

struct RsiSenderConfig {
  RsiEthernetConfig ethernet;          ///< SEND/RECEIVE lists, SENTYPE, target IP/PORT, ONLYSEND
  int cycle_ms = 4;                    ///< 4 (#IPO_FAST) or 12 (#IPO)
  int timeout_cycles = 10;             ///< ETHERNET object Timeout (KUKA default 10)
  bool timeout_counts_total = false;   ///< false: consecutive late cycles (Delay); true: total
  int precision = 4;                   ///< ETHERNET object Precision: decimals of sent DOUBLEs
  double correction_limit = 5.0;       ///< AXISCORR/POSCORR Lower/UpperLim, +- (mm or deg)
  std::uint64_t first_ipoc = 3393226;  ///< any controller-owned start value
  bool empty_first_frame = false;      ///< RSI <= 2.3 sends one empty <Rob> first
  bool tech_double_space = true;       ///< reproduce the capture's double space in <Tech>
  bool realtime = false;               ///< try SCHED_FIFO 80 for the cycle thread (benchmarks)
};

/// Why the sender ended (or kRunning).
enum class RsiSenderState { kIdle, kRunning, kTimeout, kStoppedByStop, kStopped };

struct RsiSenderCounters {
  std::uint64_t sent = 0;
  std::uint64_t on_time = 0;
  std::uint64_t late = 0;        ///< cycles without a valid, matching reply in time
  std::uint64_t stale = 0;       ///< well-formed replies with an old IPOC
  std::uint64_t malformed = 0;   ///< replies that are not well-formed <Sen>
  std::uint64_t wrong_type = 0;  ///< <Sen Type> != SENTYPE
  std::uint64_t max_delay = 0;   ///< largest Delay value sent
  std::uint64_t clamped = 0;     ///< corrections clipped at correction_limit
  std::uint64_t overruns = 0;    ///< cycles this simulator itself sent > half a cycle late
  /// late cycles whose datagram this simulator had sent within a tenth of a cycle of its tick:
  /// the lateness is the responder's side (or the host's), not a late send
  std::uint64_t late_sent_on_time = 0;
};

/// The RSI side of the simulated KRC: a fixed-rate clock (cycle_ms of simulated time) that sends
/// `<Rob Type="KUKA">` to IP_NUMBER:PORT from an ephemeral port and never waits for replies.
/// IPOC advances by cycle_ms; elements follow the SEND order with IPOC last; Delay counts
/// consecutive late cycles and resets on an on-time reply; RECEIVE channels follow HOLDON when a
/// reply is late; after `timeout_cycles` late cycles it stops with RSITimeout, as KSS29002 does;
/// a rising Stop edge ends it like RSI_MOVECORR. Corrections show only in AIPos/RIst.
class RsiSender {
 public:
  using SampleFn = std::function<RsiRobotSample(double t_sim_s)>;

  RsiSender(RsiSenderConfig config, const SimClock& clock, SampleFn sample);
  ~RsiSender();
  RsiSender(const RsiSender&) = delete;
  RsiSender& operator=(const RsiSender&) = delete;

  /// Opens the socket and starts the cycle thread (like RSI_ON).
  void start();
  /// Stops sending (like RSI_OFF) and joins the thread.
  void stop();

  RsiSenderState state() const;
  /// Human-readable end reason, e.g. the KSS29002 RSITimeout message.
  std::string message() const;
  RsiSenderCounters counters() const;
  /// Reply latency seen by the controller: datagram sent -> kernel arrival time of the matching
  /// reply (SO_TIMESTAMPNS), late replies included.
  kuka::LatencyPercentiles reply_latency() const;
  /// The histogram behind reply_latency() (merge it only after stop()).
  const kuka::LatencyHistogram& reply_histogram() const;
  std::uint64_t last_ipoc() const;
  /// Current axis (A1..A6) and Cartesian (X..C) corrections after clamping and HOLDON.
  std::array<double, 6> axis_correction() const;
  std::array<double, 6> cartesian_correction() const;
  /// Blocks until the sender is no longer running or the real-time deadline passes.
  bool wait_until_finished(double timeout_s) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

std::string_view to_string(RsiSenderState s);

}  // namespace cellbench::sim_krc
