#include "cellbench/sim_krc/rsi_sender.hpp"

#include <poll.h>
#include <pthread.h>
#include <sched.h>
#include <sys/socket.h>
#include <time.h>

#include <atomic>
#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/udp.hpp>
#include <charconv>
#include <condition_variable>
#include <cstdio>
#include <cstring>
#include <mutex>
#include <pugixml.hpp>
#include <stdexcept>
#include <thread>

namespace cellbench::sim_krc {

std::string_view to_string(RsiSenderState s) {
  switch (s) {
    case RsiSenderState::kIdle:
      return "idle";
    case RsiSenderState::kRunning:
      return "running";
    case RsiSenderState::kTimeout:
      return "RSITimeout";
    case RsiSenderState::kStoppedByStop:
      return "stopped by Stop";
    case RsiSenderState::kStopped:
      return "stopped";
  }
  return "unknown";
}

namespace {

namespace asio = boost::asio;
using udp = asio::ip::udp;
using Steady = std::chrono::steady_clock;

constexpr const char* kCart[6] = {"X", "Y", "Z", "A", "B", "C"};
constexpr const char* kAxes[6] = {"A1", "A2", "A3", "A4", "A5", "A6"};

int index_in(const std::string& attr, const char* const* names) {
  for (int i = 0; i < 6; ++i) {
    if (attr == names[i]) return i;
  }
  return -1;
}

// One RECEIVE channel as the ETHERNET object sees it.
struct Channel {
  std::string element;    // "RKorr"
  std::string attribute;  // "X", or empty for element text
  bool holdon = false;
  bool is_bool = false;
  double value = 0.0;
  int cart_index = -1;
  int axis_index = -1;
  bool is_stop = false;
};

void put_fixed(std::string& s, double v, int decimals) {
  char buf[64];
  if (v == 0.0) v = 0.0;
  const auto [p, ec] = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::fixed, decimals);
  s.append(buf, ec == std::errc() ? static_cast<std::size_t>(p - buf) : 0);
}

}  // namespace

struct RsiSender::Impl {
  Impl(RsiSenderConfig c, const SimClock& clk, SampleFn fn)
      : config(std::move(c)), clock(clk), sample(std::move(fn)) {
    if (config.cycle_ms <= 0) throw std::invalid_argument("RSI cycle must be > 0 ms");
    if (config.timeout_cycles < 0) throw std::invalid_argument("RSI Timeout must be >= 0");
    if (config.precision < 1 || config.precision > 32) {
      throw std::invalid_argument("RSI Precision must be 1..32");
    }
    for (const auto& e : config.ethernet.receive) {
      Channel ch;
      if (e.indx == "INTERNAL") continue;  // DEF_EStr, DEF_Tech.T2: shown, not wired
      const auto dot = e.tag.find('.');
      ch.element = dot == std::string::npos ? e.tag : e.tag.substr(0, dot);
      ch.attribute = dot == std::string::npos ? std::string() : e.tag.substr(dot + 1);
      ch.holdon = e.holdon;
      ch.is_bool = e.type == "BOOL";
      if (!ch.attribute.empty()) {
        ch.cart_index = index_in(ch.attribute, kCart);
        ch.axis_index = index_in(ch.attribute, kAxes);
      } else if (ch.element == "Stop") {
        ch.is_stop = true;
      }
      channels.push_back(std::move(ch));
    }
    datagram.reserve(4096);
  }

  RsiSenderConfig config;
  const SimClock& clock;
  SampleFn sample;
  std::vector<Channel> channels;

  asio::io_context io;
  udp::socket socket{io};
  std::thread thread;
  std::atomic<bool> stop_requested{false};

  mutable std::mutex mu;
  mutable std::condition_variable cv;
  RsiSenderState state = RsiSenderState::kIdle;
  std::string message;
  RsiSenderCounters counters;
  std::uint64_t last_ipoc = 0;
  std::array<double, 6> axis_corr{};
  std::array<double, 6> cart_corr{};
  kuka::LatencyHistogram latency;

  std::string datagram;
  std::array<char, 65536> rx{};

  void build(std::uint64_t ipoc, std::int64_t delay, const RsiRobotSample& s) {
    const int prec = config.precision;
    datagram.assign("<Rob Type=\"KUKA\">");
    const auto six = [&](const char* el, const char* const* names, const std::array<double, 6>& v) {
      datagram += '<';
      datagram += el;
      for (std::size_t i = 0; i < 6; ++i) {
        datagram += ' ';
        datagram += names[i];
        datagram += "=\"";
        put_fixed(datagram, v[i], prec);
        datagram += '"';
      }
      datagram += "/>";
    };
    static constexpr const char* kExt[6] = {"E1", "E2", "E3", "E4", "E5", "E6"};
    std::array<double, 6> ai = s.ai_pos_deg;
    std::array<double, 6> rist = s.r_ist.as_array();
    for (std::size_t i = 0; i < 6; ++i) {
      ai[i] += axis_corr[i];
      rist[i] += cart_corr[i];
    }
    const auto& send = config.ethernet.send;
    for (std::size_t k = 0; k < send.size(); ++k) {
      const std::string& tag = send[k].tag;
      if (tag == "DEF_RIst") {
        six("RIst", kCart, rist);
      } else if (tag == "DEF_RSol") {
        six("RSol", kCart, s.r_sol.as_array());
      } else if (tag == "DEF_AIPos") {
        six("AIPos", kAxes, ai);
      } else if (tag == "DEF_ASPos") {
        six("ASPos", kAxes, s.as_pos_deg);
      } else if (tag == "DEF_EIPos") {
        six("EIPos", kExt, {});
      } else if (tag == "DEF_ESPos") {
        six("ESPos", kExt, {});
      } else if (tag == "DEF_MACur") {
        six("MACur", kAxes, {});
      } else if (tag == "DEF_Delay") {
        datagram += "<Delay D=\"";
        datagram += std::to_string(delay);
        datagram += "\"/>";
      } else if (tag.rfind("DEF_Tech.", 0) == 0) {
        const std::string p = tag.substr(9);  // "C1" -> C11..C110
        datagram += "<Tech";
        for (int i = 1; i <= 10; ++i) {
          datagram += (i == 7 && config.tech_double_space) ? "  " : " ";
          datagram += p + std::to_string(i) + "=\"";
          put_fixed(datagram, 0.0, prec);
          datagram += '"';
        }
        datagram += "/>";
      } else if (tag.rfind("DEF_", 0) == 0) {
        continue;  // other internal values are not simulated
      } else {
        const auto dot = tag.find('.');
        const bool is_double = send[k].type == "DOUBLE";
        const auto value = [&](std::string& d) {
          if (is_double) {
            put_fixed(d, 0.0, prec);
          } else {
            d += '0';
          }
        };
        if (dot == std::string::npos) {
          datagram += '<' + tag + '>';
          value(datagram);
          datagram += "</" + tag + '>';
        } else {
          // Consecutive dotted tags with the same element become one element's attributes.
          const std::string el = tag.substr(0, dot);
          datagram += '<' + el;
          std::size_t j = k;
          for (; j < send.size() && send[j].tag.rfind(el + ".", 0) == 0; ++j) {
            datagram += ' ' + send[j].tag.substr(dot + 1) + "=\"";
            value(datagram);
            datagram += '"';
          }
          datagram += "/>";
          k = j - 1;
        }
      }
    }
    datagram += "<IPOC>";
    datagram += std::to_string(ipoc);
    datagram += "</IPOC></Rob>\n";
  }

  // Checks a reply; returns true if it is the on-time answer to `expected_ipoc`.
  bool accept_reply(std::size_t n, std::uint64_t expected_ipoc, bool& stop_edge,
                    std::uint64_t& reply_ipoc) {
    pugi::xml_document doc;
    if (!doc.load_buffer(rx.data(), n)) {
      std::lock_guard lk(mu);
      ++counters.malformed;
      return false;
    }
    const pugi::xml_node sen = doc.child("Sen");
    const pugi::xml_node ipoc_node = sen.child("IPOC");
    const std::string ipoc_text = ipoc_node.text().get();
    std::uint64_t ipoc = 0;
    const auto [p, ec] =
        std::from_chars(ipoc_text.data(), ipoc_text.data() + ipoc_text.size(), ipoc);
    if (!sen || !ipoc_node || ec != std::errc() || p != ipoc_text.data() + ipoc_text.size()) {
      std::lock_guard lk(mu);
      ++counters.malformed;
      return false;
    }
    reply_ipoc = ipoc;
    if (config.ethernet.sentype != sen.attribute("Type").value()) {
      std::lock_guard lk(mu);
      ++counters.wrong_type;
      return false;
    }
    if (ipoc != expected_ipoc) {
      std::lock_guard lk(mu);
      ++counters.stale;
      return false;
    }
    std::lock_guard lk(mu);
    for (Channel& ch : channels) {
      const pugi::xml_node el = sen.child(ch.element.c_str());
      if (!el) continue;
      double v = 0.0;
      if (ch.attribute.empty()) {
        v = el.text().as_double();
      } else {
        const auto a = el.attribute(ch.attribute.c_str());
        if (!a) continue;
        v = a.as_double();
      }
      if (ch.is_stop) {
        if (v != 0.0 && ch.value == 0.0) stop_edge = true;  // rising edge
      }
      if (ch.cart_index >= 0 || ch.axis_index >= 0) {
        const double lim = config.correction_limit;
        if (v > lim || v < -lim) {
          v = v > lim ? lim : -lim;  // RSI limits clamp silently
          ++counters.clamped;
        }
      }
      ch.value = v;
    }
    publish_corrections();
    return true;
  }

  void publish_corrections() {  // mu held
    axis_corr = {};
    cart_corr = {};
    for (const Channel& ch : channels) {
      if (ch.cart_index >= 0 && ch.axis_index < 0) {
        cart_corr[static_cast<std::size_t>(ch.cart_index)] = ch.value;
      }
      if (ch.axis_index >= 0) axis_corr[static_cast<std::size_t>(ch.axis_index)] = ch.value;
    }
  }

  static std::int64_t realtime_ns() {
    timespec ts{};
    ::clock_gettime(CLOCK_REALTIME, &ts);
    return static_cast<std::int64_t>(ts.tv_sec) * 1000000000 + ts.tv_nsec;
  }

  // One datagram without blocking, with its kernel arrival time; -1 when none is queued.
  ssize_t receive(int fd, std::int64_t& arrival_rt) {
    iovec iov{rx.data(), rx.size()};
    alignas(cmsghdr) char control[CMSG_SPACE(sizeof(timespec))];
    msghdr msg{};
    msg.msg_iov = &iov;
    msg.msg_iovlen = 1;
    msg.msg_control = control;
    msg.msg_controllen = sizeof control;
    const ssize_t n = ::recvmsg(fd, &msg, MSG_DONTWAIT);
    if (n < 0) return -1;
    arrival_rt = realtime_ns();
    for (cmsghdr* c = CMSG_FIRSTHDR(&msg); c != nullptr; c = CMSG_NXTHDR(&msg, c)) {
      if (c->cmsg_level == SOL_SOCKET && c->cmsg_type == SCM_TIMESTAMPNS) {
        timespec ts{};
        std::memcpy(&ts, CMSG_DATA(c), sizeof ts);
        arrival_rt = static_cast<std::int64_t>(ts.tv_sec) * 1000000000 + ts.tv_nsec;
      }
    }
    return n;
  }

  void finish(RsiSenderState s, std::string msg) {
    std::lock_guard lk(mu);
    state = s;
    message = std::move(msg);
    cv.notify_all();
  }

  void run() {
    const int fd = socket.native_handle();
    const udp::endpoint target(asio::ip::make_address(config.ethernet.ip_number),
                               config.ethernet.port);
    const auto period = std::chrono::duration_cast<Steady::duration>(
        std::chrono::duration<double>(config.cycle_ms * 1e-3 / clock.time_scale()));
    const Steady::time_point start = Steady::now();
    std::uint64_t ipoc = config.first_ipoc;
    std::int64_t delay = 0;
    std::uint64_t late_total = 0;
    bool replied = false;
    bool sent_on_time = true;
    bool stop_edge = false;
    std::uint64_t prev_ipoc = 0;
    std::int64_t prev_sent_rt = 0;
    boost::system::error_code ec;
    if (config.empty_first_frame) {
      socket.send_to(asio::buffer("<Rob Type=\"KUKA\"></Rob>", 23), target, 0, ec);
    }
    for (std::uint64_t k = 0; !stop_requested.load(); ++k) {
      const Steady::time_point tick = start + period * static_cast<Steady::rep>(k);
      if (k > 0 && !config.ethernet.only_send) {
        if (replied) {
          delay = 0;
          std::lock_guard lk(mu);
          ++counters.on_time;
        } else {
          ++delay;
          ++late_total;
          std::lock_guard lk(mu);
          ++counters.late;
          if (sent_on_time) ++counters.late_sent_on_time;
          counters.max_delay =
              std::max<std::uint64_t>(counters.max_delay, static_cast<std::uint64_t>(delay));
          for (Channel& ch : channels) {
            if (!ch.holdon) ch.value = 0.0;  // HOLDON=0 resets the channel
          }
          publish_corrections();
        }
        const std::uint64_t count =
            config.timeout_counts_total ? late_total : static_cast<std::uint64_t>(delay);
        if (count > static_cast<std::uint64_t>(config.timeout_cycles)) {
          finish(RsiSenderState::kTimeout,
                 "KSS29002 Signal flow (running): Object ETHERNET1 returns error RSITimeout (" +
                     std::to_string(count) + " late cycles, Timeout " +
                     std::to_string(config.timeout_cycles) + ")");
          return;
        }
      }
      if (stop_edge) {
        finish(RsiSenderState::kStoppedByStop, "RSI_MOVECORR ended by Stop (rising edge)");
        return;
      }
      const RsiRobotSample s = sample(clock.to_sim_s(tick));
      build(ipoc, delay, s);
      // Timestamps just before the send: a responder of higher priority may answer before
      // send_to returns.
      const Steady::time_point t_sent = Steady::now();
      const std::int64_t sent_rt = realtime_ns();
      socket.send_to(asio::buffer(datagram), target, 0, ec);
      sent_on_time = t_sent - tick <= period / 10;
      if (t_sent - tick > period / 2) {
        std::lock_guard lk(mu);
        ++counters.overruns;
      }
      {
        std::lock_guard lk(mu);
        ++counters.sent;
        last_ipoc = ipoc;
      }
      replied = false;
      const Steady::time_point next_tick = tick + period;
      const std::int64_t next_tick_rt =
          sent_rt +
          std::chrono::duration_cast<std::chrono::nanoseconds>(next_tick - t_sent).count();
      // Replies are judged by their kernel arrival time (SO_TIMESTAMPNS), so that this thread's
      // own wake-up delay neither makes an on-time reply late nor shows up as reply latency.
      const auto drain = [&] {
        for (;;) {
          std::int64_t arrival_rt = 0;
          const ssize_t n = receive(fd, arrival_rt);
          if (n < 0) return;
          if (config.ethernet.only_send) continue;
          std::uint64_t reply_ipoc = 0;
          const bool match = accept_reply(static_cast<std::size_t>(n), ipoc, stop_edge, reply_ipoc);
          if (match && !replied) {
            latency.record(static_cast<double>(arrival_rt - sent_rt) * 1e-3);
            if (arrival_rt <= next_tick_rt) {
              replied = true;
            } else {
              std::lock_guard lk(mu);
              ++counters.stale;  // arrived after the tick: counts as late
            }
          } else if (!match && reply_ipoc == prev_ipoc && prev_sent_rt != 0) {
            latency.record(static_cast<double>(arrival_rt - prev_sent_rt) * 1e-3);
          }
        }
      };
      for (;;) {
        const auto now = Steady::now();
        if (now >= next_tick || stop_requested.load()) {
          drain();
          break;
        }
        const auto left_ns =
            std::chrono::duration_cast<std::chrono::nanoseconds>(next_tick - now).count();
        timespec ts{static_cast<time_t>(left_ns / 1000000000),
                    static_cast<long>(left_ns % 1000000000)};
        pollfd pfd{fd, POLLIN, 0};
        if (::ppoll(&pfd, 1, &ts, nullptr) > 0) drain();
      }
      prev_ipoc = replied ? 0 : ipoc;  // a late reply to this IPOC still shows its latency
      prev_sent_rt = sent_rt;
      ipoc += static_cast<std::uint64_t>(config.cycle_ms);
    }
    finish(RsiSenderState::kStopped, "RSI_OFF");
  }
};

RsiSender::RsiSender(RsiSenderConfig config, const SimClock& clock, SampleFn sample)
    : impl_(std::make_unique<Impl>(std::move(config), clock, std::move(sample))) {}

RsiSender::~RsiSender() { stop(); }

void RsiSender::start() {
  Impl& m = *impl_;
  if (m.thread.joinable()) return;
  boost::system::error_code ec;
  const auto addr = asio::ip::make_address(m.config.ethernet.ip_number, ec);
  if (ec) {
    throw std::runtime_error("RSI IP_NUMBER '" + m.config.ethernet.ip_number +
                             "' is not an IP address");
  }
  m.socket.open(addr.is_v6() ? udp::v6() : udp::v4());
  m.socket.bind(udp::endpoint(addr.is_v6() ? udp::v6() : udp::v4(), 0));  // ephemeral port
  m.socket.non_blocking(true);
  const int on = 1;
  ::setsockopt(m.socket.native_handle(), SOL_SOCKET, SO_TIMESTAMPNS, &on, sizeof on);
  {
    std::lock_guard lk(m.mu);
    m.state = RsiSenderState::kRunning;
  }
  m.stop_requested.store(false);
  m.thread = std::thread([&m] { m.run(); });
  if (m.config.realtime) {
    sched_param sp{};
    sp.sched_priority = 80;
    if (::pthread_setschedparam(m.thread.native_handle(), SCHED_FIFO, &sp) != 0) {
      std::fprintf(stderr, "sim RSI sender: SCHED_FIFO not permitted, running SCHED_OTHER\n");
    }
  }
}

void RsiSender::stop() {
  Impl& m = *impl_;
  m.stop_requested.store(true);
  if (m.thread.joinable()) m.thread.join();
  boost::system::error_code ec;
  m.socket.close(ec);
}

RsiSenderState RsiSender::state() const {
  std::lock_guard lk(impl_->mu);
  return impl_->state;
}
std::string RsiSender::message() const {
  std::lock_guard lk(impl_->mu);
  return impl_->message;
}
RsiSenderCounters RsiSender::counters() const {
  std::lock_guard lk(impl_->mu);
  return impl_->counters;
}
kuka::LatencyPercentiles RsiSender::reply_latency() const { return impl_->latency.percentiles(); }
const kuka::LatencyHistogram& RsiSender::reply_histogram() const { return impl_->latency; }
std::uint64_t RsiSender::last_ipoc() const {
  std::lock_guard lk(impl_->mu);
  return impl_->last_ipoc;
}
std::array<double, 6> RsiSender::axis_correction() const {
  std::lock_guard lk(impl_->mu);
  return impl_->axis_corr;
}
std::array<double, 6> RsiSender::cartesian_correction() const {
  std::lock_guard lk(impl_->mu);
  return impl_->cart_corr;
}
bool RsiSender::wait_until_finished(double timeout_s) const {
  std::unique_lock lk(impl_->mu);
  return impl_->cv.wait_for(lk, std::chrono::duration<double>(timeout_s),
                            [&] { return impl_->state != RsiSenderState::kRunning; });
}

}  // namespace cellbench::sim_krc
