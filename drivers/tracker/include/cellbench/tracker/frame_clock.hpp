#pragma once

#include <cstddef>
#include <cstdint>
#include <deque>
#include <optional>
#include <utility>

namespace cellbench::tracker {

/// Turns 32-bit device frame numbers into a monotonic 64-bit count and a device time, and
/// estimates the offset between device time and host monotonic time online.
///
/// Unwrapping: the step from the previous frame is taken modulo 2^32; a step in [1, 2^31) moves
/// forward (so 0xFFFFFFFF -> 0x00000002 is +3), 0 is a duplicate, anything else is older (stale).
/// Offset: t_host_recv - t_frame over the last `window` samples; the minimum is kept (the reply
/// that travelled fastest bounds the offset best; variable latency only adds to it).
class FrameClock {
 public:
  struct Stamp {
    std::uint64_t frame = 0;  ///< unwrapped frame number
    double t_frame_s = 0.0;   ///< frame × period, device time since the first frame of the session
    double offset_s = 0.0;    ///< current estimate of host time − device time
    std::uint64_t gap = 0;    ///< frames skipped since the previous stamp
    bool wrapped = false;     ///< the 32-bit counter wrapped on this step
  };
  enum class Verdict : std::uint8_t { kNew, kDuplicate, kStale };

  explicit FrameClock(double frame_period_s = 1.0 / 60.0, std::size_t window = 256);

  /// Feeds one reply's frame number and its host receive time (seconds, monotonic).
  std::pair<Verdict, Stamp> update(std::uint32_t raw_frame, double t_host_recv_s);
  /// Forgets everything (after the tracker was re-initialised its counter starts over).
  void reset();

  [[nodiscard]] double frame_period_s() const { return period_s_; }

 private:
  double period_s_;
  std::size_t window_;
  bool started_ = false;
  std::uint32_t last_raw_ = 0;
  std::uint64_t last_frame_ = 0;
  std::uint64_t first_raw_ = 0;
  std::uint64_t count_ = 0;
  std::deque<std::pair<std::uint64_t, double>> min_queue_;  // (index, d), increasing d
};

}  // namespace cellbench::tracker
