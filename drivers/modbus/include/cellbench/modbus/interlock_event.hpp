#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace cellbench::modbus {

/// The interlock chain changed: it opened (something is open or the PLC link is down) or closed
/// (every input closed on a good poll).
struct InterlockEvent {
  enum class Kind { kOpened, kClosed };
  Kind kind = Kind::kOpened;
  std::string reason;                    ///< "door_closed open", "PLC link down: ...", "all closed"
  std::vector<std::string> open_inputs;  ///< names of open inputs (all when the link is down)
  bool link_down = false;
  std::uint64_t poll = 0;  ///< the poll (InterlockState::update count) that saw the change
};

}  // namespace cellbench::modbus
