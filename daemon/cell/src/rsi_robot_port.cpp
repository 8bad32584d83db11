#include "cellbench/cell/rsi_robot_port.hpp"

#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <deque>
#include <future>
#include <mutex>
#include <thread>
#include <utility>

namespace cellbench::cell {
namespace {

using Steady = std::chrono::steady_clock;

std::int64_t now_us() {
  return std::chrono::duration_cast<std::chrono::microseconds>(Steady::now().time_since_epoch())
      .count();
}

daemon::RobotObservation observation(const kuka::RsiState& s) {
  daemon::RobotObservation o;
  o.t_host_us = s.t_host_ns / 1000;
  o.ipoc = s.ipoc;
  o.pose_robot = s.r_ist;
  o.pose_cmd_robot = s.r_sol;
  o.joints_deg = s.ai_pos_deg;
  return o;
}

}  // namespace

RsiRobotPortOptions RsiRobotPortOptions::from_config(const daemon::Config& c) {
  RsiRobotPortOptions o;
  o.rsi.bind_host = c.sim.krc.enabled ? "127.0.0.1" : c.robot.rsi.bind;
  o.rsi.bind_port = static_cast<std::uint16_t>(c.robot.rsi.port);
  o.rsi.writer.sentype = c.robot.rsi.sentype;
  o.rsi.writer.correction_tag = c.robot.rsi.correction.tag;
  o.rsi.writer.cartesian = c.robot.rsi.correction.type == "cartesian";
  // The reply thread asks for SCHED_FIFO (RsiLinkConfig::realtime_priority, 70); without the
  // permission (systemd LimitRTPRIO, CAP_SYS_NICE) it logs a warning and runs SCHED_OTHER.
  // Under load this is what keeps replies on time (docs/kuka.md section 5, docs/performance.md).
  o.rsi.realtime = true;
  o.eki.host = c.robot.eki.host;
  o.eki.port = static_cast<std::uint16_t>(c.robot.eki.port);
  o.eki.connect_timeout_s = c.robot.eki.timeout_ms / 1000.0;
  const auto& l = c.robot.limits;
  o.eki.limits.x_min_mm = l.x_mm[0];
  o.eki.limits.x_max_mm = l.x_mm[1];
  o.eki.limits.y_min_mm = l.y_mm[0];
  o.eki.limits.y_max_mm = l.y_mm[1];
  o.eki.limits.z_min_mm = l.z_mm[0];
  o.eki.limits.z_max_mm = l.z_mm[1];
  o.eki.limits.max_lin_velocity_mm_s = l.max_lin_velocity_mm_s;
  o.eki.limits.max_lin_acceleration_mm_s2 = l.max_lin_acceleration_mm_s2;
  o.eki.limits.max_ptp_velocity_pct = l.max_ptp_velocity_pct;
  o.eki.limits.max_ptp_acceleration_pct = l.max_ptp_acceleration_pct;
  o.eki.limits.max_blend_mm = l.max_blend_mm;
  o.tool = c.robot.eki.tool;
  o.base = c.robot.eki.base;
  // 25 host cycles (time-scaled with a simulated KRC), at least the default 250 ms.
  const double scale = c.sim.krc.enabled ? c.sim.time_scale : 1.0;
  const auto cycles =
      std::chrono::milliseconds(static_cast<long long>(25.0 * c.robot.rsi.cycle_ms / scale));
  o.rsi_stale = std::max(o.rsi_stale, cycles);
  return o;
}

struct RsiRobotPort::Impl {
  struct Pending {
    std::future<kuka::MotionResult> future;
    MoveDone done;
    std::uint64_t stop_generation = 0;
    std::optional<daemon::MoveOutcome> ready;  ///< resolved without a future
  };

  explicit Impl(const RsiRobotPortOptions& o) : options(o) {}

  const RsiRobotPortOptions& options;
  /// Replaced only by the consumer thread, under the mutex, while rsi_paused.
  std::unique_ptr<kuka::RsiLink> link;
  std::unique_ptr<kuka::EkiClient> eki;
  std::atomic<bool> eki_started{false};
  std::thread thread;
  Sink sink;

  mutable std::mutex mutex;  // guards everything below
  std::condition_variable cv;
  bool stop_requested = false;
  std::optional<double> rsi_pause_s;
  std::deque<daemon::RobotObservation> history;
  std::optional<daemon::RobotObservation> latest;
  std::deque<Pending> pending;
  std::uint64_t stop_generation = 0;
  RsiRobotPortStats stats;
  kuka::RsiLinkStats rsi_stats_before;  // totals of links closed by pause_rsi()
  std::uint16_t rsi_port = 0;
  bool rsi_paused = false;
  Steady::time_point rsi_resume_at{};
  bool was_connected = false;
  std::int64_t down_since_us = 0;  // last loss (host µs); connected() waits min_down after it

  [[nodiscard]] bool raw_connected_locked(std::int64_t t_now_us) const {
    if (!eki || !eki->connected() || rsi_paused || !latest) return false;
    return t_now_us - latest->t_host_us <=
           static_cast<std::int64_t>(options.rsi_stale.count()) * 1000;
  }

  void run() {
    kuka::RsiState state;
    std::vector<daemon::RobotObservation> batch;
    std::vector<std::pair<MoveDone, daemon::MoveOutcome>> finished;
    for (;;) {
      std::optional<double> pause;
      bool reopen = false;
      {
        std::unique_lock lock(mutex);
        cv.wait_for(lock, std::chrono::milliseconds(1),
                    [&] { return stop_requested || rsi_pause_s.has_value(); });
        if (stop_requested && pending.empty()) break;
        pause = std::exchange(rsi_pause_s, std::nullopt);
        if (pause) rsi_paused = true;
        reopen = !pause && rsi_paused && Steady::now() >= rsi_resume_at && !stop_requested;
      }
      if (pause) close_link(*pause);
      if (reopen) reopen_link();

      batch.clear();
      while (link && link->try_pop(state)) batch.push_back(observation(state));
      for (const auto& o : batch) {
        if (sink) sink(o);
      }
      finished.clear();
      {
        const std::lock_guard lock(mutex);
        for (const auto& o : batch) history.push_back(o);
        if (!batch.empty()) latest = batch.back();
        stats.states += batch.size();
        const std::int64_t t_now = now_us();
        const auto keep_us = static_cast<std::int64_t>(options.history_s * 1e6);
        while (!history.empty() && history.front().t_host_us < t_now - keep_us) {
          history.pop_front();
        }
        for (auto it = pending.begin(); it != pending.end();) {
          if (auto out = resolve(*it)) {
            finished.emplace_back(std::move(it->done), *out);
            it = pending.erase(it);
          } else {
            ++it;
          }
        }
        const bool now_connected = raw_connected_locked(t_now);
        if (was_connected && !now_connected) {
          ++stats.link_losses;
          down_since_us = t_now;
        }
        was_connected = now_connected;
        if (eki) stats.eki_connects = eki->connects();
      }
      for (auto& [done, outcome] : finished) {
        if (done) done(outcome);
      }
    }
  }

  /// Consumer thread: closes the link for `duration_s` (the loop re-opens it afterwards and keeps
  /// resolving moves meanwhile).
  void close_link(double duration_s) {
    const std::lock_guard lock(mutex);
    if (link && link->running()) {
      const auto s = link->stats();
      rsi_stats_before.cycles += s.cycles;
      rsi_stats_before.late += s.late;
      rsi_stats_before.malformed += s.malformed;
      rsi_stats_before.ring_overflow += s.ring_overflow;
      rsi_stats_before.send_errors += s.send_errors;
      rsi_stats_before.clamped += s.clamped;
      link->stop();
    }
    rsi_resume_at = Steady::now() + std::chrono::duration_cast<Steady::duration>(
                                        std::chrono::duration<double>(duration_s));
  }

  /// Consumer thread: a fresh link on the same port (the KRC keeps sending there).
  void reopen_link() {
    auto cfg = options.rsi;
    cfg.bind_port = rsi_port;
    auto fresh = std::make_unique<kuka::RsiLink>(cfg);
    try {
      fresh->start();
    } catch (const std::exception&) {
      // The port could not be re-bound at once (very unlikely on loopback): try again soon.
      const std::lock_guard lock(mutex);
      rsi_resume_at = Steady::now() + std::chrono::milliseconds(50);
      return;
    }
    const std::lock_guard lock(mutex);
    link = std::move(fresh);
    rsi_paused = false;
    ++stats.rsi_restarts;
  }

  /// With the mutex held: the outcome of a pending move if it has ended.
  std::optional<daemon::MoveOutcome> resolve(Pending& p) {
    if (p.ready) return p.ready;
    if (p.future.wait_for(std::chrono::seconds(0)) != std::future_status::ready) {
      return std::nullopt;
    }
    const kuka::MotionResult r = p.future.get();
    daemon::MoveOutcome out;
    out.text = r.text;
    switch (r.outcome) {
      case kuka::MotionResult::kReached:
        out.kind = daemon::MoveOutcome::Kind::kReached;
        ++stats.moves_reached;
        break;
      case kuka::MotionResult::kError:
        if (p.stop_generation < stop_generation) {
          out.kind = daemon::MoveOutcome::Kind::kStopped;
          ++stats.moves_stopped;
        } else {
          out.kind = daemon::MoveOutcome::Kind::kError;
          ++stats.moves_failed;
        }
        break;
      case kuka::MotionResult::kDisconnected:
      case kuka::MotionResult::kShutdown:
        out.kind = daemon::MoveOutcome::Kind::kLinkLost;
        ++stats.moves_link_lost;
        break;
    }
    return out;
  }
};

RsiRobotPort::RsiRobotPort(RsiRobotPortOptions options)
    : options_(std::move(options)), impl_(std::make_unique<Impl>(options_)) {}

RsiRobotPort::~RsiRobotPort() { shutdown(); }

void RsiRobotPort::set_sink(Sink sink) { impl_->sink = std::move(sink); }

void RsiRobotPort::start_rsi() {
  Impl& m = *impl_;
  if (m.thread.joinable()) return;
  m.link = std::make_unique<kuka::RsiLink>(options_.rsi);
  m.link->start();  // throws when the address cannot be bound
  {
    const std::lock_guard lock(m.mutex);
    m.rsi_port = m.link->local_port();
    m.stop_requested = false;
  }
  m.thread = std::thread([&m] { m.run(); });
}

std::uint16_t RsiRobotPort::rsi_port() const {
  const std::lock_guard lock(impl_->mutex);
  return impl_->rsi_port;
}

void RsiRobotPort::start_eki(std::uint16_t port) {
  Impl& m = *impl_;
  if (m.eki_started.load()) return;
  auto cfg = options_.eki;
  if (port != 0) cfg.port = port;
  auto eki = std::make_unique<kuka::EkiClient>(cfg);
  eki->start();
  {
    const std::lock_guard lock(m.mutex);
    m.eki = std::move(eki);
  }
  m.eki_started.store(true);
}

void RsiRobotPort::shutdown() {
  Impl& m = *impl_;
  // EKI first: its shutdown resolves every pending future, which the thread then reports.
  if (m.eki_started.load()) m.eki->shutdown();
  {
    const std::lock_guard lock(m.mutex);
    m.stop_requested = true;
  }
  m.cv.notify_all();
  if (m.thread.joinable()) m.thread.join();
  if (m.link) m.link->stop();
  // Moves queued after the thread ended (none normally) are answered here.
  std::deque<Impl::Pending> rest;
  {
    const std::lock_guard lock(m.mutex);
    rest.swap(m.pending);
  }
  for (auto& p : rest) {
    daemon::MoveOutcome out{daemon::MoveOutcome::Kind::kLinkLost, "robot port shut down"};
    if (p.ready) out = *p.ready;
    if (p.done) p.done(out);
  }
}

void RsiRobotPort::pause_rsi(double duration_s) {
  Impl& m = *impl_;
  {
    const std::lock_guard lock(m.mutex);
    if (!m.thread.joinable()) throw std::logic_error("RsiRobotPort::pause_rsi before start_rsi");
    m.rsi_pause_s = std::max(0.0, duration_s);
  }
  m.cv.notify_all();
}

std::optional<std::uint64_t> RsiRobotPort::rsi_heartbeat() const {
  const std::lock_guard lock(impl_->mutex);
  if (!impl_->link || impl_->rsi_paused || !impl_->link->running()) return std::nullopt;
  return impl_->link->heartbeat();
}

bool RsiRobotPort::debug_stall_rsi(double seconds) {
  const std::lock_guard lock(impl_->mutex);
  if (!impl_->link || impl_->rsi_paused || !impl_->link->running()) return false;
  impl_->link->debug_stall(seconds);
  return true;
}

RsiRobotPortStats RsiRobotPort::stats() const {
  const std::lock_guard lock(impl_->mutex);
  RsiRobotPortStats s = impl_->stats;
  // The link is replaced only by the consumer thread, under pause (rsi_paused); reading its
  // atomics here is safe while it exists.
  s.rsi = impl_->rsi_stats_before;
  if (impl_->link && !impl_->rsi_paused) {
    const auto now = impl_->link->stats();
    s.rsi.cycles += now.cycles;
    s.rsi.late += now.late;
    s.rsi.malformed += now.malformed;
    s.rsi.ring_overflow += now.ring_overflow;
    s.rsi.send_errors += now.send_errors;
    s.rsi.clamped += now.clamped;
    s.rsi.last_delay = now.last_delay;
    s.rsi.period_mean_us = now.period_mean_us;
    s.rsi.period_jitter_us = now.period_jitter_us;
    s.rsi.latency = now.latency;
  }
  return s;
}

bool RsiRobotPort::eki_connected() const {
  const std::lock_guard lock(impl_->mutex);
  return impl_->eki && impl_->eki->connected();
}

bool RsiRobotPort::connected() const {
  const std::lock_guard lock(impl_->mutex);
  const std::int64_t t = now_us();
  if (impl_->down_since_us != 0 &&
      t - impl_->down_since_us < static_cast<std::int64_t>(options_.min_down.count()) * 1000) {
    return false;
  }
  return impl_->raw_connected_locked(t);
}

std::string RsiRobotPort::problem() const {
  const std::lock_guard lock(impl_->mutex);
  const Impl& m = *impl_;
  const std::int64_t t = now_us();
  if (!m.eki || !m.eki->connected()) {
    return "EKI disconnected (" + options_.eki.host + ":" +
           std::to_string(m.eki ? options_.eki.port : 0) + ")";
  }
  if (m.rsi_paused) return "RSI link closed (fault injection)";
  if (!m.latest) return "no RSI state received yet";
  const std::int64_t age_us = t - m.latest->t_host_us;
  if (age_us > static_cast<std::int64_t>(options_.rsi_stale.count()) * 1000) {
    return "no RSI state for " + std::to_string(age_us / 1000) + " ms";
  }
  if (m.down_since_us != 0 &&
      t - m.down_since_us < static_cast<std::int64_t>(options_.min_down.count()) * 1000) {
    return "robot link recovering after a loss";
  }
  return "";
}

std::optional<daemon::RobotObservation> RsiRobotPort::latest() const {
  const std::lock_guard lock(impl_->mutex);
  return impl_->latest;
}

std::vector<daemon::RobotObservation> RsiRobotPort::history(std::int64_t from_us,
                                                            std::int64_t to_us) const {
  const std::lock_guard lock(impl_->mutex);
  const auto& h = impl_->history;
  const auto first = std::lower_bound(
      h.begin(), h.end(), from_us,
      [](const daemon::RobotObservation& o, std::int64_t t) { return o.t_host_us < t; });
  std::vector<daemon::RobotObservation> out;
  for (auto it = first; it != h.end() && it->t_host_us <= to_us; ++it) out.push_back(*it);
  return out;
}

void RsiRobotPort::move(const kuka::MoveCommand& command, MoveDone done) {
  kuka::MoveCommand cmd = command;
  cmd.tool = options_.tool;
  cmd.base = options_.base;
  kuka::EkiClient::validate(cmd, options_.eki.limits);  // throws EkiCommandRejected
  Impl& m = *impl_;
  Impl::Pending p;
  p.done = std::move(done);
  {
    const std::lock_guard lock(m.mutex);
    p.stop_generation = m.stop_generation;
  }
  bool sent = false;
  if (m.eki_started.load()) {
    try {
      p.future = m.eki->move(cmd);
      sent = true;
    } catch (const kuka::EkiCommandRejected& e) {
      p.ready = daemon::MoveOutcome{daemon::MoveOutcome::Kind::kLinkLost, e.what()};
    }
  } else {
    p.ready = daemon::MoveOutcome{daemon::MoveOutcome::Kind::kLinkLost, "EKI not started"};
  }
  bool thread_running = false;
  {
    const std::lock_guard lock(m.mutex);
    if (sent) ++m.stats.moves_sent;
    if (!sent) ++m.stats.moves_link_lost;
    thread_running = m.thread.joinable() && !m.stop_requested;
    if (thread_running) m.pending.push_back(std::move(p));
  }
  if (!thread_running) {
    // No driver thread to report on: answer now (the port is not running).
    const daemon::MoveOutcome out =
        p.ready ? *p.ready
                : daemon::MoveOutcome{daemon::MoveOutcome::Kind::kLinkLost, "robot port stopped"};
    if (p.done) p.done(out);
  }
}

void RsiRobotPort::stop() {
  Impl& m = *impl_;
  {
    const std::lock_guard lock(m.mutex);
    ++m.stop_generation;
    ++m.stats.stops;
  }
  if (m.eki_started.load() && m.eki->connected()) {
    try {
      (void)m.eki->stop_motion();
    } catch (const kuka::EkiCommandRejected&) {
      // Disconnected in between: the running moves end with kLinkLost instead.
    }
  }
}

}  // namespace cellbench::cell
