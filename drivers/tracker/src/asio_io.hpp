#pragma once
// Blocking reads and writes with a deadline on any Asio stream (socket or serial port): start the
// asynchronous operation, run the io_context for at most the timeout, cancel if it did not finish.

#include <chrono>
#include <string>

#include "asio_include.hpp"
#include "cellbench/tracker/tracker_error.hpp"

namespace cellbench::tracker::asio_io {

template <typename Stream>
std::size_t read_some(boost::asio::io_context& io, Stream& s, std::string& out, std::size_t max,
                      std::chrono::milliseconds timeout, const std::string& what) {
  const std::size_t old = out.size();
  out.resize(old + max);
  boost::system::error_code ec = boost::asio::error::would_block;
  std::size_t n = 0;
  s.async_read_some(boost::asio::buffer(out.data() + old, max),
                    [&](const boost::system::error_code& e, std::size_t k) {
                      ec = e;
                      n = k;
                    });
  io.restart();
  io.run_for(timeout);
  if (ec == boost::asio::error::would_block) {
    boost::system::error_code ignored;
    s.cancel(ignored);
    io.restart();
    io.run();  // let the cancelled handler run
  }
  out.resize(old + n);
  if (n > 0) return n;
  if (!ec || ec == boost::asio::error::operation_aborted) return 0;  // timeout
  throw TrackerError(what + ": read failed: " + ec.message());
}

template <typename Stream>
void write_all(boost::asio::io_context& io, Stream& s, std::string_view bytes,
               std::chrono::milliseconds timeout, const std::string& what) {
  boost::system::error_code ec = boost::asio::error::would_block;
  boost::asio::async_write(s, boost::asio::buffer(bytes.data(), bytes.size()),
                           [&](const boost::system::error_code& e, std::size_t) { ec = e; });
  io.restart();
  io.run_for(timeout);
  if (ec == boost::asio::error::would_block) {
    boost::system::error_code ignored;
    s.cancel(ignored);
    io.restart();
    io.run();
    throw TrackerError(what + ": write timed out");
  }
  if (ec) throw TrackerError(what + ": write failed: " + ec.message());
}

}  // namespace cellbench::tracker::asio_io
