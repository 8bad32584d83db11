#pragma once

#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <mutex>
#include <optional>

#include "cellbench/tracker/tracker_sample.hpp"

namespace cellbench::tracker {

/// Bounded multi-producer/multi-consumer hand-off from the link thread to the daemon. A push to a
/// full queue drops the new sample and counts it; the producer never blocks.
class SampleQueue {
 public:
  explicit SampleQueue(std::size_t capacity);

  /// False (and counted) if the queue was full or closed.
  bool push(TrackerSample sample);
  /// Waits up to `timeout` for a sample; nullopt on timeout or when closed and empty.
  std::optional<TrackerSample> pop(std::chrono::milliseconds timeout);
  /// Wakes every waiter; later pushes are refused.
  void close();

  [[nodiscard]] std::size_t size() const;
  [[nodiscard]] std::size_t capacity() const { return capacity_; }
  [[nodiscard]] std::uint64_t overflows() const;

 private:
  const std::size_t capacity_;
  mutable std::mutex mutex_;
  std::condition_variable cv_;
  std::deque<TrackerSample> items_;
  std::uint64_t overflows_ = 0;
  bool closed_ = false;
};

}  // namespace cellbench::tracker
