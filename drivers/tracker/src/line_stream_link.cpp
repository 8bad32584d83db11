#include "cellbench/tracker/line_stream_link.hpp"

#include <condition_variable>
#include <map>
#include <mutex>
#include <thread>

#include "cellbench/tracker/frame_clock.hpp"
#include "cellbench/tracker/line_stream_parser.hpp"
#include "cellbench/tracker/tracker_error.hpp"

namespace cellbench::tracker {

struct LineStreamLink::Impl {
  TransportFactory factory;
  LineStreamLinkConfig config;
  SampleQueue queue;
  mutable std::mutex mutex;
  std::condition_variable stop_cv;
  LinkStats stats_shared;
  std::string last_error;
  bool stop_requested = false;
  std::thread thread;

  Impl(TransportFactory f, LineStreamLinkConfig c)
      : factory(std::move(f)), config(c), queue(config.queue_capacity) {}

  bool stopping() {
    const std::lock_guard lock(mutex);
    return stop_requested;
  }
  void publish(const LinkStats& s) {
    const std::lock_guard lock(mutex);
    stats_shared = s;
  }
  bool wait(std::chrono::milliseconds d) {
    std::unique_lock lock(mutex);
    return stop_cv.wait_for(lock, d, [this] { return stop_requested; });
  }
  void run();
  void stream(Transport& t, LinkStats& stats, std::uint32_t session);
};

void LineStreamLink::Impl::stream(Transport& t, LinkStats& stats, std::uint32_t session) {
  using Clock = std::chrono::steady_clock;
  const LineStreamParser parser;
  struct HandleClock {
    FrameClock clock;
    int stale_run = 0;
  };
  std::map<std::uint8_t, HandleClock> clocks;
  std::string buf;
  std::string error;
  LineSample line_sample;
  auto last_byte = Clock::now();
  while (!stopping()) {
    const std::size_t old = buf.size();
    const std::size_t n = t.read_some(buf, 4096, std::chrono::milliseconds(100));
    const auto now = Clock::now();
    if (n == 0) {
      if (now - last_byte > config.idle_timeout) {
        ++stats.timeouts;
        publish(stats);
        throw TrackerError(t.describe() + ": no data for " +
                           std::to_string(config.idle_timeout.count()) + " ms");
      }
      continue;
    }
    last_byte = now;
    const std::int64_t t_recv_us =
        std::chrono::duration_cast<std::chrono::microseconds>(now.time_since_epoch()).count();
    std::size_t start = 0;
    for (std::size_t i = old; i < buf.size(); ++i) {
      if (buf[i] != '\n') continue;
      const std::string_view line(buf.data() + start, i - start);
      start = i + 1;
      const auto r = parser.parse(line, line_sample, error);
      if (r == LineStreamParser::Result::kSkip) continue;
      if (r == LineStreamParser::Result::kError) {
        ++stats.garbage;
        stats.garbage_bytes += line.size() + 1;
        continue;
      }
      ++stats.replies;
      if (line_sample.tool.status == ToolStatus::kMissing) ++stats.missing;
      auto it =
          clocks
              .try_emplace(line_sample.tool.handle,
                           HandleClock{FrameClock(config.frame_period_s, config.offset_window)})
              .first;
      const auto [verdict, stamp] =
          it->second.clock.update(line_sample.frame, static_cast<double>(t_recv_us) * 1e-6);
      if (verdict == FrameClock::Verdict::kDuplicate) {
        ++stats.duplicates;
        continue;
      }
      if (verdict == FrameClock::Verdict::kStale) {
        ++stats.stale;
        if (++it->second.stale_run >= 3) {  // the sender restarted its counter
          it->second.stale_run = 0;
          it->second.clock.reset();
          ++stats.frame_resyncs;
        }
        continue;
      }
      it->second.stale_run = 0;
      stats.frame_gaps += stamp.gap;
      if (stamp.wrapped) ++stats.frame_wraps;
      TrackerSample s;
      s.frame = stamp.frame;
      s.frame_raw = line_sample.frame;
      s.session = session;
      s.t_frame_s = stamp.t_frame_s;
      s.t_host_recv_us = t_recv_us;
      s.offset_s = stamp.offset_s;
      s.tools.push_back(line_sample.tool);
      if (queue.push(std::move(s))) ++stats.samples;
    }
    buf.erase(0, start);
    if (buf.size() > config.max_line_bytes) {
      ++stats.garbage;
      stats.garbage_bytes += buf.size();
      buf.clear();
    }
    stats.queue_overflows = queue.overflows();
    publish(stats);
  }
}

void LineStreamLink::Impl::run() {
  LinkStats stats;
  auto backoff = config.backoff_initial;
  std::uint32_t session = 0;
  while (!stopping()) {
    try {
      auto transport = factory();
      transport->open(config.open_timeout);
      if (session > 0) ++stats.reconnects;
      ++session;
      backoff = config.backoff_initial;
      stream(*transport, stats, session);
    } catch (const std::exception& e) {
      {
        const std::lock_guard lock(mutex);
        last_error = e.what();
      }
      publish(stats);
      if (wait(backoff)) break;
      backoff = std::min(backoff * 2, config.backoff_max);
    }
  }
  publish(stats);
}

LineStreamLink::LineStreamLink(TransportFactory factory, LineStreamLinkConfig config)
    : impl_(std::make_unique<Impl>(std::move(factory), config)) {}

LineStreamLink::~LineStreamLink() { stop(); }

void LineStreamLink::start() {
  if (impl_->thread.joinable()) return;
  impl_->thread = std::thread([this] { impl_->run(); });
}

void LineStreamLink::stop() {
  {
    const std::lock_guard lock(impl_->mutex);
    impl_->stop_requested = true;
  }
  impl_->stop_cv.notify_all();
  if (impl_->thread.joinable()) impl_->thread.join();
}

SampleQueue& LineStreamLink::samples() { return impl_->queue; }

LinkStats LineStreamLink::stats() const {
  const std::lock_guard lock(impl_->mutex);
  LinkStats s = impl_->stats_shared;
  s.queue_overflows = impl_->queue.overflows();
  return s;
}

std::string LineStreamLink::last_error() const {
  const std::lock_guard lock(impl_->mutex);
  return impl_->last_error;
}

}  // namespace cellbench::tracker
