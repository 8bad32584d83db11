#include "cellbench/tracker/ndi_link.hpp"

#include <atomic>
#include <condition_variable>
#include <mutex>
#include <thread>

#include "cellbench/tracker/frame_clock.hpp"
#include "cellbench/tracker/tracker_error.hpp"

namespace cellbench::tracker {

struct NdiLink::Impl {
  TransportFactory factory;
  NdiLinkConfig config;
  SampleQueue queue;
  FrameClock clock;

  mutable std::mutex mutex;  // guards stats_shared, last_error, state, sessions
  std::condition_variable stop_cv;
  LinkStats stats_shared;
  std::string last_error;
  State state = State::kStopped;
  std::uint32_t sessions = 0;
  std::uint32_t timebase = 0;  // link thread only
  bool stop_requested = false;
  std::thread thread;

  Impl(TransportFactory f, NdiLinkConfig c)
      : factory(std::move(f)),
        config(std::move(c)),
        queue(config.queue_capacity),
        clock(config.frame_period_s, config.offset_window) {}

  bool stopping() {
    const std::lock_guard lock(mutex);
    return stop_requested;
  }
  void publish(const LinkStats& s, State st) {
    const std::lock_guard lock(mutex);
    stats_shared = s;
    stats_shared.queue_overflows = queue.overflows();
    state = st;
  }
  /// Waits for `d` or until stop; returns true if stop was requested.
  bool wait(std::chrono::milliseconds d) {
    std::unique_lock lock(mutex);
    return stop_cv.wait_for(lock, d, [this] { return stop_requested; });
  }

  void run();
  void track(Transport& transport, LinkStats& stats, std::uint32_t session);
  static constexpr int kStaleRunForResync = 3;
};

void NdiLink::Impl::track(Transport& transport, LinkStats& stats, std::uint32_t session) {
  NdiSession ndi(transport, config.session, stats);
  ndi.start();
  clock.reset();
  ++timebase;
  int stale_run = 0;
  {
    const std::lock_guard lock(mutex);
    sessions = session;
  }
  publish(stats, State::kTracking);
  TrackingReply reply;
  int failures = 0;
  while (!stopping()) {
    std::int64_t t_send = 0;
    std::int64_t t_recv = 0;
    const PollOutcome outcome = ndi.poll(reply, t_send, t_recv);
    if (outcome != PollOutcome::kReply) {
      if (++failures >= config.max_consecutive_failures) {
        publish(stats, State::kTracking);
        throw TrackerError(transport.describe() + ": " + std::to_string(failures) +
                           " failed polls in a row");
      }
      publish(stats, State::kTracking);
      continue;
    }
    failures = 0;
    const ToolRecord* timed = nullptr;
    for (const auto& t : reply.tools) {
      if (t.has_frame) {
        timed = &t;
        break;
      }
    }
    if (timed == nullptr) {
      ++stats.garbage;  // nothing to time it by (no handle carried a frame number)
      publish(stats, State::kTracking);
      continue;
    }
    const auto [verdict, stamp] = clock.update(timed->frame, static_cast<double>(t_recv) * 1e-6);
    if (verdict == FrameClock::Verdict::kDuplicate) {
      ++stats.duplicates;
    } else if (verdict == FrameClock::Verdict::kStale) {
      ++stats.stale;
      // Several older frames in a row: the tracker's counter restarted (or jumped by more than
      // 2^31). Start a new time base instead of dropping everything from now on.
      if (++stale_run >= kStaleRunForResync) {
        stale_run = 0;
        clock.reset();
        ++timebase;
        ++stats.frame_resyncs;
      }
    } else {
      stale_run = 0;
      stats.frame_gaps += stamp.gap;
      if (stamp.wrapped) ++stats.frame_wraps;
      TrackerSample s;
      s.frame = stamp.frame;
      s.frame_raw = timed->frame;
      s.session = timebase;
      s.t_frame_s = stamp.t_frame_s;
      s.t_host_send_us = t_send;
      s.t_host_recv_us = t_recv;
      s.offset_s = stamp.offset_s;
      s.tools = reply.tools;
      s.strays = reply.strays;
      s.system_status = reply.system_status;
      if (queue.push(std::move(s))) ++stats.samples;
    }
    publish(stats, State::kTracking);
    if (config.poll_interval.count() > 0) {
      if (wait(std::chrono::duration_cast<std::chrono::milliseconds>(config.poll_interval))) break;
    }
  }
  ndi.stop();
}

void NdiLink::Impl::run() {
  LinkStats stats;
  auto backoff = config.backoff_initial;
  std::uint32_t session = 0;
  while (!stopping()) {
    publish(stats, State::kConnecting);
    try {
      std::unique_ptr<Transport> transport = factory();
      transport->open(config.open_timeout);
      if (session > 0) ++stats.reconnects;
      ++session;
      track(*transport, stats, session);
      backoff = config.backoff_initial;
    } catch (const std::exception& e) {
      {
        const std::lock_guard lock(mutex);
        last_error = e.what();
      }
      if (session > 0 && sessions == session) backoff = config.backoff_initial;
      publish(stats, State::kBackoff);
      if (wait(backoff)) break;
      backoff = std::min(backoff * 2, config.backoff_max);
    }
  }
  publish(stats, State::kStopped);
}

NdiLink::NdiLink(TransportFactory factory, NdiLinkConfig config)
    : impl_(std::make_unique<Impl>(std::move(factory), std::move(config))) {}

NdiLink::~NdiLink() { stop(); }

void NdiLink::start() {
  if (impl_->thread.joinable()) return;
  {
    const std::lock_guard lock(impl_->mutex);
    impl_->stop_requested = false;
  }
  impl_->thread = std::thread([this] { impl_->run(); });
}

void NdiLink::stop() {
  {
    const std::lock_guard lock(impl_->mutex);
    impl_->stop_requested = true;
  }
  impl_->stop_cv.notify_all();
  if (impl_->thread.joinable()) impl_->thread.join();
}

SampleQueue& NdiLink::samples() { return impl_->queue; }

LinkStats NdiLink::stats() const {
  const std::lock_guard lock(impl_->mutex);
  LinkStats s = impl_->stats_shared;
  s.queue_overflows = impl_->queue.overflows();
  return s;
}

NdiLink::State NdiLink::state() const {
  const std::lock_guard lock(impl_->mutex);
  return impl_->state;
}

std::string NdiLink::last_error() const {
  const std::lock_guard lock(impl_->mutex);
  return impl_->last_error;
}

std::uint32_t NdiLink::sessions() const {
  const std::lock_guard lock(impl_->mutex);
  return impl_->sessions;
}

}  // namespace cellbench::tracker
