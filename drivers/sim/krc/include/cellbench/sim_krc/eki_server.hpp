#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>

#include "cellbench/kuka/eki_messages.hpp"
#include "cellbench/sim_krc/motion_executor.hpp"

namespace cellbench::sim_krc {

/// The EthernetKRL side of the simulated KRC: a TCP server (robot = server, one client at a time,
/// as an EKI server channel) that reads CbMove/CbStop records the way the KRL program's EKI
/// configuration maps them (attribute paths, parsed with pugixml) and writes CbState records.
class EkiServer {
 public:
  /// Returns the refusal text, or nullopt if the move was queued.
  using MoveHandler = std::function<std::optional<std::string>(const SimMove&)>;
  using StopHandler = std::function<void(std::uint32_t id)>;

  EkiServer(std::string bind_host, std::uint16_t port, MoveHandler on_move, StopHandler on_stop);
  ~EkiServer();
  EkiServer(const EkiServer&) = delete;
  EkiServer& operator=(const EkiServer&) = delete;

  void start();
  void stop();
  std::uint16_t port() const;
  /// Thread-safe: queues a CbState record for the connected client (dropped if none).
  void send_state(const kuka::EkiStateMessage& msg);
  std::uint64_t records_rejected() const;
  /// Closes the current client connection (tests: reconnect behaviour).
  void drop_client();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace cellbench::sim_krc
