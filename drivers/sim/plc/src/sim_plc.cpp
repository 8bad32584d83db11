#include "cellbench/sim_plc/sim_plc.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <modbus.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>

namespace cellbench::sim_plc {
namespace {

constexpr int kTableSize = 65536;

void check_address(int address) {
  if (address < 0 || address >= kTableSize) {
    throw std::out_of_range("SimPlc: address " + std::to_string(address) + " not in 0..65535");
  }
}

}  // namespace

struct SimPlc::Impl {
  modbus_t* ctx = nullptr;
  modbus_mapping_t* map = nullptr;
  Impl() = default;
  Impl(const Impl&) = delete;
  Impl& operator=(const Impl&) = delete;
  ~Impl() {
    if (map != nullptr) modbus_mapping_free(map);
    if (ctx != nullptr) modbus_free(ctx);
  }
};

SimPlc::SimPlc(SimPlcConfig config) : impl_(std::make_unique<Impl>()), config_(std::move(config)) {
  impl_->map = modbus_mapping_new(kTableSize, kTableSize, 0, 0);
  if (impl_->map == nullptr) throw std::runtime_error("SimPlc: cannot allocate the tables");
  for (const int a : config_.closed_inputs) {
    check_address(a);
    impl_->map->tab_input_bits[a] = 1;
  }
  port_ = config_.port;
}

SimPlc::~SimPlc() { stop(); }

void SimPlc::start() {
  std::lock_guard lock(mutex_);
  if (thread_.joinable()) return;
  // libmodbus' modbus_tcp_listen() cannot report an ephemeral port; bind the socket here.
  const int fd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd < 0) throw std::runtime_error(std::string("SimPlc: socket: ") + std::strerror(errno));
  const int one = 1;
  ::setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<std::uint16_t>(port_));
  if (::inet_pton(AF_INET, config_.bind.c_str(), &addr.sin_addr) != 1) {
    ::close(fd);
    throw std::runtime_error("SimPlc: bind address is not IPv4: " + config_.bind);
  }
  if (::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0 || ::listen(fd, 8) != 0) {
    const std::string err = std::strerror(errno);
    ::close(fd);
    throw std::runtime_error("SimPlc: cannot listen on " + config_.bind + ":" +
                             std::to_string(port_) + ": " + err);
  }
  socklen_t len = sizeof addr;
  ::getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &len);
  port_ = ntohs(addr.sin_port);
  if (impl_->ctx == nullptr) {
    impl_->ctx = modbus_new_tcp(config_.bind.c_str(), port_);
    if (impl_->ctx == nullptr) {
      ::close(fd);
      throw std::runtime_error("SimPlc: cannot create the libmodbus context");
    }
  }
  int pipe_fds[2];
  if (::pipe2(pipe_fds, O_CLOEXEC | O_NONBLOCK) != 0) {
    ::close(fd);
    throw std::runtime_error(std::string("SimPlc: pipe: ") + std::strerror(errno));
  }
  wake_write_ = pipe_fds[1];
  const int wake_read = pipe_fds[0];
  thread_ = std::thread([this, fd, wake_read] { serve(fd, wake_read); });
}

void SimPlc::stop() {
  std::thread t;
  {
    std::lock_guard lock(mutex_);
    if (!thread_.joinable()) return;
    quit_ = true;
    const char c = 'q';
    [[maybe_unused]] const auto n = ::write(wake_write_, &c, 1);
    t = std::move(thread_);
  }
  t.join();
  std::lock_guard lock(mutex_);
  ::close(wake_write_);
  wake_write_ = -1;
  quit_ = false;
  drop_ = false;
}

bool SimPlc::running() const {
  std::lock_guard lock(mutex_);
  return thread_.joinable();
}

int SimPlc::port() const {
  std::lock_guard lock(mutex_);
  return port_;
}

void SimPlc::serve(int listen_fd, int wake_fd) {
  std::vector<int> clients;
  std::vector<std::uint8_t> query(MODBUS_TCP_MAX_ADU_LENGTH);
  for (;;) {
    std::vector<pollfd> fds;
    fds.push_back({wake_fd, POLLIN, 0});
    fds.push_back({listen_fd, POLLIN, 0});
    for (const int c : clients) fds.push_back({c, POLLIN, 0});
    if (::poll(fds.data(), fds.size(), -1) < 0) {
      if (errno == EINTR) continue;
      break;
    }
    if ((fds[0].revents & POLLIN) != 0) {
      char buf[16];
      while (::read(wake_fd, buf, sizeof buf) > 0) {
      }
      std::lock_guard lock(mutex_);
      if (quit_) break;
      if (drop_) {
        for (const int c : clients) ::close(c);
        clients.clear();
        drop_ = false;
      }
      continue;  // the poll set is stale
    }
    if ((fds[1].revents & POLLIN) != 0) {
      const int c = ::accept4(listen_fd, nullptr, nullptr, SOCK_CLOEXEC);
      if (c >= 0) {
        clients.push_back(c);
        std::lock_guard lock(mutex_);
        ++counters_.clients;
      }
    }
    std::vector<int> closed;
    for (std::size_t i = 2; i < fds.size(); ++i) {
      if (fds[i].revents == 0) continue;
      const int c = fds[i].fd;
      modbus_set_socket(impl_->ctx, c);
      const int rc = modbus_receive(impl_->ctx, query.data());
      if (rc < 0) {
        closed.push_back(c);
        continue;
      }
      if (rc == 0) continue;
      std::lock_guard lock(mutex_);
      if (frozen_) {
        ++counters_.ignored;
        continue;
      }
      if (modbus_reply(impl_->ctx, query.data(), rc, impl_->map) < 0) {
        closed.push_back(c);
        continue;
      }
      ++counters_.requests;
      changed_.notify_all();
    }
    for (const int c : closed) {
      ::close(c);
      std::erase(clients, c);
    }
  }
  for (const int c : clients) ::close(c);
  ::close(listen_fd);
  ::close(wake_fd);
}

void SimPlc::set_discrete_input(int address, bool value) {
  check_address(address);
  std::lock_guard lock(mutex_);
  impl_->map->tab_input_bits[address] = value ? 1 : 0;
}

bool SimPlc::discrete_input(int address) const {
  check_address(address);
  std::lock_guard lock(mutex_);
  return impl_->map->tab_input_bits[address] != 0;
}

void SimPlc::set_coil(int address, bool value) {
  check_address(address);
  std::lock_guard lock(mutex_);
  impl_->map->tab_bits[address] = value ? 1 : 0;
  changed_.notify_all();
}

bool SimPlc::coil(int address) const {
  check_address(address);
  std::lock_guard lock(mutex_);
  return impl_->map->tab_bits[address] != 0;
}

bool SimPlc::wait_coil(int address, bool value, std::chrono::milliseconds timeout) const {
  check_address(address);
  std::unique_lock lock(mutex_);
  return changed_.wait_for(lock, timeout,
                           [&] { return (impl_->map->tab_bits[address] != 0) == value; });
}

void SimPlc::set_frozen(bool frozen) {
  std::lock_guard lock(mutex_);
  frozen_ = frozen;
}

void SimPlc::drop_clients() {
  std::lock_guard lock(mutex_);
  if (!thread_.joinable()) return;
  drop_ = true;
  const char c = 'd';
  [[maybe_unused]] const auto n = ::write(wake_write_, &c, 1);
}

SimPlcCounters SimPlc::counters() const {
  std::lock_guard lock(mutex_);
  return counters_;
}

}  // namespace cellbench::sim_plc
