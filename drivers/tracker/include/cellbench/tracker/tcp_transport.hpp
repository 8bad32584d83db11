#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "cellbench/tracker/transport.hpp"

namespace cellbench::tracker {

/// TCP link (Polaris Vega style: the Combined API over a plain stream, port 8765 by default),
/// TCP_NODELAY on. Boost.Asio inside.
class TcpTransport final : public Transport {
 public:
  static constexpr std::uint16_t kDefaultPort = 8765;

  TcpTransport(std::string host, std::uint16_t port);
  ~TcpTransport() override;

  void open(std::chrono::milliseconds timeout) override;
  void close() noexcept override;
  [[nodiscard]] bool is_open() const override;
  void write(std::string_view bytes, std::chrono::milliseconds timeout) override;
  std::size_t read_some(std::string& out, std::size_t max,
                        std::chrono::milliseconds timeout) override;
  [[nodiscard]] std::string describe() const override;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace cellbench::tracker
