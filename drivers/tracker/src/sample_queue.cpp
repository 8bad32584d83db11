#include "cellbench/tracker/sample_queue.hpp"

namespace cellbench::tracker {

SampleQueue::SampleQueue(std::size_t capacity) : capacity_(capacity == 0 ? 1 : capacity) {}

bool SampleQueue::push(TrackerSample sample) {
  {
    const std::lock_guard lock(mutex_);
    if (closed_ || items_.size() >= capacity_) {
      ++overflows_;
      return false;
    }
    items_.push_back(std::move(sample));
  }
  cv_.notify_one();
  return true;
}

std::optional<TrackerSample> SampleQueue::pop(std::chrono::milliseconds timeout) {
  std::unique_lock lock(mutex_);
  if (!cv_.wait_for(lock, timeout, [this] { return closed_ || !items_.empty(); })) {
    return std::nullopt;
  }
  if (items_.empty()) return std::nullopt;
  TrackerSample s = std::move(items_.front());
  items_.pop_front();
  return s;
}

void SampleQueue::close() {
  {
    const std::lock_guard lock(mutex_);
    closed_ = true;
  }
  cv_.notify_all();
}

std::size_t SampleQueue::size() const {
  const std::lock_guard lock(mutex_);
  return items_.size();
}

std::uint64_t SampleQueue::overflows() const {
  const std::lock_guard lock(mutex_);
  return overflows_;
}

}  // namespace cellbench::tracker
