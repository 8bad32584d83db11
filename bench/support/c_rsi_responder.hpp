#pragma once

// The reference RSI responder of the latency benchmarks: what a plain C program would do (poll,
// recvfrom, strstr("<IPOC>"), strtoull, snprintf, sendto) on its own thread, bound to an ephemeral
// loopback port. Shared by bench/drivers/rsi_latency_bench.cpp and
// bench/daemon/cell_load_bench.cpp.

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <stdexcept>
#include <string>
#include <thread>

namespace cellbench::bench {

class CRsiResponder {
 public:
  CRsiResponder() {
    fd_ = ::socket(AF_INET, SOCK_DGRAM, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    if (fd_ < 0 || ::bind(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
      const std::string why = std::strerror(errno);
      if (fd_ >= 0) ::close(fd_);
      throw std::runtime_error("C responder: bind: " + why);
    }
    socklen_t len = sizeof a;
    ::getsockname(fd_, reinterpret_cast<sockaddr*>(&a), &len);
    port_ = ntohs(a.sin_port);
    thread_ = std::thread([this] { run(); });
  }
  ~CRsiResponder() {
    stop_ = true;
    thread_.join();
    ::close(fd_);
  }
  CRsiResponder(const CRsiResponder&) = delete;
  CRsiResponder& operator=(const CRsiResponder&) = delete;

  [[nodiscard]] std::uint16_t port() const { return port_; }
  /// The responder thread, e.g. to give it a real-time priority.
  std::thread::native_handle_type native_handle() { return thread_.native_handle(); }

 private:
  void run() {
    char out[256];
    while (!stop_.load(std::memory_order_relaxed)) {
      pollfd p{fd_, POLLIN, 0};
      if (::poll(&p, 1, 50) <= 0) continue;
      sockaddr_in from{};
      socklen_t fl = sizeof from;
      const ssize_t n =
          ::recvfrom(fd_, buf_, sizeof buf_ - 1, 0, reinterpret_cast<sockaddr*>(&from), &fl);
      if (n <= 0) continue;
      buf_[n] = '\0';
      const char* ipoc = std::strstr(buf_, "<IPOC>");
      if (ipoc == nullptr) continue;
      const unsigned long long v = std::strtoull(ipoc + 6, nullptr, 10);
      const int len =
          std::snprintf(out, sizeof out, "<Sen Type=\"ImFree\"><IPOC>%llu</IPOC></Sen>", v);
      ::sendto(fd_, out, static_cast<std::size_t>(len), 0, reinterpret_cast<sockaddr*>(&from), fl);
    }
  }

  int fd_ = -1;
  std::uint16_t port_ = 0;
  char buf_[65536];
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

}  // namespace cellbench::bench
