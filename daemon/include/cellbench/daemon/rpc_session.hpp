#pragma once

#include <cstdint>
#include <set>
#include <string>

namespace cellbench::daemon {

/// What a method handler may know and change about the connection that called it.
class RpcSession {
 public:
  virtual ~RpcSession() = default;
  [[nodiscard]] virtual std::uint64_t id() const = 0;
  [[nodiscard]] virtual std::string peer() const = 0;  ///< "unix" or "tcp 127.0.0.1:port"
  [[nodiscard]] virtual bool authenticated() const = 0;
  virtual void set_authenticated() = 0;
  [[nodiscard]] virtual const std::set<std::string>& topics() const = 0;
  virtual void subscribe(const std::string& topic) = 0;
  virtual void unsubscribe(const std::string& topic) = 0;
};

}  // namespace cellbench::daemon
