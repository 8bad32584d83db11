#include "cellbench/daemon/control_client.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <nlohmann/json.hpp>
#include <utility>

namespace cellbench::daemon {
namespace {

std::string errno_text(int err) { return std::strerror(err); }

}  // namespace

ControlClient ControlClient::connect_unix(const std::string& path) {
  sockaddr_un addr{};
  if (path.size() >= sizeof(addr.sun_path)) {
    throw ControlClientError("socket path too long: " + path);
  }
  const int fd = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd < 0) throw ControlClientError("socket(): " + errno_text(errno));
  addr.sun_family = AF_UNIX;
  std::memcpy(addr.sun_path, path.c_str(), path.size() + 1);
  if (::connect(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) != 0) {
    const int err = errno;
    ::close(fd);
    std::string hint;
    if (err == ENOENT || err == ECONNREFUSED) {
      hint =
          " (is cellbenchd running? start it, or point --socket / CELLBENCH_SOCKET at its socket)";
    } else if (err == EACCES) {
      hint = " (the socket is 0660: are you in the daemon's group?)";
    }
    throw ControlClientError("cannot connect to cellbenchd at " + path + ": " + errno_text(err) +
                             hint);
  }
  return ControlClient(fd);
}

ControlClient ControlClient::connect_tcp(const std::string& host, int port) {
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<std::uint16_t>(port));
  if (::inet_pton(AF_INET, host.c_str(), &addr.sin_addr) != 1) {
    throw ControlClientError("not an IPv4 address: " + host);
  }
  const int fd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd < 0) throw ControlClientError("socket(): " + errno_text(errno));
  if (::connect(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) != 0) {
    const int err = errno;
    ::close(fd);
    throw ControlClientError("cannot connect to cellbenchd at " + host + ":" +
                             std::to_string(port) + ": " + errno_text(err));
  }
  int one = 1;
  ::setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
  return ControlClient(fd);
}

ControlClient::ControlClient(ControlClient&& other) noexcept
    : fd_(std::exchange(other.fd_, -1)),
      buffer_(std::move(other.buffer_)),
      notifications_(std::move(other.notifications_)),
      next_id_(other.next_id_),
      eof_(other.eof_) {}

ControlClient& ControlClient::operator=(ControlClient&& other) noexcept {
  if (this != &other) {
    if (fd_ >= 0) ::close(fd_);
    fd_ = std::exchange(other.fd_, -1);
    buffer_ = std::move(other.buffer_);
    notifications_ = std::move(other.notifications_);
    next_id_ = other.next_id_;
    eof_ = other.eof_;
  }
  return *this;
}

ControlClient::~ControlClient() {
  if (fd_ >= 0) ::close(fd_);
}

void ControlClient::send_raw(std::string_view bytes) {
  while (!bytes.empty()) {
    const ssize_t n = ::send(fd_, bytes.data(), bytes.size(), MSG_NOSIGNAL);
    if (n < 0) {
      if (errno == EINTR) continue;
      throw ControlClientError("sending to cellbenchd failed: " + errno_text(errno));
    }
    bytes.remove_prefix(static_cast<std::size_t>(n));
  }
}

std::optional<std::string> ControlClient::read_line(std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  for (;;) {
    const auto nl = buffer_.find('\n');
    if (nl != std::string::npos) {
      std::string line = buffer_.substr(0, nl);
      buffer_.erase(0, nl + 1);
      return line;
    }
    if (eof_) return std::nullopt;
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
        deadline - std::chrono::steady_clock::now());
    if (left.count() <= 0) return std::nullopt;
    pollfd p{fd_, POLLIN, 0};
    const int r = ::poll(&p, 1, static_cast<int>(left.count()));
    if (r < 0 && errno != EINTR) throw ControlClientError("poll: " + errno_text(errno));
    if (r <= 0) continue;
    char chunk[65536];
    const ssize_t n = ::recv(fd_, chunk, sizeof chunk, 0);
    if (n > 0) {
      buffer_.append(chunk, static_cast<std::size_t>(n));
    } else if (n == 0 || (errno != EINTR && errno != EAGAIN)) {
      eof_ = true;
    }
  }
}

std::string ControlClient::call(const std::string& method, const std::string& params_json,
                                std::chrono::milliseconds timeout) {
  const std::int64_t id = next_id_++;
  nlohmann::json req{{"jsonrpc", "2.0"}, {"id", id}, {"method", method}};
  req["params"] = nlohmann::json::parse(params_json);
  send_raw(req.dump() + "\n");
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  for (;;) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
        deadline - std::chrono::steady_clock::now());
    auto line = read_line(std::max(left, std::chrono::milliseconds(0)));
    if (!line) {
      if (eof_) throw ControlClientError("cellbenchd closed the connection");
      throw ControlClientError("no answer from cellbenchd to '" + method + "' within " +
                               std::to_string(timeout.count()) + " ms");
    }
    const auto j = nlohmann::json::parse(*line, nullptr, false);
    if (j.is_object() && j.contains("method") && !j.contains("id")) {
      notifications_.push_back(std::move(*line));
      continue;
    }
    if (j.is_object() && j.value("id", nlohmann::json()) == id) return *line;
    if (j.is_object() && j.contains("id") && j["id"].is_null())
      return *line;  // error for a bad line
  }
}

std::optional<std::string> ControlClient::next_notification(std::chrono::milliseconds timeout) {
  if (!notifications_.empty()) {
    std::string n = std::move(notifications_.front());
    notifications_.pop_front();
    return n;
  }
  return read_line(timeout);
}

}  // namespace cellbench::daemon
