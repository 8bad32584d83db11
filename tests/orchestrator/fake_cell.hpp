#pragma once

// A small kinematic fake of the cell for the orchestrator tests: the robot moves its flange
// linearly toward the target, reports RIst = the nominal (commanded) pose, while the true flange
// is offset by an injected position error; the tracker reports
// T_tracker_robot * (true flange) * p_marker + seeded noise. One thread ticks both at 4 ms.

#include <Eigen/Geometry>
#include <array>
#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <mutex>
#include <optional>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "cellbench/daemon/robot_port.hpp"
#include "cellbench/daemon/tracker_port.hpp"

namespace cellbench::test {

struct FakeCellTruth {
  Eigen::Quaterniond q_tracker_robot{Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized())};
  Eigen::Vector3d t_tracker_robot_mm{-2500.0, 400.0, 150.0};
  Eigen::Vector3d p_flange_marker_mm{0.4, -0.3, 150.6};       ///< true marker offset
  Eigen::Vector3d flange_error_mm = Eigen::Vector3d::Zero();  ///< true - reported position
  double tracker_noise_mm = 0.005;                            ///< per axis, 1 sigma
  double move_speed_mm_s = 4000.0;                            ///< host mm/s of the fake motion
  double move_min_s = 0.02;
  unsigned seed = 7;
};

class FakeCell {
 public:
  explicit FakeCell(FakeCellTruth truth);
  ~FakeCell();
  FakeCell(const FakeCell&) = delete;
  FakeCell& operator=(const FakeCell&) = delete;

  daemon::RobotPort& robot() { return robot_; }
  daemon::TrackerPort& tracker() { return tracker_; }
  const FakeCellTruth& truth() const { return truth_; }

  void set_robot_connected(bool up);
  void set_tracker_connected(bool up);
  /// Moves that fail with a controller error from now on (empty: none).
  void set_move_error(const std::string& text);
  /// Called on the fake's thread when move number `n` (1, 2, ...) reaches its target, before the
  /// orchestrator hears of it.
  void set_on_reached(std::function<void(int n)> f);

  int stops() const { return stops_.load(); }
  int moves() const { return moves_.load(); }

 private:
  class Robot final : public daemon::RobotPort {
   public:
    explicit Robot(FakeCell& c) : c_(c) {}
    bool connected() const override;
    std::string problem() const override;
    std::optional<daemon::RobotObservation> latest() const override;
    std::vector<daemon::RobotObservation> history(std::int64_t from_us,
                                                  std::int64_t to_us) const override;
    void move(const kuka::MoveCommand& command, MoveDone done) override;
    void stop() override;

   private:
    FakeCell& c_;
  };
  class Tracker final : public daemon::TrackerPort {
   public:
    explicit Tracker(FakeCell& c) : c_(c) {}
    bool connected() const override;
    std::string problem() const override;
    std::optional<daemon::TrackerObservation> latest(const std::string& tool) const override;
    std::vector<daemon::TrackerObservation> history(const std::string& tool, std::int64_t from_us,
                                                    std::int64_t to_us) const override;
    double frame_rate_hz() const override { return 250.0; }

   private:
    FakeCell& c_;
  };

  struct Motion {
    std::array<double, 6> from{};
    std::array<double, 6> to{};
    std::int64_t t0_us = 0;
    std::int64_t t1_us = 0;
    daemon::RobotPort::MoveDone done;
  };

  void tick();
  void finish_motion(daemon::MoveOutcome::Kind kind, const std::string& text);

  FakeCellTruth truth_;
  Robot robot_{*this};
  Tracker tracker_{*this};
  mutable std::mutex m_;
  std::condition_variable cv_;
  bool stop_thread_ = false;
  bool robot_up_ = true;
  bool tracker_up_ = true;
  std::string move_error_;
  std::function<void(int)> on_reached_;
  int reached_ = 0;
  std::array<double, 6> pose_{1200.0, 0.0, 1000.0, 0.0, 90.0, 0.0};
  std::optional<Motion> motion_;
  std::deque<daemon::RobotObservation> robot_hist_;
  std::deque<daemon::TrackerObservation> tracker_hist_;
  std::uint64_t ipoc_ = 0;
  std::uint64_t frame_ = 0;
  std::mt19937_64 rng_;
  std::atomic<int> stops_{0};
  std::atomic<int> moves_{0};
  std::thread thread_;
};

}  // namespace cellbench::test
