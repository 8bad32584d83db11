#pragma once

namespace CLI {
class App;
}

namespace cellbench::sim {

/// Registers `cellbench-sim plc ...`: the simulated cell PLC (Modbus TCP server) whose discrete
/// inputs are flipped with commands on stdin (`di ADDR 0|1`, `coil ADDR`, `freeze on|off`,
/// `drop`, `quit`).
void add_plc_command(CLI::App& app);

}  // namespace cellbench::sim
