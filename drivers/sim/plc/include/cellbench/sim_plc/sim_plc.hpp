#pragma once

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace cellbench::sim_plc {

struct SimPlcConfig {
  std::string bind = "127.0.0.1";           ///< IPv4 address to listen on
  int port = 0;                             ///< 0: ephemeral (see SimPlc::port())
  std::vector<int> closed_inputs{0, 1, 2};  ///< discrete inputs that start at 1
};

struct SimPlcCounters {
  std::uint64_t requests = 0;  ///< requests answered
  std::uint64_t ignored = 0;   ///< requests dropped while frozen
  std::uint64_t clients = 0;   ///< connections accepted
};

/// A Modbus TCP server standing in for the cell PLC: 65536 coils and 65536 discrete inputs, all
/// 0 except `closed_inputs`. Tests flip discrete inputs, read the coils the master wrote, freeze
/// the server (it keeps the connections and stops answering: a hung PLC) or stop and restart it on
/// the same port (a PLC that went away). One server thread; every method is thread-safe.
class SimPlc {
 public:
  explicit SimPlc(SimPlcConfig config);
  ~SimPlc();
  SimPlc(const SimPlc&) = delete;
  SimPlc& operator=(const SimPlc&) = delete;

  /// Listens (throws std::runtime_error if the port cannot be bound) and serves. After stop(),
  /// start() listens again on the same port.
  void start();
  /// Closes the listener and every connection; joins the thread.
  void stop();
  [[nodiscard]] bool running() const;
  /// The bound port (after the first start()).
  [[nodiscard]] int port() const;

  void set_discrete_input(int address, bool value);
  [[nodiscard]] bool discrete_input(int address) const;
  void set_coil(int address, bool value);
  [[nodiscard]] bool coil(int address) const;
  /// Waits until coil `address` reads `value` (true) or the timeout passes (false).
  bool wait_coil(int address, bool value, std::chrono::milliseconds timeout) const;
  /// Frozen: requests are read and dropped unanswered.
  void set_frozen(bool frozen);
  /// Closes the connected clients (the listener stays).
  void drop_clients();
  [[nodiscard]] SimPlcCounters counters() const;

 private:
  void serve(int listen_fd, int wake_fd);
  struct Impl;
  std::unique_ptr<Impl> impl_;
  SimPlcConfig config_;
  mutable std::mutex mutex_;
  mutable std::condition_variable changed_;
  SimPlcCounters counters_;
  bool frozen_ = false;
  bool drop_ = false;
  bool quit_ = false;
  int port_ = 0;
  int wake_write_ = -1;
  std::thread thread_;
};

}  // namespace cellbench::sim_plc
