#include "cellbench/cell/ndi_tracker_port.hpp"

#include <algorithm>
#include <cmath>
#include <condition_variable>
#include <deque>
#include <map>
#include <mutex>
#include <thread>
#include <utility>

#include "cellbench/tracker/line_stream_link.hpp"
#include "cellbench/tracker/serial_transport.hpp"
#include "cellbench/tracker/tcp_transport.hpp"

namespace cellbench::cell {
namespace {

using Steady = std::chrono::steady_clock;

std::int64_t now_us() {
  return std::chrono::duration_cast<std::chrono::microseconds>(Steady::now().time_since_epoch())
      .count();
}

const char* state_name(tracker::NdiLink::State s) {
  switch (s) {
    case tracker::NdiLink::State::kStopped:
      return "stopped";
    case tracker::NdiLink::State::kConnecting:
      return "connecting";
    case tracker::NdiLink::State::kTracking:
      return "tracking";
    case tracker::NdiLink::State::kBackoff:
      return "backoff";
  }
  return "unknown";
}

}  // namespace

NdiTrackerPortOptions NdiTrackerPortOptions::from_config(const daemon::Config& c) {
  NdiTrackerPortOptions o;
  o.link = c.tracker.link;
  o.host = c.tracker.host;
  o.port = static_cast<std::uint16_t>(c.tracker.port);
  o.device = c.tracker.device;
  o.baud = static_cast<unsigned>(c.tracker.baud);
  o.protocol = c.tracker.protocol;
  for (const auto& t : c.tracker.tools) {
    o.tools.push_back(
        {t.name, static_cast<std::uint8_t>(std::stoul(t.port_handle, nullptr, 16)), t.srom});
  }
  o.device_rate_hz = c.tracker.frame_rate_hz;
  o.time_scale = c.sim.tracker.enabled ? c.sim.time_scale : 1.0;
  return o;
}

struct NdiTrackerPort::Impl {
  explicit Impl(const NdiTrackerPortOptions& o) : options(o) {
    for (const auto& t : o.tools) by_handle[t.handle] = t.name;
    const double host_period_s = 1.0 / (o.device_rate_hz * o.time_scale);
    stale_us = std::max<std::int64_t>(
        static_cast<std::int64_t>(o.stale.count()) * 1000,
        static_cast<std::int64_t>(std::llround(o.stale_frames * host_period_s * 1e6)));
  }

  const NdiTrackerPortOptions& options;
  std::map<std::uint8_t, std::string> by_handle;
  std::int64_t stale_us = 0;
  std::unique_ptr<tracker::NdiLink> ndi;
  std::unique_ptr<tracker::LineStreamLink> line;
  std::thread thread;
  Sink sink;

  mutable std::mutex mutex;  // guards everything below
  std::condition_variable cv;
  bool stop_requested = false;
  std::map<std::string, std::deque<daemon::TrackerObservation>> history;
  std::map<std::string, daemon::TrackerObservation> latest;
  std::int64_t last_frame_recv_us = 0;
  NdiTrackerPortStats stats;
  bool was_connected = false;
  std::int64_t down_since_us = 0;

  tracker::SampleQueue& queue() { return ndi ? ndi->samples() : line->samples(); }

  [[nodiscard]] bool raw_connected_locked(std::int64_t t) const {
    if (ndi && ndi->state() != tracker::NdiLink::State::kTracking) return false;
    if (!ndi && !line) return false;
    return last_frame_recv_us != 0 && t - last_frame_recv_us <= stale_us;
  }

  void run() {
    std::vector<TrackerFrameRecord> records;
    for (;;) {
      {
        const std::lock_guard lock(mutex);
        if (stop_requested) break;
      }
      auto sample = queue().pop(std::chrono::milliseconds(5));
      records.clear();
      if (sample) {
        const auto t_host_us =
            static_cast<std::int64_t>(std::llround(sample->t_host_estimate_s() * 1e6));
        const auto t_device_us = static_cast<std::int64_t>(
            std::llround(static_cast<double>(sample->frame_raw) / options.device_rate_hz * 1e6));
        for (const auto& rec : sample->tools) {
          const auto it = by_handle.find(rec.handle);
          if (it == by_handle.end()) {
            const std::lock_guard lock(mutex);
            ++stats.unknown_handles;
            continue;
          }
          TrackerFrameRecord r;
          r.tool = it->second;
          r.port_handle = rec.handle;
          r.frame_raw = sample->frame_raw;
          r.t_device_us = t_device_us;
          r.port_status = rec.port_status;
          auto& o = r.observation;
          o.t_host_us = t_host_us;
          o.t_recv_us = sample->t_host_recv_us;
          o.frame = sample->frame;
          o.visible = rec.status == tracker::ToolStatus::kValid;
          o.p_tracker_mm = rec.p_tracker_tool_mm;
          o.q_tracker_tool = rec.q_tracker_tool;
          o.rms_mm = rec.rms_mm;
          records.push_back(std::move(r));
        }
        for (const auto& r : records) {
          if (sink) sink(r);
        }
      }
      const std::lock_guard lock(mutex);
      const std::int64_t t = now_us();
      if (sample) {
        ++stats.frames;
        last_frame_recv_us = sample->t_host_recv_us;
        for (const auto& r : records) {
          ++stats.records;
          ++(r.observation.visible ? stats.visible : stats.not_visible);
          history[r.tool].push_back(r.observation);
          latest[r.tool] = r.observation;
        }
      }
      const auto keep_us = static_cast<std::int64_t>(options.history_s * 1e6);
      for (auto& [name, h] : history) {
        while (!h.empty() && h.front().t_host_us < t - keep_us) h.pop_front();
      }
      const bool now_connected = raw_connected_locked(t);
      if (was_connected && !now_connected) {
        ++stats.link_losses;
        down_since_us = t;
      }
      was_connected = now_connected;
    }
  }
};

NdiTrackerPort::NdiTrackerPort(NdiTrackerPortOptions options)
    : options_(std::move(options)), impl_(std::make_unique<Impl>(options_)) {
  if (!(options_.device_rate_hz > 0.0) || !(options_.time_scale > 0.0)) {
    throw std::invalid_argument("NdiTrackerPort: rate and time scale must be > 0");
  }
}

NdiTrackerPort::~NdiTrackerPort() { shutdown(); }

void NdiTrackerPort::set_sink(Sink sink) { impl_->sink = std::move(sink); }

void NdiTrackerPort::start(std::uint16_t tcp_port) {
  Impl& m = *impl_;
  if (m.thread.joinable()) return;
  const std::string link = options_.link;
  const std::string host = options_.host;
  const std::uint16_t port = tcp_port != 0 ? tcp_port : options_.port;
  const std::string device = options_.device;
  const unsigned baud = options_.baud;
  auto factory = [link, host, port, device, baud]() -> std::unique_ptr<tracker::Transport> {
    if (link == "serial") return std::make_unique<tracker::SerialTransport>(device, baud);
    return std::make_unique<tracker::TcpTransport>(host, port);
  };
  const double host_period_s = 1.0 / (options_.device_rate_hz * options_.time_scale);
  if (options_.protocol == "line") {
    tracker::LineStreamLinkConfig lc;
    lc.frame_period_s = host_period_s;
    m.line = std::make_unique<tracker::LineStreamLink>(factory, lc);
    m.line->start();
  } else {
    tracker::NdiLinkConfig lc;
    lc.frame_period_s = host_period_s;
    lc.session.reply_timeout = options_.reply_timeout;
    lc.session.serial_baud = baud;
    for (const auto& t : options_.tools) {
      if (!t.srom.empty()) lc.session.tools.push_back({t.srom, 'D'});
    }
    lc.queue_capacity = 16384;
    // Poll about four times per frame instead of back to back (at least 1 ms apart, the driver
    // waits in whole ms): a new frame is still seen within a quarter period at normal rates, and
    // the link does not spin a core on duplicate replies.
    lc.poll_interval = std::chrono::microseconds(
        std::max<long long>(1000, static_cast<long long>(host_period_s * 1e6 / 4.0)));
    m.ndi = std::make_unique<tracker::NdiLink>(factory, lc);
    m.ndi->start();
  }
  {
    const std::lock_guard lock(m.mutex);
    m.stop_requested = false;
  }
  m.thread = std::thread([&m] { m.run(); });
}

void NdiTrackerPort::shutdown() {
  Impl& m = *impl_;
  {
    const std::lock_guard lock(m.mutex);
    m.stop_requested = true;
  }
  if (m.ndi) {
    m.ndi->stop();
    m.ndi->samples().close();
  }
  if (m.line) {
    m.line->stop();
    m.line->samples().close();
  }
  if (m.thread.joinable()) m.thread.join();
}

NdiTrackerPortStats NdiTrackerPort::stats() const {
  const std::lock_guard lock(impl_->mutex);
  NdiTrackerPortStats s = impl_->stats;
  if (impl_->ndi) {
    s.link = impl_->ndi->stats();
    s.sessions = impl_->ndi->sessions();
    s.state = state_name(impl_->ndi->state());
    s.last_error = impl_->ndi->last_error();
  } else if (impl_->line) {
    s.link = impl_->line->stats();
    s.state = impl_->raw_connected_locked(now_us()) ? "streaming" : "waiting";
    s.last_error = impl_->line->last_error();
  } else {
    s.state = "stopped";
  }
  return s;
}

bool NdiTrackerPort::connected() const {
  const std::lock_guard lock(impl_->mutex);
  const std::int64_t t = now_us();
  if (impl_->down_since_us != 0 &&
      t - impl_->down_since_us < static_cast<std::int64_t>(options_.min_down.count()) * 1000) {
    return false;
  }
  return impl_->raw_connected_locked(t);
}

std::string NdiTrackerPort::problem() const {
  const std::lock_guard lock(impl_->mutex);
  const Impl& m = *impl_;
  const std::int64_t t = now_us();
  if (!m.ndi && !m.line) return "tracker not started";
  if (m.ndi && m.ndi->state() != tracker::NdiLink::State::kTracking) {
    const std::string err = m.ndi->last_error();
    return std::string("tracker link ") + state_name(m.ndi->state()) +
           (err.empty() ? std::string() : ": " + err);
  }
  if (m.last_frame_recv_us == 0) return "no tracker frame received yet";
  if (t - m.last_frame_recv_us > m.stale_us) {
    return "no tracker frame for " + std::to_string((t - m.last_frame_recv_us) / 1000) + " ms";
  }
  if (m.down_since_us != 0 &&
      t - m.down_since_us < static_cast<std::int64_t>(options_.min_down.count()) * 1000) {
    return "tracker link recovering after a loss";
  }
  return "";
}

std::optional<daemon::TrackerObservation> NdiTrackerPort::latest(const std::string& tool) const {
  const std::lock_guard lock(impl_->mutex);
  const auto it = impl_->latest.find(tool);
  if (it == impl_->latest.end()) return std::nullopt;
  return it->second;
}

std::vector<daemon::TrackerObservation> NdiTrackerPort::history(const std::string& tool,
                                                                std::int64_t from_us,
                                                                std::int64_t to_us) const {
  const std::lock_guard lock(impl_->mutex);
  std::vector<daemon::TrackerObservation> out;
  const auto it = impl_->history.find(tool);
  if (it == impl_->history.end()) return out;
  // Host time estimates can step back slightly when the offset estimate improves: start the scan
  // a second before the window and filter, instead of assuming a strict order.
  const auto& h = it->second;
  constexpr std::int64_t kSlackUs = 1'000'000;
  const auto first = std::lower_bound(
      h.begin(), h.end(), from_us - kSlackUs,
      [](const daemon::TrackerObservation& o, std::int64_t t) { return o.t_host_us < t; });
  for (auto o = first; o != h.end() && o->t_host_us <= to_us + kSlackUs; ++o) {
    if (o->t_host_us >= from_us && o->t_host_us <= to_us) out.push_back(*o);
  }
  return out;
}

double NdiTrackerPort::frame_rate_hz() const {
  return options_.device_rate_hz * options_.time_scale;
}

}  // namespace cellbench::cell
