#include "cellbench/kuka/eki_client.hpp"

#include <atomic>
#include <boost/asio/connect.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/post.hpp>
#include <boost/asio/steady_timer.hpp>
#include <boost/asio/write.hpp>
#include <cmath>
#include <condition_variable>
#include <deque>
#include <map>
#include <mutex>
#include <sstream>
#include <thread>

#include "cellbench/kuka/xml_record_splitter.hpp"

namespace cellbench::kuka {
namespace {

namespace asio = boost::asio;
using tcp = asio::ip::tcp;

std::string fmt(double v) {
  std::ostringstream o;
  o.imbue(std::locale::classic());
  o << v;
  return o.str();
}

void check_range(const char* what, double v, double lo, double hi, const char* unit) {
  if (!std::isfinite(v) || v < lo || v > hi) {
    throw EkiCommandRejected(std::string(what) + " " + fmt(v) + " " + unit + " outside [" +
                             fmt(lo) + ", " + fmt(hi) + "] " + unit);
  }
}

}  // namespace

void EkiClient::validate(const MoveCommand& c, const MotionLimits& l) {
  check_range("target X", c.target.x_mm, l.x_min_mm, l.x_max_mm, "mm");
  check_range("target Y", c.target.y_mm, l.y_min_mm, l.y_max_mm, "mm");
  check_range("target Z", c.target.z_mm, l.z_min_mm, l.z_max_mm, "mm");
  check_range("target A", c.target.a_deg, -180.0, 180.0, "deg");
  check_range("target B", c.target.b_deg, -180.0, 180.0, "deg");
  check_range("target C", c.target.c_deg, -180.0, 180.0, "deg");
  if (c.type == MotionType::kLin) {
    check_range("LIN velocity", c.velocity, 1e-6, l.max_lin_velocity_mm_s, "mm/s");
    check_range("LIN acceleration", c.acceleration, 1e-6, l.max_lin_acceleration_mm_s2, "mm/s^2");
  } else {
    check_range("PTP velocity", c.velocity, 1e-6, l.max_ptp_velocity_pct, "%");
    check_range("PTP acceleration", c.acceleration, 1e-6, l.max_ptp_acceleration_pct, "%");
  }
  check_range("blending distance", c.blend_mm, 0.0, l.max_blend_mm, "mm");
  if (c.tool < 0 || c.tool > 16) throw EkiCommandRejected("tool number must be 0..16");
  if (c.base < 0 || c.base > 16) throw EkiCommandRejected("base number must be 0..16");
}

struct EkiClient::Impl {
  explicit Impl(EkiClientConfig c) : config(std::move(c)) {}

  struct Pending {
    std::promise<MotionResult> promise;
    EventCallback callback;
  };

  EkiClientConfig config;
  asio::io_context io;
  tcp::socket socket{io};
  asio::steady_timer timer{io};
  std::thread thread;
  std::atomic<bool> is_connected{false};
  std::atomic<bool> stopping{false};
  std::atomic<std::uint32_t> next_id{1};
  std::atomic<std::uint64_t> connect_count{0};
  mutable std::mutex mu;
  mutable std::condition_variable cv;
  double backoff_s = 0.0;
  std::uint64_t generation = 0;  // bumps per connection, so stale handlers do nothing

  // I/O-thread state.
  std::map<std::uint32_t, Pending> pending;
  std::deque<std::string> writes;
  bool writing = false;
  std::array<char, 4096> rx{};
  XmlRecordSplitter splitter;

  void set_connected(bool v) {
    {
      std::lock_guard lk(mu);
      is_connected.store(v);
    }
    cv.notify_all();
  }

  void fail_all(MotionResult::Outcome outcome, const std::string& why) {
    for (auto& [id, p] : pending) {
      MotionResult r;
      r.id = id;
      r.outcome = outcome;
      r.text = why;
      p.promise.set_value(std::move(r));
    }
    pending.clear();
    writes.clear();
    writing = false;
  }

  void connect() {
    if (stopping) return;
    boost::system::error_code ec;
    tcp::resolver resolver(io);
    const auto eps = resolver.resolve(config.host, std::to_string(config.port), ec);
    if (ec) {
      retry();
      return;
    }
    const std::uint64_t gen = ++generation;
    timer.expires_after(std::chrono::duration_cast<asio::steady_timer::duration>(
        std::chrono::duration<double>(config.connect_timeout_s)));
    timer.async_wait([this, gen](boost::system::error_code e) {
      if (!e && gen == generation && !is_connected) {
        boost::system::error_code ignore;
        socket.close(ignore);  // connect timed out: the pending connect fails
      }
    });
    asio::async_connect(socket, eps,
                        [this, gen](boost::system::error_code e, const tcp::endpoint&) {
                          if (gen != generation || stopping) return;
                          timer.cancel();
                          if (e) {
                            boost::system::error_code ignore;
                            socket.close(ignore);
                            retry();
                            return;
                          }
                          socket.set_option(tcp::no_delay(true), e);
                          backoff_s = 0.0;
                          splitter.clear();
                          ++connect_count;
                          set_connected(true);
                          read();
                        });
  }

  void retry() {
    if (stopping) return;
    backoff_s = backoff_s == 0.0 ? config.reconnect_initial_s
                                 : std::min(backoff_s * 2.0, config.reconnect_max_s);
    const std::uint64_t gen = ++generation;
    timer.expires_after(std::chrono::duration_cast<asio::steady_timer::duration>(
        std::chrono::duration<double>(backoff_s)));
    timer.async_wait([this, gen](boost::system::error_code e) {
      if (!e && gen == generation) connect();
    });
  }

  void drop(const std::string& why) {
    boost::system::error_code ignore;
    socket.close(ignore);
    if (is_connected) set_connected(false);
    fail_all(stopping ? MotionResult::kShutdown : MotionResult::kDisconnected, why);
    retry();
  }

  void read() {
    const std::uint64_t gen = generation;
    socket.async_read_some(asio::buffer(rx),
                           [this, gen](boost::system::error_code e, std::size_t n) {
                             if (gen != generation) return;
                             if (e) {
                               drop("EKI connection lost: " + e.message());
                               return;
                             }
                             splitter.append(std::string_view(rx.data(), n));
                             while (auto rec = splitter.next()) handle(*rec);
                             if (splitter.overflowed()) {
                               drop("EKI stream is not XML records or a record exceeds the buffer");
                               return;
                             }
                             read();
                           });
  }

  void handle(const std::string& record) {
    std::string err;
    const auto msg = parse_state(record, &err);
    if (!msg) return;  // unknown records are ignored (and not fatal)
    const auto it = pending.find(msg->id);
    if (it == pending.end()) return;
    if (it->second.callback) it->second.callback(*msg);
    if (msg->event == EkiEvent::kReached || msg->event == EkiEvent::kError) {
      MotionResult r;
      r.id = msg->id;
      r.outcome = msg->event == EkiEvent::kReached ? MotionResult::kReached : MotionResult::kError;
      r.text = msg->text;
      r.last_state = *msg;
      it->second.promise.set_value(std::move(r));
      pending.erase(it);
    }
  }

  void send(std::string text, bool urgent) {
    text += "\r\n";
    if (urgent && !writes.empty()) {
      // Ahead of everything not yet on the wire (the front may be half-written).
      writes.insert(writes.begin() + (writing ? 1 : 0), std::move(text));
    } else if (urgent) {
      writes.push_front(std::move(text));
    } else {
      writes.push_back(std::move(text));
    }
    if (!writing) write_next();
  }

  void write_next() {
    if (writes.empty()) {
      writing = false;
      return;
    }
    writing = true;
    const std::uint64_t gen = generation;
    asio::async_write(socket, asio::buffer(writes.front()),
                      [this, gen](boost::system::error_code e, std::size_t) {
                        if (gen != generation) return;
                        if (e) {
                          drop("EKI write failed: " + e.message());
                          return;
                        }
                        writes.pop_front();
                        write_next();
                      });
  }

  std::future<MotionResult> submit(std::string (*make)(std::uint32_t, const MoveCommand&),
                                   const MoveCommand* cmd, bool urgent, EventCallback cb) {
    if (!is_connected) throw EkiCommandRejected("EKI not connected to the controller");
    const std::uint32_t id = next_id++;
    auto promise = std::make_shared<std::promise<MotionResult>>();
    auto fut = promise->get_future();
    std::string text = make(id, cmd ? *cmd : MoveCommand{});
    asio::post(io,
               [this, id, promise, text = std::move(text), urgent, cb = std::move(cb)]() mutable {
                 if (!is_connected) {
                   MotionResult r;
                   r.id = id;
                   r.outcome = MotionResult::kDisconnected;
                   r.text = "EKI not connected";
                   promise->set_value(std::move(r));
                   return;
                 }
                 pending.emplace(id, Pending{std::move(*promise), std::move(cb)});
                 send(std::move(text), urgent);
               });
    return fut;
  }
};

EkiClient::EkiClient(EkiClientConfig config) : impl_(std::make_shared<Impl>(std::move(config))) {}

EkiClient::~EkiClient() { shutdown(); }

void EkiClient::start() {
  Impl& m = *impl_;
  if (m.thread.joinable()) return;
  m.stopping = false;
  asio::post(m.io, [&m] { m.connect(); });
  m.thread = std::thread([&m] {
    auto guard = asio::make_work_guard(m.io);
    m.io.run();
  });
}

void EkiClient::shutdown() {
  Impl& m = *impl_;
  if (!m.thread.joinable()) return;
  m.stopping = true;
  asio::post(m.io, [&m] {
    ++m.generation;
    m.timer.cancel();
    boost::system::error_code ignore;
    m.socket.close(ignore);
    m.set_connected(false);
    m.fail_all(MotionResult::kShutdown, "EKI client shut down");
    m.io.stop();
  });
  m.thread.join();
  // Anything posted after the stop never ran: resolve it too.
  m.io.restart();
  m.io.poll();
  m.fail_all(MotionResult::kShutdown, "EKI client shut down");
}

bool EkiClient::connected() const { return impl_->is_connected.load(); }

bool EkiClient::wait_connected(double timeout_s) const {
  std::unique_lock lk(impl_->mu);
  return impl_->cv.wait_for(lk, std::chrono::duration<double>(timeout_s),
                            [&] { return impl_->is_connected.load(); });
}

std::uint64_t EkiClient::connects() const { return impl_->connect_count.load(); }

std::future<MotionResult> EkiClient::move(const MoveCommand& cmd, EventCallback on_event) {
  validate(cmd, impl_->config.limits);
  return impl_->submit(&write_move, &cmd, false, std::move(on_event));
}

std::future<MotionResult> EkiClient::stop_motion() {
  return impl_->submit([](std::uint32_t id, const MoveCommand&) { return write_stop(id); }, nullptr,
                       true, {});
}

}  // namespace cellbench::kuka
