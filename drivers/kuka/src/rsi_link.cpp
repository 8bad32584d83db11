#include "cellbench/kuka/rsi_link.hpp"

#include <poll.h>
#include <pthread.h>
#include <sched.h>
#include <spdlog/spdlog.h>
#include <sys/mman.h>

#include <atomic>
#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/udp.hpp>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <thread>

#include "cellbench/kuka/rsi_parser.hpp"
#include "cellbench/kuka/spsc_ring.hpp"

namespace cellbench::kuka {
namespace {

namespace asio = boost::asio;
using udp = asio::ip::udp;

std::int64_t monotonic_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

// Correction hand-off from the consumer to the reply thread: a seqlock over atomics, so the
// reply thread never waits and never sees a half-written request.
class CorrectionSlot {
 public:
  void store(const std::array<double, 6>& v) {
    const std::uint32_t s = seq_.load(std::memory_order_relaxed);
    seq_.store(s + 1, std::memory_order_relaxed);
    std::atomic_thread_fence(std::memory_order_release);
    for (std::size_t i = 0; i < 6; ++i) values_[i].store(v[i], std::memory_order_relaxed);
    seq_.store(s + 2, std::memory_order_release);
  }
  // Returns false (keeping `out`) if a write was in progress; the next cycle picks it up.
  bool load(std::array<double, 6>& out) const {
    const std::uint32_t s0 = seq_.load(std::memory_order_acquire);
    if (s0 & 1u) return false;
    std::array<double, 6> tmp;
    for (std::size_t i = 0; i < 6; ++i) tmp[i] = values_[i].load(std::memory_order_relaxed);
    std::atomic_thread_fence(std::memory_order_acquire);
    if (seq_.load(std::memory_order_relaxed) != s0) return false;
    out = tmp;
    return true;
  }

 private:
  std::atomic<std::uint32_t> seq_{0};
  std::array<std::atomic<double>, 6> values_{};
};

}  // namespace

struct RsiLink::Impl {
  explicit Impl(RsiLinkConfig c)
      : config(std::move(c)), writer(config.writer), limiter(config.limits) {}

  RsiLinkConfig config;
  RsiWriter writer;
  CorrectionLimiter limiter;
  asio::io_context io;
  udp::socket socket{io};
  std::thread thread;
  std::atomic<bool> stop_requested{false};
  std::atomic<bool> running{false};
  std::uint16_t port = 0;

  SpscRing<RsiState, kRingCapacity> ring;
  CorrectionSlot correction;
  std::atomic<bool> stop_flag{false};
  std::atomic<std::uint64_t> heartbeat{0};
  std::atomic<std::int64_t> stall_ns{0};  // debug_stall(): sleep this long, then clear

  // Statistics: written by the reply thread only, read by anyone.
  std::atomic<std::uint64_t> cycles{0}, late{0}, malformed{0}, overflow{0}, send_errors{0},
      clamped{0};
  std::atomic<std::int64_t> last_delay{0};
  std::atomic<double> period_mean_us{0.0}, period_jitter_us{0.0};
  LatencyHistogram latency;

  // Reply-thread state, allocated once.
  std::unique_ptr<std::array<char, 65536>> rx = std::make_unique<std::array<char, 65536>>();
  std::array<char, RsiWriter::kMaxReply> tx{};
  RsiState state;

  static void bump(std::atomic<std::uint64_t>& a) {
    a.store(a.load(std::memory_order_relaxed) + 1, std::memory_order_relaxed);
  }

  void run() {
    const int fd = socket.native_handle();
    udp::endpoint from;
    std::array<double, 6> requested{};
    std::int64_t prev_rx_ns = 0;
    std::uint64_t prev_ipoc = 0;
    bool have_prev = false;
    std::int64_t prev_delay = 0;
    double n_periods = 0.0, mean_period = 0.0, m2 = 0.0;
    std::uint64_t min_step = ~std::uint64_t{0};

    while (!stop_requested.load(std::memory_order_relaxed)) {
      bump(heartbeat);
      if (const std::int64_t stall = stall_ns.load(std::memory_order_relaxed); stall > 0) {
        stall_ns.store(0, std::memory_order_relaxed);
        std::this_thread::sleep_for(std::chrono::nanoseconds(stall));
      }
      pollfd pfd{fd, POLLIN, 0};
      // The wait is bounded so that stop() is honoured within 50 ms.
      const int pr = ::poll(&pfd, 1, 50);
      if (pr <= 0) continue;
      boost::system::error_code ec;
      const std::size_t n = socket.receive_from(asio::buffer(*rx), from, 0, ec);
      if (ec) continue;  // would_block after a spurious wakeup, or ICMP refusal
      const std::int64_t t_rx = monotonic_ns();
      state.t_host_ns = t_rx;
      const RsiParseStatus st = RsiParser::parse(std::string_view(rx->data(), n), state);
      if (st != RsiParseStatus::kOk) {
        bump(malformed);
        continue;
      }
      correction.load(requested);
      bool hit = false;
      const auto& corr = limiter.step(requested, &hit);
      const std::size_t len =
          writer.write(state.ipoc, corr, stop_flag.load(std::memory_order_relaxed), tx);
      socket.send_to(asio::buffer(tx.data(), len), from, 0, ec);
      const std::int64_t t_tx = monotonic_ns();
      if (ec) bump(send_errors);
      latency.record(static_cast<double>(t_tx - t_rx) * 1e-3);
      if (hit) bump(clamped);

      if (state.has(RsiState::kDelay)) {
        if (state.delay > prev_delay) {
          late.store(late.load(std::memory_order_relaxed) +
                         static_cast<std::uint64_t>(state.delay - prev_delay),
                     std::memory_order_relaxed);
        }
        prev_delay = state.delay;
        last_delay.store(state.delay, std::memory_order_relaxed);
      }
      if (have_prev && state.ipoc > prev_ipoc) {
        // Jitter over consecutive datagrams only (IPOC step = the cycle); a lost datagram's
        // doubled interval is not jitter. Independent of any simulator time scale.
        const std::uint64_t step = state.ipoc - prev_ipoc;
        if (step < min_step) {
          min_step = step;
          n_periods = 0.0;
          mean_period = 0.0;
          m2 = 0.0;
        }
        if (step == min_step) {
          const double period_us = static_cast<double>(t_rx - prev_rx_ns) * 1e-3;
          n_periods += 1.0;
          const double d = period_us - mean_period;
          mean_period += d / n_periods;
          m2 += d * (period_us - mean_period);
          period_mean_us.store(mean_period, std::memory_order_relaxed);
          period_jitter_us.store(std::sqrt(m2 / n_periods), std::memory_order_relaxed);
        }
      }
      have_prev = true;
      prev_rx_ns = t_rx;
      prev_ipoc = state.ipoc;
      if (!ring.try_push(state)) bump(overflow);
      bump(cycles);
    }
  }
};

RsiLink::RsiLink(RsiLinkConfig config) : impl_(std::make_unique<Impl>(std::move(config))) {}

RsiLink::~RsiLink() { stop(); }

void RsiLink::start() {
  if (impl_->running.load()) return;
  Impl& m = *impl_;
  boost::system::error_code ec;
  const auto addr = asio::ip::make_address(m.config.bind_host, ec);
  if (ec)
    throw std::runtime_error("RSI bind address '" + m.config.bind_host + "' is not an IP address");
  const udp::endpoint ep(addr, m.config.bind_port);
  m.socket.open(ep.protocol(), ec);
  if (!ec) m.socket.bind(ep, ec);
  if (ec) {
    m.socket.close();
    throw std::runtime_error("RSI: cannot bind UDP " + m.config.bind_host + ":" +
                             std::to_string(m.config.bind_port) + ": " + ec.message());
  }
  m.socket.non_blocking(true);
  m.port = m.socket.local_endpoint().port();
  if (m.config.lock_memory) {
    if (::mlockall(MCL_CURRENT | MCL_FUTURE) != 0) {
      spdlog::warn("RSI: mlockall not permitted ({}); running with pageable memory",
                   std::strerror(errno));
    } else {
      spdlog::info("RSI: memory locked (mlockall)");
    }
  }
  m.stop_requested.store(false);
  m.thread = std::thread([&m] { m.run(); });
  if (m.config.realtime) {
    sched_param sp{};
    sp.sched_priority = m.config.realtime_priority;
    const int rc = ::pthread_setschedparam(m.thread.native_handle(), SCHED_FIFO, &sp);
    if (rc != 0) {
      spdlog::warn(
          "RSI: SCHED_FIFO priority {} not permitted ({}); reply thread runs SCHED_OTHER "
          "(grant CAP_SYS_NICE or LimitRTPRIO in the systemd unit)",
          m.config.realtime_priority, std::strerror(rc));
    } else {
      spdlog::info("RSI: reply thread runs SCHED_FIFO priority {}", m.config.realtime_priority);
    }
  }
  m.running.store(true);
}

void RsiLink::stop() {
  Impl& m = *impl_;
  m.stop_requested.store(true);
  if (m.thread.joinable()) m.thread.join();
  boost::system::error_code ec;
  m.socket.close(ec);
  m.running.store(false);
}

bool RsiLink::running() const { return impl_->running.load(); }
std::uint64_t RsiLink::heartbeat() const {
  return impl_->heartbeat.load(std::memory_order_relaxed);
}
void RsiLink::debug_stall(double seconds) {
  impl_->stall_ns.store(static_cast<std::int64_t>(seconds * 1e9), std::memory_order_relaxed);
}
std::uint16_t RsiLink::local_port() const { return impl_->port; }
bool RsiLink::try_pop(RsiState& out) { return impl_->ring.try_pop(out); }
void RsiLink::set_correction(const std::array<double, 6>& requested) {
  impl_->correction.store(requested);
}
void RsiLink::set_stop(bool stop) { impl_->stop_flag.store(stop); }

RsiLinkStats RsiLink::stats() const {
  const Impl& m = *impl_;
  RsiLinkStats s;
  s.cycles = m.cycles.load(std::memory_order_relaxed);
  s.late = m.late.load(std::memory_order_relaxed);
  s.malformed = m.malformed.load(std::memory_order_relaxed);
  s.ring_overflow = m.overflow.load(std::memory_order_relaxed);
  s.send_errors = m.send_errors.load(std::memory_order_relaxed);
  s.clamped = m.clamped.load(std::memory_order_relaxed);
  s.last_delay = m.last_delay.load(std::memory_order_relaxed);
  s.period_mean_us = m.period_mean_us.load(std::memory_order_relaxed);
  s.period_jitter_us = m.period_jitter_us.load(std::memory_order_relaxed);
  s.latency = m.latency.percentiles();
  return s;
}

}  // namespace cellbench::kuka
