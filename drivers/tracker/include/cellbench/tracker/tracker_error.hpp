#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>

namespace cellbench::tracker {

/// Base of the tracker driver's exceptions: a link or protocol failure that ends a session.
class TrackerError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The tracker answered a set-up command with `ERRORxx`; what() names the command and the code.
class NdiDeviceError : public TrackerError {
 public:
  NdiDeviceError(const std::string& command, std::uint8_t code);
  [[nodiscard]] std::uint8_t code() const { return code_; }

 private:
  std::uint8_t code_;
};

}  // namespace cellbench::tracker
