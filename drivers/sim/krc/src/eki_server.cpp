#include "cellbench/sim_krc/eki_server.hpp"

#include <atomic>
#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/post.hpp>
#include <boost/asio/write.hpp>
#include <charconv>
#include <deque>
#include <pugixml.hpp>
#include <thread>

#include "cellbench/kuka/xml_record_splitter.hpp"

namespace cellbench::sim_krc {
namespace {

namespace asio = boost::asio;
using tcp = asio::ip::tcp;

// EKI_GetReal/EKI_GetInt on an attribute path: false if missing or not a number.
bool get_real(const pugi::xml_node& n, const char* attr, double& out) {
  const std::string_view v = n.attribute(attr).value();
  if (v.empty()) return false;
  const auto [p, ec] = std::from_chars(v.data(), v.data() + v.size(), out);
  return ec == std::errc() && p == v.data() + v.size();
}
bool get_int(const pugi::xml_node& n, const char* attr, long long& out) {
  const std::string_view v = n.attribute(attr).value();
  if (v.empty()) return false;
  const auto [p, ec] = std::from_chars(v.data(), v.data() + v.size(), out);
  return ec == std::errc() && p == v.data() + v.size();
}

}  // namespace

struct EkiServer::Impl {
  Impl(std::string host, std::uint16_t p, MoveHandler m, StopHandler s)
      : bind_host(std::move(host)), port(p), on_move(std::move(m)), on_stop(std::move(s)) {}

  std::string bind_host;
  std::uint16_t port;
  MoveHandler on_move;
  StopHandler on_stop;
  asio::io_context io;
  tcp::acceptor acceptor{io};
  std::unique_ptr<tcp::socket> client;
  std::thread thread;
  std::array<char, 4096> rx{};
  kuka::XmlRecordSplitter splitter{16384};  // BUFFSIZE of CellbenchEki.xml
  std::deque<std::string> writes;
  std::atomic<std::uint64_t> rejected{0};

  void accept() {
    acceptor.async_accept([this](boost::system::error_code e, tcp::socket s) {
      if (e) {
        if (e != asio::error::operation_aborted) accept();
        return;
      }
      if (client) {  // an EKI server channel takes a single client
        boost::system::error_code ignore;
        s.close(ignore);
      } else {
        boost::system::error_code ignore;
        s.set_option(tcp::no_delay(true), ignore);
        client = std::make_unique<tcp::socket>(std::move(s));
        splitter.clear();
        writes.clear();
        read();
      }
      accept();
    });
  }

  void close_client() {
    if (!client) return;
    boost::system::error_code ignore;
    client->close(ignore);
    client.reset();
    writes.clear();
  }

  void read() {
    tcp::socket* c = client.get();
    c->async_read_some(asio::buffer(rx), [this, c](boost::system::error_code e, std::size_t n) {
      if (client.get() != c) return;
      if (e) {
        close_client();
        return;
      }
      splitter.append(std::string_view(rx.data(), n));
      while (auto rec = splitter.next()) handle(*rec);
      if (splitter.overflowed()) {  // buffer limit exceeded: the KRC closes the connection
        close_client();
        return;
      }
      read();
    });
  }

  void reply(std::uint32_t id, kuka::EkiEvent ev, const std::string& text) {
    kuka::EkiStateMessage m;
    m.id = id;
    m.event = ev;
    m.text = text;
    queue_write(kuka::write_state(m));
  }

  void handle(const std::string& record) {
    pugi::xml_document doc;
    if (!doc.load_buffer(record.data(), record.size())) {
      ++rejected;
      return;
    }
    const pugi::xml_node root = doc.first_child();
    const std::string name = root.name();
    long long id = 0;
    if (!get_int(root, "Id", id) || id < 0 || id > 0xffffffffLL) {
      ++rejected;
      return;
    }
    const auto uid = static_cast<std::uint32_t>(id);
    if (name == kuka::EkiProtocol::kStopRecord) {
      on_stop(uid);
      return;
    }
    if (name != kuka::EkiProtocol::kMoveRecord) {
      ++rejected;
      return;
    }
    SimMove m;
    m.id = uid;
    long long type = 0, tool = 0, base = 0;
    bool ok =
        get_int(root, "Type", type) && get_int(root, "Tool", tool) && get_int(root, "Base", base);
    ok = ok && get_real(root, "X", m.target.x_mm) && get_real(root, "Y", m.target.y_mm) &&
         get_real(root, "Z", m.target.z_mm) && get_real(root, "A", m.target.a_deg) &&
         get_real(root, "B", m.target.b_deg) && get_real(root, "C", m.target.c_deg) &&
         get_real(root, "Vel", m.velocity) && get_real(root, "Acc", m.acceleration) &&
         get_real(root, "Blend", m.blend_mm);
    if (!ok || (type != kuka::EkiProtocol::kTypePtp && type != kuka::EkiProtocol::kTypeLin)) {
      ++rejected;
      reply(uid, kuka::EkiEvent::kError, "CbMove with missing or invalid fields");
      return;
    }
    m.linear = type == kuka::EkiProtocol::kTypeLin;
    m.tool = static_cast<int>(tool);
    m.base = static_cast<int>(base);
    // Accepted first, so that a fast move's "started" cannot overtake it.
    reply(uid, kuka::EkiEvent::kAccepted, {});
    if (auto err = on_move(m)) reply(uid, kuka::EkiEvent::kError, *err);
  }

  void queue_write(std::string text) {
    if (!client) return;
    text += "\r\n";
    writes.push_back(std::move(text));
    if (writes.size() == 1) write_next();
  }

  void write_next() {
    if (writes.empty() || !client) return;
    tcp::socket* c = client.get();
    asio::async_write(*c, asio::buffer(writes.front()),
                      [this, c](boost::system::error_code e, std::size_t) {
                        if (client.get() != c) return;
                        if (e) {
                          close_client();
                          return;
                        }
                        writes.pop_front();
                        write_next();
                      });
  }
};

EkiServer::EkiServer(std::string bind_host, std::uint16_t port, MoveHandler on_move,
                     StopHandler on_stop)
    : impl_(std::make_unique<Impl>(std::move(bind_host), port, std::move(on_move),
                                   std::move(on_stop))) {}

EkiServer::~EkiServer() { stop(); }

void EkiServer::start() {
  Impl& m = *impl_;
  if (m.thread.joinable()) return;
  const tcp::endpoint ep(asio::ip::make_address(m.bind_host), m.port);
  m.acceptor.open(ep.protocol());
  m.acceptor.set_option(tcp::acceptor::reuse_address(true));
  m.acceptor.bind(ep);
  m.acceptor.listen();
  m.port = m.acceptor.local_endpoint().port();
  m.accept();
  m.thread = std::thread([&m] { m.io.run(); });
}

void EkiServer::stop() {
  Impl& m = *impl_;
  if (!m.thread.joinable()) return;
  asio::post(m.io, [&m] {
    boost::system::error_code ignore;
    m.acceptor.close(ignore);
    m.close_client();
    m.io.stop();
  });
  m.thread.join();
}

std::uint16_t EkiServer::port() const { return impl_->port; }

void EkiServer::send_state(const kuka::EkiStateMessage& msg) {
  std::string text = kuka::write_state(msg);
  asio::post(impl_->io,
             [this, text = std::move(text)]() mutable { impl_->queue_write(std::move(text)); });
}

std::uint64_t EkiServer::records_rejected() const { return impl_->rejected.load(); }

void EkiServer::drop_client() {
  asio::post(impl_->io, [this] { impl_->close_client(); });
}

}  // namespace cellbench::sim_krc
