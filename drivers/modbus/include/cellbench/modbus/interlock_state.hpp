#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "cellbench/modbus/interlock_event.hpp"

namespace cellbench::modbus {

/// The interlock logic without I/O: fed with each poll's input values or a link failure, it
/// says whether the chain is closed and reports the open/close transitions. Fail safe: until the
/// first good poll, and whenever the link is down, the chain is open and every input unknown.
class InterlockState {
 public:
  explicit InterlockState(std::vector<std::string> input_names);

  /// A good poll; `closed[i]` is whether input i is closed. Returns the transition, if any.
  std::optional<InterlockEvent> update(const std::vector<bool>& closed);
  /// A failed poll or connect. Returns the transition (only the first failure of a streak).
  std::optional<InterlockEvent> link_down(const std::string& why);

  [[nodiscard]] bool all_closed() const { return all_closed_; }
  [[nodiscard]] bool link_up() const { return link_up_; }
  /// Why the chain is open ("" when closed).
  [[nodiscard]] const std::string& open_reason() const { return reason_; }
  [[nodiscard]] const std::vector<std::string>& names() const { return names_; }
  /// Per input: closed, open, or unknown (nullopt: link down / not polled yet).
  [[nodiscard]] const std::vector<std::optional<bool>>& inputs() const { return inputs_; }
  /// Good and failed polls so far.
  [[nodiscard]] std::uint64_t polls() const { return polls_; }

 private:
  std::vector<std::string> names_;
  std::vector<std::optional<bool>> inputs_;
  bool all_closed_ = false;
  bool link_up_ = false;
  bool reported_ = false;  ///< a first transition has been reported
  std::string reason_ = "PLC not polled yet";
  std::uint64_t polls_ = 0;
};

}  // namespace cellbench::modbus
