#pragma once

#include <functional>
#include <map>
#include <nlohmann/json_fwd.hpp>
#include <string>
#include <vector>

#include "cellbench/daemon/rpc_session.hpp"

namespace cellbench::daemon {

/// A control-API method: receives the request params (an object; `{}` when omitted) and returns
/// the result, or throws RpcError. Handlers run on the daemon's io thread and must not block.
using RpcHandler = std::function<nlohmann::json(const nlohmann::json& params, RpcSession& session)>;

/// The methods the control server dispatches to; later code adds its own with add().
class MethodRegistry {
 public:
  struct Entry {
    RpcHandler handler;
    bool requires_auth = true;  ///< false only for `auth` itself
    std::string summary;        ///< one line for `methods` / docs
  };

  /// Registers `name`; throws std::invalid_argument if it is taken.
  void add(const std::string& name, RpcHandler handler, std::string summary,
           bool requires_auth = true);
  [[nodiscard]] const Entry* find(const std::string& name) const;
  [[nodiscard]] std::vector<std::string> names() const;

 private:
  std::map<std::string, Entry> entries_;
};

}  // namespace cellbench::daemon
