#include "cellbench/tracker/frame_clock.hpp"

namespace cellbench::tracker {

FrameClock::FrameClock(double frame_period_s, std::size_t window)
    : period_s_(frame_period_s), window_(window == 0 ? 1 : window) {}

void FrameClock::reset() {
  started_ = false;
  count_ = 0;
  min_queue_.clear();
}

std::pair<FrameClock::Verdict, FrameClock::Stamp> FrameClock::update(std::uint32_t raw_frame,
                                                                     double t_host_recv_s) {
  Stamp s;
  if (!started_) {
    started_ = true;
    last_raw_ = raw_frame;
    first_raw_ = raw_frame;
    last_frame_ = raw_frame;
  } else {
    const std::uint32_t step = raw_frame - last_raw_;  // modulo 2^32
    if (step == 0) return {Verdict::kDuplicate, s};
    if (step >= 0x80000000U) return {Verdict::kStale, s};
    s.wrapped = raw_frame < last_raw_;
    s.gap = step - 1;
    last_frame_ += step;
    last_raw_ = raw_frame;
  }
  s.frame = last_frame_;
  s.t_frame_s = static_cast<double>(last_frame_ - first_raw_) * period_s_;
  const double d = t_host_recv_s - s.t_frame_s;
  const std::uint64_t index = count_++;
  while (!min_queue_.empty() && min_queue_.back().second >= d) min_queue_.pop_back();
  min_queue_.emplace_back(index, d);
  while (min_queue_.front().first + window_ <= index) min_queue_.pop_front();
  s.offset_s = min_queue_.front().second;
  return {Verdict::kNew, s};
}

}  // namespace cellbench::tracker
