#include "cellbench/tracker/tracker_error.hpp"

#include "cellbench/tracker/ndi_messages.hpp"

namespace cellbench::tracker {

NdiDeviceError::NdiDeviceError(const std::string& command, std::uint8_t code)
    : TrackerError("tracker refused " + command + ": ERROR " + ndi_error_message(code)),
      code_(code) {}

}  // namespace cellbench::tracker
