#include "cellbench/modbus/modbus_client.hpp"

#include <modbus.h>

#include <cerrno>
#include <cstring>

#include "cellbench/modbus/modbus_error.hpp"

namespace cellbench::modbus {

struct ModbusClient::Ctx {
  explicit Ctx(modbus_t* ctx) : m(ctx) {}
  ~Ctx() { modbus_free(m); }
  Ctx(const Ctx&) = delete;
  Ctx& operator=(const Ctx&) = delete;
  modbus_t* m;
};

ModbusClient::ModbusClient(ModbusLinkConfig config) : config_(std::move(config)) {
  if (config_.unit_id < 0 || config_.unit_id > 247) {
    throw ModbusError("modbus: unit id " + std::to_string(config_.unit_id) + " not in 0..247");
  }
  if (config_.response_timeout_ms < 1) throw ModbusError("modbus: response timeout must be > 0");
  modbus_t* m = nullptr;
  if (config_.kind == ModbusLinkConfig::Kind::kTcp) {
    if (config_.port < 1 || config_.port > 65535) {
      throw ModbusError("modbus: tcp port " + std::to_string(config_.port) + " not in 1..65535");
    }
    m = modbus_new_tcp_pi(config_.host.c_str(), std::to_string(config_.port).c_str());
  } else {
    if (config_.parity != 'N' && config_.parity != 'E' && config_.parity != 'O') {
      throw ModbusError(std::string("modbus: rtu parity must be N, E or O, got ") + config_.parity);
    }
    m = modbus_new_rtu(config_.device.c_str(), config_.baud, config_.parity, config_.data_bits,
                       config_.stop_bits);
  }
  if (m == nullptr)
    throw ModbusError("modbus: cannot create the context for " + describe() + ": " +
                      modbus_strerror(errno));
  if (modbus_set_slave(m, config_.unit_id) != 0) {
    const std::string msg = modbus_strerror(errno);
    modbus_free(m);
    throw ModbusError("modbus: unit id " + std::to_string(config_.unit_id) + ": " + msg);
  }
  const auto ms = static_cast<std::uint32_t>(config_.response_timeout_ms);
  modbus_set_response_timeout(m, ms / 1000, (ms % 1000) * 1000);
  ctx_ = std::make_unique<Ctx>(m);
}

ModbusClient::~ModbusClient() { close(); }

ModbusError ModbusClient::error(const std::string& what) const {
  return ModbusError("modbus " + describe() + ": " + what + ": " + modbus_strerror(errno));
}

void ModbusClient::connect() {
  if (connected_) return;
  if (modbus_connect(ctx_->m) != 0) throw error("connect");
  connected_ = true;
}

void ModbusClient::close() {
  if (!connected_) return;
  modbus_close(ctx_->m);
  connected_ = false;
}

bool ModbusClient::read_bit(BitTable table, int address) {
  if (!connected_) throw ModbusError("modbus " + describe() + ": not connected");
  std::uint8_t bit = 0;
  const int rc = table == BitTable::kCoil ? modbus_read_bits(ctx_->m, address, 1, &bit)
                                          : modbus_read_input_bits(ctx_->m, address, 1, &bit);
  if (rc != 1) {
    throw error(std::string("read ") + (table == BitTable::kCoil ? "coil " : "discrete input ") +
                std::to_string(address));
  }
  return bit != 0;
}

void ModbusClient::write_coil(int address, bool value) {
  if (!connected_) throw ModbusError("modbus " + describe() + ": not connected");
  if (modbus_write_bit(ctx_->m, address, value ? 1 : 0) != 1) {
    throw error("write coil " + std::to_string(address));
  }
}

std::string ModbusClient::describe() const {
  if (config_.kind == ModbusLinkConfig::Kind::kTcp) {
    return "tcp " + config_.host + ":" + std::to_string(config_.port) + " unit " +
           std::to_string(config_.unit_id);
  }
  return "rtu " + config_.device + " " + std::to_string(config_.baud) + " " +
         std::to_string(config_.data_bits) + config_.parity + std::to_string(config_.stop_bits) +
         " unit " + std::to_string(config_.unit_id);
}

}  // namespace cellbench::modbus
