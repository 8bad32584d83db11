#include "cellbench/tracker/serial_transport.hpp"

#include <sys/ioctl.h>
#include <termios.h>

#include "asio_include.hpp"
#include "asio_io.hpp"
#include "cellbench/tracker/tracker_error.hpp"

namespace cellbench::tracker {

namespace asio = boost::asio;

struct SerialTransport::Impl {
  std::string device;
  unsigned baud;
  asio::io_context io;
  asio::serial_port port{io};
  [[nodiscard]] std::string name() const {
    return "serial " + device + " @" + std::to_string(baud);
  }
  void apply_settings() {
    using asio::serial_port_base;
    port.set_option(serial_port_base::baud_rate(baud));
    port.set_option(serial_port_base::character_size(8));
    port.set_option(serial_port_base::parity(serial_port_base::parity::none));
    port.set_option(serial_port_base::stop_bits(serial_port_base::stop_bits::one));
    port.set_option(serial_port_base::flow_control(serial_port_base::flow_control::none));
  }
};

SerialTransport::SerialTransport(std::string device, unsigned baud)
    : impl_(std::make_unique<Impl>()) {
  impl_->device = std::move(device);
  impl_->baud = baud;
}

SerialTransport::~SerialTransport() { close(); }

void SerialTransport::open(std::chrono::milliseconds /*timeout*/) {
  close();
  boost::system::error_code ec;
  impl_->port.open(impl_->device, ec);
  if (ec) throw TrackerError(impl_->name() + ": cannot open: " + ec.message());
  try {
    impl_->apply_settings();
  } catch (const boost::system::system_error& e) {
    close();
    throw TrackerError(impl_->name() + ": cannot configure 8N1: " + e.what());
  }
}

void SerialTransport::close() noexcept {
  boost::system::error_code ec;
  if (impl_->port.is_open()) impl_->port.close(ec);
}

bool SerialTransport::is_open() const { return impl_->port.is_open(); }

void SerialTransport::write(std::string_view bytes, std::chrono::milliseconds timeout) {
  if (!is_open()) throw TrackerError(impl_->name() + ": not open");
  asio_io::write_all(impl_->io, impl_->port, bytes, timeout, impl_->name());
}

std::size_t SerialTransport::read_some(std::string& out, std::size_t max,
                                       std::chrono::milliseconds timeout) {
  if (!is_open()) throw TrackerError(impl_->name() + ": not open");
  if (timeout.count() == 0) {
    int avail = 0;
    if (::ioctl(impl_->port.native_handle(), FIONREAD, &avail) != 0 || avail <= 0) return 0;
    timeout = std::chrono::milliseconds(1);
  }
  return asio_io::read_some(impl_->io, impl_->port, out, max, timeout, impl_->name());
}

void SerialTransport::send_break() {
  if (!is_open()) throw TrackerError(impl_->name() + ": not open");
  ::tcflush(impl_->port.native_handle(), TCIOFLUSH);
  boost::system::error_code ec;
  impl_->port.send_break(ec);
  if (ec) throw TrackerError(impl_->name() + ": break failed: " + ec.message());
}

void SerialTransport::set_baud(unsigned baud) {
  impl_->baud = baud;
  if (!is_open()) return;
  boost::system::error_code ec;
  impl_->port.set_option(asio::serial_port_base::baud_rate(baud), ec);
  if (ec) throw TrackerError(impl_->name() + ": cannot set baud: " + ec.message());
}

std::string SerialTransport::describe() const { return impl_->name(); }

unsigned SerialTransport::baud() const { return impl_->baud; }

}  // namespace cellbench::tracker
