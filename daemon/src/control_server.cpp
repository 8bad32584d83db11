#include "cellbench/daemon/control_server.hpp"

#include <spdlog/spdlog.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include <array>
#include <atomic>
#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/local/stream_protocol.hpp>
#include <boost/asio/post.hpp>
#include <boost/asio/steady_timer.hpp>
#include <boost/asio/write.hpp>
#include <cerrno>
#include <cstring>
#include <deque>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <stdexcept>
#include <vector>

#include "cellbench/daemon/json_rpc_dispatcher.hpp"
#include "cellbench/daemon/line_framer.hpp"
#include "cellbench/daemon/rpc_error.hpp"

namespace cellbench::daemon {

namespace asio = boost::asio;
using boost::system::error_code;
using Message = std::shared_ptr<const std::string>;

namespace {

/// A connection as the server sees it, whatever its transport.
class SessionBase : public RpcSession {
 public:
  virtual void start() = 0;
  virtual void deliver(const std::string& topic, const Message& msg) = 0;
  virtual void close() = 0;
};

/// True if something accepts connections on the Unix socket `path` (then it is not stale).
bool unix_socket_in_use(const std::string& path) {
  const int fd = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd < 0) return false;
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  std::strncpy(addr.sun_path, path.c_str(), sizeof(addr.sun_path) - 1);
  const bool live = ::connect(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) == 0;
  ::close(fd);
  return live;
}

}  // namespace

class ServerCore : public std::enable_shared_from_this<ServerCore> {
 public:
  ServerCore(asio::io_context& io, const MethodRegistry& methods, ControlServerOptions options)
      : io_(io), dispatcher_(methods), options_(std::move(options)), retry_timer_(io) {
    if (!options_.logger) throw std::invalid_argument("ControlServer: no logger");
  }

  void open() {
    if (!options_.unix_path.empty()) open_unix();
    if (options_.tcp_enabled) open_tcp();
  }

  void open_unix() {
    namespace fs = std::filesystem;
    const std::string& path = options_.unix_path;
    const fs::path parent = fs::path(path).parent_path();
    if (!parent.empty()) {
      std::error_code ec;
      fs::create_directories(parent, ec);
      if (ec)
        throw std::runtime_error("control: cannot create " + parent.string() + ": " + ec.message());
    }
    if (fs::exists(fs::symlink_status(path))) {
      if (unix_socket_in_use(path)) {
        throw std::runtime_error("control: another daemon is listening on " + path);
      }
      fs::remove(path);
    }
    unix_acceptor_.emplace(io_);
    error_code ec;
    unix_acceptor_->open(asio::local::stream_protocol(), ec);
    if (!ec) unix_acceptor_->bind(asio::local::stream_protocol::endpoint(path), ec);
    if (ec) throw std::runtime_error("control: cannot bind " + path + ": " + ec.message());
    // Before listen(): nobody can connect yet, so there is no window with wider permissions.
    if (::chmod(path.c_str(), 0660) != 0) {
      throw std::runtime_error("control: chmod 0660 " + path + ": " + std::strerror(errno));
    }
    unix_acceptor_->listen(asio::socket_base::max_listen_connections, ec);
    if (ec) throw std::runtime_error("control: cannot listen on " + path + ": " + ec.message());
    unix_bound_ = true;
    accept_unix();
  }

  void open_tcp() {
    error_code ec;
    const auto address = asio::ip::make_address(options_.tcp_bind, ec);
    if (ec || !address.is_loopback()) {
      throw std::runtime_error("control: TCP bind address must be loopback, got " +
                               options_.tcp_bind);
    }
    const asio::ip::tcp::endpoint ep(address, static_cast<std::uint16_t>(options_.tcp_port));
    tcp_acceptor_.emplace(io_);
    tcp_acceptor_->open(ep.protocol(), ec);
    if (!ec) tcp_acceptor_->set_option(asio::socket_base::reuse_address(true), ec);
    if (!ec) tcp_acceptor_->bind(ep, ec);
    if (!ec) tcp_acceptor_->listen(asio::socket_base::max_listen_connections, ec);
    if (ec) {
      throw std::runtime_error("control: cannot listen on " + options_.tcp_bind + ":" +
                               std::to_string(options_.tcp_port) + ": " + ec.message());
    }
    tcp_port_ = tcp_acceptor_->local_endpoint().port();
    accept_tcp();
  }

  void accept_unix() {
    unix_acceptor_->async_accept(
        [self = shared_from_this()](error_code ec, asio::local::stream_protocol::socket s) {
          if (self->stopped_) return;
          if (ec) return self->accept_failed(ec, [self] { self->accept_unix(); });
          self->add_session(std::move(s), true, "unix");
          self->accept_unix();
        });
  }

  void accept_tcp() {
    tcp_acceptor_->async_accept(
        [self = shared_from_this()](error_code ec, asio::ip::tcp::socket s) {
          if (self->stopped_) return;
          if (ec) return self->accept_failed(ec, [self] { self->accept_tcp(); });
          error_code ignored;
          const auto remote = s.remote_endpoint(ignored);
          s.set_option(asio::ip::tcp::no_delay(true), ignored);
          self->add_session(
              std::move(s), false,
              "tcp " + remote.address().to_string() + ":" + std::to_string(remote.port()));
          self->accept_tcp();
        });
  }

  /// Out of descriptors and the like: log and try again shortly instead of spinning.
  template <typename Retry>
  void accept_failed(const error_code& ec, Retry retry) {
    if (ec == asio::error::operation_aborted) return;
    options_.logger->warn("control: accept failed: {}; retrying in 100 ms", ec.message());
    retry_timer_.expires_after(std::chrono::milliseconds(100));
    retry_timer_.async_wait([self = shared_from_this(), retry](error_code tec) {
      if (!tec && !self->stopped_) retry();
    });
  }

  template <typename Socket>
  void add_session(Socket socket, bool authenticated, std::string peer);

  void remove(std::uint64_t id) {
    sessions_.erase(id);
    clients_.store(sessions_.size());
  }

  std::vector<std::shared_ptr<SessionBase>> snapshot() const {
    std::vector<std::shared_ptr<SessionBase>> out;
    out.reserve(sessions_.size());
    for (const auto& [id, s] : sessions_) out.push_back(s);
    return out;
  }

  void stop() {
    if (stopped_) return;
    stopped_ = true;
    error_code ignored;
    retry_timer_.cancel();
    if (unix_acceptor_) unix_acceptor_->close(ignored);
    if (tcp_acceptor_) tcp_acceptor_->close(ignored);
    for (const auto& s : snapshot()) s->close();
    sessions_.clear();
    clients_.store(0);
    if (unix_bound_) {
      std::error_code fs_ec;
      std::filesystem::remove(options_.unix_path, fs_ec);
      unix_bound_ = false;
    }
  }

  void publish(const std::string& topic, const nlohmann::json& params) {
    nlohmann::json n{{"jsonrpc", "2.0"}, {"method", topic}, {"params", params}};
    auto msg = std::make_shared<const std::string>(
        n.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace) + "\n");
    asio::post(io_, [self = shared_from_this(), topic, msg] {
      if (self->stopped_) return;
      for (const auto& s : self->snapshot()) s->deliver(topic, msg);
    });
  }

  asio::io_context& io_;
  JsonRpcDispatcher dispatcher_;
  ControlServerOptions options_;
  asio::steady_timer retry_timer_;
  std::optional<asio::local::stream_protocol::acceptor> unix_acceptor_;
  std::optional<asio::ip::tcp::acceptor> tcp_acceptor_;
  bool unix_bound_ = false;
  int tcp_port_ = 0;
  bool stopped_ = false;
  std::uint64_t next_id_ = 1;
  std::map<std::uint64_t, std::shared_ptr<SessionBase>> sessions_;

  std::atomic<std::size_t> clients_{0};
  std::atomic<std::uint64_t> accepted_{0};
  std::atomic<std::uint64_t> refused_{0};
  std::atomic<std::uint64_t> requests_{0};
  std::atomic<std::uint64_t> oversized_{0};
  std::atomic<std::uint64_t> dropped_slow_{0};
};

namespace {

template <typename Socket>
class Session final : public SessionBase, public std::enable_shared_from_this<Session<Socket>> {
 public:
  using Server = ServerCore;
  Session(std::shared_ptr<Server> server, Socket socket, std::uint64_t id, bool authenticated,
          std::string peer)
      : server_(std::move(server)),
        socket_(std::move(socket)),
        id_(id),
        authenticated_(authenticated),
        peer_(std::move(peer)),
        framer_(server_->options_.max_line_bytes) {}

  void start() override { read(); }

  [[nodiscard]] std::uint64_t id() const override { return id_; }
  [[nodiscard]] std::string peer() const override { return peer_; }
  [[nodiscard]] bool authenticated() const override { return authenticated_; }
  void set_authenticated() override { authenticated_ = true; }
  [[nodiscard]] const std::set<std::string>& topics() const override { return topics_; }
  void subscribe(const std::string& topic) override { topics_.insert(topic); }
  void unsubscribe(const std::string& topic) override { topics_.erase(topic); }

  void deliver(const std::string& topic, const Message& msg) override {
    if (topics_.count(topic) != 0) enqueue(msg);
  }

  void close() override {
    if (closed_) return;
    closed_ = true;
    error_code ignored;
    socket_.shutdown(asio::socket_base::shutdown_both, ignored);
    socket_.close(ignored);
    queue_.clear();
    server_->remove(id_);
  }

 private:
  void read() {
    socket_.async_read_some(
        asio::buffer(buf_),
        [self = this->shared_from_this()](error_code ec, std::size_t n) { self->on_read(ec, n); });
  }

  void on_read(const error_code& ec, std::size_t n) {
    if (closed_) return;
    if (ec) {
      if (ec != asio::error::eof && ec != asio::error::operation_aborted) {
        server_->options_.logger->debug("control: {} read error: {}", peer_, ec.message());
      }
      close();
      return;
    }
    framer_.feed(
        std::string_view(buf_.data(), n),
        [this](std::string_view line) {
          if (closed_ || line.find_first_not_of(" \t") == std::string_view::npos) return;
          ++server_->requests_;
          auto response = server_->dispatcher_.handle_line(line, *this);
          if (response) enqueue(std::make_shared<const std::string>(std::move(*response) + "\n"));
        },
        [this] {
          ++server_->oversized_;
          server_->options_.logger->warn("control: {} sent a request over {} bytes; skipped", peer_,
                                         server_->options_.max_line_bytes);
          enqueue(std::make_shared<const std::string>(
              JsonRpcDispatcher::error_line(rpc_code::kInvalidRequest,
                                            "Invalid Request: request exceeds " +
                                                std::to_string(server_->options_.max_line_bytes) +
                                                " bytes") +
              "\n"));
        });
    if (!closed_) read();
  }

  void enqueue(Message msg) {
    if (closed_) return;
    if (queue_.size() >= server_->options_.max_queued_messages) {
      ++server_->dropped_slow_;
      server_->options_.logger->warn(
          "control: dropping client {} ({}): {} messages queued, it does not read", id_, peer_,
          queue_.size());
      close();
      return;
    }
    queue_.push_back(std::move(msg));
    if (!writing_) write();
  }

  void write() {
    writing_ = true;
    asio::async_write(
        socket_, asio::buffer(*queue_.front()),
        [self = this->shared_from_this()](error_code ec, std::size_t) { self->on_write(ec); });
  }

  void on_write(const error_code& ec) {
    writing_ = false;
    if (closed_) return;
    if (ec) {
      close();
      return;
    }
    queue_.pop_front();
    if (!queue_.empty()) write();
  }

  std::shared_ptr<Server> server_;
  Socket socket_;
  std::uint64_t id_;
  bool authenticated_;
  std::string peer_;
  LineFramer framer_;
  std::array<char, 65536> buf_{};
  std::deque<Message> queue_;
  std::set<std::string> topics_;
  bool writing_ = false;
  bool closed_ = false;
};

}  // namespace

template <typename Socket>
void ServerCore::add_session(Socket socket, bool authenticated, std::string peer) {
  ++accepted_;
  if (sessions_.size() >= options_.max_clients) {
    ++refused_;
    options_.logger->warn("control: refusing {}: {} clients connected", peer, sessions_.size());
    error_code ignored;
    socket.close(ignored);
    return;
  }
  const std::uint64_t id = next_id_++;
  auto session = std::make_shared<Session<Socket>>(shared_from_this(), std::move(socket), id,
                                                   authenticated, std::move(peer));
  sessions_.emplace(id, session);
  clients_.store(sessions_.size());
  options_.logger->debug("control: client {} connected ({})", id, session->peer());
  session->start();
}

class ControlServer::Impl : public ServerCore {
 public:
  using ServerCore::ServerCore;
};

ControlServer::ControlServer(asio::io_context& io, const MethodRegistry& methods,
                             ControlServerOptions options)
    : impl_(std::make_shared<Impl>(io, methods, std::move(options))) {
  impl_->open();
}

ControlServer::~ControlServer() { impl_->stop(); }

void ControlServer::stop() { impl_->stop(); }
int ControlServer::tcp_port() const { return impl_->tcp_port_; }
const std::string& ControlServer::unix_path() const { return impl_->options_.unix_path; }

void ControlServer::publish(const std::string& topic, const nlohmann::json& params) {
  impl_->publish(topic, params);
}

ControlStats ControlServer::stats() const {
  ControlStats s;
  s.clients = impl_->clients_.load();
  s.accepted = impl_->accepted_.load();
  s.refused = impl_->refused_.load();
  s.requests = impl_->requests_.load();
  s.oversized = impl_->oversized_.load();
  s.dropped_slow = impl_->dropped_slow_.load();
  return s;
}

}  // namespace cellbench::daemon
