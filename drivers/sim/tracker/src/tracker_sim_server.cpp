#include "cellbench/sim_tracker/tracker_sim_server.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <pty.h>
#include <sys/eventfd.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <deque>
#include <mutex>
#include <stdexcept>
#include <thread>
#include <vector>

namespace cellbench::sim_tracker {
namespace {

/// Owns a file descriptor.
class Fd {
 public:
  Fd() = default;
  explicit Fd(int fd) : fd_(fd) {}
  Fd(const Fd&) = delete;
  Fd& operator=(const Fd&) = delete;
  Fd(Fd&& o) noexcept : fd_(o.release()) {}
  Fd& operator=(Fd&& o) noexcept {
    if (this != &o) reset(o.release());
    return *this;
  }
  ~Fd() { reset(); }
  [[nodiscard]] int get() const { return fd_; }
  [[nodiscard]] bool valid() const { return fd_ >= 0; }
  int release() {
    const int f = fd_;
    fd_ = -1;
    return f;
  }
  void reset(int fd = -1) {
    if (fd_ >= 0) ::close(fd_);
    fd_ = fd;
  }

 private:
  int fd_ = -1;
};

std::runtime_error sys_error(const std::string& what) {
  return std::runtime_error(what + ": " + std::strerror(errno));
}

void set_nonblocking(int fd) { ::fcntl(fd, F_SETFL, ::fcntl(fd, F_GETFL) | O_NONBLOCK); }

using Clock = std::chrono::steady_clock;

}  // namespace

struct TrackerSimServer::Impl {
  Link link;
  std::uint16_t port;
  NdiDevice device;
  Clock::time_point t0 = Clock::now();

  Fd listen_fd;
  Fd client_fd;   // TCP client or PTY master
  Fd slave_keep;  // PTY: the simulator keeps the slave open so the host may close and reopen
  Fd wake_fd;
  std::string pty_name;
  std::thread thread;

  mutable std::mutex mutex;  // guards device (faults, counters) and stall_until, stop
  bool stop_requested = false;
  Clock::time_point stall_until{};

  std::string rx;
  struct Pending {
    Clock::time_point due;
    std::string bytes;
    unsigned new_baud;
  };
  std::deque<Pending> pending;

  TimeSource sim_clock;  // empty: host seconds since t0

  Impl(SimTrackerConfig c, std::shared_ptr<const TruthSource> t, Link l, std::uint16_t p,
       TimeSource clock)
      : link(l), port(p), device(std::move(c), std::move(t)), sim_clock(std::move(clock)) {}

  [[nodiscard]] double now_s() const {
    if (sim_clock) return sim_clock();
    return std::chrono::duration<double>(Clock::now() - t0).count();
  }

  void open_link() {
    wake_fd.reset(::eventfd(0, EFD_NONBLOCK));
    if (!wake_fd.valid()) throw sys_error("eventfd");
    if (link == Link::kTcp) {
      listen_fd.reset(::socket(AF_INET, SOCK_STREAM, 0));
      if (!listen_fd.valid()) throw sys_error("socket");
      const int one = 1;
      ::setsockopt(listen_fd.get(), SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
      sockaddr_in a{};
      a.sin_family = AF_INET;
      a.sin_port = htons(port);
      a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
      if (::bind(listen_fd.get(), reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
        throw sys_error("bind 127.0.0.1:" + std::to_string(port));
      }
      if (::listen(listen_fd.get(), 4) != 0) throw sys_error("listen");
      socklen_t len = sizeof a;
      ::getsockname(listen_fd.get(), reinterpret_cast<sockaddr*>(&a), &len);
      port = ntohs(a.sin_port);
    } else {
      int master = -1;
      int slave = -1;
      std::array<char, 128> name{};
      if (::openpty(&master, &slave, name.data(), nullptr, nullptr) != 0)
        throw sys_error("openpty");
      client_fd.reset(master);
      slave_keep.reset(slave);
      pty_name = name.data();
      termios t{};
      ::tcgetattr(slave, &t);
      ::cfmakeraw(&t);
      ::cfsetspeed(&t, B9600);
      ::tcsetattr(slave, TCSANOW, &t);
      const int on = 1;
      if (::ioctl(master, TIOCPKT, &on) != 0) throw sys_error("TIOCPKT");
      set_nonblocking(master);
    }
  }

  void send(const std::string& bytes) {
    if (!client_fd.valid()) return;
    std::size_t off = 0;
    while (off < bytes.size()) {
      // A TCP client that has gone away must not SIGPIPE the process (the simulator runs inside
      // cellbenchd and the tests): send() with MSG_NOSIGNAL; a pty is not a socket, so write().
      ssize_t n = ::send(client_fd.get(), bytes.data() + off, bytes.size() - off, MSG_NOSIGNAL);
      if (n < 0 && errno == ENOTSOCK) {
        n = ::write(client_fd.get(), bytes.data() + off, bytes.size() - off);
      }
      if (n > 0) {
        off += static_cast<std::size_t>(n);
        continue;
      }
      if (n < 0 && errno == EINTR) continue;
      if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) {
        pollfd p{client_fd.get(), POLLOUT, 0};
        if (::poll(&p, 1, 200) > 0) continue;
      }
      return;  // peer gone or not reading: drop the rest, as a UART would
    }
  }

  void handle_bytes(const char* data, std::size_t n) {
    const Clock::time_point now = Clock::now();
    {
      const std::lock_guard lock(mutex);
      if (now < stall_until) return;  // stalled: swallowed
    }
    rx.append(data, n);
    for (;;) {
      const std::size_t cr = rx.find('\r');
      if (cr == std::string::npos) break;
      const std::string line = rx.substr(0, cr);
      rx.erase(0, cr + 1);
      NdiDevice::Reply r;
      {
        const std::lock_guard lock(mutex);
        r = device.command(line, now_s());
      }
      const double latency_s = r.tracking ? device.config().latency_ms * 1e-3 : 0.0;
      pending.push_back({now + std::chrono::duration_cast<Clock::duration>(
                                   std::chrono::duration<double>(latency_s)),
                         std::move(r.bytes), r.new_baud});
    }
    if (rx.size() > 65536) rx.clear();
  }

  void on_break() {
    rx.clear();
    pending.clear();
    std::string reply;
    {
      const std::lock_guard lock(mutex);
      reply = device.on_break();
    }
    pending.push_back({Clock::now(), std::move(reply), 0});
  }

  void flush_due() {
    const Clock::time_point now = Clock::now();
    bool stalled = false;
    {
      const std::lock_guard lock(mutex);
      stalled = now < stall_until;
    }
    while (!pending.empty() && pending.front().due <= now) {
      if (stalled) {
        pending.pop_front();  // the stalled link loses what it owed
        continue;
      }
      send(pending.front().bytes);
      pending.pop_front();
    }
  }

  void run() {
    std::vector<char> buf(8192);
    for (;;) {
      {
        const std::lock_guard lock(mutex);
        if (stop_requested) return;
      }
      std::vector<pollfd> fds;
      fds.push_back({wake_fd.get(), POLLIN, 0});
      if (listen_fd.valid()) fds.push_back({listen_fd.get(), POLLIN, 0});
      if (client_fd.valid()) fds.push_back({client_fd.get(), POLLIN, 0});
      int timeout_ms = 50;
      if (!pending.empty()) {
        const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
                              pending.front().due - Clock::now())
                              .count();
        timeout_ms = static_cast<int>(std::max<long long>(0, std::min<long long>(left, 50)));
      }
      ::poll(fds.data(), static_cast<nfds_t>(fds.size()), timeout_ms);
      for (const auto& p : fds) {
        if (p.revents == 0) continue;
        if (p.fd == listen_fd.get()) {
          Fd c(::accept(listen_fd.get(), nullptr, nullptr));
          if (c.valid()) {
            const int one = 1;
            ::setsockopt(c.get(), IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
            set_nonblocking(c.get());
            client_fd = std::move(c);
            rx.clear();
            pending.clear();
            const std::lock_guard lock(mutex);
            ++device.counters().connections;
          }
        } else if (p.fd == client_fd.get()) {
          const ssize_t n = ::read(client_fd.get(), buf.data(), buf.size());
          if (n > 0 && link == Link::kPty) {
            const auto ctrl = static_cast<unsigned char>(buf[0]);
            if (ctrl == TIOCPKT_DATA) {
              handle_bytes(buf.data() + 1, static_cast<std::size_t>(n - 1));
            } else if ((ctrl & TIOCPKT_FLUSHWRITE) != 0) {
              on_break();
            }
          } else if (n > 0) {
            handle_bytes(buf.data(), static_cast<std::size_t>(n));
          } else if (link == Link::kTcp && (n == 0 || (errno != EAGAIN && errno != EINTR))) {
            client_fd.reset();
          }
        }
      }
      flush_due();
    }
  }
};

TrackerSimServer::TrackerSimServer(SimTrackerConfig config,
                                   std::shared_ptr<const TruthSource> truth, Link link,
                                   std::uint16_t tcp_port, TimeSource now_s)
    : impl_(std::make_unique<Impl>(std::move(config), std::move(truth), link, tcp_port,
                                   std::move(now_s))) {}

TrackerSimServer::~TrackerSimServer() { stop(); }

void TrackerSimServer::start() {
  if (impl_->thread.joinable()) return;
  impl_->open_link();
  impl_->thread = std::thread([this] { impl_->run(); });
}

void TrackerSimServer::stop() {
  {
    const std::lock_guard lock(impl_->mutex);
    impl_->stop_requested = true;
  }
  if (impl_->wake_fd.valid()) {
    const std::uint64_t one = 1;
    [[maybe_unused]] const ssize_t n = ::write(impl_->wake_fd.get(), &one, sizeof one);
  }
  if (impl_->thread.joinable()) impl_->thread.join();
  // A stopped simulator is a dead device: connections reset, the pty hangs up.
  impl_->client_fd.reset();
  impl_->listen_fd.reset();
  impl_->slave_keep.reset();
}

std::uint16_t TrackerSimServer::tcp_port() const { return impl_->port; }

std::string TrackerSimServer::pty_path() const { return impl_->pty_name; }

void TrackerSimServer::inject(const SimFault& fault) {
  const std::lock_guard lock(impl_->mutex);
  if (fault.kind == SimFault::Kind::kStall) {
    impl_->stall_until = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                            std::chrono::duration<double>(fault.duration_s));
    ++impl_->device.counters().stalls;
  } else {
    impl_->device.inject(fault, impl_->now_s());
  }
}

SimTrackerCounters TrackerSimServer::counters() const {
  const std::lock_guard lock(impl_->mutex);
  SimTrackerCounters c = impl_->device.counters();
  c.baud = impl_->device.baud();
  return c;
}

}  // namespace cellbench::sim_tracker
