#pragma once

#include <stdexcept>
#include <string>

namespace cellbench::daemon {

/// JSON-RPC 2.0 error codes used by the control API (docs/api.md).
namespace rpc_code {
inline constexpr int kParseError = -32700;
inline constexpr int kInvalidRequest = -32600;
inline constexpr int kMethodNotFound = -32601;
inline constexpr int kInvalidParams = -32602;
inline constexpr int kInternalError = -32603;
inline constexpr int kUnauthorized = -32001;       ///< TCP client has not sent a valid `auth`
inline constexpr int kNotFound = -32004;           ///< e.g. runs.get of an unknown id
inline constexpr int kNoActiveRun = -32010;        ///< run.pause/resume/abort without a run
inline constexpr int kInvalidTransition = -32011;  ///< the run state machine refused the event
inline constexpr int kBusy = -32012;               ///< a run is already active
inline constexpr int kNoCalibration = -32013;      ///< a test needs a calibration: calibrate first
inline constexpr int kExportFailed = -32020;       ///< runs.export cannot create or write its files
}  // namespace rpc_code

/// Thrown by method handlers; becomes the JSON-RPC error object of the response.
class RpcError : public std::runtime_error {
 public:
  RpcError(int code, const std::string& message) : std::runtime_error(message), code_(code) {}
  [[nodiscard]] int code() const { return code_; }

 private:
  int code_;
};

}  // namespace cellbench::daemon
