#pragma once

#include <stdexcept>
#include <string>

namespace cellbench::calib {

/// What went wrong in a calibration routine; lets callers (the CLI, the daemon) map errors to exit
/// codes and API error data without parsing messages.
enum class CalibErrorKind {
  kInvalidInput,    ///< mismatched sizes, NaN/Inf, non-positive weights, too few pairs
  kDegenerate,      ///< the geometry does not determine the result (coincident or collinear points)
  kUnidentifiable,  ///< a pose set that leaves some parameter undetermined
  kNotConverged,    ///< an iterative solver did not converge
};

/// The one exception type the calib library throws at its API boundary. The message names the
/// problem (and the pair index where there is one).
class CalibError : public std::runtime_error {
 public:
  CalibError(CalibErrorKind kind, const std::string& message)
      : std::runtime_error(message), kind_(kind) {}

  [[nodiscard]] CalibErrorKind kind() const noexcept { return kind_; }

 private:
  CalibErrorKind kind_;
};

}  // namespace cellbench::calib
