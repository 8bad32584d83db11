#include "cellbench/tracker/tcp_transport.hpp"

#include "asio_include.hpp"
#include "asio_io.hpp"
#include "cellbench/tracker/tracker_error.hpp"

namespace cellbench::tracker {

namespace asio = boost::asio;
using asio::ip::tcp;

struct TcpTransport::Impl {
  std::string host;
  std::uint16_t port;
  asio::io_context io;
  tcp::socket socket{io};
  [[nodiscard]] std::string name() const { return "tcp " + host + ":" + std::to_string(port); }
};

TcpTransport::TcpTransport(std::string host, std::uint16_t port) : impl_(std::make_unique<Impl>()) {
  impl_->host = std::move(host);
  impl_->port = port;
}

TcpTransport::~TcpTransport() { close(); }

void TcpTransport::open(std::chrono::milliseconds timeout) {
  close();
  boost::system::error_code ec;
  tcp::resolver resolver(impl_->io);
  const auto endpoints = resolver.resolve(impl_->host, std::to_string(impl_->port), ec);
  if (ec) throw TrackerError(impl_->name() + ": cannot resolve: " + ec.message());
  ec = asio::error::would_block;
  asio::async_connect(impl_->socket, endpoints,
                      [&](const boost::system::error_code& e, const tcp::endpoint&) { ec = e; });
  impl_->io.restart();
  impl_->io.run_for(timeout);
  if (ec == asio::error::would_block) {
    close();
    impl_->io.restart();
    impl_->io.run();
    throw TrackerError(impl_->name() + ": connect timed out");
  }
  if (ec) {
    close();
    throw TrackerError(impl_->name() + ": connect failed: " + ec.message());
  }
  impl_->socket.set_option(tcp::no_delay(true), ec);
}

void TcpTransport::close() noexcept {
  boost::system::error_code ec;
  if (impl_->socket.is_open()) {
    impl_->socket.shutdown(tcp::socket::shutdown_both, ec);
    impl_->socket.close(ec);
  }
}

bool TcpTransport::is_open() const { return impl_->socket.is_open(); }

void TcpTransport::write(std::string_view bytes, std::chrono::milliseconds timeout) {
  if (!is_open()) throw TrackerError(impl_->name() + ": not connected");
  asio_io::write_all(impl_->io, impl_->socket, bytes, timeout, impl_->name());
}

std::size_t TcpTransport::read_some(std::string& out, std::size_t max,
                                    std::chrono::milliseconds timeout) {
  if (!is_open()) throw TrackerError(impl_->name() + ": not connected");
  if (timeout.count() == 0) {
    // Non-blocking poll for stale bytes.
    boost::system::error_code ec;
    const std::size_t avail = impl_->socket.available(ec);
    if (ec) throw TrackerError(impl_->name() + ": " + ec.message());
    if (avail == 0) return 0;
    timeout = std::chrono::milliseconds(1);
  }
  return asio_io::read_some(impl_->io, impl_->socket, out, max, timeout, impl_->name());
}

std::string TcpTransport::describe() const { return impl_->name(); }

}  // namespace cellbench::tracker
