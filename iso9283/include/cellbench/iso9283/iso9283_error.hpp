#pragma once

#include <stdexcept>
#include <string>

namespace cellbench::iso9283 {

/// What went wrong in an ISO 9283 routine, so callers (CLI, daemon) map errors without parsing
/// messages.
enum class Iso9283ErrorKind {
  kInvalidInput,      ///< NaN/Inf, out-of-range parameter, mismatched sizes, unsorted times
  kInsufficientData,  ///< too few cycles/samples for the characteristic (e.g. n < 2 for an S)
  kDegenerate,        ///< the geometry or data do not define the result (zero-length path, ...)
};

/// The one exception type the iso9283 library throws at its API boundary.
class Iso9283Error : public std::runtime_error {
 public:
  Iso9283Error(Iso9283ErrorKind kind, const std::string& message)
      : std::runtime_error(message), kind_(kind) {}

  [[nodiscard]] Iso9283ErrorKind kind() const noexcept { return kind_; }

 private:
  Iso9283ErrorKind kind_;
};

}  // namespace cellbench::iso9283
