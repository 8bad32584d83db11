#pragma once

#include <chrono>
#include <optional>
#include <string>
#include <vector>

#include "cellbench/modbus/modbus_transport.hpp"

namespace cellbench::modbus {

/// One interlock input: closed (healthy) when the bit reads `closed_value`.
struct InterlockInput {
  std::string name;  ///< e.g. door_closed, estop_healthy, robot_ready
  BitTable table = BitTable::kDiscreteInput;
  int address = 0;
  bool closed_value = true;  ///< false for an active-low contact
};

/// The PLC outputs cellbench drives (coils); absent addresses are not written.
struct InterlockOutputs {
  std::optional<int> test_running;
  std::optional<int> alarm;
};

struct InterlockMonitorConfig {
  std::vector<InterlockInput> inputs;
  InterlockOutputs outputs;
  std::chrono::milliseconds poll_period{50};
  std::chrono::milliseconds reconnect_min{100};   ///< first retry after a failure
  std::chrono::milliseconds reconnect_max{5000};  ///< back-off doubles up to this
};

}  // namespace cellbench::modbus
