#include "cellbench/modbus/interlock_state.hpp"

#include <stdexcept>

namespace cellbench::modbus {

InterlockState::InterlockState(std::vector<std::string> input_names)
    : names_(std::move(input_names)), inputs_(names_.size()) {}

std::optional<InterlockEvent> InterlockState::update(const std::vector<bool>& closed) {
  if (closed.size() != names_.size()) {
    throw std::invalid_argument("InterlockState::update: " + std::to_string(closed.size()) +
                                " values for " + std::to_string(names_.size()) + " inputs");
  }
  ++polls_;
  link_up_ = true;
  InterlockEvent e;
  for (std::size_t i = 0; i < names_.size(); ++i) {
    inputs_[i] = closed[i];
    if (!closed[i]) e.open_inputs.push_back(names_[i]);
  }
  const bool now_closed = e.open_inputs.empty();
  std::string reason;
  for (const auto& n : e.open_inputs) reason += (reason.empty() ? "" : ", ") + n + " open";
  const bool transition = !reported_ || now_closed != all_closed_;
  all_closed_ = now_closed;
  reason_ = reason;
  if (!transition) return std::nullopt;
  reported_ = true;
  e.kind = now_closed ? InterlockEvent::Kind::kClosed : InterlockEvent::Kind::kOpened;
  e.reason = now_closed ? "all closed" : reason;
  e.poll = polls_;
  return e;
}

std::optional<InterlockEvent> InterlockState::link_down(const std::string& why) {
  ++polls_;
  const bool was_up = link_up_;
  const bool was_closed = all_closed_;
  link_up_ = false;
  all_closed_ = false;
  for (auto& v : inputs_) v.reset();
  reason_ = "PLC link down: " + why;
  if (reported_ && !was_up) return std::nullopt;  // still down: reported with the first failure
  if (reported_ && !was_closed) {
    // Already open for an input; the link loss does not re-open, but keeps the chain open.
    return std::nullopt;
  }
  reported_ = true;
  InterlockEvent e;
  e.kind = InterlockEvent::Kind::kOpened;
  e.reason = reason_;
  e.open_inputs = names_;
  e.link_down = true;
  e.poll = polls_;
  return e;
}

}  // namespace cellbench::modbus
