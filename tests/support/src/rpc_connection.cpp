#include "cellbench/test/rpc_connection.hpp"

#include <algorithm>

namespace cellbench::test {

using nlohmann::json;
using namespace std::chrono_literals;

// ControlClient is used from two threads: only the reader thread reads (read_line: its buffer and
// eof flag), other threads only write (send_raw: the descriptor), serialised by send_mutex_.
RpcConnection::RpcConnection(const std::string& socket_path)
    : client_(daemon::ControlClient::connect_unix(socket_path)) {
  reader_ = std::thread([this] { read_loop(); });
}

RpcConnection::~RpcConnection() {
  {
    std::lock_guard lock(mutex_);
    stop_ = true;
  }
  reader_.join();
}

std::int64_t RpcConnection::now_us() {
  return std::chrono::duration_cast<std::chrono::microseconds>(Clock::now().time_since_epoch())
      .count();
}

void RpcConnection::read_loop() {
  for (;;) {
    {
      std::lock_guard lock(mutex_);
      if (stop_) return;
    }
    std::optional<std::string> line;
    try {
      line = client_.read_line(50ms);  // bounded, so the stop flag is seen promptly
    } catch (const daemon::ControlClientError&) {
      std::lock_guard lock(mutex_);
      closed_ = true;
      changed_.notify_all();
      return;
    }
    const std::int64_t t = now_us();
    std::lock_guard lock(mutex_);
    if (!line) {
      if (client_.eof()) {
        closed_ = true;
        changed_.notify_all();
        return;
      }
      continue;
    }
    json j = json::parse(*line, nullptr, false);
    if (j.is_discarded()) j = json{{"unparsable_line", *line}};
    if (j.is_object() && j.contains("method") && !j.contains("id")) {
      notifications_.push_back({j, t});
      history_.push_back({std::move(j), t});
    } else {
      responses_.push_back(std::move(j));
    }
    changed_.notify_all();
  }
}

void RpcConnection::send_raw(const std::string& bytes) {
  std::lock_guard lock(send_mutex_);
  client_.send_raw(bytes);
}

json RpcConnection::call(const std::string& method, const json& params,
                         std::chrono::milliseconds timeout) {
  std::int64_t id = 0;
  {
    std::lock_guard lock(mutex_);
    id = next_id_++;
  }
  const json req{{"jsonrpc", "2.0"}, {"id", id}, {"method", method}, {"params", params}};
  send_raw(req.dump() + "\n");
  std::unique_lock lock(mutex_);
  const auto deadline = Clock::now() + timeout;
  for (;;) {
    const auto it = std::find_if(responses_.begin(), responses_.end(), [&](const json& r) {
      return r.is_object() && r.contains("id") && r["id"] == id;
    });
    if (it != responses_.end()) {
      json r = std::move(*it);
      responses_.erase(it);
      return r;
    }
    if (closed_) throw std::runtime_error("cellbenchd closed the connection during " + method);
    if (changed_.wait_until(lock, deadline) == std::cv_status::timeout &&
        Clock::now() >= deadline) {
      throw std::runtime_error("no answer to " + method + " within " +
                               std::to_string(timeout.count()) + " ms");
    }
  }
}

json RpcConnection::result(const std::string& method, const json& params,
                           std::chrono::milliseconds timeout) {
  json r = call(method, params, timeout);
  if (r.contains("error")) {
    throw RpcCallError(method, r["error"].value("code", 0), r["error"].value("message", ""));
  }
  return r.value("result", json());
}

std::optional<json> RpcConnection::next_response(std::chrono::milliseconds timeout) {
  std::unique_lock lock(mutex_);
  if (!changed_.wait_for(lock, timeout, [&] { return !responses_.empty() || closed_; }))
    return std::nullopt;
  if (responses_.empty()) return std::nullopt;
  json r = std::move(responses_.front());
  responses_.pop_front();
  return r;
}

std::optional<ReceivedNotification> RpcConnection::wait_notification(
    const Predicate& pred, std::chrono::milliseconds timeout) {
  std::unique_lock lock(mutex_);
  const auto deadline = Clock::now() + timeout;
  for (;;) {
    while (!notifications_.empty()) {
      ReceivedNotification n = std::move(notifications_.front());
      notifications_.pop_front();
      if (pred(n.message)) return n;
    }
    if (closed_) return std::nullopt;
    if (changed_.wait_until(lock, deadline) == std::cv_status::timeout &&
        Clock::now() >= deadline && notifications_.empty()) {
      return std::nullopt;
    }
  }
}

std::vector<ReceivedNotification> RpcConnection::history() const {
  std::lock_guard lock(mutex_);
  return history_;
}

void RpcConnection::subscribe(const std::vector<std::string>& topics) {
  result("subscribe", json{{"topics", topics}});
}

bool RpcConnection::closed() const {
  std::lock_guard lock(mutex_);
  return closed_;
}

bool RpcConnection::wait_closed(std::chrono::milliseconds timeout) {
  std::unique_lock lock(mutex_);
  return changed_.wait_for(lock, timeout, [&] { return closed_; });
}

}  // namespace cellbench::test
