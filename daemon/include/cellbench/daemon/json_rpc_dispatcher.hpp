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
  /// Deepest nesting of arrays/objects a request may have (the request object itself is level 1).
  /// Deeper requests get -32700 (the parser refuses them): copying or printing a deeply nested
  /// value recurses once per level, and a 1 MiB line can nest 500 000 levels, enough to overflow
  /// the io thread's stack.
  static constexpr int kMaxDepth = 64;

  explicit JsonRpcDispatcher(const MethodRegistry& registry) : registry_(registry) {}

  [[nodiscard]] std::optional<std::string> handle_line(std::string_view line,
                                                       RpcSession& session) const;

  /// An error response with id null (used for oversized lines).
  static std::string error_line(int code, const std::string& message);

 private:
  const MethodRegistry& registry_;
};

}  // namespace cellbench::daemon
