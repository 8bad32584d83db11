#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include "cellbench/kuka/kuka_pose.hpp"
#include "cellbench/sim_krc/ground_truth.hpp"
#include "cellbench/sim_krc/motion_executor.hpp"
#include "cellbench/sim_krc/rsi_sender.hpp"
#include "cellbench/sim_krc/sim_clock.hpp"
#include "cellbench/sim_krc/truth_source.hpp"

namespace cellbench::sim_krc {

struct SimKrcConfig {
  double time_scale = 1.0;  ///< simulated seconds per real second
  double step_s = 0.001;    ///< motion simulation step (simulated time)
  bool rsi_enabled = true;  ///< start RSI with start() (like RSI_ON in the KRL program)
  RsiSenderConfig rsi;      ///< target IP/PORT, SEND/RECEIVE lists, Timeout, ...
  bool eki_enabled = true;
  std::string eki_bind = "127.0.0.1";
  std::uint16_t eki_port = 54600;  ///< 0: ephemeral (tests)
  ImperfectionConfig imperfections;
  kuka::JointsDeg start_deg = {0.0, -80.0, 100.0, 0.0, 60.0, 0.0};
  kuka::KukaPose tool1;  ///< TOOL_DATA[1]
};

/// The simulated KRC: one SimClock, a motion thread stepping the MotionExecutor in simulated time,
/// the RSI sender fed from it, the EKI server feeding it, and a truth history for trackers.
class SimKrc : public TruthSource {
 public:
  explicit SimKrc(SimKrcConfig config);
  ~SimKrc() override;
  SimKrc(const SimKrc&) = delete;
  SimKrc& operator=(const SimKrc&) = delete;

  void start();
  void stop();

  const SimClock& clock() const { return clock_; }
  const GroundTruth& ground_truth() const { return truth_; }
  std::uint16_t eki_port() const;
  /// The RSI sender (nullptr if RSI is disabled).
  RsiSender* rsi();
  /// Restarts RSI after an RSITimeout (like re-running RSI_ON after acknowledging KSS29002).
  void restart_rsi();
  MotionSnapshot snapshot() const;
  /// Closes the EKI client connection (as a KRC does when its buffer overflows); tests use it.
  void drop_eki_client();

  double now_s() const override { return clock_.now_s(); }
  std::optional<TruthSample> truth_at(double t_sim_s) const override;

 private:
  struct Impl;
  SimKrcConfig config_;
  SimClock clock_;
  GroundTruth truth_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace cellbench::sim_krc
