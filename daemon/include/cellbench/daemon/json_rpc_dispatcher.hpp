#pragma once

#include <optional>
#include <string>
#include <string_view>

#include "cellbench/daemon/method_registry.hpp"

namespace cellbench::daemon {

/// Turns one request line into its response line (JSON-RPC 2.0, batches included), independent of
/// any socket. Returns nothing for notifications (requests without id). Never throws.
class JsonRpcDispatcher {
 public:
  explicit JsonRpcDispatcher(const MethodRegistry& registry) : registry_(registry) {}

  [[nodiscard]] std::optional<std::string> handle_line(std::string_view line,
                                                       RpcSession& session) const;

  /// An error response with id null (used for oversized lines).
  static std::string error_line(int code, const std::string& message);

 private:
  const MethodRegistry& registry_;
};

}  // namespace cellbench::daemon
